"""What the grid world's figures share: the palette, the runs they draw, maps on axes.

A figure draws *series*: a condition of the claim (or, for `scaling`, a solver's runs),
each an ordered list of `Drawn` runs, each run with its condition, its instance (the
GridMap the solver ran on, loaded by the plan) and its outcome. Nothing here reads a runs
table, a claim file or a label: the figure input says which run belongs to which
condition and on which map.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.drawing import INK, MUTED, FigureError, plain

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from audit.domains.gridworld.maps import GridMap
    from audit.figures import FigureCondition, FigureInput, FigureInstance, FigureRun

__all__ = [
    "DYNAMIC",
    "GRIDLINE",
    "LINESTYLES",
    "OBSTACLE",
    "PALETTE",
    "Drawn",
    "Series",
    "as_list",
    "check_options",
    "condition_series",
    "dedupe",
    "draw_ends",
    "draw_map",
    "drawn_runs",
    "fmt_number",
    "legend_handles",
    "map_aspect",
    "maps_of",
    "offset_polyline",
    "panel_grid",
    "plural",
    "select",
    "solver_label",
]

# Okabe & Ito (2008) colour-blind-safe palette, yellow left out (unreadable on white).
# Orange first and blue second, so a claim listing the method then A* reads like the
# [Re] paper's Figure 1 (policy iteration orange solid, A*(8) blue dashed).
PALETTE: tuple[str, ...] = ("#E69F00", "#0072B2", "#009E73", "#D55E00", "#CC79A7", "#56B4E9")
LINESTYLES: tuple[Any, ...] = ("-", (0, (4.0, 1.6)), (0, (1.2, 1.2)), (0, (5.0, 1.5, 1.2, 1.5)))
OBSTACLE = "#9ca3af"
GRIDLINE = "#e5e7eb"
DYNAMIC = "#CC79A7"

SOLVER_NAMES = {
    "astar": "A*",
    "policy_iteration": "policy iteration",
    "value_iteration": "value iteration",
    "q_learning": "Q-learning",
    "qlearning": "Q-learning",
    "dqn": "DQN",
    "tracking": "tracked",
}

# Largest map drawn as vector rectangles; bigger ones become one raster image, so a
# 100×100 map does not put thousands of elements into the page.
_VECTOR_CELLS = 2500
_GRIDLINES_MAX = 25


# ------------------------------------------------------------------------ options


def check_options(kind: str, options: Mapping[str, Any], allowed: Iterable[str]) -> None:
    """Refuse an option the figure does not know, naming the ones it takes."""
    allowed = sorted(allowed)
    for key in options:
        if key not in allowed:
            raise FigureError(f"'{kind}' figure option must be one of {allowed} (got {key!r})")


def as_list(kind: str, name: str, value: Any) -> list[Any] | None:
    """Return an option that may be one value or a list as a list (None if unset)."""
    if value is None:
        return None
    if isinstance(value, str | int | dict):
        return [value]
    if isinstance(value, list | tuple):
        return list(value)
    raise FigureError(f"'{kind}' option '{name}' must be a name or a list (got {value!r})")


# ------------------------------------------------------------------------ runs and series


@dataclass(frozen=True)
class Drawn:
    """One successful run to draw, with its condition and its instance."""

    condition: FigureCondition
    instance: FigureInstance
    run: FigureRun

    @property
    def grid(self) -> GridMap:
        """Return the map the run used."""
        return self.instance.instance

    @property
    def seed(self) -> int | None:
        """Return the run's seed index (None: a deterministic run)."""
        return self.run.seed

    def metric(self, name: str) -> float | None:
        """Return a scalar metric of the run (`seconds`: its wall time), or None."""
        return self.run.value(name)

    @property
    def path(self) -> list[tuple[int, int]] | None:
        """Return the run's path as (row, col) cells, or None."""
        cells = self.run.output("path")
        if not isinstance(cells, list) or not cells:
            return None
        return [(int(c[0]), int(c[1])) for c in cells]


@dataclass
class Series:
    """One thing a figure draws in one style: a condition, or a solver's runs."""

    key: str
    label: str  # as drawn (plain text)
    runs: list[Drawn] = field(default_factory=list)
    name: str = ""  # the condition name, or the label for solver groups
    members: frozenset[str] = frozenset()  # the solvers and conditions of its runs


def drawn_runs(cond: FigureCondition) -> list[Drawn]:
    """Return a condition's successful runs, instance by instance, in seed order."""
    return [Drawn(cond, inst, run) for inst in cond.instances for run in inst.runs
            if run.error is None]


def condition_series(figure: FigureInput, kind: str, wanted: list[Any] | None,
                     keep: Any = None, *, missing: str = "successful runs") -> list[Series]:
    """Return one series per condition with runs to draw, in the claim's order.

    `wanted` (the `conditions` option) selects them; without it, the claim file's own
    conditions are drawn (not a block's settings). `keep` filters each condition's runs
    (e.g. those with a path); none left anywhere is a FigureError naming what is `missing`.
    """
    out = []
    for cond in figure.conditions:
        if wanted is None and not cond.declared:
            continue
        runs = [d for d in drawn_runs(cond) if keep is None or keep(d)]
        out.append(Series(cond.name, plain(cond.label), runs, cond.name,
                          frozenset({cond.solver, cond.name})))
    series = [s for s in select(out, wanted, kind) if s.runs]
    if not series:
        raise FigureError(f"{kind}: claim {figure.claim_id!r} has no {missing} to draw")
    return series


def select(series: list[Series], wanted: list[Any] | None, kind: str) -> list[Series]:
    """Keep the series named by the `conditions` option (condition name, label or solver)."""
    if wanted is None:
        return series
    out: list[Series] = []
    for w in wanted:
        hit = [s for s in series if w in (s.key, s.label, s.name)
               or (isinstance(w, str) and w in s.members)]
        if not hit:
            raise FigureError(f"'{kind}' option 'conditions' must name a condition or solver "
                              f"of the claim, one of {[s.name for s in series]} (got {w!r})")
        out.extend(s for s in hit if s not in out)
    return out


def maps_of(runs: Iterable[Drawn], wanted: list[Any] | None, kind: str
            ) -> list[tuple[str, str, GridMap]]:
    """Return the (digest, label, grid) of each map the runs use, in order; filtered by `maps`.

    `maps` names maps by label ("map 2") or by spec (`2`, `{random: {...}}`), which the
    domain loads to compare content.
    """
    found: dict[str, tuple[str, str, GridMap]] = {}
    for d in runs:
        if d.instance.digest not in found:
            found[d.instance.digest] = (d.instance.digest, d.instance.label, d.grid)
    maps = list(found.values())
    if not maps:
        raise FigureError(f"{kind}: the claim's runs use no map")
    if wanted is None:
        return maps
    from audit.domains.gridworld.maps import map_label, resolve_map

    out: list[tuple[str, str, GridMap]] = []
    for w in wanted:
        hit = [m for m in maps if m[1] == (w if isinstance(w, str) else map_label(w))]
        if not hit and not isinstance(w, str):  # the same map written another way
            try:
                digest = resolve_map(w).digest()
            except (ValueError, TypeError):
                digest = None
            hit = [m for m in maps if m[0] == digest]
        if not hit:
            raise FigureError(f"'{kind}' option 'maps' must name maps the claim's runs use, "
                              f"one of {[m[1] for m in maps]} (got {w!r})")
        out.extend(m for m in hit if m not in out)
    return out


def solver_label(solver: str, params: Mapping[str, Any]) -> str:
    """Return a short human name for a solver and its parameters, e.g. 'A*(8)'."""
    if solver == "tracking":
        planner = str(params.get("planner", "policy_iteration"))
        return solver_label(planner, params) + ", tracked"
    name = SOLVER_NAMES.get(solver, solver.replace("_", " "))
    if solver == "astar" and "actions" in params:
        name += f"({params['actions']})"
    return name


# ------------------------------------------------------------------------ drawing maps


def draw_map(ax: Axes, grid: GridMap) -> None:
    """Draw a map's cells on ax in the tracking frame: cell (r, c) spans [c, c+1]×[r, r+1]."""
    from matplotlib.collections import LineCollection, PolyCollection

    rows, cols = grid.shape
    ax.set_facecolor("white")
    if rows * cols <= _VECTOR_CELLS:
        # Horizontal runs of obstacles as rectangles: crisp at any zoom, few elements.
        verts = []
        for r in range(rows):
            line = np.concatenate(([False], grid.obstacles[r], [False]))
            edges = np.flatnonzero(np.diff(line.astype(np.int8)))
            for a, b in zip(edges[0::2], edges[1::2], strict=True):
                verts.append([(a, r), (b, r), (b, r + 1), (a, r + 1)])
        if verts:
            ax.add_collection(PolyCollection(verts, facecolors=OBSTACLE, edgecolors="none",
                                             zorder=1))
    else:
        from matplotlib.colors import ListedColormap

        ax.imshow(grid.obstacles, cmap=ListedColormap(["white", OBSTACLE]), vmin=0, vmax=1,
                  extent=(0, cols, rows, 0), interpolation="nearest", zorder=1)
    if max(rows, cols) <= _GRIDLINES_MAX:
        segs = [[(c, 0), (c, rows)] for c in range(1, cols)]
        segs += [[(0, r), (cols, r)] for r in range(1, rows)]
        ax.add_collection(LineCollection(segs, colors=GRIDLINE, linewidths=0.5, zorder=0.5))
    if grid.dynamic:
        cyc = np.array(grid.dynamic + grid.dynamic[:1], float) + 0.5
        ax.plot(cyc[:, 1], cyc[:, 0], color=DYNAMIC, lw=0.6, alpha=0.6, zorder=2)
        cells = np.array(sorted(set(grid.dynamic)), float) + 0.5
        ax.plot(cells[:, 1], cells[:, 0], "o", color=DYNAMIC, ms=2.6, mew=0, zorder=2.1)
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)  # row 0 at the top, as the maps are written
    ax.set_aspect("equal")
    ax.set_anchor("NW")  # a wide map sits under its title, not in the middle of its cell
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)
    for spine in ax.spines.values():
        spine.set_visible(True)
        spine.set_color(MUTED)
        spine.set_linewidth(0.8)


def draw_ends(ax: Axes, grid: GridMap) -> None:
    """Mark the start (square) and the goal (star) above everything else."""
    (sr, sc), (gr, gc) = grid.start, grid.goal
    # Not clipped: a corner start or goal stays whole on the panel's frame.
    ax.plot([sc + 0.5], [sr + 0.5], "s", ms=6.5, mfc=INK, mec="white", mew=0.8, zorder=6,
            clip_on=False)
    ax.plot([gc + 0.5], [gr + 0.5], "*", ms=12, mfc=INK, mec="white", mew=0.8, zorder=6,
            clip_on=False)


def legend_handles(labels: Sequence[str], *, dynamic: bool) -> tuple[list, list[str]]:
    """Return legend handles for series lines, start, goal, obstacle and dynamic obstacle."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Line2D([], [], color=PALETTE[k % len(PALETTE)], ls=LINESTYLES[k % len(LINESTYLES)],
               lw=1.8)
        for k in range(len(labels))
    ]
    names = list(labels)
    handles += [
        Line2D([], [], ls="none", marker="s", ms=6, mfc=INK, mec="white"),
        Line2D([], [], ls="none", marker="*", ms=10, mfc=INK, mec="white"),
        Patch(facecolor=OBSTACLE, edgecolor="none"),
    ]
    names += ["start", "goal", "obstacle"]
    if dynamic:
        handles.append(Line2D([], [], color=DYNAMIC, lw=0.6, marker="o", ms=2.6, mew=0))
        names.append("moving obstacle's cycle")
    return handles, names


def dedupe(cells: Sequence[tuple[int, int]]) -> np.ndarray:
    """Return path cells (n, 2) with consecutive repeats (stays, collisions) removed."""
    arr = np.asarray(cells, float).reshape(-1, 2)
    if len(arr) < 2:
        return arr
    keep = np.concatenate(([True], np.any(np.diff(arr, axis=0) != 0, axis=1)))
    return arr[keep]


def offset_polyline(xy: np.ndarray, d: float) -> np.ndarray:
    """Return a polyline (n, 2) shifted sideways by d (mitred), so parallel routes separate.

    A constant shift would hide a shared segment parallel to the shift; a sideways one
    keeps two routes through the same cells the same distance apart on every segment.
    """
    if len(xy) < 2 or d == 0:
        return xy
    seg = np.diff(xy, axis=0)
    seg /= np.hypot(seg[:, 0], seg[:, 1])[:, None]
    normal = np.column_stack((-seg[:, 1], seg[:, 0]))
    shift = np.empty_like(xy)
    shift[0], shift[-1] = normal[0], normal[-1]
    miter = normal[:-1] + normal[1:]
    length = np.hypot(miter[:, 0], miter[:, 1])
    reverse = length < 1e-9
    miter[reverse] = normal[:-1][reverse]
    length[reverse] = 1.0
    miter /= length[:, None]
    cos = np.sum(miter * normal[:-1], axis=1)
    shift[1:-1] = miter / np.maximum(cos, 0.5)[:, None]  # bounded at sharp corners
    return xy + d * shift


def panel_grid(n: int, columns: int | None) -> tuple[int, int]:
    """Return (rows, cols) of panels for n maps: 2×2 for four, one row for up to three."""
    if columns is None:
        columns = n if n <= 3 else (2 if n == 4 else 3)
    columns = max(1, min(int(columns), n))
    return math.ceil(n / columns), columns


def map_aspect(maps: Sequence[tuple[str, str, GridMap]]) -> float:
    """Return the largest rows/cols ratio of the maps (panel height per unit width)."""
    return max(g.shape[0] / g.shape[1] for _, _, g in maps)


def fmt_number(x: float | None, digits: int = 2) -> str:
    """Return a number compactly: integers without decimals, others to `digits`."""
    if x is None:
        return "–"
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.{digits}f}"


def plural(n: float | None, word: str) -> str:
    """Return '1 turn', '4 turns', or '– turns' for an unknown count."""
    if n is None:
        return f"– {word}s"
    return f"{fmt_number(n)} {word}" + ("" if n == 1 else "s")
