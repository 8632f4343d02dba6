"""Tests of the audit findings: each triggered by a claim built for it, and not otherwise."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from audit import checks, engine, plan, spec
from audit.cache import Cache
from audit.claims import blocks
from audit.results import ClaimResult, Evidence, Finding, Part, VariantPart, VariantResult

TOY = Path(__file__).parent / "data" / "toy_claims"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\n"


def _verify(write_claim, body: str, **kwargs):
    claims = spec.load_claims([write_claim(HEAD + body)])
    results, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1, **kwargs)
    return results.claims


def _kinds(result) -> set[str]:
    return {f.kind for f in result.findings}


@pytest.fixture(scope="module")
def toy_results():
    results, _ = engine.verify(spec.load_claims([TOY]), cache=Cache(enabled=False), jobs=1)
    return {c.id: c for c in results.claims}


def test_public_names() -> None:
    for name in checks.__all__:
        assert hasattr(checks, name)
    assert set(checks.CHECKS) >= {"zero_variance", "underpowered", "effect_within_seed_variation",
                                  "unstable_p", "multiple_testing", "baseline_mismatch",
                                  "fragile_spec"}


def test_a_01_metric_that_never_varies_is_not_zero_variance(write_claim) -> None:
    always = """\
id: always
kind: value
seeds: 5
conditions: {m: {solver: toy_bernoulli, maps: [1], params: {p: 1.0}}}
condition: m
metric: success
expect: {value: 1.0, tolerance: {absolute: 0.01}, reason: exact}
"""
    (c,) = _verify(write_claim, always)
    # 5 of 5 successes of a stochastic solver are not "exactly 1": Wilson gives [0.57, 1],
    # which says what the sample proves; it is not a finding, and nothing is compared exactly.
    assert "zero_variance" not in _kinds(c) and c.verdict == "inconclusive"
    assert c.evidence.ci_method == "Wilson" and not c.evidence.exact
    assert c.evidence.ci[0] < 0.6 and c.evidence.ci[1] == 1.0
    assert not any("compared exactly" in f.message for f in c.findings)


def test_zero_variance_of_a_continuous_metric_says_why(write_claim) -> None:
    # sd 0: the score never varies, but 'success' does, so the solver uses its seed.
    body = """\
id: flat
kind: value
seeds: 6
conditions: {m: {solver: toy_normal, maps: [1, 2], params: {mean: 2.0, sd: 0.0}}}
condition: m
metric: score
expect: {value: 2.5, tolerance: {absolute: 1}, reason: r}
"""
    (c,) = _verify(write_claim, body)
    (f,) = [f for f in c.findings if f.kind == "zero_variance"]
    assert "compared exactly" not in f.message
    assert "too few to show" in f.message and "6 runs" in f.message
    assert f.severity == "low" and c.verdict == "inconclusive"


def test_zero_variance_names_a_solver_that_ignores_its_seed(write_claim) -> None:
    body = """\
id: seedless
kind: value
seeds: 4
conditions: {m: {solver: toy_seedless, maps: [1], params: {}}}
condition: m
metric: score
expect: {value: 3.0, tolerance: {absolute: 1}, reason: r}
"""
    (c,) = _verify(write_claim, body)
    (f,) = [f for f in c.findings if f.kind == "zero_variance"]
    assert "ignore its seed" in f.message


def test_no_zero_variance_for_varying_or_deterministic(toy_results) -> None:
    assert "zero_variance" not in _kinds(toy_results["toy-value-stochastic"])
    assert "zero_variance" not in _kinds(toy_results["toy-value-deterministic"])


def test_underpowered_single_run(write_claim) -> None:
    body = """\
id: single
kind: comparison
seeds: 1
conditions:
  a: {solver: toy_normal, maps: [1, 2], params: {mean: 1.0}}
  b: {solver: toy_normal, maps: [1, 2], params: {mean: 0.0}}
method: a
baseline: b
metric: score
difference: absolute
expect: {value: 1.0, tolerance: {absolute: 0.5}, reason: r}
"""
    (c,) = _verify(write_claim, body)
    msgs = [f.message for f in c.findings if f.kind == "underpowered"]
    assert msgs and "single run" in msgs[0]


# A small published effect at 4 seeds: underpowered at the effect of interest.
_WEAK = """\
id: weak
kind: comparison
seeds: 4
conditions:
  a: {solver: toy_normal, maps: [1], params: {mean: 0.3}}
  b: {solver: toy_normal, maps: [1], params: {mean: 0.0}}
method: a
baseline: b
metric: score
difference: absolute
expect: {value: 0.3, tolerance: {absolute: 0.5}, reason: r}
"""


def test_underpowered_small_published_effect(write_claim) -> None:
    (c,) = _verify(write_claim, _WEAK)
    found = [f.message for f in c.findings if f.kind == "underpowered"]
    assert found and "effect of interest" in found[0] and "seeds per map are needed" in found[0]
    assert "effect_within_seed_variation" in _kinds(c)
    assert c.evidence.power < 0.8


def test_underpowered_on_dropped_runs_counts_the_runs_kept(write_claim) -> None:
    # Found from outside: "power 0.10 at 15 seeds per map ...; about 7 seeds per map are
    # needed": the power was that of the 2 runs per map with a value, not of the 15 seeds.
    claims = spec.load_claims([write_claim(HEAD + _WEAK)])
    (c,) = engine.verify(claims, cache=Cache(enabled=False), jobs=1)[0].claims
    dropped = replace(c, evidence=replace(c.evidence, n=5, dropped_runs=3))
    ctx = checks.CheckContext(runs=None, plan=plan.plan(claims))
    (found,) = checks.underpowered(dropped, ctx)
    assert "on the 5 runs with a value (3 dropped of 4 seeds per map run)" in found.message
    assert "runs per map with a value are needed" in found.message
    # Where the share dropped decides the block (over 25 %), more seeds are no advice: it
    # read "no feasible number of seeds reaches 80%" (found from outside).
    decided = replace(c, evidence=replace(c.evidence, n=5, dropped_runs=3, dropped_share=0.4))
    assert checks.underpowered(decided, ctx) == []


_NOT_SIGNIFICANT = """\
id: nodiff
kind: significance
seeds: 6
conditions:
  a: {solver: toy_normal, maps: [1, 2], params: {mean: 0.1}}
  b: {solver: toy_normal, maps: [1, 2], params: {mean: 0.0}}
a: a
b: b
metric: score
expect: not significant
margin: 0.2
"""


def test_no_power_or_seed_variation_finding_when_no_difference_is_expected(write_claim) -> None:
    # A small effect is what 'not significant' expects: neither finding is a defect there.
    (c,) = _verify(write_claim, _NOT_SIGNIFICANT)
    assert c.evidence.power is not None and c.evidence.power < 0.8
    assert abs(c.evidence.statistic) < c.evidence.sd
    assert "underpowered" not in _kinds(c)
    assert "effect_within_seed_variation" not in _kinds(c)


def test_no_seed_variation_finding_for_a_published_no_difference(write_claim) -> None:
    body = """\
id: zero-effect
kind: comparison
seeds: 6
conditions:
  a: {solver: toy_normal, maps: [1], params: {mean: 0.0}}
  b: {solver: toy_normal, maps: [1], params: {mean: 0.0}, seeds: 7}
method: a
baseline: b
metric: score
difference: absolute
expect: {value: 0, tolerance: {absolute: 3}, reason: r}
"""
    (c,) = _verify(write_claim, body)
    assert "effect_within_seed_variation" not in _kinds(c)


def test_not_underpowered_for_a_large_effect(toy_results) -> None:
    assert "underpowered" not in _kinds(toy_results["toy-significant"])
    assert "effect_within_seed_variation" not in _kinds(toy_results["toy-significant"])


def _sig_result(cid: str, p: float, alpha: float = 0.05, **evidence) -> ClaimResult:
    return ClaimResult.from_json(
        {"id": cid, "kind": "significance", "verdict": "reproduced", "findings": [],
         "evidence": {"p_value": p, "alpha": alpha, "permutations_tried": [20000],
                      "p_interval": [p, p], "unstable_p": False, **evidence}})


def test_multiple_testing_flags_verdicts_that_change() -> None:
    family = [_sig_result("a", 0.03), _sig_result("b", 0.04), _sig_result("c", 0.5),
              _sig_result("d", 0.0001)]
    ctx = checks.CheckContext(runs=None, plan=plan.Plan([], {}, {}))
    adjusted = checks.adjust_family(family)
    assert all(r.evidence.p_adjusted is None for r in family)  # new results, not changed ones
    flagged = {r.id for r in adjusted if checks.multiple_testing(r, ctx)}
    assert flagged == {"a", "b"}
    assert adjusted[0].evidence.p_adjusted.family_size == 4
    assert adjusted[0].evidence.p_adjusted.holm >= 0.03


def test_multiple_testing_is_quiet_for_a_single_test() -> None:
    (alone,) = checks.adjust_family([_sig_result("a", 0.03)])
    ctx = checks.CheckContext(runs=None, plan=plan.Plan([], {}, {}))
    assert checks.multiple_testing(alone, ctx) == []


def test_unstable_p() -> None:
    ctx = checks.CheckContext(runs=None, plan=plan.Plan([], {}, {}))
    r = _sig_result("a", 0.05, unstable_p=True, p_interval=[0.046, 0.054],
                    permutations_tried=[20000, 100000, 200000])
    (f,) = checks.unstable_p(r, ctx)
    assert "still straddles" in f.message and "20000 -> 100000 -> 200000" in f.message
    assert checks.unstable_p(_sig_result("b", 0.001), ctx) == []


def test_baseline_mismatch_with_matched_baseline_side_by_side(toy_results) -> None:
    c = toy_results["toy-comparison"]
    (f,) = [f for f in c.findings if f.kind == "baseline_mismatch"]
    assert "actions 8 vs 4" in f.message and "matched baseline (actions=8)" in f.message
    (m,) = c.evidence.matched_baseline
    assert m.verdict == "not reproduced" and m.observed == 0.0
    assert c.verdict == "reproduced"
    assert f.severity == "high"  # the matched baseline flips the verdict


_ACTIONS = """\
id: {cid}
kind: comparison
conditions:
  a: {{solver: toy_const, maps: [1], params: {{actions: 8}}}}
  b: {{solver: {base}, maps: [1], params: {{actions: 4}}}}
method: a
baseline: b
metric: score
expect: {{value: 20, tolerance: {{absolute: 1}}, reason: r}}
{extra}"""


def test_one_solver_under_other_parameters_is_an_ablation(write_claim) -> None:
    # A*(4) against A*(8) is about the action set: no mismatch, and no "matched" variant
    # comparing the method with itself.
    (c,) = _verify(write_claim, _ACTIONS.format(cid="ablation", base="toy_const", extra=""))
    assert "baseline_mismatch" not in _kinds(c) and not c.evidence.matched_baseline


def test_the_claims_contrast_is_not_a_mismatch(write_claim) -> None:
    (c,) = _verify(write_claim, _ACTIONS.format(cid="contrast", base="toy_planner",
                                                extra="contrast: [actions]\n"))
    assert "baseline_mismatch" not in _kinds(c) and not c.evidence.matched_baseline


def test_a_difference_beyond_the_contrast_is_still_a_mismatch(write_claim) -> None:
    (c,) = _verify(write_claim, _ACTIONS.format(cid="beyond", base="toy_planner",
                                                extra="contrast: [model]\n"))
    (f,) = [f for f in c.findings if f.kind == "baseline_mismatch"]
    assert "actions 8 vs 4" in f.message and "beyond the claim's contrast: model" in \
        f.message
    # The matched baseline (actions 8) gives a 0 % reduction: the verdict flips.
    assert c.verdict == "reproduced" and f.severity == "high"
    assert "verdict would be not reproduced (observed 0) instead of reproduced" in f.message


def test_a_baseline_is_never_matched_with_a_value_it_refuses(write_claim) -> None:
    # Found from outside: the matched baseline took the method's setting unchecked, so a
    # baseline declaring actions in (4,) was run with 8.
    import dataclasses

    from audit import registry
    from audit.params import Param

    info = registry.get_solver("toy_planner")
    only4 = tuple(Param("actions", int, 4, "four only", choices=(4,)) if p.name == "actions"
                  else p for p in info.params)
    registry.register_solver(dataclasses.replace(info, params=only4), replace=True)
    try:
        (c,) = _verify(write_claim, _ACTIONS.format(cid="refused", base="toy_planner",
                                                    extra=""))
    finally:
        registry.register_solver(info, replace=True)
    (f,) = [f for f in c.findings if f.kind == "baseline_mismatch"]
    assert not c.evidence.matched_baseline and "it is not re-run matched" in f.message


def test_no_baseline_mismatch_when_capabilities_match(write_claim) -> None:
    body = """\
id: matched
kind: comparison
conditions:
  a: {solver: toy_const, maps: [1], params: {actions: 8, value: 8.0}}
  b: {solver: toy_const, maps: [1], params: {actions: 8}}
method: a
baseline: b
metric: score
expect: {value: 20, tolerance: {absolute: 1}, reason: r}
"""
    (c,) = _verify(write_claim, body)
    assert "baseline_mismatch" not in _kinds(c) and not c.evidence.matched_baseline


def test_fragile_spec_under_sensitivity(write_claim) -> None:
    body = """\
id: fragile
kind: value
seeds: 10
conditions: {m: {solver: toy_bernoulli, maps: [1, 2], params: {p: 0.95}}}
condition: m
metric: success
expect: {range: [0.8, 1.0], reason: r}
"""
    (plain,) = _verify(write_claim, body)
    assert "fragile_spec" not in _kinds(plain) and not plain.evidence.sensitivity
    (c,) = _verify(write_claim, body, sensitivity=True)
    (f,) = [f for f in c.findings if f.kind == "fragile_spec"]
    assert "mode is 'wild' instead of 'calm'" in f.message
    assert c.evidence.sensitivity[0].verdict == "not reproduced"


def test_a_pinned_choice_is_not_varied(write_claim) -> None:
    body = """\
id: pinned
kind: value
seeds: 10
conditions: {m: {solver: toy_bernoulli, maps: [1], params: {p: 0.95, mode: calm}}}
condition: m
metric: success
expect: {range: [0.8, 1.0], reason: r}
"""
    (c,) = _verify(write_claim, body, sensitivity=True)
    assert not c.evidence.sensitivity and "fragile_spec" not in _kinds(c)


def test_a_broken_check_does_not_cost_the_verdict(toy_results, monkeypatch) -> None:
    def broken(result, ctx):
        raise RuntimeError("bug")

    monkeypatch.setitem(checks.CHECKS, "broken", broken)
    res = [replace(toy_results["toy-value-deterministic"], findings=())]
    (found,) = checks.run_checks(res, checks.CheckContext(runs=None, plan=plan.Plan([], {}, {})))
    # Found from outside: it had no severity while every other finding has one.
    assert Finding(kind="check_error", message="broken failed: RuntimeError: bug",
                   severity="low") in found
    assert res[0].findings == ()  # the result is left as it was: the caller attaches them


CLAIMS = Path(__file__).resolve().parents[1] / "claims"


def test_only_real_mismatches_remain_in_the_shipped_claims() -> None:
    # Planning only: which comparison of the shipped claims still has a mismatch?
    p = plan.plan(spec.load_claims([CLAIMS]))
    left = set()
    for cp in p.claims:
        contrast = checks.contrast_of(cp.claim.spec)
        for i, (_label, block) in enumerate(blocks(cp.claim.spec)):
            if block.kind != "comparison":
                continue
            names = [block.baseline] if isinstance(block.baseline, str) else block.baseline
            for name in names:
                if checks.mismatched_capabilities(cp.samples[i][block.method],
                                                  cp.samples[i][name], contrast):
                    left.add(cp.claim.id)
    assert left == {"orig-distance-range-vs-astar4"}


def test_the_papers_mismatch_flips_its_verdict_and_the_ablation_carries_none() -> None:
    claims = [c for c in spec.load_claims([CLAIMS]) if c.id in
              ("orig-distance-range-vs-astar4", "re-t1-astar4-longer")]
    results, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1)
    by_id = {c.id: c for c in results.claims}
    (f,) = [f for f in by_id["orig-distance-range-vs-astar4"].findings
            if f.kind == "baseline_mismatch"]
    assert f.severity == "high" and "actions 8 vs 4" in f.message
    assert "matched baseline (actions=8) the verdict would be not reproduced" in f.message
    assert "baseline_mismatch" not in _kinds(by_id["re-t1-astar4-longer"])
    assert not by_id["re-t1-astar4-longer"].evidence.matched_baseline


def test_the_runs_values_are_read_once_per_metric_and_table() -> None:
    import pandas as pd

    ctx = checks.CheckContext(runs=pd.DataFrame({"run_id": ["a", "b"], "score": [1.0, 2.0]}),
                              plan=plan.Plan([], {}, {}))
    first = ctx.values_by_run("score")
    assert first == {"a": 1.0, "b": 2.0} and ctx.values_by_run("score") is first
    other = replace(ctx, runs=pd.DataFrame({"run_id": ["a"], "score": [5.0]}))
    assert other.values_by_run("score") == {"a": 5.0}  # another table: read again


def _flipped(observed: float, ci: tuple[float, float], alt: float, alt_ci: tuple[float, float],
             *, fresh: bool | None = True) -> ClaimResult:
    """Return a reproduced claim whose one alternative is inconclusive."""
    v = VariantResult(label="mode='wild'", verdict="inconclusive", observed=alt, ci=alt_ci,
                      choice="mode", value="calm", alternative="wild", fresh_seeds=fresh)
    return ClaimResult(id="c", verdict="reproduced", observed=observed,
                       evidence=Evidence(ci=ci, sensitivity=(v,)))


@pytest.mark.parametrize(("alt", "alt_ci", "fresh", "severity"), [
    (1.2, (0.6, 1.8), True, "low"),      # moved 0.2, the difference's se about 0.43
    (3.0, (2.4, 3.6), True, "high"),     # moved 2.0: beyond the seeds' noise
    (1.2, (0.6, 1.8), False, "high"),    # re-scored on the claim's own runs: the choice's
    (1.2, (0.6, 1.8), None, "high"),     # not recorded (results of before)
    (1.2, (float("nan"), float("nan")), True, "high"),  # no interval to judge by
])
def test_a_flip_within_the_seeds_noise_is_low(alt, alt_ci, fresh, severity) -> None:
    res = _flipped(1.0, (0.4, 1.6), alt, alt_ci, fresh=fresh)
    (f,) = checks.fragile_spec(res, None)
    assert f.severity == severity
    assert ("within the seed noise" in f.message) == (severity == "low")


def test_a_flipped_part_is_judged_by_its_own_shift() -> None:
    parts = (Part(label="a", kind="value", verdict="reproduced", observed=1.0,
                  evidence=Evidence(ci=(0.4, 1.6))),
             Part(label="b", kind="value", verdict="reproduced", observed=5.0,
                  evidence=Evidence(ci=(4.9, 5.1))))
    def claim(b_alt: float) -> ClaimResult:
        v = VariantResult(label="x", verdict="inconclusive", choice="mode", value="calm",
                          alternative="wild", fresh_seeds=True, parts=(
                              VariantPart(label="a", verdict="inconclusive", observed=1.1,
                                          ci=(0.5, 1.7)),
                              VariantPart(label="b", verdict="reproduced", observed=b_alt,
                                          ci=(b_alt - 0.1, b_alt + 0.1))))
        return ClaimResult(id="c", kind="all", verdict="reproduced",
                           evidence=Evidence(parts=parts, sensitivity=(v,)))
    # Part b moved far but kept its verdict; part a flipped within its noise.
    (f,) = checks.fragile_spec(claim(9.0), None)
    assert f.severity == "low" and "a: 1 to 1.1" in f.message


def _fussy(map_obj, *, seed, mode: str = "calm") -> dict:
    """Return a score, or fail in the wild mode (an alternative its runs cannot take)."""
    if mode == "wild":
        raise RuntimeError("the wild mode is not implemented")
    return {"score": float(map_obj["id"])}


def test_an_alternative_that_cannot_be_evaluated_is_a_finding_in_every_report(
        write_claim, tmp_path: Path) -> None:
    from audit import registry
    from audit.report import write_report

    registry.register_solver(registry.SolverInfo(
        "toy_fussy", _fussy, "toy", True, metrics=("score",),
        params=(registry.Param("mode", str, "calm", "mode", choices=("calm", "wild")),)))
    try:
        body = ("id: fussy\nkind: value\nconditions: {m: {solver: toy_fussy, maps: [1]}}\n"
                "condition: m\nmetric: score\nexpect: {value: 1, tolerance: {absolute: 0.1}, "
                "reason: r}\n")
        claims = spec.load_claims([write_claim(HEAD + body)])
        results, runs = engine.verify(claims, cache=Cache(enabled=False), jobs=1,
                                      sensitivity=True)
    finally:
        registry.unregister("toy_fussy")
    (c,) = results.claims
    assert c.verdict == "reproduced" and c.evidence.sensitivity[0].verdict == "error"
    (f,) = [f for f in c.findings if f.kind == "sensitivity_error"]
    assert f.severity == "low" and "fragile_spec" not in _kinds(c)
    assert f.message.startswith("the alternative 'wild' of the unstated choice mode (instead "
                                "of 'calm') could not be evaluated")
    assert "the wild mode is not implemented" in f.message
    write_report(results, runs, tmp_path / "report")
    md = (tmp_path / "report" / "report.md").read_text(encoding="utf-8")
    (row,) = [line for line in md.splitlines() if line.startswith("| alternative not evaluated")]
    assert "fussy" in row and "the wild mode is not implemented" in row
    html = (tmp_path / "report" / "index.html").read_text(encoding="utf-8")
    assert "alternative not evaluated</span>" in html


def test_an_erring_part_of_an_alternative_gives_its_reason() -> None:
    v = VariantResult(label="mode='wild'", verdict="error", choice="mode", value="calm",
                      alternative="wild", parts=(
                          VariantPart(label="a", verdict="reproduced", observed=1.0),
                          VariantPart(label="b", verdict="error", reason="no runs")))
    res = ClaimResult(id="c", kind="all", verdict="reproduced",
                      evidence=Evidence(sensitivity=(v,)))
    (f,) = checks.sensitivity_error(res, None)
    assert f.message.endswith("unknown: b: no runs") and f.severity == "low"
    assert checks.fragile_spec(res, None) == []


def test_underpowered_names_both_arms_when_they_differ_in_seeds(write_claim) -> None:
    # Found from outside: "power 0.29 at 30 seeds per map ... about 29 seeds per map are
    # needed" named one arm of 30 against 4.
    body = """\
id: unequal-arms
kind: significance
seeds: 12
conditions:
  a: {solver: toy_normal, maps: [1]}
  b: {solver: toy_normal, maps: [1], params: {mean: 0.05}, seeds: 4}
a: a
b: b
metric: score
expect: significant
min_difference: 0.5
"""
    (c,) = _verify(write_claim, body)
    (msg,) = [f.message for f in c.findings if f.kind == "underpowered"]
    assert "at 12 and 4 seeds per map in its conditions" in msg
    assert "seeds per map in each condition are needed" in msg


def test_zero_variance_names_each_instance_with_its_own_value(write_claim) -> None:
    # Found from outside: "takes one value (15.0711, 18.7279) in all 6 runs on 2 of its 4
    # instances (map 1, map 3)": two values, sorted apart from their maps (map 1 was 18.73).
    body = """\
id: flat-by-map
kind: value
seeds: 4
conditions:
  m: {solver: toy_normal, maps: [2, 1], params: {sd: 0.0, mean: 5.0}}
condition: m
metric: score
expect: {range: [4, 7], reason: r}
"""
    (c,) = _verify(write_claim, body)
    msgs = [f.message for f in c.findings if f.kind == "zero_variance"]
    assert msgs, [f.message for f in c.findings]
    assert "takes one value per instance (map 2: 6, map 1: 5) in all 4 runs on each map" \
        in msgs[0]
