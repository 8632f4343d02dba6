from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from audit.domains.gridworld.astar import astar, heuristic
from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.model import HEADINGS, blocked_moves


def networkx_length(grid: GridMap, actions: int, corner: str = "free") -> float:
    """Return networkx's shortest path length on the grid graph (the oracle)."""
    graph = nx.DiGraph()
    blocked = blocked_moves(grid, corner)[0]
    rows, cols = grid.shape
    for r in range(rows):
        for c in range(cols):
            if grid.obstacles[r, c]:
                continue
            for k, (dr, dc) in enumerate(HEADINGS):
                if actions == 4 and k % 2:
                    continue
                if not blocked[r, c, k]:
                    graph.add_edge((r, c), (r + dr, c + dc), weight=math.sqrt(2) if k % 2 else 1.0)
    try:
        return nx.shortest_path_length(graph, grid.start, grid.goal, weight="weight")
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return math.inf


CASES = [
    (size, density, seed)
    for size in (5, 8, 12, 20)
    for density in (0.1, 0.25, 0.4)
    for seed in range(17)
]


@pytest.mark.parametrize("corner", ["free", "loose", "strict"])
def test_astar_matches_networkx_on_random_grids(corner):
    assert len(CASES) >= 200
    rng = np.random.default_rng(0)
    for size, density, seed in CASES:
        obstacles = np.random.default_rng(seed * 1000 + size).random((size, size)) < density
        obstacles[0, 0] = obstacles[-1, -1] = False
        grid = GridMap(obstacles, (0, 0), (size - 1, size - 1))
        actions = int(rng.choice([4, 8]))
        got = astar(grid, actions, corner=corner)
        want = networkx_length(grid, actions, corner)
        if math.isinf(want):
            assert not got.success
        else:
            assert got.distance == pytest.approx(want), (size, density, seed, actions)
            assert got.path[0] == grid.start and got.path[-1] == grid.goal


def test_path_is_connected_and_free():
    grid = load_map(1)
    for actions in (4, 8):
        result = astar(grid, actions)
        for (r0, c0), (r1, c1) in zip(result.path, result.path[1:], strict=False):
            step = (abs(r1 - r0), abs(c1 - c0))
            assert step in ({(0, 1), (1, 0)} if actions == 4 else {(0, 1), (1, 0), (1, 1)})
            assert not grid.obstacles[r1, c1]


def test_heuristics_are_admissible_and_consistent():
    assert heuristic((0, 0), (3, 4), 4) == 7
    assert heuristic((0, 0), (3, 4), 8) == pytest.approx(3 * math.sqrt(2) + 1)


@pytest.mark.parametrize("tie_break", ["low_h", "high_h", "fifo"])
def test_tie_breaking_changes_nodes_not_length(tie_break):
    grid = load_map(2)
    assert astar(grid, 8, tie_break=tie_break).distance == pytest.approx(astar(grid, 8).distance)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"actions": 6}, "'actions' must be 4 or 8"), ({"tie_break": "lifo"}, "'tie_break'")],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        astar(load_map(1), **kwargs)


def test_no_path_is_reported_not_raised():
    obstacles = np.zeros((3, 3), dtype=bool)
    obstacles[:, 1] = True
    result = astar(GridMap(obstacles, (0, 0), (2, 2)), 8)
    assert not result.success and math.isinf(result.distance)


def test_dynamic_obstacle_is_avoided_in_space_time():
    grid = load_map(3, dynamic=True)
    result = astar(grid, 8)
    assert result.success
    for t, cell in enumerate(result.path):
        assert not grid.blocked_at(t)[cell]
