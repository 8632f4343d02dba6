"""Replay a cold verification's recorded run seconds through the chunk schedules.

    python -m benchmarks.schedule CACHE_DIR [--claims claims/] [--workers 2]
    python -m benchmarks.schedule CACHE_DIR --sensitivity --warm WARM_DIR

With `--sensitivity` it replays the sweep (`plan(..., sensitivity=True)`), and with
`--warm` only the runs a warm cache WARM_DIR (a copy of which CACHE_DIR's sweep started
from) did not hold: the sweep's own work. It also prints, per solver, the declared cost
(`SolverInfo.cost`) against the recorded seconds, and the makespan with the recorded mean
of each (solver, params) group as its cost (an oracle estimate).

Reads each run's recorded `seconds` from a run cache that a cold `audit verify` filled,
then computes the makespan of the execution phase on `--workers` workers (each chunk to
the first free worker, in order, as joblib hands them out) under the chunking of before
issue 19 (`count_chunks`, frozen here: count-sized chunks in plan order) and today's
(`execution._chunks`: cost-sized, costliest first). The other jobs on a shared machine move
wall times a lot; this replay compares the two schedules on the very same run times.
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from audit import execution, plan, spec
from audit.cache import canonical_json

__all__ = ["count_chunks", "makespan", "recorded_seconds"]


def count_chunks(misses: list[plan.RunRequest], jobs: int) -> list[list[plan.RunRequest]]:
    """Return the chunks of before issue 19: groups cut to len/(4 x jobs) runs, plan order."""
    groups: dict[tuple[str, str], list[plan.RunRequest]] = {}
    for r in misses:
        groups.setdefault((r.solver, canonical_json(r.params)), []).append(r)
    size = max(1, math.ceil(len(misses) / (max(jobs, 1) * 4)))
    return [g[i : i + size] for g in groups.values() for i in range(0, len(g), size)]


def recorded_seconds(cache_dir: Path) -> dict[tuple, float]:
    """Return each cached run's recorded seconds by (solver, instance digest, params, seed)."""
    out = {}
    for f in cache_dir.glob("[0-9a-f][0-9a-f]/*"):
        try:
            d = json.loads(f.read_text(encoding="utf-8").split("\n", 1)[1])
        except (OSError, ValueError, IndexError):
            continue
        if "solver" in d and "seconds" in d:
            digest = d.get("map_digest") or d.get("instance_digest")
            out[(d["solver"], digest, canonical_json(d["params"]), d["seed"])] = d["seconds"]
    return out


def makespan(chunks: list[list[plan.RunRequest]], seconds: Callable[[plan.RunRequest],
             float], workers: int) -> float:
    """Return when the last worker finishes, each chunk going to the first free worker."""
    free = [0.0] * workers
    for chunk in chunks:
        start = heapq.heappop(free)
        heapq.heappush(free, start + sum(seconds(r) for r in chunk))
    return max(free)


def main(argv: list[str] | None = None) -> None:
    """Print the ideal, old and new makespans of a recorded cold verification."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cache_dir", type=Path)
    ap.add_argument("--claims", default="claims/")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sensitivity", action="store_true")
    ap.add_argument("--warm", type=Path, default=None)
    args = ap.parse_args(argv)
    planned = plan.plan(spec.load_claims([args.claims]), sensitivity=args.sensitivity)
    recorded = recorded_seconds(args.cache_dir)
    warm = set(recorded_seconds(args.warm)) if args.warm is not None else set()
    runs = [r for r in planned.requests.values()
            if (ident := (r.solver, r.map_digest, canonical_json(r.params), r.seed)) in recorded
            and ident not in warm]

    def seconds(r: plan.RunRequest) -> float:
        return recorded[(r.solver, r.map_digest, canonical_json(r.params), r.seed)]

    total = sum(seconds(r) for r in runs)
    old = makespan(count_chunks(runs, args.workers), seconds, args.workers)
    new = makespan(execution._chunks(runs, args.workers), seconds, args.workers)
    print(f"{len(runs)} of {len(planned.requests)} runs recorded; {total:.1f} s in all, "
          f"{total / args.workers:.1f} s ideal on {args.workers} workers")
    print(f"before issue 19: {old:.1f} s   now: {new:.1f} s   ratio {old / new:.2f}x")
    _costs(runs, seconds, args.workers, new)


def _costs(runs: list[plan.RunRequest], seconds: Callable[[plan.RunRequest], float],
           workers: int, now: float) -> None:
    """Print each solver's declared cost against its recorded seconds, and the oracle's makespan."""
    from audit import plugins

    per: dict[str, list[float]] = {}
    groups: dict[tuple[str, str], list[float]] = {}
    for r in runs:
        info = plugins.get_solver(r.solver)
        row = per.setdefault(r.solver, [0, 0.0, 0.0])
        row[0] += 1
        row[1] += seconds(r)
        row[2] += execution._run_cost(info, r.params)
        groups.setdefault((r.solver, canonical_json(r.params)), []).append(seconds(r))
    for name, (n, took, declared) in sorted(per.items(), key=lambda kv: -kv[1][1]):
        print(f"  {name:24s} {n:6d} runs  recorded {took:7.1f} s  declared {declared:7.1f} s  "
              f"({declared / took:.2f}x)")
    declared_cost = execution._run_cost

    def oracle(info: Any, params: dict) -> float:
        took = groups.get((info.name, canonical_json(params)))
        return sum(took) / len(took) if took else declared_cost(info, params)

    execution._run_cost = oracle
    try:
        best = makespan(execution._chunks(runs, workers), seconds, workers)
    finally:
        execution._run_cost = declared_cost
    print(f"with the recorded mean of each (solver, params) as its cost: {best:.1f} s "
          f"(declared costs: {now:.1f} s)")


if __name__ == "__main__":
    main()
