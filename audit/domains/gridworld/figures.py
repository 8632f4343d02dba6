"""Figures of the grid-world domain: routes over the maps, tracked trajectories, scaling.

Each figure function has the registry's signature
``fn(runs: pandas.DataFrame, claim: dict, **options) -> matplotlib.figure.Figure`` and is
declared in ``FIGURES`` and registered by ``plugin.py`` through the plugin API:

* ``routes``: the [Re] paper's Figure 1, one panel per map with obstacles shaded, the start
  square, the goal star and each condition's route, drawn slightly off centre so shared
  cells stay visible; a dynamic obstacle's cycle is drawn as small dots.
* ``tracking``: per map, the tracked trajectories over the map and, below, speed v(t) and
  heading θ(t) for each compared path (re-simulated from the run's path and parameters).
* ``scaling``: cost against grid size on log-log axes, one line per solver, with the
  least-squares growth exponent in the legend.

A runs-table row is matched to the claim's conditions (``claim["conditions"]``, else the
claim file's ``yaml``) by solver, map content digest and parameters; its GridMap is
rebuilt from the condition's map spec, or from the map label when no spec is known. A
figure with nothing to draw raises ValueError with the reason, which the report shows in
place of the figure. matplotlib, pandas and PyYAML are imported only when a figure is drawn.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from audit.domains.gridworld.maps import GridMap, map_label, resolve_map

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "FIGURES",
    "PALETTE",
    "routes_figure",
    "scaling_figure",
    "tracking_figure",
]

# Okabe & Ito (2008) colour-blind-safe palette, yellow left out (unreadable on white).
# Orange first and blue second, so a claim listing the method then A* reads like the
# [Re] paper's Figure 1 (policy iteration orange solid, A*(8) blue dashed).
PALETTE: tuple[str, ...] = ("#E69F00", "#0072B2", "#009E73", "#D55E00", "#CC79A7", "#56B4E9")
LINESTYLES: tuple[Any, ...] = ("-", (0, (4.0, 1.6)), (0, (1.2, 1.2)), (0, (5.0, 1.5, 1.2, 1.5)))
INK = "#1f2937"
MUTED = "#6b7280"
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

# Largest map drawn as vector rectangles; bigger ones become one raster image, so a
# 100×100 map does not put thousands of elements into the page.
_VECTOR_CELLS = 2500
_GRIDLINES_MAX = 25
_MAX_POINTS = 500  # samples per drawn time series; the 100 Hz simulation is decimated


# ------------------------------------------------------------------------ small helpers


def _plain(text: Any) -> str:
    """Return text that matplotlib draws literally (no mathtext from claim-supplied `$`)."""
    return str(text).replace("$", r"\$")


def _new_figure(width: float, height: float) -> Figure:
    """Return a pyplot-free Figure (Agg-compatible), so no global figure registry grows."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")  # headless: never let a GUI backend be picked
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height))


def _check_options(kind: str, options: Mapping[str, Any], allowed: Iterable[str]) -> None:
    """Refuse an option the figure does not know, naming the ones it takes."""
    allowed = sorted(allowed)
    for key in options:
        if key not in allowed:
            raise ValueError(f"'{kind}' figure option must be one of {allowed} (got {key!r})")


def _as_list(kind: str, name: str, value: Any) -> list[Any] | None:
    """Return an option that may be one value or a list as a list (None if unset)."""
    if value is None:
        return None
    if isinstance(value, str | int | dict):
        return [value]
    if isinstance(value, list | tuple):
        return list(value)
    raise ValueError(f"'{kind}' option '{name}' must be a name or a list (got {value!r})")


def _finite(value: Any) -> float | None:
    """Return value as a finite float, or None."""
    try:
        f = float(value)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def _is_missing(value: Any) -> bool:
    """Tell whether a runs-table cell is empty (None, NaN, pandas NA, '')."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return True
    try:
        return bool(value != value)  # NaN and pd.NA (whose comparison raises) are missing
    except (TypeError, ValueError):
        return True


def _json_cell(value: Any) -> Any:
    """Return a JSON column's cell parsed (the engine stores JSON text; CSV keeps it)."""
    if isinstance(value, list | dict):
        return value
    if _is_missing(value):
        return None
    try:
        return json.loads(value)
    except (TypeError, ValueError):
        return None


def _canonical(value: Any) -> str:
    """Return canonical JSON of a value, the key under which maps and params are compared."""
    from audit.cache import canonical_json

    return canonical_json(value)


# ---------------------------------------------------------------- from runs to GridMaps


@functools.lru_cache(maxsize=256)
def _load_spec(spec_json: str) -> GridMap:
    """Return the GridMap of a canonical-JSON map spec, built once (random maps cost)."""
    return resolve_map(json.loads(spec_json))


_LABELS = (
    (re.compile(r"map ([1-4])( dyn)?"),
     lambda m: {"builtin": {"map": int(m[1]), "dynamic": bool(m[2])}}),
    (re.compile(r"map ([1-4])@(\d+)"), lambda m: {"scaled": {"map": int(m[1]), "size": int(m[2])}}),
    (re.compile(r"random (\d+) d([0-9.]+) s(-?\d+)"),
     lambda m: {"random": {"size": int(m[1]), "density": float(m[2]), "seed": int(m[3])}}),
)


def _spec_from_label(label: str) -> Any | None:
    """Return the map spec a `map_label` text stands for, or None (e.g. 'inline')."""
    for pattern, build in _LABELS:
        m = pattern.fullmatch(label.strip())
        if m:
            return build(m)
    return None


def _claim_conditions(claim: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Return the claim's conditions {name: {solver, label, params, maps}}, or {}.

    The engine's ClaimResult carries them as `conditions`; a results file without them
    still has the claim file's text under `yaml` (one claim, or a list of claims).
    """
    conditions = claim.get("conditions")
    if not isinstance(conditions, Mapping) and claim.get("yaml"):
        import yaml

        try:
            doc = yaml.safe_load(claim["yaml"])
        except yaml.YAMLError:
            doc = None
        docs = doc if isinstance(doc, list) else [doc]
        mine = [d for d in docs if isinstance(d, dict) and d.get("id") == claim.get("id")]
        if not mine and len(docs) == 1 and isinstance(docs[0], dict):
            mine = docs
        conditions = mine[0].get("conditions") if mine else None
    if not isinstance(conditions, Mapping):
        return {}
    out = {}
    for name, cond in conditions.items():
        if isinstance(cond, Mapping) and cond.get("solver"):
            out[str(name)] = {
                "solver": str(cond["solver"]),
                "label": cond.get("label"),
                "params": dict(cond.get("params") or {}),
                # the engine writes `instances`; a claim file may say `maps`
                "maps": list(cond.get("instances") or cond.get("maps") or []),
            }
    return out


def _solver_info(name: str) -> Any | None:
    """Return the registered solver `name`, or None if it is not registered."""
    from audit.plugins import get_solver

    try:
        return get_solver(name)
    except Exception:  # an unregistered plugin: the figure still draws what it can
        return None


@dataclass
class _Run:
    """One runs-table row matched to a condition, with its map rebuilt."""

    index: int  # position in the claim's runs, for a stable order
    solver: str
    params: dict[str, Any]
    seed: int | None
    map_label: str
    grid: GridMap | None
    map_key: str  # digest if known, else the label: identifies the map across conditions
    condition: str | None  # condition name; None when the claim names no condition for it
    exact: bool  # parameters equal the condition's own (not a variant's)
    row: Any  # the pandas row

    def metric(self, name: str) -> float | None:
        """Return a scalar metric of the run, or None."""
        return _finite(self.row.get(name)) if name in self.row.index else None

    @property
    def path(self) -> list[tuple[int, int]] | None:
        """Return the run's path as (row, col) cells, or None."""
        if "path" not in self.row.index:
            return None
        cells = _json_cell(self.row["path"])
        if not isinstance(cells, list) or not cells:
            return None
        return [(int(c[0]), int(c[1])) for c in cells]


def _claim_rows(runs: pd.DataFrame, claim: Mapping[str, Any], kind: str,
                conditions: Mapping[str, Any]) -> pd.DataFrame:
    """Return the rows of the runs table that belong to the claim.

    Those are the claim's own runs (`claim["runs"]`, else the `claim_ids` column) and any
    run of one of its conditions' solvers on one of their maps: the engine lists only the
    runs a claim's verdict reads, but a figure may draw every condition (runs are
    content-addressed, so a matching row is that condition's run).
    """
    if runs is None or len(runs) == 0:
        raise ValueError(f"{kind}: the runs table is empty (claim {claim.get('id')!r})")
    ids = [str(i) for i in claim.get("runs") or []]
    if ids and "run_id" in runs.columns:
        mine = runs["run_id"].astype(str).isin(ids)
    elif claim.get("id") and "claim_ids" in runs.columns:
        cid = str(claim["id"])
        mine = runs["claim_ids"].fillna("").astype(str).map(lambda s: cid in s.split(";"))
    else:
        mine = runs["run_id"].notna() if "run_id" in runs.columns else runs.index == runs.index
    if conditions and "solver" in runs.columns:
        digests, labels = set(), set()
        for cond in conditions.values():
            for spec in cond["maps"]:
                labels.add(map_label(spec))
                with contextlib.suppress(ValueError, TypeError):  # the engine reports it
                    digests.add(_load_spec(_canonical(spec)).digest())
        on_map = (runs["instance"].astype(str).isin(labels) if "instance" in runs.columns
                  else False)
        if "instance_digest" in runs.columns:
            on_map = on_map | runs["instance_digest"].astype(str).isin(digests)
        solvers = {c["solver"] for c in conditions.values()}
        mine = mine | (runs["solver"].astype(str).isin(solvers) & on_map)
    df = runs[mine]
    if "error" in df.columns:
        df = df[df["error"].map(_is_missing)]
    if df.empty:
        raise ValueError(f"{kind}: claim {claim.get('id')!r} has no successful runs to draw")
    return df


def _match_runs(runs: pd.DataFrame, claim: Mapping[str, Any], kind: str
                ) -> tuple[list[_Run], dict[str, dict[str, Any]]]:
    """Match the claim's rows to its conditions and rebuild their maps; return both.

    A row outside the claim's own runs is kept only if it is exactly a condition's run.
    """
    conditions = _claim_conditions(claim)
    df = _claim_rows(runs, claim, kind, conditions)
    ids = {str(i) for i in claim.get("runs") or []}
    # Every (condition, map spec) the claim names, keyed by content digest and label.
    by_digest: dict[str, list[tuple[str, GridMap]]] = {}
    by_label: dict[str, list[tuple[str, GridMap]]] = {}
    for name, cond in conditions.items():
        for spec in cond["maps"]:
            try:
                grid = _load_spec(_canonical(spec))
            except (ValueError, TypeError):
                continue
            by_digest.setdefault(grid.digest(), []).append((name, grid))
            by_label.setdefault(map_label(spec), []).append((name, grid))
    defaults = {n: dict(getattr(_solver_info(c["solver"]), "defaults", {}) or {})
                for n, c in conditions.items()}
    out = []
    for i, (_, row) in enumerate(df.iterrows()):
        solver = str(row.get("solver", ""))
        params = _json_cell(row.get("params")) or {}
        label = "" if _is_missing(row.get("instance")) else str(row.get("instance"))
        digest = row.get("instance_digest") if "instance_digest" in row.index else None
        digest = None if _is_missing(digest) else str(digest)
        seed = row.get("seed")
        seed = None if _is_missing(seed) else int(seed)
        found = (by_digest.get(digest) if digest else None) or by_label.get(label) or []
        grid = found[0][1] if found else None
        if grid is None:
            spec = _spec_from_label(label)
            if spec is not None:
                try:
                    grid = _load_spec(_canonical(spec))
                except (ValueError, TypeError):
                    grid = None
        # The condition: same solver, on this map; its own parameters exactly, else the
        # most specific one whose pinned parameters all agree (a variant of it).
        names = [n for n, _ in found] or list(conditions)
        cands = [n for n in dict.fromkeys(names) if conditions[n]["solver"] == solver]
        exact = [n for n in cands
                 if json.loads(_canonical({**defaults[n], **conditions[n]["params"]})) == params]
        loose = [n for n in cands
                 if all(params.get(k) == json.loads(_canonical(v))
                        for k, v in conditions[n]["params"].items())]
        loose.sort(key=lambda n: -len(conditions[n]["params"]))
        condition = exact[0] if exact else (loose[0] if loose else None)
        key = digest or (grid.digest() if grid is not None else label)
        own = not ids or str(row.get("run_id")) in ids
        if own or exact:
            out.append(_Run(i, solver, params, seed, label, grid, key, condition, bool(exact),
                            row))
    return out, conditions


def _solver_label(solver: str, params: Mapping[str, Any]) -> str:
    """Return a short human name for a solver and its parameters, e.g. 'A*(8)'."""
    if solver == "tracking":
        planner = str(params.get("planner", "policy_iteration"))
        return _solver_label(planner, params) + ", tracked"
    name = SOLVER_NAMES.get(solver, solver.replace("_", " "))
    if solver == "astar" and "actions" in params:
        name += f"({params['actions']})"
    return name


@dataclass
class _Series:
    """One thing a figure draws in one style: a condition (or a solver's runs)."""

    key: str
    label: str
    runs: list[_Run]
    name: str = ""  # the condition name, or the label for solver groups


def _group(runs: list[_Run], conditions: Mapping[str, Any], *, by: str = "condition",
           variants: bool = False) -> list[_Series]:
    """Group runs into series, in the claim's condition order, then first appearance.

    `by="condition"` uses the claim's conditions (their own runs, variants only when asked)
    and falls back to solver + parameters for runs no condition names.
    `by="solver"` draws one series per solver, split by any parameter that varies.
    """
    groups: dict[str, list[_Run]] = {}
    labels: dict[str, str] = {}
    if by == "solver":
        if conditions and not variants:  # the conditions' own runs, not their variants'
            runs = [r for r in runs if r.exact or r.condition is None]
        varying: dict[str, set[str]] = {}
        for s in dict.fromkeys(r.solver for r in runs):
            ps = [r.params for r in runs if r.solver == s]
            keys = set().union(*ps)
            varying[s] = {k for k in keys if len({_canonical(p.get(k)) for p in ps}) > 1}
        for r in runs:
            extra = {k: r.params.get(k) for k in sorted(varying[r.solver])}
            key = r.solver + _canonical(extra)
            groups.setdefault(key, []).append(r)
            if key not in labels:
                label = _solver_label(r.solver, r.params)
                rest = {k: v for k, v in extra.items()
                        if not (r.solver == "astar" and k == "actions")}  # in 'A*(8)' already
                if rest:
                    label += " (" + ", ".join(f"{k}={v}" for k, v in rest.items()) + ")"
                labels[key] = label
        return [_Series(k, _plain(labels[k]), v, labels[k]) for k, v in groups.items()]
    known = [r for r in runs if r.condition is not None and (r.exact or variants)]
    if not known:  # e.g. runs made under other defaults: the nearest condition of each run
        known = [r for r in runs if r.condition is not None]
    order = {n: i for i, n in enumerate(conditions)}
    for r in sorted(known, key=lambda r: (order[r.condition], r.index)):
        groups.setdefault(r.condition, []).append(r)
        cond = conditions[r.condition]
        labels[r.condition] = str(cond.get("label") or r.condition)
    if not conditions:  # no condition known: one series per solver and parameters
        for r in runs:
            key = r.solver + _canonical(r.params)
            groups.setdefault(key, []).append(r)
            labels.setdefault(key, _solver_label(r.solver, r.params))
        # Parameters differing between series of one solver make the labels distinct.
        counts: dict[str, int] = {}
        for lab in labels.values():
            counts[lab] = counts.get(lab, 0) + 1
        if any(c > 1 for c in counts.values()):
            keys = list(groups)
            for key in keys:
                lab = labels[key]
                if counts[lab] > 1:
                    same = [groups[k][0].params for k in keys if labels[k] == lab]
                    mine = groups[key][0].params
                    diff = {k: mine.get(k) for k in sorted(set().union(*same))
                            if len({_canonical(p.get(k)) for p in same}) > 1}
                    labels[key] = lab + " (" + ", ".join(f"{k}={v}" for k, v in diff.items()) + ")"
    return [_Series(k, _plain(labels[k]), v, k if k in conditions else labels[k])
            for k, v in groups.items()]


def _select(series: list[_Series], wanted: list[Any] | None, kind: str) -> list[_Series]:
    """Keep the series named by the `conditions` option (condition name, label or solver)."""
    if wanted is None:
        return series
    out = []
    for w in wanted:
        hit = [s for s in series if w in (s.key, s.label, s.name)
               or any(w in (r.solver, r.condition) for r in s.runs)]
        if not hit:
            raise ValueError(f"'{kind}' option 'conditions' must name a condition or solver of "
                             f"the claim, one of {[s.name for s in series]} (got {w!r})")
        out.extend(s for s in hit if s not in out)
    return out


def _maps(runs: Iterable[_Run], wanted: list[Any] | None, kind: str
          ) -> list[tuple[str, str, GridMap]]:
    """Return the (key, label, grid) of each map the runs use, in order; filtered by `maps`."""
    found: dict[str, tuple[str, str, GridMap]] = {}
    for r in runs:
        if r.grid is not None and r.map_key not in found:
            found[r.map_key] = (r.map_key, r.map_label or r.grid.name or "map", r.grid)
    if not found:
        raise ValueError(f"{kind}: no map of the claim's runs could be rebuilt (labels "
                         f"{sorted({r.map_label for r in runs})}; give the claim's "
                         "conditions with their map specs)")
    maps = list(found.values())
    if wanted is None:
        return maps
    out = []
    for w in wanted:
        label = w if isinstance(w, str) else map_label(w)
        hit = [m for m in maps if m[1] == label]
        if not hit:  # a spec, or a label naming a map by another spelling
            spec = _spec_from_label(w) if isinstance(w, str) else w
            try:
                digest = None if spec is None else _load_spec(_canonical(spec)).digest()
            except (ValueError, TypeError):
                digest = None
            hit = [m for m in maps if digest is not None and m[2].digest() == digest]
        if not hit:
            raise ValueError(f"'{kind}' option 'maps' must name maps the claim's runs use, "
                             f"one of {[m[1] for m in maps]} (got {w!r})")
        out.extend(m for m in hit if m not in out)
    return out


# ------------------------------------------------------------------------ drawing maps


def _draw_map(ax: Axes, grid: GridMap) -> None:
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


def _draw_ends(ax: Axes, grid: GridMap) -> None:
    """Mark the start (square) and the goal (star) above everything else."""
    (sr, sc), (gr, gc) = grid.start, grid.goal
    # Not clipped: a corner start or goal stays whole on the panel's frame.
    ax.plot([sc + 0.5], [sr + 0.5], "s", ms=6.5, mfc=INK, mec="white", mew=0.8, zorder=6,
            clip_on=False)
    ax.plot([gc + 0.5], [gr + 0.5], "*", ms=12, mfc=INK, mec="white", mew=0.8, zorder=6,
            clip_on=False)


def _legend_handles(labels: Sequence[str], *, dynamic: bool) -> tuple[list, list[str]]:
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


def _dedupe(cells: Sequence[tuple[int, int]]) -> np.ndarray:
    """Return path cells (n, 2) with consecutive repeats (stays, collisions) removed."""
    arr = np.asarray(cells, float).reshape(-1, 2)
    if len(arr) < 2:
        return arr
    keep = np.concatenate(([True], np.any(np.diff(arr, axis=0) != 0, axis=1)))
    return arr[keep]


def _offset_polyline(xy: np.ndarray, d: float) -> np.ndarray:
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


def _panel_grid(n: int, columns: int | None) -> tuple[int, int]:
    """Return (rows, cols) of panels for n maps: 2×2 for four, one row for up to three."""
    if columns is None:
        columns = n if n <= 3 else (2 if n == 4 else 3)
    columns = max(1, min(int(columns), n))
    return math.ceil(n / columns), columns


def _map_aspect(maps: Sequence[tuple[str, str, GridMap]]) -> float:
    """Return the largest rows/cols ratio of the maps (panel height per unit width)."""
    return max(g.shape[0] / g.shape[1] for _, _, g in maps)


# ------------------------------------------------------------------------------ routes


def _fmt_number(x: float | None, digits: int = 2) -> str:
    """Return a number compactly: integers without decimals, others to `digits`."""
    if x is None:
        return "–"
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.{digits}f}"


def _plural(n: float | None, word: str) -> str:
    """Return '1 turn', '4 turns', or '– turns' for an unknown count."""
    if n is None:
        return f"– {word}s"
    return f"{_fmt_number(n)} {word}" + ("" if n == 1 else "s")


def routes_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw each condition's route over each map (the [Re] paper's Figure 1).

    Options: `conditions` (condition names, labels or solver names to draw; default every
    condition whose runs are deterministic and carry a path), `maps` (map labels or specs;
    default every map those runs use), `columns` (panels per row; default 2×2 for four
    maps) and `stats` (default true: each panel's key gives each route's length and turns).
    """
    _check_options("routes", options, {"conditions", "maps", "columns", "stats"})
    matched, conditions = _match_runs(runs, claim, "routes")
    wanted = _as_list("routes", "conditions", options.get("conditions"))
    with_path = [r for r in matched if r.path]
    if not with_path:
        raise ValueError(f"routes: claim {claim.get('id')!r} has no runs with a path")
    if wanted is None:  # only deterministic routes by default: one route per map is a fact
        det = {s: getattr(_solver_info(s), "deterministic", None) for s in
               {r.solver for r in with_path}}
        with_path = [r for r in with_path
                     if det[r.solver] or (det[r.solver] is None and r.seed is None)]
        if not with_path:
            raise ValueError(f"routes: claim {claim.get('id')!r} has no deterministic runs "
                             "with a path (name stochastic conditions with 'conditions')")
    series = _select(_group(with_path, conditions), wanted, "routes")
    if not series:
        raise ValueError(f"routes: no run of claim {claim.get('id')!r} matches its conditions")
    maps = _maps([r for s in series for r in s.runs], _as_list("routes", "maps",
                                                               options.get("maps")), "routes")
    stats = bool(options.get("stats", True))
    nrows, ncols = _panel_grid(len(maps), options.get("columns"))
    panel = 2.45 if ncols <= 2 else 2.05
    aspect = _map_aspect(maps)
    key_h = (0.16 + 0.15 * math.ceil(len(series) / 2)) if stats else 0.05
    top_h = 0.22 + 0.17 * math.ceil((len(series) + 3 + any(m[2].dynamic for m in maps)) / 3)
    title_h, gap_w, side = 0.22, 0.25, 0.15
    width = 2 * side + ncols * panel + (ncols - 1) * gap_w
    cell_h = title_h + panel * aspect + key_h
    height = top_h + nrows * cell_h + 0.08
    fig = _new_figure(width, height)
    for i, (key, label, grid) in enumerate(maps):
        r, c = divmod(i, ncols)
        left = side + c * (panel + gap_w)
        bottom = height - top_h - r * cell_h - title_h - panel * aspect
        ax = fig.add_axes((left / width, bottom / height, panel / width,
                           panel * aspect / height))
        _draw_map(ax, grid)
        ax.set_title(_plain(label), loc="left", pad=4)
        # A sideways offset of about 2 pt, never more than a fifth of a cell.
        pts_per_cell = panel * 72 / max(grid.shape[1], grid.shape[0] / aspect)
        step = min(2.0 / pts_per_cell, 0.2)
        handles, texts = [], []
        for k, s in enumerate(series):
            run = next((r for r in sorted(s.runs, key=lambda r: (r.seed is not None,
                                                                  r.seed or 0, r.index))
                        if r.map_key == key and r.path), None)
            colour, style = PALETTE[k % len(PALETTE)], LINESTYLES[k % len(LINESTYLES)]
            if run is None:
                continue
            xy = _dedupe(run.path)[:, ::-1] + 0.5  # (row, col) -> (x, y) at cell centres
            xy = _offset_polyline(xy, (k - (len(series) - 1) / 2) * step)
            (line,) = ax.plot(xy[:, 0], xy[:, 1], color=colour, ls=style, lw=1.8,
                              solid_capstyle="round", solid_joinstyle="round",
                              dash_capstyle="butt", zorder=3 + 0.1 * k)
            turns, dist = run.metric("turns"), run.metric("distance")
            if run.metric("success") == 0 or dist is None:
                text = f"goal not reached ({len(run.path) - 1} moves drawn)"
            else:
                text = f"length {_fmt_number(dist)}, {_plural(turns, 'turn')}"
            if run.seed is not None:
                text += f" (seed {run.seed})"
            handles.append(line)
            texts.append(text)
        _draw_ends(ax, grid)
        if stats and handles:
            ax.legend(handles, texts, loc="upper left", bbox_to_anchor=(-0.02, 0.0),
                      ncol=1 if ncols > 2 or len(handles) > 2 else 2, handlelength=1.9,
                      handletextpad=0.5, columnspacing=0.9, borderaxespad=0.25, fontsize=6.8,
                      frameon=False)
    handles, names = _legend_handles([s.label for s in series],
                                     dynamic=any(m[2].dynamic for m in maps))
    fig.legend(handles, names, loc="upper left", bbox_to_anchor=(side / width, 1 - 0.05 / height),
               ncol=3, handlelength=2.4, columnspacing=1.4, frameon=False, fontsize=7.5,
               borderaxespad=0)
    return fig


# ---------------------------------------------------------------------------- tracking


def _config(params: Mapping[str, Any]) -> Any:
    """Return the TrackingConfig a tracking run used (its params that are config fields)."""
    from dataclasses import fields

    from audit.domains.gridworld.tracking import TrackingConfig

    names = {f.name for f in fields(TrackingConfig)}
    return TrackingConfig(**{k: float(v) for k, v in params.items() if k in names})


def _decimate(n: int) -> np.ndarray:
    """Return indices of at most _MAX_POINTS samples out of n, first and last kept."""
    if n <= _MAX_POINTS:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, _MAX_POINTS).round().astype(int))


def tracking_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw tracked trajectories over each map, with speed and heading against time below.

    Each run's path is tracked again with the run's limits (`track_path`, a few ms), so
    the drawn curves are the simulation the metrics came from. Options: `conditions`
    (which tracking conditions to compare; default all), `maps` (default all).
    """
    from audit.domains.gridworld.tracking import track_path

    _check_options("tracking", options, {"conditions", "maps"})
    matched, conditions = _match_runs(runs, claim, "tracking")
    wanted = _as_list("tracking", "conditions", options.get("conditions"))
    tracked = [r for r in matched if r.path and (r.solver == "tracking" or wanted is not None)]
    if not tracked:
        raise ValueError(f"tracking: claim {claim.get('id')!r} has no tracking runs with a "
                         "path (solver 'tracking')")
    series = _select(_group(tracked, conditions), wanted, "tracking")
    if not series:
        raise ValueError(f"tracking: no run of claim {claim.get('id')!r} matches its "
                         "conditions")
    maps = _maps([r for s in series for r in s.runs],
                 _as_list("tracking", "maps", options.get("maps")), "tracking")
    results: dict[tuple[int, str], Any] = {}
    for k, s in enumerate(series):
        for key, _, _ in maps:
            run = next((r for r in s.runs if r.map_key == key), None)
            if run is not None:
                results[k, key] = (run, track_path(run.path, _config(run.params)))
    ncols = len(maps)
    panel = 2.05 if ncols > 2 else 2.45
    aspect = _map_aspect(maps)
    side_l, side_r, gap_w = 0.55, 0.12, 0.22
    top_h = 0.22 + 0.17 * math.ceil((len(series) + 3 + any(m[2].dynamic for m in maps)) / 3)
    title_h, key_h, plot_h, gap_h, bottom_h = 0.22, 0.16 + 0.15 * len(series), 0.85, 0.12, 0.36
    width = side_l + side_r + ncols * panel + (ncols - 1) * gap_w
    height = top_h + title_h + panel * aspect + key_h + 2 * plot_h + gap_h + bottom_h
    fig = _new_figure(width, height)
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
        _draw_map(ax, grid)
        ax.set_title(_plain(label), loc="left", pad=4)
        handles, texts = [], []
        t_end = 0.0
        for k, _s in enumerate(series):
            if (k, key) not in results:
                continue
            run, res = results[k, key]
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
            text = (f"{res.time_to_goal:.1f} s, {_plural(res.turns, 'turn')}, "
                    f"effort {res.effort:.3g}")
            if not res.reached:
                text += " (not reached)"
            handles.append(line)
            texts.append(text)
        _draw_ends(ax, grid)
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
    handles, names = _legend_handles([s.label for s in series],
                                     dynamic=any(m[2].dynamic for m in maps))
    fig.legend(handles, names, loc="upper left", bbox_to_anchor=(side_l / width,
                                                                 1 - 0.05 / height),
               ncol=3, handlelength=2.4, columnspacing=1.4, frameon=False, fontsize=7.5,
               borderaxespad=0)
    return fig


# ----------------------------------------------------------------------------- scaling


def _grid_size(run: _Run) -> int | None:
    """Return a run's grid size (its map's rows), or None if the map is unknown."""
    if run.grid is not None:
        return int(run.grid.shape[0])
    m = re.search(r"(\d+)\s*x\s*\d+|@(\d+)|random (\d+)", run.map_label)
    if m:
        return int(next(g for g in m.groups() if g))
    return None


def scaling_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw cost against grid size on log-log axes, one line per solver, with fitted exponents.

    x is the grid size n (rows of each run's map); each point is the mean over the maps
    and seeds of that size (the faint dots are the single runs); the legend, above the
    panel, gives the least-squares slope of log cost on log n over those points, the growth
    exponent (`audit.stats.growth_exponent`), ± the half-width of its 95 % t-interval when
    three or more sizes allow one. Options: `metric` (a runs-table column, or a list of
    them, one panel each, stacked; default the claim's metric, else the first of expanded, sweeps,
    visits, seconds present), `by` ("solver", the default, split by any parameter that
    varies; "condition"; or "label": one line per condition label, so conditions that
    differ only in a budget grown with the map, such as Q-learning's episodes, are one
    line), `aggregate` ("mean", the default, or "median": robust to a first run in a
    worker that pays start-up costs in its wall time), `conditions` (which to draw) and
    `fit` (default true).
    """
    _check_options("scaling", options, {"metric", "by", "conditions", "fit", "aggregate"})
    how = options.get("aggregate", "mean")
    if how not in ("mean", "median"):
        raise ValueError(f"'scaling' option 'aggregate' must be 'mean' or 'median' (got {how!r})")
    centre = np.mean if how == "mean" else np.median
    by = options.get("by", "solver")
    if by not in ("solver", "condition", "label"):
        raise ValueError("'scaling' option 'by' must be 'solver', 'condition' or 'label' "
                         f"(got {by!r})")
    matched, conditions = _match_runs(runs, claim, "scaling")
    df = runs.loc[[r.row.name for r in matched]]
    metrics = _as_list("scaling", "metric", options.get("metric"))
    if metrics is None:
        own = claim.get("metric")
        cands = ([own] if own else []) + ["expanded", "sweeps", "visits", "seconds"]
        metrics = [m for m in cands if m in df.columns and
                   df[m].map(lambda v: _finite(v) is not None).any()][:1]
        if not metrics:
            raise ValueError(f"scaling: claim {claim.get('id')!r} has no cost metric to plot; "
                             "name one with option 'metric'")
    for m in metrics:
        if not isinstance(m, str) or m not in df.columns:
            cols = [c for c in df.columns if c not in ("run_id", "claim_ids", "solver", "instance",
                                                       "params", "seed", "path",
                                                       "instance_digest")]
            raise ValueError(f"'scaling' option 'metric' must be a runs-table column, one of "
                             f"{cols} (got {m!r})")
    if by == "solver":
        series = _group(matched, conditions, by="solver")
    else:
        series = _group(matched, conditions)
    if by == "label":  # conditions sharing a label are one line (a budget grown per size)
        merged: dict[str, _Series] = {}
        for s in series:
            if s.label in merged:
                merged[s.label].runs.extend(s.runs)
            else:
                merged[s.label] = _Series(s.label, s.label, list(s.runs), s.label)
        series = list(merged.values())
    series = _select(series, _as_list("scaling", "conditions", options.get("conditions")),
                     "scaling")
    fit = bool(options.get("fit", True))
    # Panels are stacked, one metric each, so the figure keeps a report card's width and
    # its text stays legible; each legend sits above its panel, never over the data.
    width = 0.66 + 3.1 + 0.12
    key_h = 0.08 + 0.16 * len(series)
    plot_h = 2.28
    pitch = key_h + plot_h + 0.46
    height = pitch * len(metrics) + 0.06
    fig = _new_figure(width, height)
    drawn = 0
    sizes_all: set[int] = set()
    for j, metric in enumerate(metrics):
        bottom = height - 0.06 - (j + 1) * pitch + 0.46
        ax = fig.add_axes((0.66 / width, bottom / height, 3.1 / width, plot_h / height))
        ax.set_xscale("log")
        ax.set_yscale("log")
        data = {}
        for k, s in enumerate(series):
            pts = [(_grid_size(r), r.metric(metric)) for r in s.runs]
            pts = [(n, v) for n, v in pts if n is not None and v is not None and v > 0]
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
        ax.set_ylabel(_plain(METRIC_LABELS.get(metric, metric)))
        ax.grid(True, which="major", axis="both", color=GRIDLINE, lw=0.6)
        if handles:
            ax.legend(handles=handles, loc="lower left", bbox_to_anchor=(-0.01, 1.0),
                      handlelength=2.0, fontsize=7, frameon=False, borderaxespad=0.2)
            if max(values) / min(values) < 10:  # within a decade: 6000 reads better than 6×10^3
                ax.yaxis.set_major_formatter(_plain_formatter())
                ax.yaxis.set_minor_formatter(_plain_formatter())
    if not drawn:
        raise ValueError(f"scaling: no run of claim {claim.get('id')!r} has a positive "
                         f"{' or '.join(map(repr, metrics))} on a map of known size")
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


FIGURES = {"routes": routes_figure, "tracking": tracking_figure, "scaling": scaling_figure}
