"""Calibrate the statistics: error rates and coverage of the product's own verdicts.

    python -m benchmarks.calibration [--reps 2000] [--max-reps 8000] [--quick] [--jobs N]
                                     [--write] [--json FILE]
    python -m benchmarks.calibration --from FILE --write   # the table of a recorded run
    python -m benchmarks.calibration --from FILE --only TEXT --json FILE2  # some cells again

Synthetic solvers are registered through the plugin API, as a third party would
(`audit.registry.register_solver(SolverInfo(...))`); every run draws from the seed the
engine hands it (`audit.engine.run_seed` of its run identity), and every replicate is
decided by `audit.verdict.evaluate_block`, the function `audit verify` uses. Each figure
is a rate over `--reps` replicates with its Monte-Carlo standard error
sqrt(r (1 - r) / reps); a cell whose 99 % Monte-Carlo range still holds an edge of its
target gets more replicates (doubling, up to `--max-reps`), so that a verdict of "met" or
"not met" is not decided by Monte-Carlo noise. `--write` replaces the table in
docs/statistics.md and the summary the report's header shows (audit/calibration.json).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from audit import registry, stats, verdict
from audit.claims import validate_claim
from audit.params import Metric
from audit.plan import run_seed
from audit.registry import DomainInfo, SolverInfo

__all__ = ["Cell", "library_skewness", "main", "register", "run"]

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "statistics.md"
SUMMARY = ROOT / "audit" / "calibration.json"
START, END = "<!-- calibration:start -->", "<!-- calibration:end -->"
PERMUTATIONS = 2000  # per replicate: p's Monte-Carlo se <= 0.005 at alpha 0.05
MAP_OFFSETS = (0.0, 0.7, -0.4, 1.3)  # fixed map effects (sd about 1 after scaling)
BERNOULLI_P = (0.24, 0.10, 0.40, 0.30)  # per-map success rates, first = the 1-map case
# Gamma runs of shape 4 have skewness 2 / sqrt(4) = 1: the 90th percentile of the |sample
# skewness| of the claim library's non-binary samples that a mean reads (`--skewness`).
GAMMA_SHAPE = 4.0
# Success fractions of ROLLOUTS rollouts, as Tables 6-7 average them: each seed's policy
# reaches the goal always with probability `always`, else with a Beta(a, b) probability.
# The claims' most skewed samples are of this shape (`--skewness`: 14 runs at 1, one below).
ROLLOUTS = 20  # the library's own: Q-learning's eval_rollouts, A* under slip's trials
# "fraction mostly 1" is the library's 13-14 of 15 seeds at 1 (its cells come last in the
# table's order of running, so adding them moved no other cell's replicates).
FRACTIONS = {"fraction": (0.0, 9.0, 1.0), "fraction at 1": (0.6, 2.0, 2.0),
             "fraction mostly 1": (0.9, 9.0, 1.0)}
MC_Z = 2.576  # a cell is settled once its 99 % Monte-Carlo range clears its target's edges


# --------------------------------------------------------------------------- the plugin

def _load_map(spec_: Any) -> dict[str, Any]:
    """Return a calibration map: its index and its fixed effect."""
    return {"id": int(spec_)}


def _calib(map_obj: dict[str, Any], *, seed: int | None, dist: str = "normal",
           shift: float = 0.0, map_effect: float = 0.0, rep: int = 0, arm: str = "a",
           ps: list[float] | None = None, sd: float = 1.0) -> dict[str, float]:
    """Return one synthetic run's value: normal, lognormal, exponential, gamma or Bernoulli.

    Seeded as documented. `rep` and `arm` only name the run (replicate, condition): two
    conditions that are the same run identity would be the same runs, as in `audit verify`.
    `ps` gives each map's success rate (else BERNOULLI_P). `sd` scales a normal run's spread
    and is a parameter only where a cell gives it (the other cells' run seeds stay theirs).
    """
    rng = np.random.default_rng(seed)
    i = map_obj["id"] - 1
    location = shift + map_effect * MAP_OFFSETS[i]
    if dist == "normal":
        return {"score": float(rng.normal(location, sd))}
    if dist == "lognormal":
        return {"score": float(rng.lognormal(location, 1.0))}
    if dist == "exponential":
        return {"score": float(rng.exponential(math.exp(location)))}
    if dist == "gamma":  # mean exp(location), as the exponential's
        return {"score": float(rng.gamma(GAMMA_SHAPE, math.exp(location) / GAMMA_SHAPE))}
    if dist in FRACTIONS:  # a success fraction of ROLLOUTS greedy rollouts
        always, a, b = FRACTIONS[dist]
        policy = 1.0 if rng.random() < always else rng.beta(a, b)
        return {"score": float(rng.binomial(ROLLOUTS, policy) / ROLLOUTS)}
    p = ps[i] if ps is not None else min(1.0, BERNOULLI_P[i if map_effect else 0] + shift)
    return {"score": float(rng.random() < p)}


def _calib_batch(maps: list[dict[str, Any]], seeds: list[int], **params: Any) -> list[dict]:
    """Return `_calib` for many runs (equal to the loop, as the solver contract says)."""
    return [_calib(m, seed=s, **params) for m, s in zip(maps, seeds, strict=True)]


def register() -> None:
    """Register the calibration domain and its solvers (continuous, binary, fraction)."""
    registry.register_domain(DomainInfo("calibration", _load_map, lambda m: f"calib-{m['id']}",
                                        lambda s: f"map {s}"))
    for name, kind in (("calib_continuous", "continuous"), ("calib_binary", "binary"),
                       ("calib_fraction", "fraction")):
        registry.register_solver(SolverInfo(
            name, _calib, "calibration", False, metric_info=(Metric("score", kind),),
            defaults={"dist": "normal", "shift": 0.0, "map_effect": 0.0, "rep": 0, "arm": "a",
                      "ps": None},
            batch=_calib_batch), replace=True)


def _sample(solver: str, name: str, n_maps: int, seeds: int, **params: Any
            ) -> verdict.CellSample:
    """Return one condition's runs as the engine would: per map, seeds 0..n-1."""
    info = registry.get_solver(solver)
    merged = {**dict(info.defaults), **params}
    values = []
    for m in range(1, n_maps + 1):
        digest = f"calib-{m}"
        runs = info.batch([{"id": m}] * seeds,
                          [run_seed(solver, digest, merged, s) for s in range(seeds)], **merged)
        values.append(np.array([r["score"] for r in runs]))
    kind = info.metric("score").kind
    return verdict.CellSample(name, False, [f"map {m}" for m in range(1, n_maps + 1)], values,
                              kind=kind)


# --------------------------------------------------------------------------- cells

def _block(kind: str, **fields: Any) -> Any:
    """Return a validated claim block (the spec's own model)."""
    return validate_claim({
        "id": "calibration", "title": "t", "source": {"paper": "p", "location": "l"},
        "statement": "s", "kind": kind, "metric": "score", **fields})


@dataclass(frozen=True)
class Cell:
    """One line of the table: what is measured, its target and how one replicate goes.

    `bounds` is the target range of the rate (None: unbounded on that side); a cell
    without bounds is reported, not judged.
    """

    section: str
    label: str
    target: str
    bounds: tuple[float | None, float | None] | None
    replicate: Callable[[int], bool]  # rep -> the event counted

    def ok(self, rate: float) -> bool:
        """Return whether `rate` meets the target (a reported cell always does)."""
        if self.bounds is None:
            return True
        lo, hi = self.bounds
        return (lo is None or rate >= lo) and (hi is None or rate <= hi)

    def settled(self, rate: float, reps: int) -> bool:
        """Return whether the rate's 99 % Monte-Carlo range lies clear of the target's edges."""
        if self.bounds is None:
            return True
        # Agresti–Coull's rate, so that 0 or all of the replicates is no certainty.
        tilde = (rate * reps + 2) / (reps + 4)
        half = MC_Z * stats.mc_standard_error(tilde, reps)
        return all(e is None or not rate - half <= e <= rate + half for e in self.bounds)


def _significance(dist: str, seeds: int, maps: int, effect: float, shift: float = 0.0,
                  pooled: bool = False) -> Callable[[int], bool]:
    solver = "calib_binary" if dist == "bernoulli" else "calib_continuous"
    block = _block("significance", a="a", b="b", expect="significant",
                   permutations=PERMUTATIONS)

    def one(rep: int) -> bool:
        a = _sample(solver, "a", maps, seeds, dist=dist, map_effect=effect, shift=shift, rep=rep)
        b = _sample(solver, "b", maps, seeds, dist=dist, map_effect=effect, rep=rep, arm="b")
        if pooled:  # the test before issue 14: maps concatenated, no strata
            rng = np.random.default_rng(rep)
            res = stats.permutation_test(a.pooled(), b.pooled(), permutations=PERMUTATIONS,
                                         rng=rng)
            return res.p_value < 0.05
        return bool(verdict.evaluate_block(block, {"a": a, "b": b}).evidence.significant)
    return one


def _unequal(dist: str, arms: tuple[tuple[int, float], tuple[int, float]], maps: int,
             shift: float = 0.0) -> Callable[[int], bool]:
    """A significance claim whose arms differ in seeds (and a normal run's sd): (seeds, sd) each.

    `arms[1]` with 0 seeds is a deterministic condition at the first arm's true mean per map.
    """
    block = _block("significance", a="a", b="b", expect="significant",
                   permutations=PERMUTATIONS)
    (seeds_a, sd_a), (seeds_b, sd_b) = arms

    def params(sd: float) -> dict[str, Any]:
        return {"sd": sd} if sd != 1.0 else {}

    def one(rep: int) -> bool:
        a = _sample("calib_continuous", "a", maps, seeds_a, dist=dist, map_effect=1.0,
                    shift=shift, rep=rep, **params(sd_a))
        if seeds_b:
            b = _sample("calib_continuous", "b", maps, seeds_b, dist=dist, map_effect=1.0,
                        rep=rep, arm="b", **params(sd_b))
        else:
            means = [MAP_OFFSETS[i] if dist == "normal" else math.exp(MAP_OFFSETS[i])
                     for i in range(maps)]  # normal: the location; gamma: exp(location)
            b = verdict.CellSample("b", True, [f"map {m}" for m in range(1, maps + 1)],
                                   [np.array([v]) for v in means])
        return bool(verdict.evaluate_block(block, {"a": a, "b": b}).evidence.significant)
    return one


def _rates(rep: int, maps: int) -> list[float]:
    """Return a replicate's per-map success rates, uniform on [0.05, 0.95]."""
    return [float(p) for p in np.random.default_rng([rep, 14]).uniform(0.05, 0.95, maps)]


def _coverage(dist: str, how: str, seeds: int, maps: int, varied_p: bool = False
              ) -> Callable[[int], bool]:
    """Count replicates whose interval holds the truth.

    `varied_p`: each replicate draws its maps' success rates afresh, so the rate is the
    coverage averaged over p. A 0/1 metric's coverage at one fixed p is a saw-tooth in p
    and n for every interval (Brown, Cai & DasGupta 2001: Wilson at n = 5 covers 98.7 % at
    p = 0.24 and 86 % at its worst), so the average is the figure that judges the method.
    """
    solver = {"bernoulli": "calib_binary", **dict.fromkeys(FRACTIONS, "calib_fraction")}.get(
        dist, "calib_continuous")  # a success fraction is declared one, as the grid world's
    effect = 1.0 if maps > 1 else 0.0
    if dist == "normal":
        truth = float(np.mean([effect * o for o in MAP_OFFSETS[:maps]]))  # mean = median
    elif dist == "lognormal":
        truth = float(np.mean([math.exp(effect * o + 0.5) for o in MAP_OFFSETS[:maps]]))
    elif dist in ("exponential", "gamma"):
        truth = float(np.mean([math.exp(effect * o) for o in MAP_OFFSETS[:maps]]))
    elif dist in FRACTIONS:
        always, a, b = FRACTIONS[dist]
        truth = always + (1 - always) * a / (a + b)
    else:
        truth = float(np.mean(BERNOULLI_P[:maps]) if maps > 1 else BERNOULLI_P[0])

    def one(rep: int) -> bool:
        params: dict[str, Any] = {"dist": dist, "map_effect": effect, "rep": rep}
        target = truth
        if varied_p:
            params["ps"] = _rates(rep, maps)
            target = float(np.mean(params["ps"]))
        block = _block("value", condition="m", aggregate=how,
                       expect={"value": target, "tolerance": {"absolute": 1.0}, "reason": "r"})
        s = _sample(solver, "m", maps, seeds, **params)
        lo, hi = verdict.evaluate_block(block, {"m": s}).evidence.ci or (None, None)
        # An undefined end (None: no interval) covers nothing.
        return lo is not None and hi is not None and lo <= target <= hi
    return one


def _band(kind: str, seeds: int, truth: float, counted: str) -> Callable[[int], bool]:
    """A value (or absolute comparison) claim with band [-1, 1]; count `counted` verdicts."""
    expect = {"value": 0.0, "tolerance": {"absolute": 1.0}, "reason": "r"}
    if kind == "value":
        block = _block("value", condition="m", expect=expect)
    else:
        block = _block("comparison", method="m", baseline="b", difference="absolute",
                       expect=expect)

    def one(rep: int) -> bool:
        # sd 2 runs: at 5 to 30 seeds the interval is about as wide as the band.
        m = _sample("calib_continuous", "m", 1, seeds, shift=truth / 2, rep=rep)
        m.values = [2 * v for v in m.values]
        samples = {"m": m}
        if kind == "comparison":
            b = _sample("calib_continuous", "b", 1, seeds, rep=rep, arm="b")
            b.values = [2 * v for v in b.values]
            samples["b"] = b
        return verdict.evaluate_block(block, samples).verdict == counted
    return one


def cells(quick: bool = False) -> Iterator[Cell]:
    """Yield every cell of the calibration table (a small subset when `quick`)."""
    seeds_list = (5,) if quick else (5, 10, 30)
    for dist in ("normal", "lognormal", "bernoulli"):
        discrete = dist == "bernoulli"
        target = "<= 5 %" if discrete else "4-6 %"
        bounds = (None, 0.05) if discrete else (0.04, 0.06)
        for seeds in seeds_list:
            for maps, effect in ((1, 0.0), (4, 0.0), (4, 1.0)):
                if quick and (dist != "normal" or maps == 1):
                    continue
                yield Cell("false positives (significance, alpha 0.05)",
                           f"{dist}, {seeds} seeds x {maps} map{'s' * (maps > 1)}"
                           f"{', map effects' if effect else ''}", target, bounds,
                           _significance(dist, seeds, maps, effect))
    if not quick:
        # Arms of different sizes, where the permutation test of the difference alone held no
        # level under unequal spreads (31 % in the first cell, found from outside); exactness
        # needs exchangeable runs, so the target is the level held (<= 6 %), not 4-6 %.
        for dist, arms, maps, text in (
                ("normal", ((4, 3.0), (30, 1.0)), 2, "normal, 4 seeds (sd 3) against 30 (sd 1)"),
                ("normal", ((5, 2.0), (15, 1.0)), 2, "normal, 5 seeds (sd 2) against 15 (sd 1)"),
                ("normal", ((4, 1.0), (30, 3.0)), 2, "normal, 4 seeds (sd 1) against 30 (sd 3)"),
                ("normal", ((5, 1.0), (15, 1.0)), 2, "normal, 5 seeds against 15"),
                ("lognormal", ((5, 1.0), (15, 1.0)), 1, "lognormal, 5 seeds against 15"),
                ("normal", ((10, 1.0), (0, 0.0)), 2,
                 "normal, 10 seeds against a deterministic condition at their mean"),
                ("gamma", ((10, 1.0), (0, 0.0)), 2,
                 "gamma (skewness 1), 10 seeds against a deterministic condition at their "
                 "mean")):
            yield Cell("false positives, arms of different sizes (significance, alpha 0.05)",
                       f"{text} x {maps} map{'s, map effects' if maps > 1 else ''}", "<= 6 %",
                       (None, 0.06), _unequal(dist, arms, maps))
        for pooled in (False, True):
            yield Cell("power at a stated effect (0.4 sd, 10 seeds x 4 maps, map effects)",
                       "pooled (before)" if pooled else "stratified (now)", "stratified > pooled",
                       None, _significance("normal", 10, 4, 1.0, 0.4, pooled))
    for seeds in seeds_list:
        for dist, how, maps, varied in (
                ("normal", "mean", 1, False), ("normal", "mean", 4, False),
                ("gamma", "mean", 1, False), ("fraction", "mean", 1, False),
                ("fraction at 1", "mean", 1, False), ("exponential", "mean", 1, False),
                ("lognormal", "mean", 1, False), ("normal", "median", 1, False),
                ("bernoulli", "mean", 1, True), ("bernoulli", "mean", 4, True),
                ("bernoulli", "mean", 1, False)):
            if quick and (how != "mean" or dist in ("lognormal", "exponential", "gamma",
                                                    *FRACTIONS)
                          or (not varied and dist == "bernoulli")):
                continue
            yield _coverage_cell(dist, how, seeds, maps, varied)
    for kind in ("value",) if quick else ("value", "comparison"):
        for seeds in seeds_list:
            for where, truth, counted in (("inside (at the centre)", 0.0, "not reproduced"),
                                          ("outside (1.5 x the half-width)", 1.5, "reproduced"),
                                          ("at the edge", 1.0, "reproduced")):
                yield Cell(f"verdict errors of {kind} claims (band ±1, run sd 2)",
                           f"truth {where}, {seeds} seeds: {counted}", "<= 5 %",
                           (None, 0.05), _band(kind, seeds, truth, counted))
    if not quick:
        for seeds in seeds_list:
            yield _coverage_cell("fraction mostly 1", "mean", seeds, 1, False)


def _coverage_cell(dist: str, how: str, seeds: int, maps: int, varied: bool) -> Cell:
    """Return the coverage cell of an aggregate `how` of `dist` runs."""
    what = "success rate" if dist == "bernoulli" else how
    if dist == "bernoulli":
        what += (", p uniform on [0.05, 0.95] per map" if varied else
                 f", p = {BERNOULLI_P[0]} fixed")
    if dist == "gamma":
        what += f" (shape {GAMMA_SHAPE:g}, skewness {2 / math.sqrt(GAMMA_SHAPE):g})"
    shown = dist
    if dist in FRACTIONS:
        always, a, b = FRACTIONS[dist]
        what += f" of success fractions ({ROLLOUTS} rollouts each)"
        shown = (f"policy success Beta({a:g}, {b:g})" +
                 (f", or 1 in {always:.0%} of seeds" if always else ""))
    fixed_p = dist == "bernoulli" and not varied
    return Cell("coverage of the 95 % interval", f"{what}, {shown}, {seeds} seeds x "
                f"{maps} map{'s' * (maps > 1)}",
                "reported (saw-tooth in p)" if fixed_p else "93-97 %",
                None if fixed_p else (0.93, 0.97), _coverage(dist, how, seeds, maps, varied))


def _count(fn: Callable[[int], bool], start: int, stop: int, offset: int) -> int:
    """Return how many replicates start..stop-1 `fn` counts (each its own run ids)."""
    return sum(bool(fn(offset + r)) for r in range(start, stop))


def _run_cell(index: int, reps: int, quick: bool, max_reps: int | None = None
              ) -> dict[str, Any]:
    """Return the row of cell `index` (in a worker: registers the plugin first).

    While the rate's 99 % Monte-Carlo range holds an edge of the target, the replicates
    double (up to `max_reps`): the extra replicates continue the same sequence, so a
    larger run extends a smaller one.
    """
    register()
    cell = list(cells(quick))[index]
    offset = index * 1_000_000
    limit = max(max_reps or reps, reps)
    hits, done = _count(cell.replicate, 0, reps, offset), reps
    while not cell.settled(hits / done, done) and done < limit:
        more = min(done, limit - done)
        hits += _count(cell.replicate, done, done + more, offset)
        done += more
    rate = hits / done
    return {"section": cell.section, "label": cell.label, "rate": rate,
            "mc_se": math.sqrt(rate * (1 - rate) / done), "reps": done,
            "target": cell.target, "met": bool(cell.ok(rate)),
            "settled": bool(cell.settled(rate, done))}


def run(reps: int = 2000, quick: bool = False, jobs: int = 1, max_reps: int | None = None,
        only: str | None = None) -> list[dict[str, Any]]:
    """Return one row per cell: section, label, rate, Monte-Carlo se, reps, target, met.

    With `only`, just the cells whose label contains it (each keeps its own replicates).
    """
    register()
    picked = [i for i, c in enumerate(cells(quick)) if only is None or only in c.label]
    if jobs == 1:
        return [_run_cell(i, reps, quick, max_reps) for i in picked]
    from joblib import Parallel, delayed

    return list(Parallel(n_jobs=jobs)(delayed(_run_cell)(i, reps, quick, max_reps)
                                      for i in picked))


def merged(recorded: list[dict[str, Any]], fresh: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return the recorded rows with `fresh` ones replacing or joining them, in table order."""
    key = lambda r: (r["section"], r["label"])  # noqa: E731
    rows = {**{key(r): r for r in recorded}, **{key(r): r for r in fresh}}
    order = [(c.section, c.label) for c in cells()]
    # Shown by section (in the order sections first appear), each in the order of running.
    sections = list(dict.fromkeys(s for s, _ in order))
    order.sort(key=lambda k: sections.index(k[0]))
    return [rows[k] for k in order if k in rows]


def table(rows: list[dict[str, Any]]) -> str:
    """Return the rows as Markdown, one table per section."""
    out, section = [], None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            out += ["", f"**{section}**", "",
                    "| cell | rate | MC s.e. | replicates | target | met |",
                    "|---|---|---|---|---|---|"]
        met = "yes" if r["met"] else "**no**"
        if r["target"].startswith("reported"):
            met = "–"
        out.append(f"| {r['label']} | {100 * r['rate']:.1f} % | {100 * r['mc_se']:.1f} % | "
                   f"{r['reps']} | {r['target']} | {met} |")
    return "\n".join(out).strip() + "\n"


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Return the report header's figures: mean false positives and mean coverage."""
    fp = [r["rate"] for r in rows if r["section"].startswith("false positives")
          and not r["label"].startswith("bernoulli")]
    cov = [r["rate"] for r in rows if r["section"].startswith("coverage")
           and r["target"] == "93-97 %"]
    judged = [r for r in rows if not r["target"].startswith("reported")]
    return {"false_positives": float(np.mean(fp)) if fp else None,
            "false_positives_range": [min(fp), max(fp)] if fp else None,
            "coverage": float(np.mean(cov)) if cov else None,
            "coverage_range": [min(cov), max(cov)] if cov else None,
            "cells": len(judged), "cells_met": sum(r["met"] for r in judged),
            "reps": min(r["reps"] for r in rows) if rows else 0,
            "command": "python -m benchmarks.calibration --write", "doc": "docs/statistics.md"}


def library_skewness(paths: list[str], cache_dir: str) -> dict[str, Any]:
    """Return the |sample skewness| of the claims' non-binary samples a mean reads, by size.

    One figure per stochastic (condition, map) sample of 5 or more runs with some spread,
    from the runs `audit verify` cached under `cache_dir` (missing runs are run).
    """
    from scipy.stats import skew

    from audit import plugins, spec
    from audit.cache import Cache
    from audit.claims import blocks
    from audit.execution import execute
    from audit.plan import plan

    plugins.discover()
    plan_obj = plan(spec.load_claims(paths))
    records = execute(plan_obj.requests, plan_obj.maps, cache=Cache(cache_dir), jobs=1)
    found: dict[tuple[str, int], float] = {}
    for cp in plan_obj.claims:
        for (_, block), conds in zip(blocks(cp.claim.spec), cp.samples, strict=True):
            if (getattr(block, "aggregate", None) or "mean") not in ("mean", "sum"):
                continue
            for rc in conds.values():
                declared = rc.info.metric(block.metric)
                if rc.info.deterministic or (declared and declared.kind == "binary"):
                    continue
                for keys in rc.keys:
                    metrics = [records[k].metrics or {} for k in keys]
                    v = np.array([float(m.get(block.metric, math.nan)) for m in metrics])
                    v = v[np.isfinite(v)]
                    if v.size >= 5 and np.ptp(v) > 0:  # one figure per distinct sample
                        small = "fewer than 10 runs" if v.size < 10 else "10 or more runs"
                        found[(small, block.metric, hash(v.tobytes()))] = abs(
                            float(skew(v, bias=False)))
    out: dict[str, Any] = {}
    for group in sorted({k[0] for k in found}):
        g = np.array([v for k, v in found.items() if k[0] == group])
        metrics = sorted({k[1] for k in found if k[0] == group})
        out[group] = {"samples": int(g.size), "median": round(float(np.median(g)), 2),
                      "p90": round(float(np.quantile(g, 0.9)), 2),
                      "max": round(float(g.max()), 2), "metrics": metrics}
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the calibration, print the table, optionally write the docs and the summary."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.calibration", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=2000, help="replicates per cell")
    parser.add_argument("--max-reps", type=int, default=8000,
                        help="replicates a cell may grow to while its target is unsettled")
    parser.add_argument("--quick", action="store_true", help="a few cells only")
    parser.add_argument("--write", action="store_true",
                        help="write docs/statistics.md's table and audit/calibration.json")
    parser.add_argument("--json", type=Path, help="write the rows to this JSON file")
    parser.add_argument("--jobs", type=int, default=1, help="cells run in parallel")
    parser.add_argument("--from", dest="recorded", type=Path, metavar="FILE",
                        help="use the rows a --json run recorded instead of running")
    parser.add_argument("--only", metavar="TEXT",
                        help="run only the cells whose label contains TEXT; with --from, "
                             "their rows replace or join the recorded ones")
    parser.add_argument("--skewness", metavar="CACHE_DIR",
                        help="print the |sample skewness| of claims/'s samples and exit")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    if args.skewness:
        print(json.dumps(library_skewness([str(ROOT / "claims")], args.skewness), indent=2))
        return 0
    fresh = [] if args.recorded and not args.only else run(
        args.reps, args.quick, args.jobs, max(args.max_reps, args.reps), args.only)
    if args.recorded:
        rows = merged(json.loads(args.recorded.read_text(encoding="utf-8"))["rows"], fresh)
    else:
        rows = merged([], fresh)
    text = table(rows)
    print(text)
    judged = [r for r in rows if not r["target"].startswith("reported")]
    reps = sorted({r["reps"] for r in rows})
    print(f"{len(judged)} cells judged, {sum(r['met'] for r in judged)} meet their target "
          f"({len(rows) - len(judged)} reported), {reps[0] if reps else 0}-"
          f"{reps[-1] if reps else 0} replicates per cell, "
          f"{time.perf_counter() - started:.0f} s")
    if args.json:
        args.json.write_text(json.dumps({"rows": rows, "summary": summary(rows)}, indent=2))
    if args.write:
        doc = DOC.read_text(encoding="utf-8")
        head, _, rest = doc.partition(START)
        _, _, tail = rest.partition(END)
        DOC.write_text(f"{head}{START}\n{text}{END}{tail}", encoding="utf-8")
        SUMMARY.write_text(json.dumps(summary(rows), indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
