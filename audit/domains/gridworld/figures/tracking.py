"""The `tracking` figure: tracked trajectories over each map, speed and heading against time.

The trajectories are simulated again here, explicitly, from what the plan and the run
hold: the run's planned path (its `path` output) and its condition's resolved parameters
(the controller's limits and the start offsets), through the same `track_path` the
solver ran; the simulation is deterministic and takes a few milliseconds, and the
figure's cache key names the controller's code. The alternative, returning the
trajectory as a non-scalar metric, would store thousands of samples per tracking run in
the run cache and in runs.csv for a figure that draws a handful of runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.domains.gridworld.figures.common import (
    GRIDLINE,
    LINESTYLES,
    PALETTE,
    as_list,
    check_options,
    condition_series,
    draw_ends,
    draw_map,
    legend_handles,
    map_aspect,
    maps_of,
    plural,
)
from audit.drawing import new_figure, plain

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from audit.domains.gridworld.tracking import TrackingResult
    from audit.figures import FigureInput

__all__ = ["simulate", "tracking_figure"]

_MAX_POINTS = 500  # samples per drawn time series; the 100 Hz simulation is decimated


def simulate(path: Sequence[Sequence[int]], params: Mapping[str, Any]) -> TrackingResult:
    """Track a run's path again under its parameters, as the `tracking` solver did."""
    from audit.domains.gridworld.tracking import track_with_params

    return track_with_params(path, params)


def _decimate(n: int) -> np.ndarray:
    """Return indices of at most _MAX_POINTS samples out of n, first and last kept."""
    if n <= _MAX_POINTS:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, _MAX_POINTS).round().astype(int))


def tracking_figure(figure: FigureInput) -> Figure:
    """Draw tracked trajectories over each map, with speed and heading against time below.

    Per map, the tracked trajectories over the map and, below, speed v(t) and heading θ(t)
    for each compared path. Options: `conditions` (which conditions to compare; default
    every `tracking` condition of the claim file), `maps` (default all).
    """
    options = figure.options
    check_options("tracking", options, {"conditions", "maps"})
    wanted = as_list("tracking", "conditions", options.get("conditions"))
    series = condition_series(
        figure, "tracking", wanted,
        lambda d: (d.condition.solver == "tracking" or wanted is not None)
        and d.path is not None,
        missing="tracking runs with a path (solver 'tracking')")
    maps = maps_of([r for s in series for r in s.runs],
                   as_list("tracking", "maps", options.get("maps")), "tracking")
    results: dict[tuple[int, str], Any] = {}
    for k, s in enumerate(series):
        for key, _, _ in maps:
            run = next((r for r in s.runs if r.instance.digest == key), None)
            if run is not None:
                results[k, key] = simulate(run.path or [], run.condition.params)
    ncols = len(maps)
    panel = 2.05 if ncols > 2 else 2.45
    aspect = map_aspect(maps)
    side_l, side_r, gap_w = 0.55, 0.12, 0.22
    top_h = 0.22 + 0.17 * math.ceil((len(series) + 3 + any(m[2].dynamic for m in maps)) / 3)
    title_h, key_h, plot_h, gap_h, bottom_h = 0.22, 0.16 + 0.15 * len(series), 0.85, 0.12, 0.36
    width = side_l + side_r + ncols * panel + (ncols - 1) * gap_w
    height = top_h + title_h + panel * aspect + key_h + 2 * plot_h + gap_h + bottom_h
    fig = new_figure((width, height))
    v_axes: list[Axes] = []
    th_axes: list[Axes] = []
    th_all: list[np.ndarray] = []
    t_max, v_top = 0.0, 0.0
    for c, (key, label, grid) in enumerate(maps):
        left = side_l + c * (panel + gap_w)
        map_bottom = height - top_h - title_h - panel * aspect
        ax = fig.add_axes((left / width, map_bottom / height, panel / width,
                           panel * aspect / height))
        th_bottom = bottom_h
        v_bottom = th_bottom + plot_h + gap_h
        av = fig.add_axes((left / width, v_bottom / height, panel / width, plot_h / height),
                          sharey=v_axes[0] if v_axes else None)
        at = fig.add_axes((left / width, th_bottom / height, panel / width, plot_h / height),
                          sharex=av, sharey=th_axes[0] if th_axes else None)
        v_axes.append(av)
        th_axes.append(at)
        draw_map(ax, grid)
        ax.set_title(plain(label), loc="left", pad=4)
        handles, texts = [], []
        t_end = 0.0
        for k, _s in enumerate(series):
            if (k, key) not in results:
                continue
            res = results[k, key]
            colour, style = PALETTE[k % len(PALETTE)], LINESTYLES[k % len(LINESTYLES)]
            idx = _decimate(len(res.t))
            # Drawn exactly (no offset): these are positions; the styles keep both visible.
            (line,) = ax.plot(res.x[idx], res.y[idx], color=colour, ls=style, lw=1.6,
                              zorder=3 + 0.1 * k)
            av.plot(res.t[idx], res.v[idx], color=colour, ls=style, lw=1.2, zorder=3 + 0.1 * k)
            v_top = max(v_top, float(np.max(res.v)))
            theta = np.degrees(res.theta[idx])
            th_all.append(theta)
            at.plot(res.t[idx], theta, color=colour, ls=style, lw=1.2, zorder=3 + 0.1 * k)
            for a, y in ((av, res.v[-1]), (at, theta[-1])):
                a.plot([res.t[-1]], [y], "o", ms=3, color=colour, zorder=4)
            t_end = max(t_end, float(res.t[-1]))
            text = (f"{res.time_to_goal:.1f} s, {plural(res.turns, 'turn')}, "
                    f"effort {res.effort:.3g}")
            if not res.reached:
                text += " (not reached)"
            handles.append(line)
            texts.append(text)
        draw_ends(ax, grid)
        if handles:
            ax.legend(handles, texts, loc="upper left", bbox_to_anchor=(-0.02, 0.0), ncol=1,
                      handlelength=2.2, borderaxespad=0.25, fontsize=6.8, frameon=False)
        t_max = max(t_max, t_end)
        av.tick_params(labelbottom=False)
        at.set_xlabel("time (s)")
        for a in (av, at):
            a.grid(True, axis="both", color=GRIDLINE, lw=0.5)
            if c:
                a.tick_params(labelleft=False)
    v_axes[0].set_ylabel("speed v (m/s)")
    th_axes[0].set_ylabel("heading θ (°)")
    # One time axis for every map, so their durations compare at a glance.
    for av in v_axes:
        av.set_xlim(0, t_max * 1.03 if t_max else 1.0)
    v_axes[0].set_ylim(0, v_top * 1.15 if v_top > 0 else 1.0)
    if th_all:
        from matplotlib.ticker import MultipleLocator

        span = max(float(np.max(a)) for a in th_all) - min(float(np.min(a)) for a in th_all)
        th_axes[0].yaxis.set_major_locator(MultipleLocator(45 if span <= 200 else 90))
    handles, names = legend_handles([s.label for s in series],
                                    dynamic=any(m[2].dynamic for m in maps))
    fig.legend(handles, names, loc="upper left", bbox_to_anchor=(side_l / width,
                                                                 1 - 0.05 / height),
               ncol=3, handlelength=2.4, columnspacing=1.4, frameon=False, fontsize=7.5,
               borderaxespad=0)
    return fig
