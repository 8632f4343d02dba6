"""The `scaling` figure: cost against grid size on log-log axes, with fitted growth exponents."""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.domains.gridworld.figures.common import (
    GRIDLINE,
    PALETTE,
    Drawn,
    Series,
    as_list,
    check_options,
    drawn_runs,
    select,
    solver_label,
)
from audit.drawing import FigureError, new_figure, plain

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from audit.figures import FigureInput

__all__ = ["METRIC_LABELS", "scaling_figure"]

METRIC_LABELS = {
    "expanded": "nodes expanded",
    "sweeps": "evaluation sweeps",
    "iterations": "improvement steps",
    "visits": "state visits",
    "episodes": "episodes",
    "steps": "environment steps",
    "seconds": "wall time (s)",
    "wall_time": "wall time (s)",
    "time_to_goal": "time to goal (s)",
    "distance": "path length",
    "effort": "effort (nodes, sweeps or visits)",
}
_DEFAULT_METRICS = ("expanded", "sweeps", "visits", "seconds")


def _text(value: Any) -> str:
    """Return a parameter value as canonical JSON text, to compare values of any type."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _by_solver(runs: list[Drawn]) -> list[Series]:
    """Return one series per solver, split by any parameter that varies among its runs."""
    varying: dict[str, set[str]] = {}
    for s in dict.fromkeys(d.condition.solver for d in runs):
        ps = [d.condition.params for d in runs if d.condition.solver == s]
        keys = set().union(*ps)
        varying[s] = {k for k in keys if len({_text(p.get(k)) for p in ps}) > 1}
    groups: dict[str, Series] = {}
    for d in runs:
        solver, params = d.condition.solver, d.condition.params
        extra = {k: params.get(k) for k in sorted(varying[solver])}
        key = solver + _text(extra)
        if key not in groups:
            label = solver_label(solver, params)
            rest = {k: v for k, v in extra.items()
                    if not (solver == "astar" and k == "actions")}  # in 'A*(8)' already
            if rest:
                label += " (" + ", ".join(f"{k}={v}" for k, v in rest.items()) + ")"
            groups[key] = Series(key, plain(label), [], label)
        g = groups[key]
        g.runs.append(d)
        g.members = g.members | {solver, d.condition.name}
    return list(groups.values())


def _series(figure: FigureInput, by: str) -> list[Series]:
    """Return the series of the claim file's conditions grouped `by` solver, condition or label.

    A run shared by two conditions is drawn once.
    """
    seen: set[str] = set()
    per_condition = []
    for cond in figure.conditions:
        if not cond.declared:  # a block's setting, not a condition of the claim file
            continue
        runs = [d for d in drawn_runs(cond) if d.run.key not in seen]
        seen.update(d.run.key for d in runs)
        per_condition.append((cond, runs))
    if by == "solver":
        return _by_solver([d for _, runs in per_condition for d in runs])
    series: dict[str, Series] = {}
    for cond, runs in per_condition:
        # `label`: conditions sharing a label are one line (a budget grown per size).
        key = cond.label if by == "label" else cond.name
        s = series.setdefault(key, Series(key, plain(cond.label), [],
                                          cond.label if by == "label" else cond.name))
        s.runs.extend(runs)
        s.members = s.members | {cond.solver, cond.name}
    return list(series.values())


def scaling_figure(figure: FigureInput) -> Figure:
    """Draw cost against grid size on log-log axes, one line per solver, with fitted exponents.

    x is the grid size n (rows of each run's map); each point is the mean over the maps
    and seeds of that size (the faint dots are the single runs); the legend, above the
    panel, gives the least-squares slope of log cost on log n over those points, the growth
    exponent (`audit.stats.growth_exponent`), ± the half-width of its 95 % t-interval when
    three or more sizes allow one. Options: `metric` (a metric of the runs or `seconds`,
    or a list of them, one panel each, stacked; default the claim's metric, else the first
    of expanded, sweeps, visits, seconds present), `by` ("solver", the default, split by
    any parameter that varies; "condition"; or "label": one line per condition label, so
    conditions that differ only in a budget grown with the map, such as Q-learning's
    episodes, are one line), `aggregate` ("mean", the default, or "median": robust to a
    first run in a worker that pays start-up costs in its wall time), `conditions` (which
    to draw) and `fit` (default true).
    """
    options = figure.options
    check_options("scaling", options, {"metric", "by", "conditions", "fit", "aggregate"})
    how = options.get("aggregate", "mean")
    if how not in ("mean", "median"):
        raise FigureError(f"'scaling' option 'aggregate' must be 'mean' or 'median' "
                          f"(got {how!r})")
    centre = np.mean if how == "mean" else np.median
    by = options.get("by", "solver")
    if by not in ("solver", "condition", "label"):
        raise FigureError("'scaling' option 'by' must be 'solver', 'condition' or 'label' "
                          f"(got {by!r})")
    series = [s for s in _series(figure, by) if s.runs]
    if not series:
        raise FigureError(f"scaling: claim {figure.claim_id!r} has no successful runs to draw")
    runs = [d for s in series for d in s.runs]
    available = sorted({m for d in runs for m in d.run.metrics} | {"seconds"})
    metrics = as_list("scaling", "metric", options.get("metric"))
    if metrics is None:
        own = figure.result.metric
        cands = ([own] if own else []) + list(_DEFAULT_METRICS)
        metrics = [m for m in cands if any(d.metric(m) is not None for d in runs)][:1]
        if not metrics:
            raise FigureError(f"scaling: claim {figure.claim_id!r} has no cost metric to plot; "
                              "name one with option 'metric'")
    for m in metrics:
        if not isinstance(m, str) or m not in available:
            raise FigureError(f"'scaling' option 'metric' must be a metric of the claim's "
                              f"runs, one of {available} (got {m!r})")
    series = select(series, as_list("scaling", "conditions", options.get("conditions")),
                    "scaling")
    fit = bool(options.get("fit", True))
    # Panels are stacked, one metric each, so the figure keeps a report card's width and
    # its text stays legible; each legend sits above its panel, never over the data.
    width = 0.66 + 3.1 + 0.12
    key_h = 0.08 + 0.16 * len(series)
    plot_h = 2.28
    pitch = key_h + plot_h + 0.46
    height = pitch * len(metrics) + 0.06
    fig = new_figure((width, height))
    drawn = 0
    sizes_all: set[int] = set()
    for j, metric in enumerate(metrics):
        bottom = height - 0.06 - (j + 1) * pitch + 0.46
        ax = fig.add_axes((0.66 / width, bottom / height, 3.1 / width, plot_h / height))
        ax.set_xscale("log")
        ax.set_yscale("log")
        data = {}
        for k, s in enumerate(series):
            pts = [(int(d.grid.shape[0]), d.metric(metric)) for d in s.runs]
            pts = [(n, v) for n, v in pts if v is not None and v > 0]
            if pts:
                data[k] = (np.array([p[0] for p in pts], float),
                           np.array([p[1] for p in pts], float))
        values = [v for _, vs in data.values() for v in vs]
        if values and max(values) == min(values):  # a flat cost: a factor-4 window around it
            ax.set_ylim(values[0] / 2, values[0] * 2)
        handles = []
        for k, (n_arr, v_arr) in data.items():
            s = series[k]
            sizes = np.unique(n_arr)
            means = np.array([centre(v_arr[n_arr == n]) for n in sizes])
            sizes_all.update(int(n) for n in sizes)
            colour = PALETTE[k % len(PALETTE)]
            marker = "osD^v<>"[k % 7]
            ax.plot(n_arr, v_arr, marker, ms=2.4, color=colour, alpha=0.35, mew=0, zorder=2)
            label = s.label
            if fit and sizes.size >= 2:
                from audit.stats import growth_exponent

                slope, ci, intercept, _ = growth_exponent(sizes, means)
                xs = np.array([sizes.min(), sizes.max()])
                ax.plot(xs, np.exp(intercept) * xs**slope, color=colour, lw=0.9,
                        ls=(0, (3, 2)), zorder=2.5)
                label = f"{label}  $\\propto n^{{{slope:.2f}}}$"
                if math.isfinite(ci[0]):  # the 95 % t-interval over the size points
                    label += f" ± {(ci[1] - ci[0]) / 2:.2f}"
            (h,) = ax.plot(sizes, means, marker=marker, ms=4.5, color=colour, lw=1.4,
                           mec="white", mew=0.6, zorder=3, label=label)
            handles.append(h)
            drawn += 1
        ax.set_xlabel("grid size n (n × n cells)")
        ax.set_ylabel(plain(METRIC_LABELS.get(metric, metric)))
        ax.grid(True, which="major", axis="both", color=GRIDLINE, lw=0.6)
        if handles:
            ax.legend(handles=handles, loc="lower left", bbox_to_anchor=(-0.01, 1.0),
                      handlelength=2.0, fontsize=7, frameon=False, borderaxespad=0.2)
            if max(values) / min(values) < 10:  # within a decade: 6000 reads better than 6×10^3
                ax.yaxis.set_major_formatter(_plain_formatter())
                ax.yaxis.set_minor_formatter(_plain_formatter())
    if not drawn:
        raise FigureError(f"scaling: no run of claim {figure.claim_id!r} has a positive "
                          f"{' or '.join(map(repr, metrics))}")
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator

    ticks = sorted(sizes_all)
    for ax in fig.axes:
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_major_formatter(_plain_formatter())
        ax.xaxis.set_minor_locator(NullLocator())
        ax.xaxis.set_minor_formatter(NullFormatter())
        lo, hi = min(ticks), max(ticks)
        ax.set_xlim(lo / 1.25, hi * 1.25) if lo < hi else ax.set_xlim(lo / 2, hi * 2)
    return fig


def _plain_formatter() -> Any:
    """Return a tick formatter that prints a size as a plain integer (10, not 10^1)."""
    from matplotlib.ticker import FuncFormatter

    return FuncFormatter(lambda x, _pos: f"{x:g}")
