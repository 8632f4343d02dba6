"""The built-in benchmark cases: Q-learning, policy iteration, permutation test, A*."""

from __future__ import annotations

from typing import Any

import numpy as np

from benchmarks.harness import Measurement, case, skip

__all__: list[str] = []


def _ql_pairs(quick: bool) -> list[tuple[Any, int]]:
    """Return (model, seed) pairs: 4 maps × slip 0 / 0.2 (quick: 2 maps, slip 0.2)."""
    from audit.domains.gridworld.maps import load_map
    from audit.domains.gridworld.model import Rules, build_model

    maps, slips = ((1, 2), (0.2,)) if quick else ((1, 2, 3, 4), (0.0, 0.2))
    return [(build_model(load_map(m), Rules(slip=s)), 0) for m in maps for s in slips]


def _ql_product(pairs: list[tuple[Any, int]]) -> list[Any]:
    from audit.domains.gridworld.qlearning import learn

    return [learn(model, seed=seed) for model, seed in pairs]


def _ql_reference(pairs: list[tuple[Any, int]]) -> list[Any]:
    from benchmarks.reference import q_learning_reference

    return [q_learning_reference(model, seed=seed) for model, seed in pairs]


def _eval_rollouts() -> int:
    from audit.domains.gridworld.qlearning import DEFAULTS

    return DEFAULTS.eval_rollouts


def _ql_check(product: list[Any], reference: list[Any]) -> None:
    for p, r in zip(product, reference, strict=True):
        assert p.visits == r.visits, "visits differ"
        assert np.array_equal(p.q, np.array(r.q)), "Q tables differ"
        assert np.array_equal(p.curve, np.array(r.curve)), "learning curves differ"
        assert p.success * _eval_rollouts() == r.eval_hits, "evaluations differ"


case(
    name="qlearning_steps",
    description="Tabular Q-learning, default budget, training + evaluation; same models",
    product=_ql_product,
    reference=_ql_reference,
    check=_ql_check,
    work=lambda out: sum(r.visits for r in out),
    unit="steps",
    target="ratio >= 30",
    met=lambda m: m.ratio is not None and m.ratio >= 30,
    repeats=5,
    reference_repeats=1,
)(_ql_pairs)


def _protocol_setup(quick: bool) -> dict[str, Any]:
    from audit.domains.gridworld.maps import load_map

    seeds = 3 if quick else 15
    return {"grids": [load_map(m) for m in (1, 2, 3, 4) for _ in range(seeds)],
            "seeds": [s for _ in range(4) for s in range(seeds)]}


def _protocol(ctx: dict[str, Any]) -> int:
    import os

    from audit.domains.gridworld.qlearning import q_learning_batch
    from benchmarks.tables import conditions

    runs = 0
    for c in conditions():
        runs += len(q_learning_batch(ctx["grids"], ctx["seeds"], episodes=c.episodes,
                                     init=c.init, slip=c.slip, collision=c.collision,
                                     workers=os.cpu_count() or 1))
    return runs


case(
    name="qlearning_protocol",
    description="Every Q-learning condition of Tables 4-7, 4 maps x 15 seeds (quick: 3)",
    product=_protocol,
    work=lambda runs: runs,
    unit="runs",
    target="<= 10 s",
    met=lambda m: m.product_s <= 10.0,
    repeats=3,
)(_protocol_setup)


def _pi_setup(quick: bool) -> Any:
    from audit.domains.gridworld.maps import load_map

    return load_map(1)


def _pi_product(grid: Any) -> Any:
    from audit.domains.gridworld.dp import policy_iteration

    return policy_iteration(grid)


def _pi_reference(grid: Any) -> Any:
    from audit.domains.gridworld.model import build_model
    from benchmarks.reference import policy_iteration_reference

    return policy_iteration_reference(build_model(grid))


def _pi_check(product: Any, reference: Any) -> None:
    values, policy, sweeps = reference
    assert product.sweeps == sweeps, "sweep counts differ"
    assert np.array_equal(product.policy, np.array(policy)), "policies differ"
    assert np.array_equal(product.values, np.array(values)), "values differ"


def _pi_met(m: Measurement) -> bool:
    return m.product_s <= 0.020


case(
    name="policy_iteration_10x10",
    description="Policy iteration on map 1 from the GridMap (model build included)",
    product=_pi_product,
    reference=_pi_reference,
    check=_pi_check,
    work=lambda out: out.sweeps,
    unit="sweeps",
    target="<= 20 ms",
    met=_pi_met,
    repeats=9,
    reference_repeats=1,
)(_pi_setup)


def _perm_setup(quick: bool) -> Any:
    try:
        from audit.stats import permutation_test
    except ImportError:
        skip("audit.stats.permutation_test not importable")
    rng = np.random.default_rng(1)
    return permutation_test, rng.normal(0.0, 1.0, 60), rng.normal(0.3, 1.0, 60)


def _perm(ctx: Any, method: str) -> float:
    test, x, y = ctx
    return test(x, y, permutations=20_000, rng=np.random.default_rng(0), method=method).p_value


def _perm_check(product: float, reference: float) -> None:
    assert product == reference, f"p-values differ: {product} vs {reference}"


case(
    name="permutation_test",
    description="Two-sided permutation test, 20 000 permutations, 60 vs 60 (reference: scipy)",
    product=lambda ctx: _perm(ctx, "fast"),
    reference=lambda ctx: _perm(ctx, "scipy"),
    check=_perm_check,
    target="<= 50 ms",
    met=lambda m: m.product_s <= 0.050,
    repeats=7,
    reference_repeats=3,
)(_perm_setup)


def _astar_case(number: int) -> None:
    def setup(quick: bool) -> Any:
        from audit.domains.gridworld.maps import load_map

        return load_map(number)

    def product(grid: Any) -> Any:
        from audit.domains.gridworld.astar import astar

        return astar(grid, 8)

    case(
        name=f"astar_map{number}",
        description=f"A* with 8 actions on map {number}",
        product=product,
        work=lambda out: out.expanded,
        unit="nodes",
        repeats=21,
    )(setup)


for _number in (1, 2, 3, 4):
    _astar_case(_number)
