"""Benchmark case for the deep Q-network: one full published-budget run on map 1.

``audit.domains.gridworld.dqn.dqn(load_map(1), seed=0)``: 1000 episodes, the published
configuration, training and evaluation, against ``benchmarks.reference_dqn.dqn_reference``,
today's float64 BLAS implementation as it was before issue 19, side by side in one process.
The two do the same work (1000 episodes of the same protocol on the same seed) but not the
same arithmetic (float32 against float64), so their runs part after the first few hundred
updates and take slightly different numbers of steps: the ratio is of wall time per run,
and the per-step throughputs are reported too. The per-update equivalence (float32 against
the float64 reference, within a stated tolerance) is tested in tests/test_dqn.py. It takes
seconds, so it is marked slow and ``--quick`` skips it.
"""

from __future__ import annotations

from typing import Any

from benchmarks.harness import case, skip

__all__: list[str] = []


def _product(grid: Any) -> Any:
    from audit.domains.gridworld.dqn import dqn

    return dqn(grid, seed=0)


def _reference(grid: Any) -> Any:
    from benchmarks.reference_dqn import dqn_reference

    return dqn_reference(grid, seed=0)


def _check(product: Any, reference: Any) -> None:
    """Raise unless both runs did the whole budget and learned a route to the goal."""
    for name, out in (("product", product), ("reference", reference)):
        if out.episodes != 1000 or not out.reached or out.updates != out.visits - 63:
            raise AssertionError(f"{name} run is not a full, successful 1000-episode run")


@case(name="dqn_map1",
      description="DQN, 1000 episodes (published budget), map 1, seed 0; float32 vs today's "
                  "float64 (benchmarks/reference_dqn.py); median of 3",
      product=_product, reference=_reference, check=_check, work=lambda out: out.visits,
      unit="steps",
      figures=lambda out: {"steps": out.visits, "updates": out.updates, "success": out.success},
      target="ratio >= 2", met=lambda m: m.ratio >= 2.0, repeats=3, reference_repeats=3,
      slow=True)
def _setup(quick: bool) -> Any:
    try:
        import audit.domains.gridworld.dqn  # noqa: F401
        import benchmarks.reference_dqn  # noqa: F401
    except ImportError as exc:
        skip(f"audit.domains.gridworld.dqn not importable ({exc})")
    from audit.domains.gridworld.maps import load_map
    from benchmarks.reference_dqn import dqn_reference

    grid = load_map(1)
    dqn_reference(grid, seed=0, episodes=2)  # the harness warms the product only
    return grid
