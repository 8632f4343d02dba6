"""Figures of the cliff-walking domain: learning curves and greedy paths on the 4 x 12 grid.

Each function is ``fn(figure: audit.figures.FigureInput) -> Figure``:

* ``cliff_curves``: sum of rewards per episode against episodes, one line per condition:
  each run's curve smoothed by a moving average of ``config.SMOOTHING`` episodes (printed
  on the axis), then per episode the median over seeds and a 25-75 % band; y clipped to
  [-100, 0] as the book's graph is.
* ``cliff_paths``: the grid with the cliff shaded and, per condition, its most common
  greedy path after training, with how many seeds walk it.

A condition's runs are those the plan gave it (every condition of the claim file, also
one no part reads, drawn for contrast), in the claim's order. matplotlib is imported
only here, when a figure is drawn.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.domains.cliffwalking.config import SMOOTHING
from audit.domains.cliffwalking.model import CliffMap
from audit.drawing import FigureError, new_figure, plain

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from audit.figures import FigureInput

__all__ = ["FIGURES", "curves_figure", "paths_figure"]

# Okabe & Ito colour-blind-safe colours, as the grid world's figures use.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")
CLIFF = "#9ca3af"


def _series(figure: FigureInput, output: str) -> list[tuple[str, list[Any]]]:
    """Return (label, each successful run's `output`) per condition, in the claim's order."""
    out: list[tuple[str, list[Any]]] = []
    for cond in figure.conditions:
        if not cond.declared:
            continue
        values = [run.output(output) for run in cond.runs() if run.error is None]
        values = [v for v in values if v is not None]
        if values:
            out.append((plain(cond.label), values))
    if not out:
        raise FigureError(f"claim {figure.claim_id!r} has no runs with a {output!r} to draw")
    return out


def _smooth(values: np.ndarray, width: int) -> np.ndarray:
    """Return the trailing moving average over `width` points (fewer at the start)."""
    c = np.cumsum(np.insert(values, 0, 0.0))
    n = np.arange(1, values.size + 1)
    lo = np.maximum(n - width, 0)
    return (c[n] - c[lo]) / (n - lo)


def curves_figure(figure: FigureInput) -> Figure:
    """Draw each condition's sum of rewards per episode: median over seeds and 25-75 % band.

    Each run's curve is first smoothed (moving average of `smoothing` episodes, so a fall
    into the cliff counts in its neighbourhood), then the median and quartiles are taken
    over the seeds, per episode.
    """
    width = int(figure.options.get("smoothing", SMOOTHING))
    fig = new_figure((6.4, 3.0))
    ax = fig.add_axes((0.14, 0.16, 0.83, 0.78))
    for k, (label, curves) in enumerate(_series(figure, "curve")):
        arr = np.asarray([_smooth(np.asarray(c, dtype=float), width) for c in curves])
        q25, med, q75 = np.percentile(arr, [25, 50, 75], axis=0)  # (episodes,) each
        x = np.arange(1, arr.shape[1] + 1)
        colour = PALETTE[k % len(PALETTE)]
        ax.fill_between(x, q25, q75, color=colour, alpha=0.2, lw=0)
        ax.plot(x, med, color=colour, lw=1.4,
                label=f"{label} (median of {arr.shape[0]} seeds, 25–75 % band)")
    ax.set_ylim(-100, 0)
    ax.set_xlim(1, None)
    ax.set_xlabel("episodes")
    ax.set_ylabel(f"sum of rewards during episode\n(moving average of {width} episodes)")
    ax.legend(loc="lower right")
    return fig


def paths_figure(figure: FigureInput) -> Figure:
    """Draw the grid, its cliff, and each condition's most common greedy path."""
    grid = CliffMap()
    fig = new_figure((6.4, 2.6))
    ax = fig.add_axes((0.02, 0.22, 0.96, 0.72))
    from matplotlib.patches import Rectangle

    for r, c in grid.cliff:
        ax.add_patch(Rectangle((c - 0.5, r - 0.5), 1, 1, color=CLIFF, lw=0))
    ax.text(5.5, 3, "The Cliff", ha="center", va="center", color="white", fontsize=8)
    for r, c, text in ((*grid.start, "S"), (*grid.goal, "G")):
        ax.text(c, r, text, ha="center", va="center", fontsize=9, fontweight="bold")
    series = _series(figure, "path")
    handles = []
    for k, (label, paths) in enumerate(series):
        common, count = Counter(tuple(map(tuple, p)) for p in paths).most_common(1)[0]
        cells = np.asarray(common, dtype=float)
        offset = (k - (len(series) - 1) / 2) * 0.12  # keep shared cells visible
        (h,) = ax.plot(cells[:, 1] + offset, cells[:, 0] + offset, color=PALETTE[k],
                       lw=1.8, marker="o", ms=2.5,
                       label=f"{label}: {len(common) - 1} steps, {count} of {len(paths)} seeds")
        handles.append(h)
    ax.set_xlim(-0.5, grid.cols - 0.5)
    ax.set_ylim(grid.rows - 0.5, -0.5)
    ax.set_xticks(np.arange(-0.5, grid.cols), minor=True)
    ax.set_yticks(np.arange(-0.5, grid.rows), minor=True)
    ax.grid(True, which="minor", color="#e5e7eb", lw=0.6)
    ax.grid(False, which="major")
    ax.tick_params(which="both", length=0, labelbottom=False, labelleft=False)
    ax.set_aspect("equal")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.02), ncol=2,
              fontsize=7)
    return fig


FIGURES = {"cliff_curves": curves_figure, "cliff_paths": paths_figure}
