"""Tests of evaluation's reading of runs: a metric's values must fit its declared kind."""

from __future__ import annotations

from typing import Any

import pytest

from audit import engine, registry, spec
from audit.cache import Cache
from audit.params import Metric


def _kinds(map_obj: dict[str, Any], *, seed: int | None, hit: float = 1.0, share: float = 0.5,
           n: float = 3.0, word: float = 1.0, text: bool = False) -> dict[str, Any]:
    """Return the values the claim sets, whatever the seed (a run that obeys no contract)."""
    return {"hit": hit, "share": share, "n": n, "word": "abc" if text else word}


KINDS = registry.SolverInfo(
    "toy_kinds", _kinds, "toy", True,
    defaults={"hit": 1.0, "share": 0.5, "n": 3.0, "word": 1.0, "text": False},
    metric_info=(Metric("hit", "binary"), Metric("share", "fraction"), Metric("n", "count"),
                 Metric("word")))


@pytest.fixture(autouse=True)
def _toy_kinds():
    """Register the solver for this module's tests only."""
    registry.register_solver(KINDS, replace=True)
    yield
    registry.unregister(KINDS.name)


def _verify(write_claim, header, metric: str, params: str) -> Any:
    text = (f"{header}id: k\nkind: value\nconditions: {{m: {{solver: toy_kinds, maps: [1], "
            f"params: {params}}}}}\ncondition: m\nmetric: {metric}\n"
            "expect: {range: [0, 10], reason: r}\n")
    results, _ = engine.verify(spec.load_claims([write_claim(text)]),
                               cache=Cache(enabled=False), jobs=1)
    return results.claims[0]


@pytest.mark.parametrize(("metric", "params", "expected"), [
    ("hit", "{hit: 2.0}", "'hit' must be 0 or 1, as toy_kinds declares it binary (got 2.0"),
    ("share", "{share: 1.7}", "'share' must be a share in [0, 1], as toy_kinds declares it "
                              "fraction (got 1.7"),
    ("n", "{n: 2.5}", "'n' must be a non-negative whole number, as toy_kinds declares it count"),
    ("n", "{n: -1.0}", "'n' must be a non-negative whole number"),
    ("word", "{text: true}", "'word' must be a number (got \"abc\" in run"),
])
def test_a_value_outside_its_declared_kind_is_an_error_naming_the_run(
        write_claim, header, metric, params, expected) -> None:
    # Before: a binary 2 failed deep in the statistics ("'successes' must be in [0, n]"),
    # a fraction of 1.7 was accepted and a string read as "not finite in any run".
    claim = _verify(write_claim, header, metric, params)
    assert claim.verdict == "error"
    assert expected in str(claim.reason or claim.error), claim.reason or claim.error
    assert "on map 1" in str(claim.reason or claim.error)


@pytest.mark.parametrize(("metric", "params"), [
    ("hit", "{hit: 0.0}"), ("share", "{share: 1.0}"), ("share", "{share: 0.0}"),
    ("n", "{n: 0.0}"), ("n", "{n: 7.0}"), ("word", "{word: -3.5}")])
def test_a_value_of_its_declared_kind_is_evaluated(write_claim, header, metric, params) -> None:
    assert _verify(write_claim, header, metric, params).verdict != "error"


def test_an_error_still_shows_what_the_claim_expects(write_claim, header) -> None:
    # Found from outside: an error's row showed Published "—" and Tolerance "—" though the
    # file states 6.7 ± 1.8.
    text = (f"{header}id: e\nkind: value\nconditions: {{m: {{solver: toy_const, maps: [1], "
            "params: {value: .nan}}}\ncondition: m\nmetric: score\n"
            "expect: {value: 6.7, tolerance: {absolute: 1.8}, reason: r}\n")
    results, _ = engine.verify(spec.load_claims([write_claim(text)]),
                               cache=Cache(enabled=False), jobs=1)
    (claim,) = results.claims
    assert claim.verdict == "error" and claim.published == 6.7
    assert claim.band == pytest.approx((4.9, 8.5)) and claim.tolerance.absolute == 1.8


def test_an_all_claim_counts_the_stochastic_seeds_and_each_run_once(write_claim,
                                                                    header) -> None:
    # Found from outside: a stochastic part (12 seeds) and two parts reading one
    # deterministic run gave seeds_run 1 ("Sample 1 seed") and n 14, the run counted twice.
    text = (f"{header}id: a\nkind: all\nseeds: 12\nmetric: score\nconditions:\n"
            "  sim: {solver: toy_normal, maps: [1]}\n  an: {solver: toy_const, maps: [1]}\n"
            "parts:\n"
            "  - {kind: value, condition: sim, expect: {range: [-9, 9], reason: r}}\n"
            "  - {kind: value, condition: an, expect: {range: [0, 20], reason: r}}\n"
            "  - {kind: value, condition: an, metric: turns, expect: {range: [0, 99], "
            "reason: r}}\n")
    results, _ = engine.verify(spec.load_claims([write_claim(text)]),
                               cache=Cache(enabled=False), jobs=1)
    (claim,) = results.claims
    assert [p.evidence.seeds_run for p in claim.evidence.parts] == [12, 1, 1]
    assert claim.evidence.seeds_run == 12 and claim.evidence.n == 13
    assert len(claim.runs) == 13


def test_an_all_claim_of_deterministic_parts_reports_one_seed(write_claim, header) -> None:
    (claim,) = engine.verify(spec.load_claims([write_claim(
        f"{header}id: d\nkind: all\nmetric: score\nconditions:\n"
        "  an: {solver: toy_const, maps: [1, 2]}\nparts:\n"
        "  - {kind: value, condition: an, expect: {range: [0, 20], reason: r}}\n"
        "  - {kind: value, condition: an, metric: turns, expect: {range: [0, 99], "
        "reason: r}}\n")]), cache=Cache(enabled=False), jobs=1)[0].claims
    assert claim.evidence.seeds_run == 1 and claim.evidence.n == 2


def test_a_relative_difference_is_in_percent_unless_the_claim_says_otherwise() -> None:
    # Found from outside: four of the original study's percentage claims read "17.7 vs
    # 3.2-36", no unit, where the one that set `unit: "%"` read "45 %".
    from types import SimpleNamespace

    from audit.evaluation import _unit

    assert _unit(SimpleNamespace(unit=None, difference="relative_reduction")) == "%"
    assert _unit(SimpleNamespace(unit=None, difference="relative_increase")) == "%"
    assert _unit(SimpleNamespace(unit=None, difference="absolute")) is None
    assert _unit(SimpleNamespace(unit="pp", difference="relative_reduction")) == "pp"
    assert _unit(SimpleNamespace(unit="m")) == "m"  # a value claim has no difference
