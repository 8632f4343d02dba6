"""Tests of the claim-result and figure caches: same numbers warm and cold, right invalidation."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from audit import engine, evaluation, plan, spec
from audit.cache import Cache, CacheWarning
from audit.report import write_report
from audit.results import CacheStats, PAdjusted, Results, RunRecord

TOY = Path(__file__).parent / "data" / "toy_claims"
VOLATILE = {"created", "wall_time_s", "environment", "cache"}
HEAVY = ("pandas", "scipy", "statsmodels", "pingouin", "matplotlib", "numba")


def _numbers(results: Results) -> str:
    """Return the results without volatile fields, for comparisons across runs."""
    return json.dumps({k: v for k, v in results.to_json().items() if k not in VOLATILE})


@pytest.fixture(scope="module")
def toy_claims():
    return spec.load_claims([TOY])


def _no_statistics(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make any evaluation of a claim fail loudly, so a pass proves it came from the cache."""
    import audit.verdict

    def boom(*args, **kwargs):
        raise AssertionError("a claim was evaluated despite a cached result")

    monkeypatch.setattr(audit.verdict, "evaluate_block", boom)


def test_warm_results_equal_cold_and_uncached_ones(toy_claims, tmp_path, monkeypatch) -> None:
    cold, runs_cold = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    assert list((tmp_path / "results").rglob("*.json"))
    uncached, _ = engine.verify(toy_claims, cache=Cache(enabled=False), jobs=1)
    _no_statistics(monkeypatch)
    warm, runs_warm = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    assert warm.cache.misses == 0
    assert _numbers(cold) == _numbers(warm) == _numbers(uncached)  # key order included
    assert runs_cold.to_pandas().drop(columns="cache_hit").equals(
        runs_warm.to_pandas().drop(columns="cache_hit"))
    assert runs_cold.content_digest == runs_warm.content_digest is not None


def test_no_cache_writes_nothing(toy_claims, tmp_path) -> None:
    off = Cache(tmp_path / "c", enabled=False)
    drawn: dict = {}
    results, runs = engine.verify(toy_claims[:3], cache=off, jobs=1, on_figures=drawn.update)
    write_report(results, runs, tmp_path / "out", figures=drawn)
    assert drawn and not (tmp_path / "c").exists()
    assert runs.content_digest is None  # no stored outcomes to name the runs by


SIG = """\
HEADER
id: toy-sig-edit
kind: significance
seeds: SEEDS
conditions:
  high: {solver: toy_normal, maps: [1], params: {mean: 2.0}}
  low: {solver: toy_normal, maps: [1], params: {mean: 0.0}}
a: high
b: low
metric: score
permutations: 2000
expect: EXPECT
"""


def _sig(write_claim, header, seeds: int = 8, expect: str = "significant"):
    text = SIG.replace("HEADER\n", header).replace("SEEDS", str(seeds))
    return spec.load_claims([write_claim(text.replace("EXPECT", expect), "sig.yaml")])


def test_a_changed_claim_file_or_changed_runs_invalidate_its_result(
        write_claim, header, tmp_path) -> None:
    cache = Cache(tmp_path / "c")
    (first,) = engine.verify(_sig(write_claim, header), cache=cache, jobs=1)[0].claims
    assert first.verdict == "reproduced"
    # The claim file changed: its expectation flips the verdict; a stale result would not.
    (flipped,) = engine.verify(_sig(write_claim, header, expect="not significant"),
                               cache=cache, jobs=1)[0].claims
    assert flipped.verdict == "not reproduced"
    # More seeds: other runs, so other numbers, exactly as without any cache.
    more, _ = engine.verify(_sig(write_claim, header, seeds=12), cache=cache, jobs=1)
    fresh, _ = engine.verify(_sig(write_claim, header, seeds=12), cache=Cache(enabled=False),
                             jobs=1)
    assert more.claims[0].evidence.n == 24
    assert _numbers(more) == _numbers(fresh)


def test_key_names_the_spec_runs_and_flags(write_claim, header) -> None:
    def key(claims, **kw):
        p = plan.plan(claims, sensitivity=kw.pop("sensitivity", False))
        records = {k: RunRecord({"x": 1.0}, None, 1.0, False) for k in p.requests}
        return evaluation.claim_result_key(p.claims[0], records, sensitivity=False, timeout=None,
                                       **kw)

    base = key(_sig(write_claim, header))
    assert base == key(_sig(write_claim, header))  # deterministic
    assert base != key(_sig(write_claim, header, expect="not significant"))
    assert base != key(_sig(write_claim, header, seeds=9))
    p = plan.plan(_sig(write_claim, header))
    records = {k: RunRecord({"x": 1.0}, None, 1.0, False) for k in p.requests}
    keys = {evaluation.claim_result_key(p.claims[0], records, sensitivity=s, timeout=t)
            for s in (False, True) for t in (None, 5.0)}
    assert len(keys) == 4


def test_a_changed_metric_declaration_invalidates_the_result(write_claim, header) -> None:
    # Found from outside: a plugin that redeclared a metric `continuous` instead of
    # `fraction` kept its cached Korn-Graubard results until --no-cache.
    import dataclasses

    from audit import registry

    claims = _sig(write_claim, header)
    p = plan.plan(claims)
    records = {k: RunRecord({"score": 1.0}, None, 1.0, False) for k in p.requests}
    before = evaluation.claim_result_key(p.claims[0], records, sensitivity=False, timeout=None)
    info = registry.get_solver("toy_normal")
    kinds = tuple(dataclasses.replace(m, kind="count") if m.name == "score" else m
                  for m in info.metric_info)
    registry.register_solver(dataclasses.replace(info, metric_info=kinds), replace=True)
    try:
        p2 = plan.plan(claims)
        after = evaluation.claim_result_key(p2.claims[0], records, sensitivity=False,
                                            timeout=None)
    finally:
        registry.register_solver(info, replace=True)
    assert set(p2.requests) == set(p.requests)  # the same runs ...
    assert after != before  # ... evaluated anew


def test_multiple_testing_is_recomputed_for_the_family_at_hand(
        toy_claims, tmp_path, monkeypatch) -> None:
    both = [c for c in toy_claims if c.id in ("toy-significant", "toy-not-significant")]
    cache = Cache(tmp_path)
    full, _ = engine.verify(both, cache=cache, jobs=1)
    assert {c.evidence.p_adjusted.family_size for c in full.claims} == {2}
    alone_fresh, _ = engine.verify(both[:1], cache=Cache(enabled=False), jobs=1)
    _no_statistics(monkeypatch)
    alone_warm, _ = engine.verify(both[:1], cache=cache, jobs=1)
    (c,) = alone_warm.claims
    assert c.evidence.p_adjusted == PAdjusted(holm=c.evidence.p_value, bh=c.evidence.p_value,
                                              family_size=1)
    assert _numbers(alone_warm) == _numbers(alone_fresh)
    again, _ = engine.verify(both, cache=cache, jobs=1)
    assert _numbers(again) == _numbers(full)


FIGURE_CLAIM = """\
HEADER
id: toy-figure
kind: value
conditions: {m: {solver: toy_const, maps: [1, 2]}}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: exact}
figures: [{kind: bars, options: {title: Bars}}]
"""


def _report(claims: list, cache: Cache, out: Path) -> str:
    """Verify with the figure stage and write the report; return its page."""
    drawn: dict = {}
    results, runs = engine.verify(claims, cache=cache, jobs=1, on_figures=drawn.update)
    write_report(results, runs, out, figures=drawn)
    return (out / "index.html").read_text()


def test_figures_come_from_the_cache_when_their_data_is_unchanged(
        write_claim, header, tmp_path, monkeypatch) -> None:
    import audit.drawing

    claims = spec.load_claims([write_claim(FIGURE_CLAIM.replace("HEADER\n", header))])
    cold = _report(claims, Cache(tmp_path / "c"), tmp_path / "cold")
    assert len(list((tmp_path / "c" / "figures").rglob("*.json"))) == 2  # band + bars

    def boom(*args, **kwargs):
        raise AssertionError("a figure was drawn despite a cached one")

    with monkeypatch.context() as m:
        m.setattr(audit.drawing, "matplotlib", boom)  # every drawing starts here
        warm = _report(claims, Cache(tmp_path / "c"), tmp_path / "warm")
    images = re.compile(r'<img class="plot" src="(data:image/svg\+xml;base64,[^"]+)"')
    assert images.findall(warm) == images.findall(cold) and len(images.findall(cold)) == 2


def test_a_warm_verify_imports_no_pandas_statistics_or_plotting(audit_env, tmp_path) -> None:
    code = ("import sys; from audit.cli import main; "
            f"code = main(['verify', {str(TOY)!r}, '--out', {str(tmp_path / 'r')!r}, '-j', '1', "
            f"'--cache-dir', {str(tmp_path / 'c')!r}, '--plugin', 'toy_solvers']); "
            f"print(code, sorted(m for m in {HEAVY!r} if m in sys.modules))")
    run = [sys.executable, "-c", code]
    cold = subprocess.run(run, env=audit_env, capture_output=True, text=True, check=True)
    assert cold.stdout.strip().splitlines()[-1].split()[0] == "0", cold.stdout + cold.stderr
    warm = subprocess.run(run, env=audit_env, capture_output=True, text=True, check=True)
    assert warm.stdout.strip().splitlines()[-1] == "0 []", warm.stdout + warm.stderr


# --------------------------------------------------------------------------- code fingerprints

# A plugin package as a user writes one: the solver reads a constant from a helper module of
# its package (imported inside the function, as real solvers do for heavy modules); a
# figure module draws with a helper of its own; a per-claim check; and a module nobody uses.
PLUGIN = {
    "editpkg/__init__.py": "",
    "editpkg/solver.py": """\
        from audit.registry import SolverInfo

        def _run(map_obj, *, seed):
            from editpkg.helper import BASE
            return {"score": BASE + map_obj["offset"]}

        SOLVER = SolverInfo("edit_solver", _run, "toy", True, metrics=("score",), version="1")
        """,
    "editpkg/helper.py": "BASE = 18.73\n",
    "editpkg/unused.py": "X = 1\n",
    "editpkg/figs.py": """\
        from audit.registry import register_figure
        from editpkg import drawing

        def score_bars(figure):
            from matplotlib.figure import Figure
            fig = Figure(figsize=(2, 1))
            fig.add_subplot().bar([0], [figure.result.observed], color=drawing.COLOUR)
            return fig

        register_figure("edit_bars", score_bars)
        """,
    "editpkg/drawing.py": 'COLOUR = "#2563eb"\n',
    "editpkg/checks.py": """\
        from audit.checks import check

        @check("edit_note")
        def note(result, ctx):
            return [{"kind": "edit_note", "message": "note v1"}]
        """,
}

EDIT_CLAIM = """\
HEADER
id: toy-edited-plugin
kind: value
conditions: {m: {solver: "editpkg.solver:SOLVER", maps: [1]}}
condition: m
metric: score
expect: {value: 18.73, tolerance: {absolute: 0.01}, reason: exact}
figures: [{kind: edit_bars}]
"""


def _entries(cache: Path) -> dict[str, set[str]]:
    """Return the entry files of each kind of cache entry: runs, claim results, figures."""
    def names(folder: Path) -> set[str]:
        return {p.name for p in folder.glob("??/*.json")}

    return {"runs": names(cache), "results": names(cache / "results"),
            "figures": names(cache / "figures")}


def test_an_edit_invalidates_exactly_what_the_edited_code_produced(
        write_claim, header, tmp_path, audit_env) -> None:
    import textwrap

    plug = tmp_path / "plug"
    for rel, text in PLUGIN.items():
        (plug / rel).parent.mkdir(parents=True, exist_ok=True)
        (plug / rel).write_text(textwrap.dedent(text), encoding="utf-8")
    claim = write_claim(EDIT_CLAIM.replace("HEADER\n", header))
    cache, out = tmp_path / "c", tmp_path / "r"
    env = {**audit_env, "PYTHONPATH": f"{plug}:{audit_env['PYTHONPATH']}"}

    def verify() -> tuple[dict, dict[str, set[str]]]:
        """Run `audit verify` in a new process (a process fingerprints its code once)."""
        before = _entries(cache)
        run = subprocess.run(
            [sys.executable, "-m", "audit", "verify", str(claim), "--out", str(out), "-j", "1",
             "--cache-dir", str(cache), "--plugin", "toy_solvers", "--plugin", "editpkg.figs",
             "--plugin", "editpkg.checks"],
            env=env, capture_output=True, text=True, check=False)
        assert run.returncode in (0, 1), run.stdout + run.stderr
        assert "warning" not in run.stderr, run.stderr
        results = json.loads((out / "results.json").read_text())
        after = _entries(cache)
        return results, {kind: after[kind] - before[kind] for kind in after}

    def edit(rel: str, old: str, new: str) -> None:
        path = plug / rel
        path.write_text(path.read_text().replace(old, new))

    first, new = verify()
    (c,) = first["claims"]
    assert c["observed"] == pytest.approx(18.73) and c["verdict"] == "reproduced"
    assert {k: len(v) for k, v in new.items()} == {"runs": 1, "results": 1, "figures": 2}
    page = (out / "index.html").read_text()

    # A module the solver, the figure and the check do not use: everything stays cached.
    edit("editpkg/unused.py", "X = 1", "X = 2")
    again, new = verify()
    assert (again["cache"]["hits"], again["cache"]["misses"]) == (1, 0)
    assert new == {"runs": set(), "results": set(), "figures": set()}

    # The solver's helper (same solver name, same `version`): new numbers, never the old.
    edit("editpkg/helper.py", "18.73", "118.73")
    edited, new = verify()
    (c,) = edited["claims"]
    assert c["observed"] == pytest.approx(118.73) and c["verdict"] == "not reproduced"
    assert edited["cache"]["misses"] == 1
    assert {k: len(v) for k, v in new.items()} == {"runs": 1, "results": 1, "figures": 2}

    # The figure's drawing helper: the figure is drawn again; runs and result stay cached.
    edit("editpkg/drawing.py", "#2563eb", "#ea580c")
    redrawn, new = verify()
    assert redrawn["cache"]["misses"] == 0
    assert {k: len(v) for k, v in new.items()} == {"runs": 0, "results": 0, "figures": 1}
    assert (out / "index.html").read_text() != page

    # The per-claim check's code: the claim result is recomputed with the new finding; no
    # figure reads findings, so none is drawn again.
    edit("editpkg/checks.py", "note v1", "note v2")
    checked, new = verify()
    (c,) = checked["claims"]
    assert [f["message"] for f in c["findings"] if f["kind"] == "edit_note"] == ["note v2"]
    assert {k: len(v) for k, v in new.items()} == {"runs": 0, "results": 1, "figures": 0}


def test_run_identity_leaves_out_the_code_and_the_cache_key_names_it(monkeypatch) -> None:
    from audit import registry

    info = registry.get_solver("toy_const")
    args = (info, "d" * 64, {"value": 1.0}, None)
    identity, key = plan.run_identity(*args), plan.run_key(*args)
    assert identity != key
    monkeypatch.setattr(plan, "solver_fingerprint", lambda info: "0" * 64)
    assert plan.run_identity(*args) == identity  # the identity never names the code
    assert plan.run_key(*args) != key


# --------------------------------------------------------------------------- damaged entries

def _overwrite(cache: Cache, payload: object) -> int:
    """Store `payload` (with a valid checksum) under every key of `cache`; return how many."""
    keys = [p.stem for p in cache.root.glob("??/*.json")]
    for key in keys:
        if isinstance(payload, dict):
            cache.put(key, payload)
        else:  # not even an object: written as put() would, bypassing its type
            body = json.dumps(payload).encode()
            import hashlib

            head = json.dumps({"checksum": hashlib.sha256(body).hexdigest(), "format": 2,
                               "key": key, "size": len(body)}, sort_keys=True).encode()
            cache.path(key).write_bytes(head + b"\n" + body)
    return len(keys)


@pytest.mark.parametrize("payload", [
    "a string",
    {"metrics": {}},
    {"metrics": [1, 2]},
    {"metrics": {"score": "12.5"}},
    {"metrics": {"score": 1.0}, "metrics_json": {"path": [[0, 0]]}},
    {"metrics": {"score": 1.0}, "seconds": "slow"},
], ids=["string", "empty-metrics", "list-metrics", "string-metric", "bad-json", "bad-seconds"])
def test_a_run_entry_of_the_wrong_shape_is_recomputed_and_counted(
        toy_claims, tmp_path, payload) -> None:
    claims = [c for c in toy_claims if c.id == "toy-value-deterministic"]
    cache = Cache(tmp_path / "c")
    fresh, _ = engine.verify(claims, cache=cache, jobs=1)
    n = _overwrite(Cache(tmp_path / "c"), payload)
    assert n >= 1
    with pytest.warns(CacheWarning, match="not a (valid entry|JSON object)"):
        again, _ = engine.verify(claims, cache=Cache(tmp_path / "c"), jobs=1)
    assert again.claims[0].verdict == "reproduced", again.claims[0].error
    assert _numbers(again) == _numbers(fresh)
    assert again.cache == CacheStats(hits=0, misses=n, damaged=n)
    # Replaced: the next verification is served from the cache, with nothing damaged.
    third, _ = engine.verify(claims, cache=Cache(tmp_path / "c"), jobs=1)
    assert third.cache == CacheStats(hits=n, misses=0, damaged=0)


GOOD_RESULT = {"verdict": "reproduced", "observed": 1.0, "published": 1.0, "band": [0.9, 1.1],
               "tolerance": {"absolute": 0.1}, "metric": "score", "evidence": {}, "items": [],
               "reason": "", "error": None}


@pytest.mark.parametrize("payload", [
    {"result": "garbage", "findings": {}},
    {"result": {**GOOD_RESULT, "verdict": "splendid"}, "findings": {}},
    {"result": {**GOOD_RESULT, "observed": "12.5"}, "findings": {}},
    {"result": {**GOOD_RESULT, "items": "none"}, "findings": {}},
    {"result": {**GOOD_RESULT, "evidence": {"p_value": "small"}}, "findings": {}},
    {"result": {**GOOD_RESULT, "evidence": {"parts": [{"verdict": 1}]}}, "findings": {}},
    {"result": {k: v for k, v in GOOD_RESULT.items() if k != "reason"}, "findings": {}},
    {"result": GOOD_RESULT, "findings": {"zero_variance": "none"}},
    {"result": GOOD_RESULT, "findings": {"zero_variance": [{"kind": 1}]}},
    {"result": GOOD_RESULT},
    {"result": GOOD_RESULT, "findings": {}, "more": 1},
    {"result": {**GOOD_RESULT, "evidence": {"colour": "red"}}, "findings": {}},
    {"result": {**GOOD_RESULT, "band": [0.9]}, "findings": {}},
    {"result": {**GOOD_RESULT, "items": [{"value": 1.0}]}, "findings": {}},
    {"result": GOOD_RESULT, "findings": {"zero_variance": [{"kind": "z", "message": "m",
                                                            "severity": "severe"}]}},
], ids=["string", "verdict", "observed", "items", "p-value", "part", "missing-field",
        "findings", "finding", "no-findings", "unknown-key", "unknown-evidence", "short-band",
        "item-without-label", "severity"])
def test_a_garbage_claim_result_entry_is_recomputed_not_served(
        toy_claims, tmp_path, payload) -> None:
    cache = Cache(tmp_path / "c")
    fresh, _ = engine.verify(toy_claims, cache=cache, jobs=1)
    n = _overwrite(Cache(tmp_path / "c" / "results"), payload)
    assert n == len(toy_claims)
    with pytest.warns(CacheWarning, match="not a valid entry"):
        again, _ = engine.verify(toy_claims, cache=Cache(tmp_path / "c"), jobs=1)
    assert _numbers(again) == _numbers(fresh)
    assert again.cache.damaged == n
    third, _ = engine.verify(toy_claims, cache=Cache(tmp_path / "c"), jobs=1)
    assert third.cache.damaged == 0 and _numbers(third) == _numbers(fresh)


@pytest.mark.parametrize("payload", [
    {"html": "<meta http-equiv=refresh content='0;url=https://example.invalid'>"},
    {"svg": 42},
    {"svg": "<html><body>not a figure</body></html>"},
    {"error": ["not", "text"]},
    {"svg": "<svg/>", "error": "both"},
], ids=["no-svg", "number", "html", "error-list", "both"])
def test_a_figure_entry_of_the_wrong_shape_is_drawn_again_and_counted(
        write_claim, header, tmp_path, payload) -> None:
    claims = spec.load_claims([write_claim(FIGURE_CLAIM.replace("HEADER\n", header))])
    cold = _report(claims, Cache(tmp_path / "c"), tmp_path / "cold")
    n = _overwrite(Cache(tmp_path / "c" / "figures"), payload)
    assert n == 2
    with pytest.warns(CacheWarning, match="not a valid entry"):
        warm = _report(claims, Cache(tmp_path / "c"), tmp_path / "warm")
    assert "2 damaged cache entries recomputed" in warm
    assert json.loads((tmp_path / "warm" / "results.json").read_text())["cache"]["damaged"] == 2
    assert warm.count("data:image/svg+xml;base64,") == cold.count("data:image/svg+xml;base64,")
    assert "example.invalid" not in warm
