"""End-to-end reliability: injection, interrupts, cache integrity, isolation, determinism, plugins.

Unit-level versions of several of these live beside their modules (test_report.py for
escaping, test_cache.py for damaged entries, test_engine.py for backends); here each is
driven through `audit verify` as a user runs it, in-process or in real subprocesses.
"""

from __future__ import annotations

import csv
import json
import re
import signal
import subprocess
import sys
import time
import warnings
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest

from audit import cli, engine, registry, spec
from audit.cache import Cache, CacheWarning
from audit.errors import ExitCode, PluginError, UnknownNameError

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
    assert len(rows) == 1 and rows[0].count("|") - rows[0].count("\\|") == 8, rows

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
    assert results["cache"] == {"hits": stored, "misses": 6 - stored, "damaged": 0}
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
    assert second["cache"] == {"hits": len(entries) - 5, "misses": 5, "damaged": 5}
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
    assert third["cache"] == {"hits": stored, "misses": 0, "damaged": 0}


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
    path = write_claim(ISOLATION + (HARD_EXIT if jobs > 1 else ""))
    out = tmp_path / "r"
    start = time.perf_counter()
    code = cli.main(["verify", str(path), "--out", str(out), "--jobs", str(jobs), "--no-cache",
                     "--timeout", "1"])
    elapsed = time.perf_counter() - start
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
    assert elapsed < 25  # the 30 s solver was stopped at its limit


def test_spec_bounds_are_enforced_before_anything_is_built(write_claim) -> None:
    # The bounds in one place, so docs/claims.md's "Limits" stay true.
    assert spec.MAX_FILE_BYTES == 1_000_000 and spec.MAX_DEPTH == 40
    assert spec.MAX_ALIASES == 200 and spec.MAX_EXPANDED_NODES == 200_000
    assert spec.MAX_SEEDS == 1000 and spec.MAX_PERMUTATIONS == 1_000_000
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
    start = time.perf_counter()
    with pytest.raises(spec.SpecErrors) as info:
        spec.load_claims([path])
    assert time.perf_counter() - start < 2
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
def mixed_claims(tmp_path_factory) -> list[spec.LoadedClaim]:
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


def _claim_numbers(result: dict[str, Any]) -> str:
    """Return a claim's result without what depends on the whole verification.

    Holm and BH adjust p across every significance test of a verification (by design), so
    `p_adjusted` and the `multiple_testing` finding are left out.
    """
    claim = json.loads(json.dumps(result))
    claim["evidence"].pop("p_adjusted", None)
    claim["findings"] = [f for f in claim["findings"] if f["kind"] != "multiple_testing"]
    return json.dumps(claim, sort_keys=True)


def test_a_runs_numbers_do_not_depend_on_its_neighbours(mixed_claims) -> None:
    grid = [c for c in mixed_claims if c.id.startswith("grid-")]
    sig = [c for c in mixed_claims if c.id == "toy-significant"]
    alone, _ = engine.verify([*grid, *sig], cache=Cache(enabled=False), jobs=1)
    mixed, runs = engine.verify(list(reversed(mixed_claims)), cache=Cache(enabled=False), jobs=1)
    first = {c["id"]: _claim_numbers(c) for c in alone["claims"]}
    second = {c["id"]: _claim_numbers(c) for c in mixed["claims"]}
    assert first == {k: second[k] for k in first}
    # The two grid claims share the heuristic runs, and they ran once.
    shared = runs[runs["claim_ids"] == "grid-heuristic-distance;grid-heuristic-init"]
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
