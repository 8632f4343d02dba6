"""Benchmark case for the deep Q-network: one full published-budget run on map 1.

``audit.domains.gridworld.dqn.dqn(load_map(1), seed=0)``: 1000 episodes, the published
configuration, training and evaluation. It takes seconds, so it is marked slow and
``--quick`` skips it.
"""

from __future__ import annotations

from typing import Any

from benchmarks.harness import case, skip

__all__: list[str] = []


def _product(grid: Any) -> Any:
    from audit.domains.gridworld.dqn import dqn

    return dqn(grid, seed=0)


@case(name="dqn_map1",
      description="DQN, 1000 episodes (published budget), map 1, seed 0; median of 3",
      product=_product, work=lambda out: out.visits, unit="steps",
      figures=lambda out: {"updates": out.updates, "success": out.success},
      repeats=3, slow=True)
def _setup(quick: bool) -> Any:
    try:
        import audit.domains.gridworld.dqn  # noqa: F401
    except ImportError as exc:
        skip(f"audit.domains.gridworld.dqn not importable ({exc})")
    from audit.domains.gridworld.maps import load_map

    return load_map(1)
