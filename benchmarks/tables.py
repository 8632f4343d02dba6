"""Measure the [Re] paper's Tables 4–7 and §7.5 (15 seeds × 4 maps) next to its numbers.

    python -m benchmarks.tables [--seeds 15] [--observation state|cell] [--json FILE]

Nothing here is tuned: every solver runs with its documented defaults
(docs/learning.md); the published figures are printed beside ours for comparison only.
``--observation`` selects what the Q-learner's table is indexed by (an unstated choice,
default "state", the issue's specification; "cell" is the declared alternative).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from audit.domains.gridworld.amortisation import break_even
from audit.domains.gridworld.dp import policy_iteration
from audit.domains.gridworld.execution import astar_under_slip, optimistic_replanning
from audit.domains.gridworld.maps import load_map
from audit.domains.gridworld.qlearning import OBSERVATIONS, QLResult, q_learning_batch

__all__ = ["PUBLISHED", "Condition", "conditions", "main", "run_protocol"]

MAPS = (1, 2, 3, 4)
SLIPS = (0.0, 0.1, 0.2, 0.3, 0.4)


@dataclass(frozen=True)
class Condition:
    """One Q-learning condition of the protocol (episodes None = the default budget)."""

    slip: float
    collision: str = "recoverable"
    episodes: int | None = None
    init: str = "zero"


def conditions() -> list[Condition]:
    """Return every distinct Q-learning condition of Tables 4–7, each run once."""
    out = [Condition(s) for s in SLIPS]  # Tables 4 and 6 (slip 0 is Table 4)
    out += [Condition(s, "terminal") for s in (0.2, 0.3)]  # Table 5
    out += [Condition(s, "recoverable", e, i) for s in (0.0, 0.2) for e in (100, 250, 500)
            for i in ("zero", "heuristic")]  # Table 7
    return out


# The [Re] paper's numbers, for printing beside ours.
PUBLISHED: dict[str, Any] = {
    "table4": {1: (19.22, 0.66, 6.7, 1.8, 37927), 2: (15.54, 0.62, 4.0, 1.9, 27354),
               3: (16.65, 0.95, 5.5, 1.7, 30246), 4: (15.71, 0.67, 6.1, 1.4, 29947)},
    "table5": {(0.2, "recoverable"): 1.0, (0.2, "terminal"): 0.25,
               (0.3, "recoverable"): 1.0, (0.3, "terminal"): 0.0},
    "table6": {0.0: (1.0, 1.0, 1.0, 285, 34612), 0.1: (0.0, 1.0, 1.0, 363, 45968),
               0.2: (0.0, 1.0, 1.0, 434, 60975), 0.3: (0.0, 1.0, 0.95, 491, 83614),
               0.4: (0.0, 1.0, 0.90, 620, 115361)},
    "table7": {(0.0, 100): (0.033, 0.181, 0.683, 0.469, "< 0.001"),
               (0.0, 250): (0.733, 0.446, 1.000, 0.000, "< 0.001"),
               (0.0, 500): (1.000, 0.000, 1.000, 0.000, "1.000"),
               (0.2, 100): (0.313, 0.349, 0.584, 0.366, "0.0002"),
               (0.2, 250): (0.707, 0.376, 0.820, 0.331, "0.089"),
               (0.2, 500): (0.972, 0.135, 1.000, 0.000, "0.057")},
    "visits7": {250: (16504, 12651), 500: (20761, 16910)},
    "section75": {"optimistic_nodes": 291, "ql_visits": 34612, "replan_nodes": 434,
                  "break_even": 80},
}


def run_protocol(seeds: int = 15, observation: str = "state") -> dict[str, Any]:
    """Run every condition on 4 maps × ``seeds`` seeds; return raw per-run figures.

    ``observation`` is passed to every Q-learning run (qlearning.OBSERVATIONS).
    """
    grids = [load_map(m) for m in MAPS for _ in range(seeds)]
    seed_list = [s for _ in MAPS for s in range(seeds)]
    timings: dict[str, float] = {}
    started = time.perf_counter()
    ql: dict[Condition, list[QLResult]] = {}
    for cond in conditions():
        ql[cond] = q_learning_batch(grids, seed_list, episodes=cond.episodes, init=cond.init,
                                    slip=cond.slip, collision=cond.collision,
                                    observation=observation, workers=os.cpu_count() or 1)
    timings["q_learning"] = time.perf_counter() - started
    started = time.perf_counter()
    astar_runs = {
        (slip, strategy): [astar_under_slip(g, slip=slip, strategy=strategy, seed=s)
                           for g, s in zip(grids, seed_list, strict=True)]
        for slip in SLIPS for strategy in ("plan_once", "replan")
    }
    timings["astar_under_slip"] = time.perf_counter() - started
    started = time.perf_counter()
    optimistic = [optimistic_replanning(load_map(m)) for m in MAPS]
    optimistic_dyn = [optimistic_replanning(load_map(m, dynamic=True)) for m in (3, 4)]
    pi = {m: policy_iteration(load_map(m)) for m in MAPS}
    timings["optimistic_and_pi"] = time.perf_counter() - started
    return {"ql": ql, "astar": astar_runs, "optimistic": optimistic,
            "optimistic_dynamic": optimistic_dyn, "pi": pi, "timings": timings,
            "seeds": seeds, "observation": observation}


def _ms(values: Any) -> tuple[float, float, int]:
    """Return (mean, sd with ddof=0 over finite values, count of finite values)."""
    arr = np.asarray(values, dtype=float)
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return math.nan, math.nan, 0
    return float(arr.mean()), float(arr.std()), int(arr.size)


def _p_value(x: list[float], y: list[float]) -> str:
    """Return the two-sided permutation p (20 000 permutations) as text, if stats exists."""
    try:
        from audit.stats import permutation_test
    except ImportError:
        return "n/a"
    if np.ptp(np.concatenate([x, y])) == 0:
        return "1.000"
    res = permutation_test(y, x, permutations=20_000, rng=np.random.default_rng(0))
    return f"{res.p_value:.4f}"


def report(raw: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """Return the Markdown tables (ours vs published) and the summary figures as a dict."""
    ql, astar_runs, seeds = raw["ql"], raw["astar"], raw["seeds"]
    lines: list[str] = []
    observation = raw.get("observation", "state")
    summary: dict[str, Any] = {"seeds": seeds, "timings": raw["timings"],
                               "observation": observation}
    n = seeds
    lines += [f"Q-learning observation: {observation!r} "
              f"({'policy iteration' if observation == 'state' else 'cell only'}), "
              f"{seeds} seeds × {len(MAPS)} maps.", ""]

    def per_map(runs: list[QLResult], m: int) -> list[QLResult]:
        i = MAPS.index(m)
        return runs[i * n:(i + 1) * n]

    base = ql[Condition(0.0)]
    lines += ["### Table 4 — Q-learning (default budget, slip 0) vs policy iteration", "",
              "| map | QL distance | [Re] | PI | QL turns | [Re] | PI | reached | QL visits "
              "| [Re] |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    summary["table4"] = {}
    for m in MAPS:
        runs = per_map(base, m)
        d, t = _ms([r.distance for r in runs]), _ms([r.turns for r in runs])
        v = _ms([r.visits for r in runs])
        pub = PUBLISHED["table4"][m]
        pi = raw["pi"][m]
        lines.append(f"| {m} | {d[0]:.2f} ± {d[1]:.2f} | {pub[0]:.2f} ± {pub[1]:.2f} | "
                     f"{pi.distance:.2f} | {t[0]:.1f} ± {t[1]:.1f} | {pub[2]:.1f} ± {pub[3]:.1f} | "
                     f"{pi.turns:.0f} | {d[2]}/{n} | {v[0]:,.0f} | {pub[4]:,} |")
        summary["table4"][m] = {"distance": d, "turns": t, "visits": v}
    all_d = _ms([r.distance for r in base])
    all_t = _ms([r.turns for r in base])
    lines += ["", f"Run-to-run sd over all maps: distance ± {all_d[1]:.2f}, turns ± {all_t[1]:.2f} "
              "([Re]: ± 1.65 m, ± 1.93 turns).", ""]

    lines += ["### Table 5 — success by collision reading (default budget, 60 runs)", "",
              "| slip | recoverable | [Re] | terminal | [Re] |", "|---|---|---|---|---|"]
    summary["table5"] = {}
    for slip in (0.2, 0.3):
        rec = _ms([r.success for r in ql[Condition(slip)]])
        ter = _ms([r.success for r in ql[Condition(slip, "terminal")]])
        lines.append(f"| {slip} | {rec[0]:.1%} ± {rec[1]:.1%} | "
                     f"{PUBLISHED['table5'][(slip, 'recoverable')]:.0%} | "
                     f"{ter[0]:.1%} ± {ter[1]:.1%} | "
                     f"{PUBLISHED['table5'][(slip, 'terminal')]:.0%} |")
        summary["table5"][slip] = {"recoverable": rec, "terminal": ter}
    lines.append("")

    lines += ["### Table 6 — unreliable execution (means over 60 runs; [Re] in brackets)", "",
              "| slip | A* plan-once | A* replan | Q-learning | replan nodes | QL visits |",
              "|---|---|---|---|---|---|"]
    summary["table6"] = {}
    for slip in SLIPS:
        once = _ms([r.success for r in astar_runs[(slip, "plan_once")]])
        rep = _ms([r.success for r in astar_runs[(slip, "replan")]])
        nodes = _ms([r.expanded for r in astar_runs[(slip, "replan")]])
        qs = _ms([r.success for r in ql[Condition(slip)]])
        vis = _ms([r.visits for r in ql[Condition(slip)]])
        p = PUBLISHED["table6"][slip]
        lines.append(f"| {slip} | {once[0]:.0%} [{p[0]:.0%}] | {rep[0]:.0%} [{p[1]:.0%}] | "
                     f"{qs[0]:.0%} ± {qs[1]:.0%} [{p[2]:.0%}] | {nodes[0]:.0f} [{p[3]}] | "
                     f"{vis[0]:,.0f} [{p[4]:,}] |")
        summary["table6"][slip] = {"plan_once": once, "replan": rep, "replan_nodes": nodes,
                                   "ql_success": qs, "ql_visits": vis}
    lines.append("")

    lines += ["### Table 7 — success by initialisation (60 runs per cell)", "",
              "| slip | episodes | zero | [Re] | heuristic | [Re] | diff | p | [Re] p |",
              "|---|---|---|---|---|---|---|---|---|"]
    summary["table7"] = {}
    for slip in (0.0, 0.2):
        for episodes in (100, 250, 500):
            zero = [r.success for r in ql[Condition(slip, "recoverable", episodes, "zero")]]
            heur = [r.success for r in ql[Condition(slip, "recoverable", episodes, "heuristic")]]
            z, h = _ms(zero), _ms(heur)
            p = _p_value(zero, heur)
            pub = PUBLISHED["table7"][(slip, episodes)]
            lines.append(f"| {slip} | {episodes} | {z[0]:.3f} ± {z[1]:.3f} | "
                         f"{pub[0]:.3f} ± {pub[1]:.3f} | {h[0]:.3f} ± {h[1]:.3f} | "
                         f"{pub[2]:.3f} ± {pub[3]:.3f} | {h[0] - z[0]:+.3f} | {p} | {pub[4]} |")
            summary["table7"][(slip, episodes)] = {"zero": z, "heuristic": h, "p": p}
    lines.append("")
    lines.append("Training visits at slip 0 (zero vs heuristic; [Re] in brackets):")
    summary["visits7"] = {}
    for episodes in (250, 500):
        vz = _ms([r.visits for r in ql[Condition(0.0, "recoverable", episodes, "zero")]])
        vh = _ms([r.visits for r in ql[Condition(0.0, "recoverable", episodes, "heuristic")]])
        pz, ph = PUBLISHED["visits7"][episodes]
        lines.append(f"- {episodes} episodes: {vz[0]:,.0f} vs {vh[0]:,.0f} [{pz:,} vs {ph:,}]")
        summary["visits7"][episodes] = {"zero": vz, "heuristic": vh}
    lines.append("")

    opt = raw["optimistic"]
    opt_nodes = _ms([r.expanded for r in opt])
    ql_visits = summary["table6"][0.0]["ql_visits"][0]
    replan_nodes = summary["table6"][0.2]["replan_nodes"][0]
    be = break_even(ql_visits, replan_nodes)
    pub = PUBLISHED["section75"]
    heur_visits = _ms([r.visits for r in ql[Condition(0.0, "recoverable", 500, "heuristic")]])[0]
    lines += ["### §7.5 — unknown map and amortised cost", "",
              f"- optimistic replanning (sensor range 1): success "
              f"{sum(r.success for r in opt)}/{len(opt)} maps, "
              f"{opt_nodes[0]:.0f} ± {opt_nodes[1]:.0f} nodes per map [Re: 291]; per map "
              + ", ".join(f"{r.expanded}" for r in opt),
              f"- dynamic maps 3, 4: success "
              f"{sum(r.success for r in raw['optimistic_dynamic'])}/2, nodes "
              + ", ".join(f"{r.expanded}" for r in raw["optimistic_dynamic"]),
              f"- break-even = QL visits (slip 0, default budget) / A* replan nodes (slip 0.2) "
              f"= {ql_visits:,.0f} / {replan_nodes:.0f} = {be:.0f} traversals "
              f"[Re: {pub['ql_visits']:,} / {pub['replan_nodes']} = "
              f"{break_even(pub['ql_visits'], pub['replan_nodes']):.0f}]",
              f"- with heuristic init at 500 episodes: {heur_visits:,.0f} / {replan_nodes:.0f} "
              f"= {break_even(heur_visits, replan_nodes):.0f} traversals", ""]
    summary["section75"] = {"optimistic_nodes": opt_nodes, "break_even": be,
                            "ql_visits": ql_visits, "replan_nodes": replan_nodes}
    t = raw["timings"]
    lines.append("Wall time: " + ", ".join(f"{k} {v:.1f} s" for k, v in t.items()))
    return "\n".join(lines), summary


def main(argv: list[str] | None = None) -> int:
    """Run the protocol and print the tables."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.tables", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=15)
    parser.add_argument("--observation", choices=OBSERVATIONS, default="state",
                        help="what the Q-learner's table is indexed by (default: state)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    text, summary = report(run_protocol(args.seeds, args.observation))
    print(text)
    if args.json:
        def keys(obj: Any) -> Any:
            if isinstance(obj, dict):
                return {str(k): keys(v) for k, v in obj.items()}
            return obj

        args.json.write_text(json.dumps(keys(summary), indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
