"""Measure cost against grid size: A*(8), policy iteration and Q-learning on 10×10 to 100×100.

    python -m benchmarks.scaling [--sizes 10 20 50 100] [--seeds 3] [--ql-max-size 50]
                                 [--json FILE]

At each size n the maps are the four reconstructed maps scaled to n×n (nearest-cell
resampling) and three random n×n maps at obstacle density 0.2 (map seeds 0, 1, 2), the
maps of claims/extensions/scaling.yaml. Every solver runs through the registry with its
defaults, as `audit verify` runs it; Q-learning gets a budget of 50 episodes per cell
(and, at sizes up to 20, also its default 1000 episodes, to show why). Each run is timed
alone (`time.perf_counter`) after a warm-up on a 10×10 map, so no run pays start-up or
compilation. The table gives medians per (solver, size); the growth exponents are the
least-squares slopes of log median cost on log n (`audit.stats.growth_exponent`, 95 %
t-interval); "interactive up to" is the largest size whose slowest run took under 1 s,
and the size the fitted wall-time law reaches 1 s at. Q-learning stops at
`--ql-max-size` (default 50): a 100×100 run takes about half a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from audit.domains.gridworld.maps import resolve_map
from audit.plugins import get_solver
from audit.stats import growth_exponent

__all__ = ["INTERACTIVE_S", "Row", "main", "maps_of_size", "measure", "report"]

EPISODES_PER_CELL = 50
INTERACTIVE_S = 1.0
DENSITY = 0.2


@dataclass(frozen=True)
class Series:
    """One line of the study: a solver with fixed parameters (episodes may grow with n)."""

    name: str
    solver: str
    params: dict[str, Any]
    per_cell: bool = False  # episodes = EPISODES_PER_CELL × cells
    max_size: int | None = None


@dataclass(frozen=True)
class Row:
    """The runs of one series at one size, summarised."""

    series: str
    size: int
    runs: int
    effort_median: float
    seconds_median: float
    seconds_max: float
    success: float


def maps_of_size(n: int) -> list[dict[str, Any]]:
    """Return the map specs of size n: the four scaled maps and three random ones."""
    return ([{"scaled": {"map": m, "size": n}} for m in (1, 2, 3, 4)]
            + [{"random": {"size": n, "density": DENSITY, "seed": s}} for s in (0, 1, 2)])


def _series(ql_max_size: int) -> list[Series]:
    """Return the study's series."""
    return [
        Series("A*(8)", "astar", {"actions": 8}),
        Series("policy iteration", "policy_iteration", {}),
        Series(f"Q-learning, {EPISODES_PER_CELL} episodes per cell", "q_learning", {},
               per_cell=True, max_size=ql_max_size),
        Series("Q-learning, default 1000 episodes", "q_learning", {}, max_size=20),
    ]


def measure(sizes: list[int], seeds: int, ql_max_size: int) -> list[Row]:
    """Run every series at every size it allows; return one summary row per (series, size)."""
    rows = []
    for s in _series(ql_max_size):
        info = get_solver(s.solver)
        base = {**dict(info.defaults), **s.params}
        info.fn(resolve_map(1), seed=0, **base)  # warm-up: imports and compiled kernels
        for n in sizes:
            if s.max_size is not None and n > s.max_size:
                continue
            params = {**base, "episodes": EPISODES_PER_CELL * n * n} if s.per_cell else base
            efforts, seconds, success = [], [], []
            for spec in maps_of_size(n):
                grid = resolve_map(spec)
                for seed in (range(seeds) if not info.deterministic else [None]):
                    start = time.perf_counter()
                    metrics = info.fn(grid, seed=seed, **params)
                    seconds.append(time.perf_counter() - start)
                    efforts.append(float(metrics["effort"]))
                    success.append(float(metrics["success"]))
            row = Row(s.name, n, len(seconds), float(np.median(efforts)),
                      float(np.median(seconds)), float(max(seconds)), float(np.mean(success)))
            rows.append(row)
            print(f"  {row.series:<38} {n:>4}  {row.seconds_median:8.4f} s", file=sys.stderr,
                  flush=True)
    return rows


def _fit(rows: list[Row], key: str) -> dict[str, Any] | None:
    """Return the growth law of a series' per-size medians of `key`, or None."""
    sizes = np.array([r.size for r in rows], float)
    values = np.array([getattr(r, key) for r in rows], float)
    if np.unique(sizes).size < 2 or np.any(values <= 0):
        return None
    fit = growth_exponent(sizes, values)
    return {"exponent": fit.exponent, "ci": list(fit.ci), "intercept": fit.intercept}


def report(rows: list[Row]) -> tuple[str, dict[str, Any]]:
    """Return the Markdown tables and a JSON-able summary of the measured rows."""
    lines = ["| size | solver | runs | effort (median) | seconds (median) | seconds (max) "
             "| success |", "|---|---|---|---|---|---|---|"]
    order = {name: i for i, name in enumerate(dict.fromkeys(r.series for r in rows))}
    for r in sorted(rows, key=lambda r: (r.size, order[r.series])):
        lines.append(f"| {r.size}×{r.size} | {r.series} | {r.runs} | {r.effort_median:,.0f} | "
                     f"{r.seconds_median:.4f} | {r.seconds_max:.4f} | {r.success:.2f} |")
    lines += ["", "| solver | effort exponent | wall-time exponent | interactive (< 1 s) up to "
              "| fitted 1 s size |", "|---|---|---|---|---|"]
    summary: dict[str, Any] = {"rows": [asdict(r) for r in rows], "fits": {}}

    def law(f: dict[str, Any] | None) -> str:
        if f is None:
            return "–"
        lo, hi = f["ci"]
        ci = f" [{lo:.2f}, {hi:.2f}]" if math.isfinite(lo) else ""
        return f"{f['exponent']:.2f}{ci}"

    for name in dict.fromkeys(r.series for r in rows):
        mine = sorted((r for r in rows if r.series == name), key=lambda r: r.size)
        effort, wall = _fit(mine, "effort_median"), _fit(mine, "seconds_median")
        fast = [r.size for r in mine if r.seconds_max < INTERACTIVE_S]
        upto = f"{max(fast)}×{max(fast)}" if fast else "none measured"
        if fast and max(fast) == mine[-1].size:
            upto += " (largest measured)"
        at_1s = None
        if wall is not None and wall["exponent"] > 0:
            at_1s = math.exp((math.log(INTERACTIVE_S) - wall["intercept"]) / wall["exponent"])
        shown = "–" if at_1s is None else f"≈ {at_1s:.0f}" if at_1s <= 1000 else "> 1000"
        lines.append(f"| {name} | {law(effort)} | {law(wall)} | {upto} | {shown} |")
        summary["fits"][name] = {"effort": effort, "seconds": wall,
                                 "interactive_up_to": max(fast) if fast else None,
                                 "fitted_1s_size": at_1s}
    return "\n".join(lines), summary


def main(argv: list[str] | None = None) -> int:
    """Measure and print the scaling tables."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.scaling", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 50, 100])
    parser.add_argument("--seeds", type=int, default=3, help="seeds per map of Q-learning")
    parser.add_argument("--ql-max-size", type=int, default=50)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    text, summary = report(measure(sorted(args.sizes), args.seeds, args.ql_max_size))
    print(text)
    print(f"\n{time.perf_counter() - started:.0f} s in all")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
