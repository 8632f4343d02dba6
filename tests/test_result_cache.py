"""Tests of the claim-result and figure caches: same numbers warm and cold, right invalidation."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from audit import engine, spec
from audit.cache import Cache
from audit.report import figures as figs
from audit.report import write_report

TOY = Path(__file__).parent / "data" / "toy_claims"
VOLATILE = {"created", "wall_time_s", "environment", "cache"}
HEAVY = ("scipy.stats", "statsmodels", "pingouin", "matplotlib", "numba")


def _numbers(results: dict) -> str:
    """Return the results without volatile fields, for comparisons across runs."""
    return json.dumps({k: v for k, v in results.items() if k not in VOLATILE})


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
    assert warm["cache"]["misses"] == 0
    assert _numbers(cold) == _numbers(warm) == _numbers(uncached)  # key order included
    assert runs_cold.drop(columns="cache_hit").equals(runs_warm.drop(columns="cache_hit"))
    assert runs_cold.attrs["content_digest"] == runs_warm.attrs["content_digest"] is not None


def test_no_cache_writes_nothing(toy_claims, tmp_path) -> None:
    off = Cache(tmp_path / "c", enabled=False)
    results, runs = engine.verify(toy_claims[:3], cache=off, jobs=1)
    write_report(results, runs, tmp_path / "out", figure_cache=off.child("figures"))
    assert not (tmp_path / "c").exists()
    assert runs.attrs["content_digest"] is None  # no stored outcomes to name the runs by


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
    (first,) = engine.verify(_sig(write_claim, header), cache=cache, jobs=1)[0]["claims"]
    assert first["verdict"] == "reproduced"
    # The claim file changed: its expectation flips the verdict; a stale result would not.
    (flipped,) = engine.verify(_sig(write_claim, header, expect="not significant"),
                               cache=cache, jobs=1)[0]["claims"]
    assert flipped["verdict"] == "not reproduced"
    # More seeds: other runs, so other numbers, exactly as without any cache.
    more, _ = engine.verify(_sig(write_claim, header, seeds=12), cache=cache, jobs=1)
    fresh, _ = engine.verify(_sig(write_claim, header, seeds=12), cache=Cache(enabled=False),
                             jobs=1)
    assert more["claims"][0]["evidence"]["n"] == 24
    assert _numbers(more) == _numbers(fresh)


def test_key_names_the_spec_runs_and_flags(write_claim, header) -> None:
    def key(claims, **kw):
        p = engine.plan(claims, sensitivity=kw.pop("sensitivity", False))
        results = {k: {"error": None, "seconds": 1.0} for k in p.requests}
        return engine.claim_result_key(p.claims[0], results, sensitivity=False, timeout=None,
                                       **kw)

    base = key(_sig(write_claim, header))
    assert base == key(_sig(write_claim, header))  # deterministic
    assert base != key(_sig(write_claim, header, expect="not significant"))
    assert base != key(_sig(write_claim, header, seeds=9))
    p = engine.plan(_sig(write_claim, header))
    results = {k: {"error": None, "seconds": 1.0} for k in p.requests}
    keys = {engine.claim_result_key(p.claims[0], results, sensitivity=s, timeout=t)
            for s in (False, True) for t in (None, 5.0)}
    assert len(keys) == 4


def test_multiple_testing_is_recomputed_for_the_family_at_hand(
        toy_claims, tmp_path, monkeypatch) -> None:
    both = [c for c in toy_claims if c.id in ("toy-significant", "toy-not-significant")]
    cache = Cache(tmp_path)
    full, _ = engine.verify(both, cache=cache, jobs=1)
    assert {c["evidence"]["p_adjusted"]["family_size"] for c in full["claims"]} == {2}
    alone_fresh, _ = engine.verify(both[:1], cache=Cache(enabled=False), jobs=1)
    _no_statistics(monkeypatch)
    alone_warm, _ = engine.verify(both[:1], cache=cache, jobs=1)
    (c,) = alone_warm["claims"]
    assert c["evidence"]["p_adjusted"] == {"holm": c["evidence"]["p_value"],
                                           "bh": c["evidence"]["p_value"], "family_size": 1}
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


def test_figures_come_from_the_cache_when_their_data_is_unchanged(
        write_claim, header, tmp_path, monkeypatch) -> None:
    claims = spec.load_claims([write_claim(FIGURE_CLAIM.replace("HEADER\n", header))])
    cache = Cache(tmp_path / "c")
    results, runs = engine.verify(claims, cache=cache, jobs=1)
    write_report(results, runs, tmp_path / "cold", figure_cache=cache.child("figures"))
    assert len(list((tmp_path / "c" / "figures").rglob("*.json"))) == 2  # band + bars

    def boom(*args, **kwargs):
        raise AssertionError("a figure was drawn despite a cached one")

    with monkeypatch.context() as m:
        m.setattr(figs, "_matplotlib", boom)  # every drawing starts here
        write_report(results, runs, tmp_path / "warm", figure_cache=cache.child("figures"))
    html = (tmp_path / "warm" / "index.html").read_text()
    assert html == (tmp_path / "cold" / "index.html").read_text()
    assert html.count('<img class="plot" src="data:image/svg+xml;base64,') >= 2
    # Other data, other figure: a changed observation is drawn again, not served stale.
    changed = json.loads(json.dumps(results))
    changed["claims"][0]["items"][0]["value"] = 99.0
    fc = figs.FigureCache(cache.child("figures"))
    fc.band_plot(runs, changed["claims"][0])
    assert (fc.hits, fc.misses) == (0, 1)


def test_a_figure_that_cannot_be_drawn_is_cached_as_its_error(tmp_path) -> None:
    fc = figs.FigureCache(Cache(tmp_path))
    runs = type("Runs", (), {"attrs": {"content_digest": "d" * 64}})()
    claim = {"id": "c", "items": []}
    for _ in range(2):
        with pytest.raises(figs.FigureError, match="no items with numeric values"):
            fc.figure("bars", runs, claim, {})
    assert (fc.hits, fc.misses) == (1, 1)


def test_a_warm_verify_imports_no_statistics_or_plotting(audit_env, tmp_path) -> None:
    code = ("import sys; from audit.cli import main; "
            f"code = main(['verify', {str(TOY)!r}, '--out', {str(tmp_path / 'r')!r}, '-j', '1', "
            f"'--cache-dir', {str(tmp_path / 'c')!r}, '--plugin', 'toy_solvers']); "
            f"print(code, sorted(m for m in {HEAVY!r} if m in sys.modules))")
    run = [sys.executable, "-c", code]
    cold = subprocess.run(run, env=audit_env, capture_output=True, text=True, check=True)
    assert cold.stdout.strip().splitlines()[-1].split()[0] == "0", cold.stdout + cold.stderr
    warm = subprocess.run(run, env=audit_env, capture_output=True, text=True, check=True)
    assert warm.stdout.strip().splitlines()[-1] == "0 []", warm.stdout + warm.stderr
