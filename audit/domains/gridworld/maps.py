"""Grid maps: obstacles, start, goal and an optional cyclic dynamic obstacle."""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "MAP_ASCII",
    "MAX_SIDE",
    "GridMap",
    "check_map_spec",
    "load_map",
    "map_label",
    "render_text",
    "resolve_map",
]

Cell = tuple[int, int]

# The four maps of the [Re] paper, reconstructed from its descriptions (vertically arranged
# static obstacles, added obstacles, differing start conditions) so that A* path lengths
# equal its Table 1; see docs/maps.md for how each was found and what it was fitted to.
# '#' obstacle, '.' free, 'S' start, 'G' goal.
MAP_ASCII: dict[int, str] = {
    1: """
S..#......
...#......
...#......
...#......
...#..#...
...#..#...
......#...
......#...
......#...
......#..G
""",
    2: """
S.........
..........
...#......
...#..#...
...#..#...
...#..#...
...#..#...
......#...
..........
.........G
""",
    3: """
S.........
....#.....
....#.....
....#.....
....#.....
....#..#..
.......#..
.......#..
.......#..
.......#.G
""",
    4: """
S.........
....#.....
....#.....
....#.....
....#.....
......#...
......#...
......#...
......#...
......#..G
""",
}

# Dynamic-obstacle variants of maps 3 and 4 (the original study has a dynamic obstacle in
# two of its maps; the [Re] paper's Table 1 is static). A single cell patrolling a row.
DYNAMIC_PATROL: dict[int, tuple[Cell, ...]] = {
    3: tuple((8, c) for c in (*range(0, 6), *range(4, 0, -1))),
    4: tuple((7, c) for c in (*range(3, 6), *range(4, 0, -1), *range(1, 3))),
}


@dataclass(frozen=True, eq=False)
class GridMap:
    """An N×M grid with boolean obstacles indexed ``[row, col]``, a start and a goal."""

    obstacles: np.ndarray
    start: Cell
    goal: Cell
    dynamic: tuple[Cell, ...] = field(default=())
    name: str = ""

    def __post_init__(self) -> None:
        obstacles = np.asarray(self.obstacles)
        if obstacles.ndim != 2 or min(obstacles.shape, default=0) < 1:
            raise ValueError(f"'obstacles' must be a 2-D array (got shape {obstacles.shape})")
        if obstacles.dtype != bool:
            if not np.isin(obstacles, (0, 1)).all():
                raise ValueError("'obstacles' must hold booleans or 0/1 (got other values)")
            obstacles = obstacles.astype(bool)
        obstacles = obstacles.copy()
        obstacles.setflags(write=False)
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "start", _cell("start", self.start, obstacles.shape))
        object.__setattr__(self, "goal", _cell("goal", self.goal, obstacles.shape))
        dynamic = tuple(_cell("dynamic", c, obstacles.shape) for c in self.dynamic)
        object.__setattr__(self, "dynamic", dynamic)
        for label, cell in (("start", self.start), ("goal", self.goal)):
            if obstacles[cell]:
                raise ValueError(f"'{label}' must be a free cell (got obstacle at {cell})")
        if self.start == self.goal:
            raise ValueError(f"'goal' must differ from 'start' (got {self.goal})")
        for step in dynamic:
            if obstacles[step]:
                raise ValueError(f"'dynamic' must move through free cells (got {step})")
        for a, b in zip(dynamic, dynamic[1:] + dynamic[:1], strict=True):
            if max(abs(a[0] - b[0]), abs(a[1] - b[1])) > 1:
                raise ValueError(f"'dynamic' must move one cell per step (got {a} -> {b})")
        if dynamic and dynamic[0] == self.start:
            raise ValueError(f"'dynamic' must not start on the start cell {self.start}")
        if self.goal in dynamic:
            raise ValueError(f"'dynamic' must not pass through the goal {self.goal}")

    # ---- constructors -------------------------------------------------------------------

    @classmethod
    def from_array(
        cls,
        obstacles: Any,
        start: Sequence[int],
        goal: Sequence[int],
        dynamic: Iterable[Sequence[int]] = (),
        name: str = "",
    ) -> GridMap:
        """Build a map from an array of obstacles (truthy = blocked)."""
        return cls(
            np.asarray(obstacles), tuple(start), tuple(goal), tuple(map(tuple, dynamic)), name
        )

    @classmethod
    def from_ascii(
        cls, text: str, dynamic: Iterable[Sequence[int]] = (), name: str = ""
    ) -> GridMap:
        """Build a map from ASCII art: '#' obstacle, '.' free, 'S' start, 'G' goal."""
        rows = [line.strip() for line in text.strip("\n").splitlines() if line.strip()]
        if not rows:
            raise ValueError("'ascii' must contain at least one row (got empty text)")
        widths = {len(r) for r in rows}
        if len(widths) != 1:
            raise ValueError(f"'ascii' rows must all have one width (got widths {sorted(widths)})")
        grid = np.array([list(r) for r in rows])
        unknown = sorted(set("".join(rows)) - set("#.SG"))
        if unknown:
            raise ValueError(f"'ascii' may only use '#', '.', 'S', 'G' (got {''.join(unknown)!r})")
        starts, goals = np.argwhere(grid == "S"), np.argwhere(grid == "G")
        if len(starts) != 1 or len(goals) != 1:
            raise ValueError(
                f"'ascii' must mark exactly one 'S' and one 'G' "
                f"(got {len(starts)} and {len(goals)})"
            )
        return cls(grid == "#", tuple(starts[0]), tuple(goals[0]), tuple(map(tuple, dynamic)), name)

    @classmethod
    def random(cls, size: int, density: float, seed: int, *, max_tries: int = 1000) -> GridMap:
        """Draw a solvable size×size map, corner start and goal, at an obstacle density."""
        if cls is GridMap:
            # A pure function of its arguments, and maps are read-only: validating a claim
            # and planning its runs draw each map once per process, not once each.
            return _random_map(size, density, seed, max_tries)
        return cls._draw(size, density, seed, max_tries)

    @classmethod
    def _draw(cls, size: int, density: float, seed: int, max_tries: int) -> GridMap:
        """Draw the map `random` returns (rejection sampling until the goal is reachable)."""
        if not 2 <= size <= 500:
            raise ValueError(f"'size' must be in [2, 500] (got {size!r})")
        if not 0.0 <= density < 1.0:
            raise ValueError(f"'density' must be in [0, 1) (got {density!r})")
        rng = np.random.default_rng(seed)
        for _ in range(max_tries):
            obstacles = rng.random((size, size)) < density
            obstacles[0, 0] = obstacles[-1, -1] = False
            grid = cls(obstacles, (0, 0), (size - 1, size - 1), name=f"random {size}x{size}")
            # Solvable means 4-connected: what A*(4) finds, without the map needing a solver.
            if grid.reachable():
                return grid
        raise ValueError(f"no solvable map at density {density} after {max_tries} draws")

    # ---- queries --------------------------------------------------------------------------

    def reachable(self) -> bool:
        """Return whether the goal is reachable from the start by cardinal moves (static map)."""
        rows, cols = self.obstacles.shape
        # Breadth first over a flat list of the free cells: Python's list indexing, several
        # times faster than NumPy's per-cell indexing (a warm verification draws its random
        # maps, up to 100x100, once per process).
        free = [not b for b in self.obstacles.ravel().tolist()]
        start, goal = self.start[0] * cols + self.start[1], self.goal[0] * cols + self.goal[1]
        free[start] = False  # a cell leaves `free` when it is first reached
        frontier = [start]
        while frontier:
            reached = []
            for i in frontier:
                if i == goal:
                    return True
                c = i % cols
                for j in (i - cols, i + cols):
                    if 0 <= j < rows * cols and free[j]:
                        free[j] = False
                        reached.append(j)
                for j in ((i - 1,) if c > 0 else ()) + ((i + 1,) if c < cols - 1 else ()):
                    if free[j]:
                        free[j] = False
                        reached.append(j)
            frontier = reached
        return False

    @property
    def shape(self) -> tuple[int, int]:
        """Return (rows, cols)."""
        return self.obstacles.shape  # type: ignore[return-value]

    @property
    def period(self) -> int:
        """Return the dynamic obstacle's cycle length (1 for a static map)."""
        return max(len(self.dynamic), 1)

    def blocked_at(self, phase: int) -> np.ndarray:
        """Return the obstacles at time-phase ``phase``, dynamic obstacle included."""
        if not self.dynamic:
            return self.obstacles
        grid = self.obstacles.copy()
        grid[self.dynamic[phase % len(self.dynamic)]] = True
        return grid

    def to_ascii(self) -> str:
        """Return the map as ASCII art (the dynamic obstacle's cells shown as 'o')."""
        chars = np.where(self.obstacles, "#", ".").astype("<U1")
        for cell in self.dynamic:
            chars[cell] = "o"
        chars[self.start], chars[self.goal] = "S", "G"
        return "\n".join("".join(row) for row in chars)

    def digest(self) -> str:
        """Return a content hash (obstacles, start, goal, dynamic path)."""
        payload = {
            "shape": list(self.shape),
            "obstacles": np.packbits(self.obstacles).tobytes().hex(),
            "start": list(self.start),
            "goal": list(self.goal),
            "dynamic": [list(c) for c in self.dynamic],
        }
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GridMap) and self.digest() == other.digest()

    def __hash__(self) -> int:
        return hash(self.digest())

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (
            f"GridMap{label}({self.shape[0]}x{self.shape[1]}, start={self.start}, goal={self.goal})"
        )


def _cell(label: str, value: Any, shape: tuple[int, ...]) -> Cell:
    """Validate one (row, col) cell against the grid's shape."""
    try:
        row, col = (int(v) for v in value)
        if (row, col) != tuple(value):
            raise TypeError
    except (TypeError, ValueError):
        raise ValueError(
            f"'{label}' must be a (row, col) pair of integers (got {value!r})"
        ) from None
    if not (0 <= row < shape[0] and 0 <= col < shape[1]):
        raise ValueError(
            f"'{label}' must lie inside the {shape[0]}x{shape[1]} grid (got {(row, col)})"
        )
    return row, col


def load_map(number: int, *, dynamic: bool = False) -> GridMap:
    """Return one of the [Re] paper's four reconstructed 10×10 maps (1–4)."""
    if number not in MAP_ASCII:
        raise ValueError(f"'map' must be one of {sorted(MAP_ASCII)} (got {number!r})")
    if dynamic and number not in DYNAMIC_PATROL:
        raise ValueError(f"'dynamic' is defined for maps {sorted(DYNAMIC_PATROL)} (got {number})")
    patrol = DYNAMIC_PATROL[number] if dynamic else ()
    suffix = " (dynamic)" if dynamic else ""
    return GridMap.from_ascii(MAP_ASCII[number], dynamic=patrol, name=f"map {number}{suffix}")


def scaled_map(number: int, size: int) -> GridMap:
    """Return map ``number`` scaled to size×size by nearest-cell resampling."""
    if not 10 <= size <= 500:
        raise ValueError(f"'size' must be in [10, 500] (got {size!r})")
    base = load_map(number)
    idx = (np.arange(size) * base.shape[0]) // size
    obstacles = base.obstacles[np.ix_(idx, idx)]
    obstacles[0, 0] = obstacles[-1, -1] = False
    return GridMap(obstacles, (0, 0), (size - 1, size - 1), name=f"map {number} at {size}x{size}")


@functools.lru_cache(maxsize=512)
def _random_map(size: int, density: float, seed: int, max_tries: int) -> GridMap:
    """Return `GridMap.random(size, density, seed)`, drawn once per process per argument set."""
    return GridMap._draw(size, density, seed, max_tries)


def resolve_map(spec: Any) -> GridMap:
    """Turn a claim file's map spec (an int, or a mapping) into a GridMap."""
    if isinstance(spec, GridMap):
        return spec
    if isinstance(spec, bool):
        raise ValueError(f"'map' must be 1-4 or a mapping (got {spec!r})")
    if isinstance(spec, int):
        return load_map(spec)
    if isinstance(spec, str) and spec.strip().isdigit():
        return load_map(int(spec))
    if not isinstance(spec, dict) or len(spec) != 1:
        raise ValueError(
            "'map' must be 1-4 or one of {ascii: ...}, {random: ...}, {scaled: ...}, "
            f"{{builtin: ...}} (got {spec!r})"
        )
    ((kind, body),) = spec.items()
    if kind == "ascii":
        if isinstance(body, str):
            return GridMap.from_ascii(body, name="inline")
        if not isinstance(body, dict) or "text" not in body:
            raise ValueError(f"'ascii' must be text or {{text, dynamic}} (got {body!r})")
        return GridMap.from_ascii(body["text"], dynamic=body.get("dynamic", ()), name="inline")
    if kind == "builtin":
        if not isinstance(body, dict) or "map" not in body:
            raise ValueError(f"'builtin' must be {{map: N, dynamic: bool}} (got {body!r})")
        return load_map(int(body["map"]), dynamic=bool(body.get("dynamic", False)))
    if kind == "random":
        if not isinstance(body, dict) or set(body) - {"size", "density", "seed"}:
            raise ValueError(f"'random' takes size, density, seed (got {body!r})")
        return GridMap.random(
            int(body.get("size", 10)), float(body.get("density", 0.2)), int(body.get("seed", 0))
        )
    if kind == "scaled":
        if not isinstance(body, dict) or set(body) - {"map", "size"}:
            raise ValueError(f"'scaled' takes map, size (got {body!r})")
        return scaled_map(int(body.get("map", 1)), int(body.get("size", 20)))
    raise ValueError(f"'map' kind must be ascii, builtin, random or scaled (got {kind!r})")


# The largest map side a claim may ask for. Policy iteration holds (S, 8, K) arrays with
# S = 9 x cells: a 200x200 map is ~1 GB of transition arrays, a 990x990 one over 4 GB.
MAX_SIDE = 200


def _side(body: dict, key: str, default: int, low: int) -> list[tuple[str, str]]:
    """Return the problem of a map spec's side length `key`, without building anything."""
    value = body.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= MAX_SIDE:
        return [(f"a '{key}' in [{low}, {MAX_SIDE}] (an integer, cells per side)",
                 repr(value))]
    return []


def check_map_spec(spec: Any) -> list[tuple[str, str]]:
    """Return (expected, got) for each size defect of a map spec, cheaply, building nothing.

    Only the bounds are checked here (a map larger than MAX_SIDE per side); everything
    else is `resolve_map`'s to refuse, once the spec is known to be small.
    """
    if not isinstance(spec, dict) or len(spec) != 1:
        return []
    ((kind, body),) = spec.items()
    if kind == "ascii":
        text = body.get("text") if isinstance(body, dict) else body
        if not isinstance(text, str):
            return []
        lines = [line for line in text.strip("\n").splitlines() if line.strip()]
        cols = max((len(line.strip()) for line in lines), default=0)
        if len(lines) > MAX_SIDE or cols > MAX_SIDE:
            return [(f"an 'ascii' map at most {MAX_SIDE}x{MAX_SIDE} cells",
                     f"{len(lines)}x{cols}")]
        return []
    if kind == "random" and isinstance(body, dict):
        return _side(body, "size", 10, 2)
    if kind == "scaled" and isinstance(body, dict):
        return _side(body, "size", 20, 10)
    return []


def map_label(spec: Any) -> str:
    """Return a short human label for a map spec."""
    if isinstance(spec, int) and not isinstance(spec, bool):
        return f"map {spec}"
    if isinstance(spec, dict) and len(spec) == 1:
        ((kind, body),) = spec.items()
        if kind == "builtin" and isinstance(body, dict):
            return f"map {body.get('map')}" + (" dyn" if body.get("dynamic") else "")
        if kind == "random" and isinstance(body, dict):
            return f"random {body.get('size')} d{body.get('density')} s{body.get('seed')}"
        if kind == "scaled" and isinstance(body, dict):
            return f"map {body.get('map')}@{body.get('size')}"
        if kind == "ascii":
            # Two inline maps were both "ascii": items, reasons and runs.csv could not tell
            # them apart (found from outside). The content's digest names each one.
            try:
                return f"ascii {resolve_map(spec).digest()[:6]}"
            except ValueError:
                return kind
        return kind
    return str(spec)


def render_text(grid: GridMap, path: Sequence[Cell] = ()) -> str:
    """Draw a map for the terminal, with an optional path marked '*'."""
    chars = np.where(grid.obstacles, "█", "·").astype("<U1")
    for cell in path:
        chars[tuple(cell)] = "*"
    for cell in grid.dynamic:
        chars[cell] = "o"
    chars[grid.start], chars[grid.goal] = "S", "G"
    return "\n".join(" ".join(row) for row in chars)
