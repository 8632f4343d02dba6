"""--sensitivity makes only the runs an alternative can change (issue 19).

A choice is varied only for the solvers whose choice it is (`Choice.solvers`), only where
its parameter can change the metric a claim reads (`Param.affects`, `Param.used_when`),
and a parameter that only scores a finished run is scored again on the claim's own runs
(`SolverInfo.rescore`). The declarations are only worth anything if they are exact: the
second half runs the grid world's and the cliff's solvers twice with the same seed and
checks that what a declaration calls unchanged is unchanged, bit for bit.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from audit import engine, execution, plugins, registry, spec
from audit import plan as planning
from audit.cache import Cache
from audit.claims import blocks
from audit.params import Metric, Param

CLAIMS = Path(__file__).resolve().parent.parent / "claims"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\n"

# ---------------------------------------------------------------- a domain built for it


def _load(spec_: Any) -> dict[str, Any]:
    if not isinstance(spec_, int) or isinstance(spec_, bool) or not 1 <= spec_ <= 3:
        raise ValueError(f"'map' must be 1..3 (got {spec_!r})")
    return {"id": spec_}


def _walk(instance: dict[str, Any], *, seed: int | None, level: float = 1.0,
          window: int = 4, decay: bool = False, schedule: str = "slow",
          count_by: str = "steps") -> dict[str, Any]:
    """Return a seeded walk: its score depends on level (and schedule when decaying)."""
    rng = np.random.default_rng([instance["id"], int(seed or 0)])
    steps = rng.integers(1, 4, size=8) * (2 if decay and schedule == "fast" else 1)
    returns = rng.normal(level, 1.0, size=10)
    path = [[0, int(c)] for c in np.cumsum(steps)]
    return {"score": float(returns.mean() + level), "late": float(returns[-window:].mean()),
            "turns": _count(path, count_by), "path": path}


def _count(path: list[list[int]], count_by: str) -> float:
    return float(len(path)) if count_by == "steps" else float(path[-1][1])


def _rescore_turns(metrics: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    path = metrics["path"]
    return {"turns": _count(json.loads(path) if isinstance(path, str) else path,
                            params["count_by"])}


_PARAMS = (
    Param("level", float, 1.0, "what the run learns from"),
    Param("window", int, 4, "returns late averages", low=1, high=10, affects=("late",)),
    Param("decay", bool, False, "whether the schedule is read"),
    Param("schedule", str, "slow", "read only when decaying", choices=("slow", "fast"),
          used_when=lambda p: bool(p.get("decay"))),
    Param("count_by", str, "steps", "how turns are counted", choices=("steps", "end"),
          affects=("turns",)),
)
_METRICS = (Metric("score"), Metric("late"), Metric("turns"), Metric("path", scalar=False))
WALK = registry.SolverInfo("sweep_walk", _walk, "sweeptest", deterministic=False,
                           params=_PARAMS, metric_info=_METRICS,
                           rescore={"count_by": _rescore_turns})
# Another solver with a `level` parameter whose level is not an unstated choice.
OTHER = registry.SolverInfo("sweep_other", _walk, "sweeptest", deterministic=False,
                            params=_PARAMS[:1], metric_info=_METRICS)
CHOICES = [
    registry.Choice("level", 1.0, "r", (3.0,), solvers=("sweep_walk",)),
    registry.Choice("window", 4, "r", (2,)),
    registry.Choice("schedule", "slow", "r", ("fast",)),
    registry.Choice("count_by", "steps", "r", ("end",)),
]


@pytest.fixture(autouse=True, scope="module")
def _sweeptest():
    """Register the test domain and its solvers for this module only."""
    plugins.load()
    registry.register_domain(registry.DomainInfo(
        "sweeptest", _load, lambda m: f"sweep-{m['id']}", lambda s: f"map {s}",
        lambda: list(CHOICES), default_seeds=4))
    for info in (WALK, OTHER):
        registry.register_solver(info, replace=True)
    yield
    for info in (WALK, OTHER):
        registry.unregister(info.name)
    registry._domains.pop("sweeptest", None)


def _claim(write_claim, metric: str, solver: str = "sweep_walk", params: str = "{}",
           expect: str = "{range: [-100, 100], reason: r}") -> Any:
    body = (f"id: c\nkind: value\nconditions: {{m: {{solver: {solver}, maps: [1, 2], "
            f"params: {params}}}}}\ncondition: m\nmetric: {metric}\nexpect: {expect}\n")
    return spec.load_claims([write_claim(HEAD + body)])


def _variants(claims) -> dict[str, set[str]]:
    """Return variant label -> the solvers its new runs use, from a --sensitivity plan."""
    base, sens = planning.plan(claims), planning.plan(claims, sensitivity=True)
    out = {}
    for v in sens.claims[0].variants:
        keys = {k for per in v.replace for rc in per.values() for k in rc.all_keys()}
        out[v.label] = {sens.requests[k].solver for k in keys - set(base.requests)}
    return out


def test_a_choice_is_varied_only_where_it_can_change_the_metric(write_claim) -> None:
    # score: window only averages, count_by only counts, schedule is unread without decay.
    assert _variants(_claim(write_claim, "score")) == {"level=3.0": {"sweep_walk"}}
    assert _variants(_claim(write_claim, "late")) == {"level=3.0": {"sweep_walk"},
                                                       "window=2": {"sweep_walk"}}
    decaying = _variants(_claim(write_claim, "score", params="{decay: true}"))
    assert decaying == {"level=3.0": {"sweep_walk"}, "schedule='fast'": {"sweep_walk"}}


def test_a_choice_of_another_solver_is_not_varied(write_claim) -> None:
    # sweep_other has a `level` parameter too, but the choice is sweep_walk's.
    claims = _claim(write_claim, "score", solver="sweep_other")
    assert _variants(claims) == {}
    assert planning.plan(claims, sensitivity=True).requests == planning.plan(claims).requests


def test_a_single_run_of_a_stochastic_solver_is_not_rerun(write_claim) -> None:
    # One seed: no interval, so the claim is inconclusive under every alternative.
    body = ("id: c\nkind: value\nconditions: {m: {solver: sweep_walk, maps: [1, 2], "
            "seeds: 1}}\ncondition: m\nmetric: score\nexpect: {range: [-100, 100], "
            "reason: r}\n")
    claims = spec.load_claims([write_claim(HEAD + body)])
    assert _variants(claims) == {}
    # A significance test needs no interval: one run per map can still be significant.
    body = ("id: c\nkind: significance\nconditions: {a: {solver: sweep_walk, maps: [1, 2], "
            "seeds: 1}, b: {solver: sweep_walk, maps: [1, 2], seeds: 1, params: "
            "{level: 2.0}}}\na: a\nb: b\nmetric: score\nexpect: significant\n")
    claims = spec.load_claims([write_claim(HEAD + body)])
    assert _variants(claims) == {"level=3.0": {"sweep_walk"}}


def test_a_single_runs_part_is_inconclusive_whatever_it_returns() -> None:
    from audit import verdict

    block = spec.validate_claim({
        "id": "c", "title": "t", "source": {"paper": "p", "location": "l"}, "statement": "s",
        "kind": "value", "condition": "m", "metric": "x",
        "expect": {"range": [0.0, 1.0], "reason": "r"}})
    for value in (-5.0, 0.5, 0.0, 1.0, 7.0):
        sample = verdict.CellSample("m", False, ["map 1", "map 2"],
                                    [np.array([value]), np.array([value / 2])])
        assert verdict.evaluate_block(block, {"m": sample}).verdict == verdict.INCONCLUSIVE


def test_a_scoring_parameter_is_rescored_on_the_claims_own_runs(write_claim) -> None:
    claims = _claim(write_claim, "turns")
    assert _variants(claims) == {"level=3.0": {"sweep_walk"}, "count_by='end'": set()}
    results, runs = engine.verify(claims, cache=Cache(enabled=False), jobs=1, sensitivity=True)
    (entry,) = [e for e in results.claims[0].evidence.sensitivity if e.choice == "count_by"]
    # The same runs, with the same seeds, counted the other way: what running them with
    # count_by=end and those seeds gives.
    plan = planning.plan(claims)
    expected = [_walk(plan.maps[r.map_digest], seed=r.solver_seed, count_by="end")["turns"]
                for r in plan.requests.values()]
    assert entry.observed == pytest.approx(float(np.mean(expected)), abs=1e-12)
    assert len(runs) == len(plan.requests) + 2 * 4  # the level variant's runs only
    # Re-scored: no fresh seeds, so a flip is the choice's alone; the level is re-run.
    fresh = {e.choice: e.fresh_seeds for e in results.claims[0].evidence.sensitivity}
    assert fresh == {"count_by": False, "level": True}


def test_a_variant_with_the_claims_own_samples_reuses_its_outcome(write_claim,
                                                                  monkeypatch) -> None:
    # A re-scored choice that counts every run the same gives the block the claim's own
    # samples: its outcome is taken, not worked out again (the statistics are a function
    # of the block and its samples), and every number is what working it out gives.
    from audit import evaluation, verdict

    monkeypatch.setitem(WALK.rescore, "count_by", lambda metrics, params: {
        "turns": _count(json.loads(metrics["path"]), "steps")})
    claims = _claim(write_claim, "turns")
    calls = []
    real = verdict.evaluate_block
    monkeypatch.setattr(verdict, "evaluate_block", lambda *a, **k: calls.append(1) or real(
        *a, **k))
    shared, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1, sensitivity=True)
    assert len(calls) == 2  # the claim and its level=3.0 variant; count_by='end' reused
    (same,) = [e for e in shared.claims[0].evidence.sensitivity if e.choice == "count_by"]
    assert (same.verdict, same.observed) == (shared.claims[0].verdict,
                                             shared.claims[0].observed)
    monkeypatch.setattr(evaluation, "_sample_key", lambda samples: object())  # never equal
    alone, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1, sensitivity=True)
    assert len(calls) == 5
    assert alone.claims[0].to_json() == shared.claims[0].to_json()


def test_rescore_must_name_a_parameter_that_declares_what_it_affects() -> None:
    with pytest.raises(ValueError, match="'rescore' must name parameters"):
        registry.SolverInfo("x", _walk, "sweeptest", deterministic=False, params=_PARAMS,
                            metric_info=_METRICS, rescore={"level": _rescore_turns})


def test_a_broken_used_when_counts_as_reading_the_parameter() -> None:
    def broken(params):
        raise KeyError("decay")

    param = Param("schedule", str, "slow", used_when=broken)
    assert param.can_change("score", {}, {"schedule": "fast"})
    assert not Param("w", int, 1, affects=("late",)).can_change("score", {}, {"w": 2})
    assert Param("w", int, 1, affects=("late",)).describe()["affects"] == ["late"]


# ---------------------------------------------------------------- the declarations are exact


def _scalars(metrics: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in metrics.items() if k != "curve"}


def _same(a: dict[str, Any], b: dict[str, Any], but: tuple[str, ...] = ()) -> bool:
    """Return whether two metrics dicts agree exactly (inf and NaN included) except `but`."""
    keys = (set(a) | set(b)) - set(but)
    return all(json.dumps(a.get(k)) == json.dumps(b.get(k)) for k in keys)


@pytest.mark.parametrize("solver, params", [
    ("astar", {}), ("astar", {"actions": 4}), ("policy_iteration", {}),
    ("value_iteration", {}), ("q_learning", {}), ("q_learning", {"episodes": 5}),
    ("q_learning", {"slip": 0.2, "episodes": 300}), ("dqn", {"episodes": 15}),
])
def test_turn_definition_only_counts_turns_and_is_rescored_exactly(solver, params) -> None:
    from audit.domains.gridworld.maps import resolve_map

    info = plugins.get_solver(solver)
    assert info.param("turn_definition").affects == ("turns",)
    for m in (1, 3):
        seed = None if info.deterministic else 1000 + m
        change = info.fn(resolve_map(m), seed=seed, **params)
        angle = info.fn(resolve_map(m), seed=seed, turn_definition="angle", **params)
        assert _same(change, angle, but=("turns", "wall_time"))  # wall time: the clock
        rescored = info.rescore["turn_definition"](
            execution._scalarise(change), {**info.defaults, **params, "turn_definition": "angle"})
        assert json.dumps(rescored["turns"]) == json.dumps(angle["turns"])
    if solver == "q_learning" and params == {"episodes": 5}:
        assert math.isinf(change["turns"])  # a route that misses the goal stays infinite


def test_eval_rollouts_without_slip_change_nothing() -> None:
    from audit.domains.gridworld.maps import resolve_map

    info = plugins.get_solver("q_learning")
    param = info.param("eval_rollouts")
    assert param.affects == ("success",)
    assert not param.can_change("success", {"slip": 0.0}, {"slip": 0.0, "eval_rollouts": 100})
    assert param.can_change("success", {"slip": 0.1}, {"slip": 0.1, "eval_rollouts": 100})
    for m in (1, 2, 4):
        a = info.fn(resolve_map(m), seed=7 + m, episodes=400)
        b = info.fn(resolve_map(m), seed=7 + m, episodes=400, eval_rollouts=100)
        assert _same(a, b)


def _epsilons(start: float, decay: float, floor: float, episodes: int) -> list[float]:
    """Return the ε of each episode, as training computes them."""
    out, eps = [], start
    for _ in range(episodes):
        out.append(eps)
        eps = max(floor, eps * decay)
    return out


@settings(max_examples=300, deadline=None)
@given(start=st.floats(0.01, 1.0), decay=st.floats(0.5, 1.0, exclude_min=True),
       floor=st.floats(0.0, 0.2), episodes=st.integers(1, 3000))
def test_a_floor_that_never_binds_leaves_every_epsilon_unchanged(start, decay, floor,
                                                                   episodes) -> None:
    from audit.domains.gridworld.qlconfig import epsilon_floor_binds

    floor = min(floor, start)
    params = {"epsilon_start": start, "epsilon_decay": decay, "epsilon_min": floor,
              "episodes": episodes}
    if not epsilon_floor_binds(params):
        assert _epsilons(start, decay, floor, episodes) == _epsilons(start, decay, 0.0,
                                                                     episodes)


def test_epsilon_min_is_read_only_when_epsilon_reaches_it() -> None:
    from audit.domains.gridworld.maps import resolve_map
    from audit.domains.gridworld.qlconfig import epsilon_floor_binds

    info = plugins.get_solver("q_learning")
    # ε = 0.995^k: 0.082 after 500 episodes, 0.0067 after 1000, so 0.01 binds only there.
    assert not epsilon_floor_binds({"episodes": 500, "epsilon_min": 0.05})
    assert epsilon_floor_binds({"episodes": 1000})
    assert epsilon_floor_binds({"episodes": 1000, "epsilon_min": 0.05})
    assert not epsilon_floor_binds({"episodes": 1000, "epsilon_min": 0.0})
    base = info.fn(resolve_map(2), seed=11, episodes=500)
    for floor in (0.0, 0.05):
        assert _same(base, info.fn(resolve_map(2), seed=11, episodes=500, epsilon_min=floor))


def test_the_cliffs_schedule_and_window_declarations_are_exact() -> None:
    from audit.domains.cliffwalking.model import load_map

    info = plugins.get_solver("cliff_sarsa")
    grid = load_map("cliff")
    base = info.fn(grid, seed=3, episodes=60)
    assert _same(base, info.fn(grid, seed=3, episodes=60, decay_schedule="inverse"))
    assert _same(base, info.fn(grid, seed=3, episodes=60, window=20), but=("late_return",))
    assert not info.param("decay_schedule").can_change("greedy_return", {}, {})
    assert info.param("decay_schedule").can_change("greedy_return", {"epsilon_decay": True},
                                                   {"epsilon_decay": True})


# ---------------------------------------------------------------- the claims' sweep


@pytest.fixture(scope="module")
def claims_plans():
    claims = spec.load_claims([CLAIMS])
    return planning.plan(claims), planning.plan(claims, sensitivity=True)


def test_the_sweep_makes_no_run_an_alternative_cannot_change(claims_plans) -> None:
    base, sens = claims_plans
    new = [r for k, r in sens.requests.items() if k not in base.requests]
    # The scaling study's 50×50 Q-learning part is one run: inconclusive whatever it gives.
    assert not [r for r in new if r.solver == "q_learning" and r.params["episodes"] == 125000]
    # The DQN's 1000 episodes are published: only Q-learning's budget is varied.
    assert not [r for r in new if r.solver == "dqn" and r.params["episodes"] != 1000]
    # Turns are counted again on the claims' own routes, never trained or planned again.
    assert not [r for r in new if r.params.get("turn_definition", "change") != "change"]
    for cp in sens.claims:
        metrics = {b.metric for _, b in blocks(cp.claim.spec)}
        labels = {v.label for v in cp.variants}
        if "turns" not in metrics:
            assert "turn_definition='angle'" not in labels, cp.claim.id


# ------------------------------------------- an alternative one side of a comparison lacks


def _world(instance: dict[str, Any], *, seed: int | None, rule: str = "a",
           gain: float = 0.0) -> dict[str, Any]:
    rng = np.random.default_rng([instance["id"], int(seed or 0)])
    return {"score": float(rng.normal(gain + (1.0 if rule == "b" else 0.0), 1.0))}


def _ruled(params: dict[str, Any]) -> dict[str, Any]:
    return {"rule": params.get("rule", "a")}  # a solver without the parameter lives under 'a'


RULED = registry.SolverInfo("sweep_ruled", _world, "sweeptest", deterministic=False,
                            params=(Param("rule", str, "a", "the world's rule",
                                          choices=("a", "b")),),
                            metric_info=(Metric("score"),), capabilities=_ruled)
FIXED = registry.SolverInfo("sweep_fixed", _world, "sweeptest", deterministic=False,
                            params=(Param("gain", float, 0.0, "a shift"),),
                            metric_info=(Metric("score"),), capabilities=_ruled)


@pytest.fixture
def _ruled_world():
    CHOICES.append(registry.Choice("rule", "a", "r", ("b",)))
    for info in (RULED, FIXED):
        registry.register_solver(info, replace=True)
    yield
    CHOICES.pop()
    for info in (RULED, FIXED):
        registry.unregister(info.name)


def _comparison(write_claim, method: str, baseline: str) -> Any:
    body = (f"id: c\nkind: comparison\nseeds: 4\nconditions:\n"
            f"  m: {{solver: {method}, maps: [1, 2]}}\n"
            f"  b: {{solver: {baseline}, maps: [1, 2], seeds: 5}}\n"
            "method: m\nbaseline: b\nmetric: score\ndifference: absolute\n"
            "expect: {range: [-0.5, 0.5], reason: r}\n")
    return spec.load_claims([write_claim(HEAD + body)])


@pytest.mark.usefixtures("_ruled_world")
def test_an_alternative_one_side_cannot_take_is_not_run(write_claim) -> None:
    # The rule is the world's: the fixed solver lives under 'a' whatever the choice says, so
    # varying it on the ruled side alone would compare two worlds (a made-up flip: the
    # ruled solver scores 1 higher under 'b').
    claims = _comparison(write_claim, "sweep_ruled", "sweep_fixed")
    (v,) = [v for v in planning.plan(claims, sensitivity=True).claims[0].variants
            if v.label == "rule='b'"]
    assert not any(v.replace) and "rule 'b'" in v.meta["unrunnable"]
    assert "sweep_fixed cannot take the alternative" in v.meta["unrunnable"]
    results, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1, sensitivity=True)
    (res,) = results.claims
    (sv,) = [s for s in res.evidence.sensitivity if s.alternative == "b"]
    assert sv.verdict == "error" and sv.error.startswith("not comparable: ")
    (f,) = [f for f in res.findings if f.kind == "sensitivity_error"]
    assert "not the choice" in f.message
    assert not any(f.kind == "fragile_spec" for f in res.findings)


@pytest.mark.usefixtures("_ruled_world")
def test_an_alternative_both_sides_take_is_run(write_claim) -> None:
    claims = _comparison(write_claim, "sweep_ruled", "sweep_ruled")
    (v,) = [v for v in planning.plan(claims, sensitivity=True).claims[0].variants
            if v.label == "rule='b'"]
    assert "unrunnable" not in v.meta and set(v.replace[0]) == {"m", "b"}


# ------------------------------------------- an alternative that breaks a solver's rule

def _bounded(instance: dict[str, Any], *, seed: int | None, lo: float = 0.0,
             hi: float = 1.0) -> dict[str, Any]:
    rng = np.random.default_rng([instance["id"], int(seed or 0)])
    return {"score": float(rng.uniform(lo, hi))}


BOUNDED = registry.SolverInfo(
    "sweep_bounded", _bounded, "sweeptest", deterministic=False,
    params=(Param("lo", float, 0.0, "low end"), Param("hi", float, 1.0, "high end")),
    metric_info=(Metric("score"),),
    check_params=lambda p: [("lo", f"a number <= hi ({p['hi']:g})", repr(p["lo"]))]
    if p["lo"] > p["hi"] else [])


def test_an_alternative_that_breaks_a_solvers_rule_is_not_run(write_claim) -> None:
    # Found from outside: a choice's alternative lo: 5 beside the claim's hi: 2 ran to
    # negative widths and the claim read as reproduced under it, no finding said so.
    CHOICES.append(registry.Choice("lo", 0.0, "r", (5.0,), solvers=("sweep_bounded",)))
    registry.register_solver(BOUNDED, replace=True)
    try:
        body = ("id: c\nkind: value\nseeds: 4\nconditions:\n"
                "  m: {solver: sweep_bounded, maps: [1, 2], params: {hi: 2.0}}\n"
                "condition: m\nmetric: score\nexpect: {range: [0, 2], reason: r}\n")
        claims = spec.load_claims([write_claim(HEAD + body)])
        (v,) = [v for v in planning.plan(claims, sensitivity=True).claims[0].variants
                if v.label == "lo=5.0"]
        assert not any(v.replace)
        assert "breaks its rule 'lo' must be a number <= hi (2) (got 5.0)" in \
            v.meta["unrunnable"]
    finally:
        CHOICES.pop()
        registry.unregister("sweep_bounded")
