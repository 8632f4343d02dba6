"""A* on the grid with four or eight actions (Manhattan or octile heuristic)."""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from audit.domains.gridworld.maps import Cell, GridMap
from audit.domains.gridworld.metrics import path_distance, path_turns, route
from audit.domains.gridworld.model import CARDINAL, HEADINGS, blocked_moves

__all__ = ["TIE_BREAKS", "AStarResult", "astar", "heuristic"]

SQRT2 = math.sqrt(2.0)
TIE_BREAKS = ("low_h", "high_h", "fifo")


@dataclass(frozen=True)
class AStarResult:
    """An A* search result: the path (empty if none), its length, turns and effort."""

    path: list[Cell]
    distance: float
    turns: float
    expanded: int
    success: bool
    actions: int
    extra: dict = field(default_factory=dict)

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return {
            "distance": self.distance,
            "turns": self.turns,
            "expanded": self.expanded,
            "success": float(self.success),
            "path": route(self.path),
        }


def heuristic(cell: Cell, goal: Cell, actions: int) -> float:
    """Return the admissible distance-to-go: Manhattan for 4 actions, octile for 8."""
    dr, dc = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    if actions == 4:
        return float(dr + dc)
    return (SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)


def astar(
    grid: GridMap,
    actions: int = 8,
    *,
    start: Cell | None = None,
    phase: int = 0,
    tie_break: str = "low_h",
    corner: str = "free",
    turn_definition: str = "change",
    blocked: np.ndarray | None = None,
) -> AStarResult:
    """Search a shortest path (unit / √2 move costs) from ``start`` to the goal.

    Nodes are (row, col, phase of the dynamic obstacle); on a static map the phase is
    always 0. Ties in f are broken by ``tie_break``: ``"low_h"`` (default) prefers the node
    nearer the goal, then the earlier-inserted one; ``"high_h"`` prefers the farther one;
    ``"fifo"`` insertion order only. Neighbours are generated in heading order 0..7 (east
    first, counter-clockwise in (row, col) terms). ``expanded`` counts nodes removed from the
    open list and expanded, the goal included.
    """
    if actions not in (4, 8):
        raise ValueError(f"'actions' must be 4 or 8 (got {actions!r})")
    if tie_break not in TIE_BREAKS:
        raise ValueError(f"'tie_break' must be one of {TIE_BREAKS} (got {tie_break!r})")
    start = tuple(start) if start is not None else grid.start
    goal = grid.goal
    period = grid.period
    if blocked is None:
        blocked = blocked_moves(grid, corner)
    headings = CARDINAL if actions == 4 else np.arange(8)
    moves = [
        (int(k), int(HEADINGS[k, 0]), int(HEADINGS[k, 1]), SQRT2 if k % 2 else 1.0)
        for k in headings
    ]
    sign = {"low_h": 1.0, "high_h": -1.0, "fifo": 0.0}[tie_break]

    root = (start[0], start[1], phase % period)
    g = {root: 0.0}
    parent: dict[tuple[int, int, int], tuple[int, int, int] | None] = {root: None}
    counter = 0
    h0 = heuristic(start, goal, actions)
    open_heap = [(h0, sign * h0, counter, root)]
    closed: set[tuple[int, int, int]] = set()
    expanded = 0
    found = None
    while open_heap:
        _, _, _, node = heapq.heappop(open_heap)
        if node in closed:
            continue
        closed.add(node)
        expanded += 1
        r, c, p = node
        if (r, c) == goal:
            found = node
            break
        base = g[node]
        np_ = (p + 1) % period
        for k, dr, dc, cost in moves:
            if blocked[p, r, c, k]:
                continue
            child = (r + dr, c + dc, np_)
            if child in closed:
                continue
            new_g = base + cost
            if new_g < g.get(child, math.inf) - 1e-12:
                g[child] = new_g
                parent[child] = node
                h = heuristic((child[0], child[1]), goal, actions)
                counter += 1
                heapq.heappush(open_heap, (new_g + h, sign * h, counter, child))
    if found is None:
        return AStarResult([], math.inf, math.inf, expanded, False, actions)
    path: list[Cell] = []
    node: tuple[int, int, int] | None = found
    while node is not None:
        path.append((node[0], node[1]))
        node = parent[node]
    path.reverse()
    return AStarResult(
        path, path_distance(path), path_turns(path, turn_definition), expanded, True, actions
    )
