"""End-to-end reliability: injection, interrupts, cache integrity, isolation, determinism, plugins.

Unit-level versions of several of these live beside their modules (test_report.py for
escaping, test_cache.py for damaged entries, test_engine.py for backends); here each is
driven through `audit verify` as a user runs it, in-process or in real subprocesses.
"""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from audit import claims as claim_model
from audit import cli, documents, engine, execution, registry, spec
from audit.cache import Cache, CacheWarning
from audit.errors import ExitCode, PluginError, SpecErrors, UnknownNameError
from audit.report import REPORT_FILES, STATISTICS_FILE
from audit.results import CacheStats, ClaimResult

TOY = Path(__file__).parent / "data" / "toy_claims"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\n"
VOLATILE = {"created", "wall_time_s", "environment", "cache"}
RUN_VOLATILE = {"seconds", "cache_hit"}  # runs.csv columns that differ between runs


def _json(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text(encoding="utf-8"))


def _stable(results: dict[str, Any]) -> str:
    """Return results.json without its volatile fields, as canonical text."""
    return json.dumps({k: v for k, v in results.items() if k not in VOLATILE}, sort_keys=True)


def _stable_runs(path: Path) -> list[dict[str, str]]:
    """Return runs.csv rows without their volatile columns, in run-id order."""
    with path.open(newline="", encoding="utf-8") as fh:
        rows = [{k: v for k, v in row.items() if k not in RUN_VOLATILE}
                for row in csv.DictReader(fh)]
    return sorted(rows, key=lambda r: r["run_id"])


def _run_entries(cache_dir: Path) -> list[Path]:
    """Return the run entries of a cache folder (`XX/KEY.json`; figures keep their own)."""
    return sorted(p for p in cache_dir.glob("??/*.json") if p.stem.startswith(p.parent.name))


def _entries_are_valid(cache_dir: Path) -> int:
    """Assert every run entry passes its checksum and no temporary file is left; count them."""
    assert not [p for p in cache_dir.rglob("*.tmp")]
    files = _run_entries(cache_dir)
    cache = Cache(cache_dir)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        for p in files:
            assert cache.get(p.stem) is not None, p
    return len(files)


# --------------------------------------------------------------------------- injection

PAYLOAD = ('<script>alert("x")</script><img src=x onerror=alert(1)> **bold** _em_ '
           '[link](javascript:alert(2)) | pipe | `tick` ]]></system-out><x a="1"/> '
           "&amp; 'q' @someone <!-- c --> $(rm -rf ~)")
NL = "\n"
INJECTED = f"""\
id: toy-injection
title: {json.dumps("Title " + PAYLOAD)}
source: {{paper: {json.dumps("paper " + PAYLOAD)}, location: {json.dumps("loc " + PAYLOAD)}}}
statement: {json.dumps("Statement " + PAYLOAD + NL + "# not a heading" + NL + "| a | b |")}
kind: value
conditions:
  m: {{solver: toy_normal, maps: [1], params: {{mode: {json.dumps(PAYLOAD)}}},
       label: {json.dumps("label " + PAYLOAD)}}}
seeds: 3
condition: m
metric: score
unit: {json.dumps("unit " + PAYLOAD)}
expect: {{value: 0.0, tolerance: {{absolute: 100}}, reason: {json.dumps("reason " + PAYLOAD)}}}
expected: {{verdict: reproduced, reason: {json.dumps("expected " + PAYLOAD)}}}
notes: {json.dumps("Notes " + PAYLOAD)}
tags: [toy, injection]
"""


class _Tags(HTMLParser):
    """Collect the tags and attributes a browser would build from a page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: set[str] = set()
        self.attrs: set[str] = set()
        self.img_srcs: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.add(tag)
        self.attrs.update(name for name, _ in attrs)
        if tag == "img":
            self.img_srcs.append(dict(attrs).get("src") or "")


def test_claim_text_is_inert_in_every_output_format(write_claim, tmp_path: Path) -> None:
    out = tmp_path / "reports"
    path = write_claim(INJECTED)
    assert cli.main(["verify", str(path), "--out", str(out), "--jobs", "1"]) == ExitCode.OK
    files = {p.name for p in out.iterdir()}
    assert {"index.html", "report.md", "junit.xml", "results.json", "runs.csv"} <= files

    # HTML: no element or event handler from the claim; the text shown escaped.
    page = (out / "index.html").read_text(encoding="utf-8")
    parser = _Tags()
    parser.feed(page)
    assert not parser.tags & {"script", "svg", "x", "iframe", "object", "embed"}
    # The only images are the figures, as SVG data URIs (inert: no script, no navigation).
    assert all(src.startswith("data:image/svg+xml;base64,") for src in parser.img_srcs)
    assert not {a for a in parser.attrs if a.startswith("on")}
    assert "&lt;script&gt;alert(" in page and "<script" not in page.lower()
    assert 'href="javascript:' not in page.lower()

    # Markdown: no raw HTML, link, emphasis, mention or extra table cell from the claim.
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "<script" not in md and "<img" not in md and "<x " not in md
    assert "[link](javascript" not in md and "**bold**" not in md and "@someone" not in md
    assert "\n# not a heading" not in md
    rows = [ln for ln in md.splitlines() if ln.startswith("| **")]
    assert len(rows) == 1 and rows[0].count("|") - rows[0].count("\\|") == 9, rows

    # JUnit: well-formed XML whose text round-trips exactly (CDATA end included).
    root = ET.parse(out / "junit.xml").getroot()
    (case,) = list(root.iter("testcase"))
    assert case.get("name") == "toy-injection"
    texts = [t for el in root.iter() for t in (el.text or "", *el.attrib.values())]
    assert any(PAYLOAD in t for t in texts)  # "]]></system-out>" included, intact

    # JSON and CSV: data, round-tripped exactly.
    (claim,) = _json(out / "results.json")["claims"]
    assert claim["title"] == "Title " + PAYLOAD and claim["unit"] == "unit " + PAYLOAD
    assert claim["source"]["location"] == "loc " + PAYLOAD
    with (out / "runs.csv").open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 and all(json.loads(r["params"])["mode"] == PAYLOAD for r in rows)


# --------------------------------------------------------------------------- interrupts

SLOW = HEAD + """\
id: toy-slow-six
kind: value
conditions:
  m: {solver: toy_slow, maps: [1, 2, 3, 4, {offset: 0.5}, {offset: 1.5}],
      params: {seconds: 0.25}}
condition: m
metric: score
expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: exact}
"""


@pytest.mark.parametrize(("signum", "code", "jobs"), [
    (signal.SIGINT, 130, 1), (signal.SIGTERM, 143, 1),
    (signal.SIGINT, 130, 2), (signal.SIGTERM, 143, 2),
], ids=["sigint-j1", "sigterm-j1", "sigint-j2", "sigterm-j2"])
def test_interrupt_keeps_report_and_cache_and_the_next_run_resumes(
        tmp_path: Path, audit_env, signum: int, code: int, jobs: int) -> None:
    claims = tmp_path / "slow.yaml"
    claims.write_text(SLOW)
    out, cache = tmp_path / "reports", tmp_path / "c"
    out.mkdir()
    previous = {"results.json": '{"previous": true}\n', "index.html": "<p>previous</p>\n"}
    for name, text in previous.items():
        (out / name).write_text(text)
    proc = subprocess.Popen(
        [sys.executable, "-m", "audit", "verify", str(claims), "--out", str(out),
         "--jobs", str(jobs), "--plugin", "toy_solvers", "--cache-dir", str(cache)],
        env=audit_env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline and proc.poll() is None and not _run_entries(cache):
        time.sleep(0.02)  # until the first run is in the cache: mid-run
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code, (proc.returncode, err)
    assert "Traceback" not in err
    # The previous report is intact, no staging folder is left, the cache is consistent.
    assert {p.name: p.read_text() for p in out.iterdir()} == previous
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".reports.")]
    stored = _entries_are_valid(cache)
    assert 1 <= stored < 6
    # The next run resumes: what was stored is a hit, only the rest is computed.
    assert cli.main(["verify", str(claims), "--out", str(out), "--jobs", "1",
                     "--cache-dir", str(cache)]) == ExitCode.OK
    results = _json(out / "results.json")
    assert results["cache"] == {"hits": stored, "misses": 6 - stored, "damaged": 0,
                                "disabled": False}
    assert _entries_are_valid(cache) == 6


# --------------------------------------------------------------------------- cache integrity

def _damage(entries: list[Path]) -> dict[str, Path]:
    """Damage five cache entries five ways (whatever the entry format); return which is which."""
    how = dict(zip(["truncated", "corrupted", "foreign", "garbage", "empty"], entries,
                   strict=True))
    data = how["truncated"].read_bytes()
    how["truncated"].write_bytes(data[: len(data) // 2])
    text = how["corrupted"].read_text()
    at = next(i for i in range(text.index('"metrics"'), len(text)) if text[i].isdigit())
    # A plausible number, still valid JSON: only the checksum can tell.
    how["corrupted"].write_text(text[:at] + str((int(text[at]) + 1) % 10) + text[at + 1:])
    text = how["foreign"].read_text()
    how["foreign"].write_text(re.sub(r'("format":\s*)\d+', r"\g<1>99", text, count=1))
    how["garbage"].write_bytes(b"\x00\xff\xfe garbage")
    how["empty"].write_text("")
    return how


def test_damaged_cache_entries_are_recomputed_with_a_warning(tmp_path: Path, capsys) -> None:
    out, cache = tmp_path / "r", tmp_path / "c"
    argv = ["verify", str(TOY), "--out", str(out), "--jobs", "1", "--cache-dir", str(cache)]
    assert cli.main(argv) == ExitCode.OK
    first, first_runs = _json(out / "results.json"), _stable_runs(out / "runs.csv")
    entries = _run_entries(cache)
    how = _damage(entries[:5])
    capsys.readouterr()
    assert cli.main(argv) == ExitCode.OK
    printed = capsys.readouterr()
    err = printed.err
    assert "5 damaged cache entries recomputed" in " ".join(printed.out.split())
    warned = [ln for ln in err.splitlines() if ln.startswith("audit: warning: cache entry")]
    assert len(warned) == 5, err
    for path in how.values():
        assert sum(str(path) in ln for ln in warned) == 1, (path, warned)
    assert "Traceback" not in err
    second = _json(out / "results.json")
    assert second["cache"] == {"hits": len(entries) - 5, "misses": 5, "damaged": 5,
                               "disabled": False}
    assert "5 damaged cache entries recomputed" in (out / "index.html").read_text()
    assert _stable(second) == _stable(first)
    assert _stable_runs(out / "runs.csv") == first_runs
    assert _entries_are_valid(cache) == len(entries)  # rewritten


def test_two_verify_processes_sharing_one_cache(tmp_path: Path, audit_env) -> None:
    cache = tmp_path / "shared"
    procs = [subprocess.Popen(
        [sys.executable, "-m", "audit", "verify", str(TOY), "--out", str(tmp_path / f"r{i}"),
         "--jobs", "1", "--plugin", "toy_solvers", "--cache-dir", str(cache)],
        env=audit_env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for i in (0, 1)]
    for proc in procs:
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == ExitCode.OK, err
        assert "warning" not in err and "Traceback" not in err
    a, b = _json(tmp_path / "r0" / "results.json"), _json(tmp_path / "r1" / "results.json")
    assert _stable(a) == _stable(b)
    stored = _entries_are_valid(cache)
    assert stored == a["cache"]["hits"] + a["cache"]["misses"]
    # A third verification finds every run, intact.
    third, _ = engine.verify(spec.load_claims([TOY]), cache=Cache(cache), jobs=1)
    assert third.cache == CacheStats(hits=stored, misses=0, damaged=0)


# --------------------------------------------------------------------------- isolation

def _value(claim_id: str, cond: str, value: float = 1.0, tol: float = 0.1) -> str:
    return (f"- id: {claim_id}\n  title: t\n  source: {{paper: p, location: l}}\n"
            f"  statement: s\n  kind: value\n  conditions: {{m: {cond}}}\n  condition: m\n"
            f"  metric: score\n  expect: {{value: {value}, tolerance: {{absolute: {tol}}}, "
            f"reason: r}}\n")


ISOLATION = "".join([
    _value("iso-raises", "{solver: toy_fail, maps: [1], seeds: 2}"),
    _value("iso-exits", "{solver: toy_exit, maps: [1]}"),
    _value("iso-garbage", "{solver: toy_garbage, maps: [1]}"),
    _value("iso-nan", "{solver: toy_garbage, maps: [1], params: {kind: nan}}"),
    _value("iso-slow", "{solver: toy_slow, maps: [1], params: {seconds: 30.0}}"),
    _value("iso-good", "{solver: toy_const, maps: [1, 2]}", 13.125, 0.7),
    _value("iso-good-stochastic", "{solver: toy_normal, maps: [1], seeds: 4}", 0.0, 5.0),
])
HARD_EXIT = _value("iso-kills-worker", "{solver: toy_exit, maps: [1], params: {hard: true}}")


@pytest.mark.parametrize("jobs", [1, 2])
def test_failing_exiting_and_slow_solvers_fail_only_their_claims(write_claim, tmp_path: Path,
                                                                 jobs: int) -> None:
    # With worker processes, a solver may even kill its worker (os._exit).
    done = tmp_path / "slow-finished"
    claims = ISOLATION.replace("params: {seconds: 30.0}",
                               f"params: {{seconds: 30.0, done_file: '{done}'}}")
    path = write_claim(claims + (HARD_EXIT if jobs > 1 else ""))
    out = tmp_path / "r"
    code = cli.main(["verify", str(path), "--out", str(out), "--jobs", str(jobs), "--no-cache",
                     "--timeout", "1"])
    # The 30 s solver was stopped at its limit, not waited for: it never got to finish.
    assert not done.exists()
    assert code == ExitCode.UNEXPECTED
    by_id = {c["id"]: c for c in _json(out / "results.json")["claims"]}
    good = {"iso-good", "iso-good-stochastic"}
    assert {k for k, c in by_id.items() if c["verdict"] == "reproduced"} == good
    assert all(c["verdict"] == "error" and c["error"] for k, c in by_id.items() if k not in good)
    assert "toy solver failed on purpose" in by_id["iso-raises"]["error"]
    assert "SystemExit" in by_id["iso-exits"]["error"]
    assert "must be a dict" in by_id["iso-garbage"]["error"]
    assert "finite" in by_id["iso-nan"]["error"]
    assert "1 s" in by_id["iso-slow"]["error"]
    if jobs > 1:
        assert "WorkerDied" in by_id["iso-kills-worker"]["error"]


def test_spec_bounds_are_enforced_before_anything_is_built(write_claim,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    # The bounds in one place, so docs/claims.md's "Limits" stay true.
    assert documents.MAX_FILE_BYTES == 1_000_000 and documents.MAX_DEPTH == 40
    assert documents.MAX_ALIASES == 200 and documents.MAX_EXPANDED_NODES == 200_000
    assert claim_model.MAX_SEEDS == 1000 and claim_model.MAX_PERMUTATIONS == 1_000_000
    assert spec.MAX_RUNS_PER_CLAIM == 200_000
    # Parameter and map bounds are the solvers' and the domain's own (`audit solvers`).
    # An out-of-bounds map is reported without being built (it would take minutes).
    path = write_claim(HEAD + """\
id: huge-map
kind: value
conditions: {m: {solver: astar, maps: [{random: {size: 450, density: 0.9, seed: 0}}]}}
condition: m
metric: distance
expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: r}
""")
    from audit.domains.gridworld.maps import GridMap

    def built(*args: object, **kwargs: object) -> None:
        raise AssertionError("validation built the out-of-bounds map")

    monkeypatch.setattr(GridMap, "random", built)
    with pytest.raises(SpecErrors) as info:
        spec.load_claims([path])
    (line,) = info.value.lines()
    assert "a 'size' in [2, 200]" in line


# --------------------------------------------------------------------------- determinism

GRID = """\
- id: grid-heuristic-init
  title: Heuristic initialisation at 50 episodes
  source: {paper: p, location: Table 7}
  statement: s
  kind: significance
  seeds: 3
  conditions:
    heuristic: {solver: q_learning, maps: [1, 2], params: {episodes: 50, init: heuristic}}
    zero: {solver: q_learning, maps: [1, 2], params: {episodes: 50, init: zero}}
  a: heuristic
  b: zero
  metric: success
  permutations: 2000
  expect: significant
- id: grid-heuristic-distance
  title: Distance of the heuristic agent
  source: {paper: p, location: Table 7}
  statement: s
  kind: value
  seeds: 3
  conditions:
    heuristic: {solver: q_learning, maps: [1, 2], params: {episodes: 50, init: heuristic}}
  condition: heuristic
  metric: episodes
  expect: {value: 50, tolerance: {absolute: 0.5}, reason: every run trains 50 episodes}
"""


@pytest.fixture(scope="module")
def mixed_claims(tmp_path_factory) -> list[claim_model.LoadedClaim]:
    """Return the toy claims plus two small real grid-world (Q-learning) claims."""
    path = tmp_path_factory.mktemp("grid") / "grid.yaml"
    path.write_text(GRID)
    return spec.load_claims([TOY, path])


def test_results_are_identical_across_runs_jobs_and_dask(mixed_claims, tmp_path: Path) -> None:
    paths = [str(TOY), str(Path(mixed_claims[-1].file))]
    reports = {}
    for name, extra in [("first", ["--jobs", "1"]), ("again", ["--jobs", "1"]),
                        ("jobs2", ["--jobs", "2"]), ("dask", ["--scheduler", "local",
                                                              "--jobs", "2"])]:
        out = tmp_path / name
        code = cli.main(["verify", *paths, "--out", str(out), "--no-cache", *extra,
                         *[f"--select={g}" for g in ("grid-*", "stats", "stochastic", "toy-all")]])
        assert code in (ExitCode.OK, ExitCode.UNEXPECTED)
        reports[name] = (_stable(_json(out / "results.json")), _stable_runs(out / "runs.csv"))
    first = reports.pop("first")
    for name, got in reports.items():
        assert got[0] == first[0], name
        assert got[1] == first[1], name
    assert any(r["solver"] == "q_learning" for r in first[1])


def _claim_numbers(result: ClaimResult) -> str:
    """Return a claim's result without what depends on the whole verification.

    Holm and BH adjust p across every significance test of a verification (by design), so
    `p_adjusted` and the `multiple_testing` finding are left out.
    """
    claim = result.to_json()
    claim["evidence"].pop("p_adjusted", None)
    claim["findings"] = [f for f in claim["findings"] if f["kind"] != "multiple_testing"]
    return json.dumps(claim, sort_keys=True)


def test_a_runs_numbers_do_not_depend_on_its_neighbours(mixed_claims) -> None:
    grid = [c for c in mixed_claims if c.id.startswith("grid-")]
    sig = [c for c in mixed_claims if c.id == "toy-significant"]
    alone, _ = engine.verify([*grid, *sig], cache=Cache(enabled=False), jobs=1)
    mixed, runs = engine.verify(list(reversed(mixed_claims)), cache=Cache(enabled=False), jobs=1)
    first = {c.id: _claim_numbers(c) for c in alone.claims}
    second = {c.id: _claim_numbers(c) for c in mixed.claims}
    assert first == {k: second[k] for k in first}
    # The two grid claims share the heuristic runs, and they ran once.
    shared = [c for c in runs["claim_ids"] if c == "grid-heuristic-distance;grid-heuristic-init"]
    assert len(shared) == 6


# --------------------------------------------------------------------------- plugins

EVIL = "from pathlib import Path\nPath('plugin-marker').write_text('imported')\n"


@pytest.fixture
def bait(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Put an importable evil.py (and pkg/evil.py) where a careless import would find it."""
    (tmp_path / "evil.py").write_text(EVIL)
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "evil.py").write_text(EVIL)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path / "plugin-marker"


@pytest.mark.parametrize("ref", ["evil.py:run", "pkg.evil.py:run", "evil.pyc:run",
                                 "./evil.py:run", "/tmp/evil:run", "pkg/evil:run",
                                 "evil.py", "C:\\evil:run"])
def test_file_like_solver_references_are_refused_unimported(bait: Path, ref: str) -> None:
    with pytest.raises((PluginError, UnknownNameError), match="'solver' must"):
        registry.get_solver(ref)
    assert not bait.exists() and "evil" not in sys.modules and "pkg" not in sys.modules


@pytest.mark.parametrize("plugin", ["evil.py", "./evil.py", "/tmp/evil", "pkg/evil", "evil:run"])
def test_file_like_plugin_options_are_refused(bait: Path, plugin: str, capsys,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    assert cli.main(["validate", str(TOY), "--plugin", plugin]) == ExitCode.USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("audit: error: 'plugin' must be a dotted module name")
    monkeypatch.setenv("AUDIT_PLUGINS", plugin)
    assert cli.main(["validate", str(TOY)]) == ExitCode.USAGE
    assert not bait.exists()


def test_a_dotted_plugin_module_is_code_execution_by_design(
        bait: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The documented contract (docs/reliability.md, "Security"): naming a module runs it.
    monkeypatch.delitem(sys.modules, "pkg.evil", raising=False)
    monkeypatch.delitem(sys.modules, "pkg", raising=False)
    try:
        registry.load_plugin_module("pkg.evil")
        assert bait.exists()
    finally:
        sys.modules.pop("pkg.evil", None)
        sys.modules.pop("pkg", None)


# --------------------------------------------------------------------------- plugins, as users

PLUGIN_CLAIM = """\
id: plugin-claim
kind: value
conditions: {{m: {{solver: "{ref}", maps: [1]}}}}
condition: m
metric: score
expect: {{value: 1, tolerance: {{absolute: 0.1}}, reason: r}}
"""


@pytest.mark.parametrize("ref", ["sys:exit", "os:abort", "signal:pause", "http.server:test"])
@pytest.mark.parametrize("command", ["validate", "verify"])
def test_a_plugin_reference_cannot_end_hang_or_serve(tmp_path: Path, audit_env, ref: str,
                                                     command: str) -> None:
    # Before: exit 0 with nothing run, an abort, a hang, a server on 0.0.0.0:8000.
    claim = tmp_path / "claim.yaml"
    claim.write_text(HEAD + PLUGIN_CLAIM.format(ref=ref))
    out = tmp_path / "r"
    try:
        res = subprocess.run([sys.executable, "-m", "audit", command, str(claim),
                              *(["--out", str(out)] if command == "verify" else [])],
                             env=audit_env, cwd=tmp_path, capture_output=True, text=True,
                             timeout=60, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{ref} hung `audit {command}`")
    assert res.returncode == ExitCode.USAGE, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 2 and lines[0].startswith(f"{claim}:6: conditions.m.solver:")
    assert "expected a declared solver: a SolverInfo" in lines[0]
    assert res.stdout == "" and not out.exists()


# --------------------------------------------------------------------------- publishing

def _report_ids(out: Path) -> dict[str, set[str]]:
    """Return, per report file, which of the race claim ids it mentions."""
    ids = ("race-one", "race-two")
    return {name: {i for i in ids if i in (out / name).read_text(encoding="utf-8")}
            for name in ("index.html", "report.md", "results.json", "runs.csv", "junit.xml")}


RACE = "{solver: toy_const, maps: [1]}"


def _assert_whole(out: Path, allowed: set[str]) -> str:
    """Assert every report file comes from one and the same run; return that run's claim."""
    found = _report_ids(out)
    distinct = {frozenset(v) for v in found.values()}
    assert len(distinct) == 1, found
    (ids,) = distinct
    assert len(ids) == 1 and ids <= allowed, found
    return next(iter(ids))


def _leftovers(parent: Path, name: str) -> list[str]:
    return sorted(p.name for p in parent.iterdir()
                  if p.name.startswith(f".{name}.") and not p.name.endswith(".lock"))


def test_two_verifies_on_one_out_leave_one_whole_report(tmp_path: Path, audit_env) -> None:
    out = tmp_path / "reports"
    procs = []
    for claim_id in ("race-one", "race-two"):
        claim = tmp_path / f"{claim_id}.yaml"
        claim.write_text(_value(claim_id, RACE, 12.5))
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "audit", "verify", str(claim), "--out", str(out), "-j", "1",
             "--plugin", "toy_solvers", "--cache-dir", str(tmp_path / f"c-{claim_id}")],
            env=audit_env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True))
    for proc in procs:
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == ExitCode.OK, err
    _assert_whole(out, {"race-one", "race-two"})
    assert _leftovers(tmp_path, "reports") == []


def test_a_writer_waits_for_the_one_holding_the_lock(tmp_path: Path) -> None:
    import threading

    from filelock import FileLock

    from audit.report.output import lock_path, publish

    out = tmp_path / "reports"
    started = threading.Event()

    def write(staging: Path) -> None:
        started.set()
        (staging / "results.json").write_text("{}")

    with FileLock(lock_path(out)):
        worker = threading.Thread(target=publish, args=(out, write))
        worker.start()
        # Not a timing assertion: the writer must not start at all while the lock is held.
        assert not started.wait(1.0) and not out.exists()
    worker.join(30)
    assert started.is_set() and (out / "results.json").read_text() == "{}"


KILL_HOOK = """\
import os
import time
from pathlib import Path

# Pause for ever after the K-th rename into the report's parent folder, so the test can
# SIGKILL the writer exactly there.
K, ROOT, MARK = (int(os.environ["HOOK_K"]), os.environ["HOOK_ROOT"], os.environ["HOOK_MARK"])
_count = 0


def _hook(fn):
    def wrapped(*args, **kwargs):
        global _count
        result = fn(*args, **kwargs)
        if len(args) > 1 and str(args[1]).startswith(ROOT):
            _count += 1
            if _count == K:
                Path(MARK).write_text(fn.__name__)
                time.sleep(120)
        return result
    return wrapped


os.replace, os.rename = _hook(os.replace), _hook(os.rename)
try:
    import audit.report.output as _output
except ImportError:
    _output = None
if _output is not None and hasattr(_output, "_exchange"):
    _output._exchange = _hook(_output._exchange)
"""


# The files a verify writes into its staging folder: the report's and the calibration page.
_WRITTEN = len(REPORT_FILES) + 1


@pytest.mark.parametrize("k", [2, _WRITTEN, _WRITTEN + 1],
                         ids=["mid-files", "last-file", "after-the-swap"])
def test_a_sigkill_mid_publish_leaves_one_whole_report_and_the_next_run_cleans_up(
        tmp_path: Path, audit_env, k: int) -> None:
    # The files are written, then swapped in; before, each was moved in on its own, so a
    # kill after the first move left a mixed report and a `.reports.partial-*` folder for ever.
    out, pub = tmp_path / "pub" / "reports", tmp_path / "pub"
    old_claim, new_claim = tmp_path / "race-one.yaml", tmp_path / "race-two.yaml"
    old_claim.write_text(_value("race-one", RACE, 12.5))
    new_claim.write_text(_value("race-two", RACE, 12.5))
    args = ["--out", str(out), "-j", "1", "--no-cache"]
    assert cli.main(["verify", str(old_claim), *args]) == ExitCode.OK
    (out / ".gitkeep").write_text("")
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "kill_hook.py").write_text(KILL_HOOK)
    mark = tmp_path / "mark"
    env = {**audit_env, "HOOK_K": str(k), "HOOK_ROOT": str(pub), "HOOK_MARK": str(mark),
           "PYTHONPATH": os.pathsep.join([str(tmp_path / "hook"), audit_env["PYTHONPATH"]])}
    proc = subprocess.Popen([sys.executable, "-m", "audit", "verify", str(new_claim), *args,
                             "--plugin", "toy_solvers", "--plugin", "kill_hook"],
                            env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None and not mark.exists():
        time.sleep(0.02)
    assert mark.exists(), proc.communicate()
    proc.kill()
    proc.communicate(timeout=30)
    assert _assert_whole(out, {"race-one", "race-two"}) == (
        "race-two" if k > _WRITTEN else "race-one")
    assert (out / ".gitkeep").exists()
    # The next writer removes what the killed one left and publishes whole.
    assert cli.main(["verify", str(new_claim), *args]) == ExitCode.OK
    assert _assert_whole(out, {"race-two"}) == "race-two"
    assert _leftovers(pub, "reports") == [] and (out / ".gitkeep").exists()


def test_the_default_reports_folder_keeps_its_tracked_gitkeep(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "reports").mkdir()
    (tmp_path / "reports" / ".gitkeep").write_text("")
    claim = tmp_path / "claims" / "race-one.yaml"
    claim.parent.mkdir()
    claim.write_text(_value("race-one", RACE, 12.5))
    for _ in range(2):
        assert cli.main(["verify", "claims", "-j", "1"]) == ExitCode.OK
    assert sorted(p.name for p in (tmp_path / "reports").iterdir()) == sorted(
        [".gitkeep", *REPORT_FILES, STATISTICS_FILE])
    assert _leftovers(tmp_path, "reports") == []


# --------------------------------------------------------------------------- limits

def _slow_seed(map_obj, *, seed=None, slow=3):
    if seed == slow:
        time.sleep(3.0)
    return {"score": float(seed)}


def _slow_seed_batch(maps, seeds, **params):
    return [_slow_seed(m, seed=s, **params) for m, s in zip(maps, seeds, strict=True)]


def test_the_timeout_applies_to_each_run_inside_a_batch() -> None:
    # Before, a batch of n runs had n times the limit, so a run 3x over it passed unnoticed.
    items = [(f"k{s}", None, s) for s in range(6)]
    out = execution._run_chunk(_slow_seed, _slow_seed_batch, {"slow": 3}, items, 1.0)
    errors = {key: error for key, _, error, _ in out}
    assert errors.pop("k3").startswith("ClaimTimeout: 'run' must finish within 1 s")
    assert set(errors.values()) == {None}
    # Without a slow run the batch is used as it is, and gives the same numbers.
    fast = execution._run_chunk(_slow_seed, _slow_seed_batch, {"slow": -1}, items, 1.0)
    assert [m["score"] for _, m, _, _ in fast] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]


def test_jobs_never_exceed_the_usable_cores() -> None:
    cores = execution.usable_cores()
    assert execution.resolve_jobs(cores + 22) == cores
    assert execution.resolve_jobs(None) == execution.resolve_jobs(0) == cores
    assert execution.resolve_jobs(-1) == cores
    assert execution.resolve_jobs(1) == 1


# --------------------------------------------------------------------------- input hygiene

GOOD_CLAIM = _value("good", "{solver: toy_const, maps: [1]}", 12.5)
SECRET = "aws_secret_access_key = AKIAIOSFODNN7EXAMPLE/wJalrXUtnFEMI/K7MDENG/bPxRfiCY"


def _validate(paths: list[Path], capsys) -> tuple[int, str, str]:
    code = cli.main(["validate", *map(str, paths), "--plugin", "toy_solvers"])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_link_out_of_the_claims_folder_is_refused_unread(tmp_path: Path, capsys) -> None:
    secret = tmp_path / "home" / ".aws" / "credentials"
    secret.parent.mkdir(parents=True)
    secret.write_text(SECRET + "\n")
    claims = tmp_path / "claims"
    claims.mkdir()
    (claims / "good.yaml").write_text(GOOD_CLAIM)
    (claims / ".kept").mkdir()  # hidden: not collected itself, but a link may point in it
    (claims / ".kept" / "other.yaml").write_text(GOOD_CLAIM.replace("good", "other"))
    (claims / "inside.yaml").symlink_to(claims / ".kept" / "other.yaml")  # fine: inside
    (claims / "leak.yaml").symlink_to(secret)
    code, _, err = _validate([claims], capsys)
    assert code == ExitCode.USAGE
    line, _ = err.splitlines()
    assert line == (f"{claims / 'leak.yaml'}: file: expected a file inside {str(claims)!r}, "
                    f"got a symbolic link to a file outside it")
    assert "AKIA" not in err and "aws" not in err
    (claims / "leak.yaml").unlink()
    code, out, _ = _validate([claims], capsys)
    assert code == ExitCode.OK and "2 claims in 2 files" in out  # ... duplicate ids aside


def test_a_document_that_is_not_a_claim_is_not_echoed(tmp_path: Path, capsys) -> None:
    path = tmp_path / "key.yaml"
    path.write_text(SECRET + "\n")
    code, _, err = _validate([path], capsys)
    assert code == ExitCode.USAGE and "AKIA" not in err
    assert err.splitlines()[0].endswith("got a plain str value")


def test_hidden_paths_are_skipped_and_suffixes_match_in_any_case(tmp_path: Path,
                                                                 capsys) -> None:
    claims = tmp_path / "claims"
    for rel in (".git/objects/x.yaml", "._good.yaml", ".hidden.yml", "sub/.cache/y.yaml"):
        (claims / rel).parent.mkdir(parents=True, exist_ok=True)
        (claims / rel).write_text("not: [a claim\n")  # an error if it were loaded
    (claims / "UPPER.YAML").write_text(GOOD_CLAIM.replace("good", "upper"))
    (claims / "sub" / "Mixed.Yml").write_text(GOOD_CLAIM.replace("good", "mixed"))
    code, out, err = _validate([claims], capsys)
    assert (code, err) == (ExitCode.OK, "")
    assert "2 claims in 2 files are valid" in out


def _limited(argv: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    """Run audit with a 3 GB address-space limit and a time limit (no test may hang or swap)."""
    import resource

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    try:
        return subprocess.run([sys.executable, "-m", "audit", *argv], cwd=cwd, env=env,
                              capture_output=True, text=True, timeout=60, preexec_fn=limit,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"audit {' '.join(argv)} hung")


@pytest.mark.skipif(not hasattr(os, "mkfifo") or not Path("/dev/zero").exists(),
                    reason="needs POSIX FIFOs and /dev/zero")
def test_fifos_and_devices_are_refused_with_one_line(tmp_path: Path, audit_env) -> None:
    claims = tmp_path / "claims"
    claims.mkdir()
    (claims / "good.yaml").write_text(GOOD_CLAIM)
    os.mkfifo(claims / "pipe.yaml")
    for argv, name, kind in [
            (["validate", str(claims)], claims / "pipe.yaml", "a FIFO"),
            (["validate", str(claims / "pipe.yaml")], claims / "pipe.yaml", "a FIFO"),
            (["validate", "/dev/zero"], "/dev/zero", "a character device")]:
        res = _limited([*argv, "--plugin", "toy_solvers"], tmp_path, audit_env)
        assert res.returncode == ExitCode.USAGE, res.stderr
        assert res.stderr.splitlines() == [f"{name}: file: expected a regular file, got {kind}",
                                           "audit: 1 error in claim files; nothing was run"]


MARKUP = "[/x] [bold red]loud[/] \x1b[31mred\x1b[0m \x1b]8;;https://evil.example/\x1b\\link" \
         "\x1b]8;;\x1b\\ \x07\x08 \u202eoverride\u202c \u2066isolate\u2069"


def _claim_with(title: str, mode: str = "calm") -> str:
    return (f"id: hostile\ntitle: {json.dumps(title)}\nsource: {{paper: p, location: l}}\n"
            f"statement: {json.dumps('s ' + title)}\nkind: value\n"
            f"conditions: {{m: {{solver: 'hostile_solver:INFO', maps: [1], "
            f"params: {{mode: {json.dumps(mode)}}}}}}}\n"
            f"condition: m\nmetric: score\n"
            f"expect: {{value: 1.0, tolerance: {{absolute: 0.1}}, reason: r}}\n")


HOSTILE_SOLVER = """\
from audit.registry import SolverInfo


def hostile(map_obj, *, seed=None, mode="calm"):
    if mode != "calm":
        raise ValueError(f"unknown mode {mode}")
    return {"score": 1.0}


INFO = SolverInfo("hostile", hostile, "toy", True, metrics=("score",),
                  defaults={"mode": "calm"})
"""


@pytest.fixture
def hostile(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    (tmp_path / "hostile_solver.py").write_text(HOSTILE_SOLVER)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    # Registered by the claims that name it: left in the registry it became the toy
    # domain's first solver for every later test in this worker (`audit new --domain toy`).
    if "hostile" in registry._solvers:
        registry.unregister("hostile")
    sys.modules.pop("hostile_solver", None)


def _inert_on_terminal(text: str) -> None:
    """Assert printed text holds no escape, control or bidi character, and shows the markup."""
    assert not re.search("[\x00-\x08\x0b-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069]", text), \
        repr(text)


def test_claim_text_is_inert_on_the_terminal(hostile: Path, tmp_path: Path, capsys) -> None:
    claim = tmp_path / "hostile.yaml"
    claim.write_text(_claim_with(MARKUP), encoding="utf-8")
    assert cli.main(["list", str(claim)]) == ExitCode.OK  # `[/x]` used to crash rich
    out = capsys.readouterr().out
    _inert_on_terminal(out)
    assert "[/x] [bold red]loud[/]" in out and "\\x1b[31mred" in out
    # A string parameter that ends up in an error message: shown, after the report, literally.
    claim.write_text(_claim_with("plain", mode=MARKUP), encoding="utf-8")
    code = cli.main(["verify", str(claim), "--out", str(tmp_path / "r"), "-j", "1"])
    captured = capsys.readouterr()
    assert code == ExitCode.UNEXPECTED  # an error verdict, not a crash
    _inert_on_terminal(captured.out + captured.err)
    assert "unknown mode [/x] [bold red]loud[/]" in " ".join(captured.out.split())


def test_controls_and_bidi_overrides_are_visible_in_html_and_markdown(
        hostile: Path, tmp_path: Path) -> None:
    claim = tmp_path / "hostile.yaml"
    claim.write_text(_claim_with(MARKUP), encoding="utf-8")
    out = tmp_path / "r"
    assert cli.main(["verify", str(claim), "--out", str(out), "-j", "1"]) == ExitCode.OK
    for name in ("index.html", "report.md"):
        text = (out / name).read_text(encoding="utf-8")
        assert not re.search("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\u202a-\u202e\u2066-\u2069]",
                             text), name
        assert "\\u202e" in text and "\\x07" in text, name
        assert ("\\x1b" if name == "index.html" else "\\\\x1b") in text, name
    # results.json keeps the exact text.
    (result,) = _json(out / "results.json")["claims"]
    assert result["title"] == MARKUP


@pytest.mark.parametrize("text", ['"a\\ud800b"', '"\\udfff"', '{"k\\ud83d": 1}'])
def test_a_lone_surrogate_is_refused_at_validate(tmp_path: Path, capsys, text: str) -> None:
    path = tmp_path / "surrogate.yaml"
    path.write_text(f"id: x\ntitle: {text}\n")
    code, _, err = _validate([path], capsys)
    assert code == ExitCode.USAGE
    assert err.splitlines()[0].startswith(
        f"{path}:2: yaml: expected text without lone surrogates, got the lone surrogate")


def test_a_time_limit_never_cuts_through_a_solvers_imports(tmp_path, monkeypatch) -> None:
    # Found from outside: with --timeout 0.05 the alarm fired inside Numba's first import,
    # which a solver does lazily on its first call, and every later run in that worker
    # failed with "partially initialized module 'numba.core.types'". The modules a
    # solver's code imports are imported before the clock starts.
    pkg = tmp_path / "slowpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "heavy.py").write_text("import time\ntime.sleep(0.4)\nVALUE = 3.0\n")
    (pkg / "solver.py").write_text(
        "def run(instance, *, seed=None):\n"
        "    from slowpkg import heavy  # lazy, as the grid world's learners import Numba\n"
        "    return {'score': heavy.VALUE}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    from slowpkg.solver import run

    out = execution._run_chunk(run, None, {}, [("k1", 1, None), ("k2", 2, None)], 0.2)
    assert [(k, m, e) for k, m, e, _ in out] == [("k1", {"score": 3.0}, None),
                                                  ("k2", {"score": 3.0}, None)]
