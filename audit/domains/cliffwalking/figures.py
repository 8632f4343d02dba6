"""Figures of the cliff-walking domain: learning curves and greedy paths on the 4 x 12 grid.

Each function has the registry's signature ``fn(runs, claim, **options) -> Figure``:

* ``cliff_curves``: sum of rewards per episode against episodes, one line per condition:
  each run's curve smoothed by a moving average of ``config.SMOOTHING`` episodes (printed
  on the axis), then per episode the median over seeds and a 25-75 % band; y clipped to
  [-100, 0] as the book's graph is.
* ``cliff_paths``: the grid with the cliff shaded and, per condition, its most common
  greedy path after training, with how many seeds walk it.

A condition's rows are the runs-table rows with its solver and resolved parameters.
matplotlib is imported only here, when a figure is drawn.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.domains.cliffwalking.config import DEFAULTS, SMOOTHING
from audit.domains.cliffwalking.model import CliffMap

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["FIGURES", "curves_figure", "paths_figure"]

# Okabe & Ito colour-blind-safe colours, as the grid world's figures use.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")
CLIFF = "#9ca3af"


def _new_figure(width: float, height: float) -> Figure:
    """Return a pyplot-free Figure on the Agg backend."""
    import sys

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height))


def _series(runs: pd.DataFrame, claim: Mapping[str, Any], column: str
            ) -> list[tuple[str, list[Any]]]:
    """Return (label, parsed `column` cells) per claim condition, in the claim's order.

    A condition's runs are the rows with its solver and its resolved parameters (the
    defaults overridden by the condition's): runs are content-addressed, so those rows are
    its runs even when no part of the claim reads them (a condition drawn for contrast).
    """
    conditions = claim.get("conditions") or {}
    wanted = {name: (c.get("solver"), {**DEFAULTS, **(c.get("params") or {})})
              for name, c in conditions.items()}
    out: dict[str, list[Any]] = {}
    for _, row in runs.iterrows():
        params = json.loads(row["params"]) if isinstance(row["params"], str) else row["params"]
        name = next((n for n, (solver, full) in wanted.items()
                     if row["solver"] == solver and params == full), None)
        if name is None or column not in row.index or not isinstance(row[column], str):
            continue
        label = conditions[name].get("label") or name
        out.setdefault(label, []).append(json.loads(row[column]))
    if not out:
        raise ValueError(f"claim {claim.get('id')!r} has no runs with a {column!r} to draw")
    return list(out.items())


def _smooth(values: np.ndarray, width: int) -> np.ndarray:
    """Return the trailing moving average over `width` points (fewer at the start)."""
    c = np.cumsum(np.insert(values, 0, 0.0))
    n = np.arange(1, values.size + 1)
    lo = np.maximum(n - width, 0)
    return (c[n] - c[lo]) / (n - lo)


def curves_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw each condition's sum of rewards per episode: median over seeds and 25-75 % band.

    Each run's curve is first smoothed (moving average of `smoothing` episodes, so a fall
    into the cliff counts in its neighbourhood), then the median and quartiles are taken
    over the seeds, per episode.
    """
    width = int(options.get("smoothing", SMOOTHING))
    fig = _new_figure(6.4, 3.0)
    ax = fig.add_axes((0.14, 0.16, 0.83, 0.78))
    for k, (label, curves) in enumerate(_series(runs, claim, "curve")):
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


def paths_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw the grid, its cliff, and each condition's most common greedy path."""
    grid = CliffMap()
    fig = _new_figure(6.4, 2.6)
    ax = fig.add_axes((0.02, 0.22, 0.96, 0.72))
    from matplotlib.patches import Rectangle

    for r, c in grid.cliff:
        ax.add_patch(Rectangle((c - 0.5, r - 0.5), 1, 1, color=CLIFF, lw=0))
    ax.text(5.5, 3, "The Cliff", ha="center", va="center", color="white", fontsize=8)
    for r, c, text in ((*grid.start, "S"), (*grid.goal, "G")):
        ax.text(c, r, text, ha="center", va="center", fontsize=9, fontweight="bold")
    series = _series(runs, claim, "path")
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
