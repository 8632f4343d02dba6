"""The cliff-walking grid of Sutton & Barto's Example 6.6 as arrays the learners step.

The grid is 4 x 12; the agent starts bottom-left, the goal is bottom-right and the cells
between them on the bottom row are the cliff. Every move costs -1; stepping into the cliff
costs -100 and puts the agent back on the start; reaching the goal ends the episode; a move
off the grid leaves the agent where it is. States and actions are numbered as Gymnasium's
``CliffWalking-v1`` numbers them (state = row * 12 + col; actions up, right, down, left),
and ``tests/test_cliffwalking.py`` checks the arrays against its ``env.unwrapped.P`` for
every state and action. NumPy only: no Numba, no Gymnasium.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "ACTIONS",
    "CLIFF_REWARD",
    "MAP_NAMES",
    "MOVES",
    "STEP_REWARD",
    "CliffMap",
    "CliffModel",
    "build_model",
    "edge_cells",
    "load_map",
    "map_label",
    "path_cells",
]

#: Gymnasium's action numbering: 0 up, 1 right, 2 down, 3 left.
ACTIONS: tuple[str, ...] = ("up", "right", "down", "left")
#: (row, col) displacement of each action.
MOVES: tuple[tuple[int, int], ...] = ((-1, 0), (0, 1), (1, 0), (0, -1))
STEP_REWARD = -1.0
CLIFF_REWARD = -100.0
#: The instance names a claim may write under `maps:`.
MAP_NAMES: tuple[str, ...] = ("cliff",)


@dataclass(frozen=True)
class CliffMap:
    """A cliff-walking grid: its shape, start, goal and cliff cells, as (row, col)."""

    rows: int = 4
    cols: int = 12
    start: tuple[int, int] = (3, 0)
    goal: tuple[int, int] = (3, 11)
    cliff: frozenset[tuple[int, int]] = field(
        default_factory=lambda: frozenset((3, c) for c in range(1, 11)))

    @property
    def n_states(self) -> int:
        """Return the number of cells (cliff and goal cells included, as Gymnasium does)."""
        return self.rows * self.cols

    def index(self, cell: tuple[int, int]) -> int:
        """Return the state number of a (row, col) cell."""
        return int(cell[0]) * self.cols + int(cell[1])

    def cell(self, state: int) -> tuple[int, int]:
        """Return the (row, col) cell of a state number."""
        return divmod(int(state), self.cols)

    def digest(self) -> str:
        """Return a content hash of the grid (the run cache keys on content)."""
        text = f"{self.rows}x{self.cols}|{self.start}|{self.goal}|{sorted(self.cliff)}"
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class CliffModel:
    """The deterministic MDP of a grid: per (state, action) its successor, reward and end.

    Arrays have shape (n_states, 4): ``next_state`` int64, ``reward`` float64 and
    ``terminal`` bool (the move reaches the goal).
    """

    grid: CliffMap
    next_state: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray

    @property
    def start(self) -> int:
        """Return the start state's number."""
        return self.grid.index(self.grid.start)


@functools.lru_cache(maxsize=8)
def build_model(grid: CliffMap) -> CliffModel:
    """Return the successor, reward and termination arrays of every state and action.

    Cached per grid (a frozen, hashable value): every run of a batch shares the arrays,
    which no learner writes to.
    """
    n = grid.n_states
    next_state = np.empty((n, len(MOVES)), dtype=np.int64)
    reward = np.empty((n, len(MOVES)), dtype=np.float64)
    terminal = np.zeros((n, len(MOVES)), dtype=bool)
    for s in range(n):
        r, c = grid.cell(s)
        for a, (dr, dc) in enumerate(MOVES):
            # Off-grid moves are clipped to the border: the agent stays in place.
            target = (min(max(r + dr, 0), grid.rows - 1), min(max(c + dc, 0), grid.cols - 1))
            if target in grid.cliff:
                next_state[s, a], reward[s, a] = grid.index(grid.start), CLIFF_REWARD
            else:
                next_state[s, a], reward[s, a] = grid.index(target), STEP_REWARD
                terminal[s, a] = target == grid.goal
    return CliffModel(grid, next_state, reward, terminal)


def load_map(spec: Any) -> CliffMap:
    """Return the grid a claim's map spec names: `cliff`, Example 6.6's 4 x 12 grid."""
    if spec == "cliff":
        return CliffMap()
    raise ValueError(f"'map' must be one of {list(MAP_NAMES)} (got {spec!r})")


def map_label(spec: Any) -> str:
    """Return a short label for a map spec."""
    return "cliff 4x12" if spec == "cliff" else str(spec)


def path_cells(grid: CliffMap, states: Sequence[int]) -> list[list[int]]:
    """Return a state sequence as [row, col] cells (the JSON form of a path)."""
    return [list(grid.cell(s)) for s in states]


def edge_cells(grid: CliffMap, cells: Sequence[Sequence[int]]) -> int:
    """Count the path's cells directly above a cliff cell: the cliff's edge."""
    return sum(1 for r, c in cells if (int(r) + 1, int(c)) in grid.cliff)
