"""The `routes` figure: each condition's route over each map (the [Re] paper's Figure 1)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from audit.domains.gridworld.figures.common import (
    LINESTYLES,
    PALETTE,
    as_list,
    check_options,
    condition_series,
    dedupe,
    draw_ends,
    draw_map,
    fmt_number,
    legend_handles,
    map_aspect,
    maps_of,
    offset_polyline,
    panel_grid,
    plural,
)
from audit.drawing import new_figure, plain

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from audit.figures import FigureInput

__all__ = ["routes_figure"]


def routes_figure(figure: FigureInput) -> Figure:
    """Draw each condition's route over each map (the [Re] paper's Figure 1).

    One panel per map with obstacles shaded, the start square, the goal star and each
    condition's route, drawn slightly off centre so shared cells stay visible; a dynamic
    obstacle's cycle is drawn as small dots. Options: `conditions` (condition names,
    labels or solver names to draw; default every condition of the claim file whose
    solver is deterministic), `maps` (map labels or specs; default every map those runs
    use), `columns` (panels per row; default 2×2 for four maps) and `stats` (default
    true: each panel's key gives each route's length and turns). A stochastic condition
    named in `conditions` draws its first seed's route.
    """
    options = figure.options
    check_options("routes", options, {"conditions", "maps", "columns", "stats"})
    wanted = as_list("routes", "conditions", options.get("conditions"))
    # Only deterministic routes by default: one route per map is a fact, not a sample.
    series = condition_series(
        figure, "routes", wanted,
        lambda d: (wanted is not None or d.condition.deterministic) and d.path is not None,
        missing="runs with a path" if wanted is not None else
        "deterministic runs with a path (name stochastic conditions with 'conditions')")
    maps = maps_of([r for s in series for r in s.runs],
                   as_list("routes", "maps", options.get("maps")), "routes")
    stats = bool(options.get("stats", True))
    nrows, ncols = panel_grid(len(maps), options.get("columns"))
    panel = 2.45 if ncols <= 2 else 2.05
    aspect = map_aspect(maps)
    key_h = (0.16 + 0.15 * math.ceil(len(series) / 2)) if stats else 0.05
    top_h = 0.22 + 0.17 * math.ceil((len(series) + 3 + any(m[2].dynamic for m in maps)) / 3)
    title_h, gap_w, side = 0.22, 0.25, 0.15
    width = 2 * side + ncols * panel + (ncols - 1) * gap_w
    cell_h = title_h + panel * aspect + key_h
    height = top_h + nrows * cell_h + 0.08
    fig = new_figure((width, height))
    for i, (key, label, grid) in enumerate(maps):
        r, c = divmod(i, ncols)
        left = side + c * (panel + gap_w)
        bottom = height - top_h - r * cell_h - title_h - panel * aspect
        ax = fig.add_axes((left / width, bottom / height, panel / width,
                           panel * aspect / height))
        draw_map(ax, grid)
        ax.set_title(plain(label), loc="left", pad=4)
        # A sideways offset of about 2 pt, never more than a fifth of a cell.
        pts_per_cell = panel * 72 / max(grid.shape[1], grid.shape[0] / aspect)
        step = min(2.0 / pts_per_cell, 0.2)
        handles, texts = [], []
        for k, s in enumerate(series):
            # The deterministic run, else the first seed's (runs are in seed order).
            run = next((d for d in sorted(s.runs, key=lambda d: d.seed is not None)
                        if d.instance.digest == key), None)
            colour, style = PALETTE[k % len(PALETTE)], LINESTYLES[k % len(LINESTYLES)]
            if run is None:
                continue
            path = run.path or []
            xy = dedupe(path)[:, ::-1] + 0.5  # (row, col) -> (x, y) at cell centres
            xy = offset_polyline(xy, (k - (len(series) - 1) / 2) * step)
            (line,) = ax.plot(xy[:, 0], xy[:, 1], color=colour, ls=style, lw=1.8,
                              solid_capstyle="round", solid_joinstyle="round",
                              dash_capstyle="butt", zorder=3 + 0.1 * k)
            turns, dist = run.metric("turns"), run.metric("distance")
            if run.metric("success") == 0 or dist is None:
                text = f"goal not reached ({len(path) - 1} moves drawn)"
            else:
                text = f"length {fmt_number(dist)}, {plural(turns, 'turn')}"
            if run.seed is not None:
                text += f" (seed {run.seed})"
            handles.append(line)
            texts.append(text)
        draw_ends(ax, grid)
        if stats and handles:
            ax.legend(handles, texts, loc="upper left", bbox_to_anchor=(-0.02, 0.0),
                      ncol=1 if ncols > 2 or len(handles) > 2 else 2, handlelength=1.9,
                      handletextpad=0.5, columnspacing=0.9, borderaxespad=0.25, fontsize=6.8,
                      frameon=False)
    handles, names = legend_handles([s.label for s in series],
                                    dynamic=any(m[2].dynamic for m in maps))
    fig.legend(handles, names, loc="upper left", bbox_to_anchor=(side / width, 1 - 0.05 / height),
               ncol=3, handlelength=2.4, columnspacing=1.4, frameon=False, fontsize=7.5,
               borderaxespad=0)
    return fig
