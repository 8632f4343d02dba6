from __future__ import annotations

import numpy as np
import pytest

from audit.domains.gridworld.astar import astar
from audit.domains.gridworld.maps import (
    MAP_ASCII,
    GridMap,
    load_map,
    map_label,
    render_text,
    resolve_map,
    scaled_map,
)

# The [Re] paper's Table 1: A*(4) and A*(8) path lengths, the only numbers the maps are fitted to.
TABLE1 = {1: (24.00, 18.73), 2: (18.00, 15.07), 3: (18.00, 15.07), 4: (18.00, 15.07)}


@pytest.mark.parametrize("number", sorted(TABLE1))
def test_reconstructed_maps_match_table1_lengths(number):
    grid = load_map(number)
    assert grid.shape == (10, 10) and grid.start == (0, 0) and grid.goal == (9, 9)
    want4, want8 = TABLE1[number]
    assert round(astar(grid, 4).distance, 2) == want4
    assert round(astar(grid, 8).distance, 2) == want8


def test_maps_are_distinct():
    digests = {load_map(n).digest() for n in MAP_ASCII}
    assert len(digests) == len(MAP_ASCII)


def test_from_ascii_round_trips():
    grid = load_map(2)
    assert GridMap.from_ascii(grid.to_ascii()) == grid


def test_from_array_and_digest_depends_on_content():
    obstacles = np.zeros((4, 5), dtype=bool)
    a = GridMap.from_array(obstacles, (0, 0), (3, 4))
    obstacles[1, 1] = True
    b = GridMap.from_array(obstacles, (0, 0), (3, 4))
    assert a.digest() != b.digest()
    assert a.shape == (4, 5)


def test_obstacles_are_read_only():
    grid = load_map(1)
    with pytest.raises(ValueError):
        grid.obstacles[0, 1] = True


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"obstacles": np.zeros(5), "start": (0, 0), "goal": (0, 1)}, "2-D"),
        (
            {"obstacles": np.zeros((3, 3)), "start": (0, 0), "goal": (3, 3)},
            "'goal' must lie inside",
        ),
        ({"obstacles": np.zeros((3, 3)), "start": (-1, 0), "goal": (2, 2)}, "'start' must lie"),
        ({"obstacles": np.eye(3), "start": (0, 0), "goal": (2, 1)}, "'start' must be a free cell"),
        ({"obstacles": np.eye(3), "start": (0, 1), "goal": (2, 2)}, "'goal' must be a free cell"),
        ({"obstacles": np.zeros((3, 3)), "start": (1, 1), "goal": (1, 1)}, "must differ"),
        ({"obstacles": np.zeros((3, 3)), "start": (0.5, 1), "goal": (2, 2)}, "pair of integers"),
        ({"obstacles": np.full((3, 3), 7), "start": (0, 0), "goal": (2, 2)}, "booleans"),
        (
            {
                "obstacles": np.zeros((3, 3)),
                "start": (0, 0),
                "goal": (2, 2),
                "dynamic": ((1, 1), (1, 3)),
            },
            "'dynamic' must lie inside",
        ),
        (
            {
                "obstacles": np.zeros((4, 4)),
                "start": (0, 0),
                "goal": (3, 3),
                "dynamic": ((1, 0), (1, 2)),
            },
            "one cell per step",
        ),
        (
            {
                "obstacles": np.zeros((4, 4)),
                "start": (0, 0),
                "goal": (3, 3),
                "dynamic": ((3, 2), (3, 3)),
            },
            "goal",
        ),
        (
            {
                "obstacles": np.zeros((4, 4)),
                "start": (0, 0),
                "goal": (3, 3),
                "dynamic": ((0, 0), (0, 1)),
            },
            "'dynamic' must not start on the start",
        ),
    ],
)
def test_bad_maps_are_refused_with_a_clear_message(kwargs, match):
    with pytest.raises(ValueError, match=match):
        GridMap(**kwargs)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "at least one row"),
        ("S..\n..G.", "one width"),
        ("S.x\n..G", "may only use"),
        ("...\n..G", "exactly one 'S'"),
        ("S.G\n..G", "exactly one 'S' and one 'G'"),
        ("S#.\n..G".replace("S#", "#S"), None),
    ],
)
def test_ascii_errors(text, match):
    if match is None:
        GridMap.from_ascii(text)
        return
    with pytest.raises(ValueError, match=match):
        GridMap.from_ascii(text)


def test_random_maps_are_seeded_and_solvable():
    a, b = GridMap.random(12, 0.25, seed=3), GridMap.random(12, 0.25, seed=3)
    assert a == b
    assert GridMap.random(12, 0.25, seed=4) != a
    assert astar(a, 4).success


@pytest.mark.parametrize(("size", "density"), [(1, 0.1), (10, 1.0), (10, -0.1), (501, 0.1)])
def test_random_map_bounds(size, density):
    with pytest.raises(ValueError):
        GridMap.random(size, density, seed=0)


def test_dynamic_variants_move_through_free_cells():
    for n in (3, 4):
        grid = load_map(n, dynamic=True)
        assert grid.period > 1
        for phase in range(grid.period):
            assert grid.blocked_at(phase).sum() == grid.obstacles.sum() + 1
    with pytest.raises(ValueError, match="'dynamic' is defined"):
        load_map(1, dynamic=True)


@pytest.mark.parametrize(
    "spec",
    [
        1,
        "2",
        {"ascii": "S.\n.G"},
        {"ascii": {"text": "S..\n...\n..G", "dynamic": [[1, 0], [1, 1]]}},
        {"builtin": {"map": 3, "dynamic": True}},
        {"random": {"size": 8, "density": 0.1, "seed": 1}},
        {"scaled": {"map": 1, "size": 20}},
    ],
)
def test_resolve_map_specs(spec):
    grid = resolve_map(spec)
    assert isinstance(grid, GridMap)
    assert map_label(spec)


@pytest.mark.parametrize(
    "spec",
    [
        0,
        5,
        True,
        "x",
        {"ascii": 3},
        {"random": {"sides": 3}},
        {"what": 1},
        [1, 2],
        None,
        {"scaled": {"map": 1, "size": 5}},
    ],
)
def test_resolve_map_rejects_bad_specs(spec):
    with pytest.raises(ValueError):
        resolve_map(spec)


def test_scaled_map_keeps_structure():
    grid = scaled_map(1, 20)
    assert grid.shape == (20, 20)
    assert abs(grid.obstacles.mean() - load_map(1).obstacles.mean()) < 0.05
    assert astar(grid, 8).success


def test_render_text_marks_path():
    grid = load_map(2)
    text = render_text(grid, astar(grid, 8).path)
    assert text.count("*") == len(astar(grid, 8).path) - 2
    assert "S" in text and "G" in text


@pytest.mark.parametrize("seed", range(40))
def test_reachable_agrees_with_networkx_and_astar(seed: int) -> None:
    import networkx as nx

    from audit.domains.gridworld.astar import astar

    rng = np.random.default_rng(seed)
    size = int(rng.integers(2, 12))
    obstacles = rng.random((size, size)) < 0.35
    obstacles[0, 0] = obstacles[-1, -1] = False
    grid = GridMap(obstacles, (0, 0), (size - 1, size - 1))
    g = nx.grid_2d_graph(size, size)
    g.remove_nodes_from([tuple(map(int, c)) for c in np.argwhere(obstacles)])
    expected = nx.has_path(g, (0, 0), (size - 1, size - 1))
    assert grid.reachable() == expected == astar(grid, actions=4).success


@pytest.mark.parametrize("seed", range(60))
def test_reachable_agrees_with_networkx_on_any_grid(seed: int) -> None:
    # Rectangular grids, a start and a goal anywhere (the search runs over a flat list).
    import networkx as nx

    rng = np.random.default_rng(1000 + seed)
    rows, cols = (int(n) for n in rng.integers(1, 9, size=2))
    if rows * cols < 2:
        cols = 2
    obstacles = rng.random((rows, cols)) < 0.4
    cells = rng.choice(rows * cols, size=2, replace=False)
    start, goal = (tuple(int(v) for v in divmod(int(c), cols)) for c in cells)
    obstacles[start] = obstacles[goal] = False
    grid = GridMap(obstacles, start, goal)
    g = nx.grid_2d_graph(rows, cols)
    g.remove_nodes_from([tuple(map(int, c)) for c in np.argwhere(obstacles)])
    assert grid.reachable() == nx.has_path(g, start, goal)


def test_a_random_map_is_drawn_once_per_process_per_argument_set() -> None:
    # Validation and planning both resolve a claim's maps: the second asks for the same map.
    a, b = GridMap.random(30, 0.25, 7), GridMap.random(30, 0.25, 7)
    assert a is b and not a.obstacles.flags.writeable
    c = GridMap.random(30, 0.25, 8)
    assert c is not a and not np.array_equal(c.obstacles, a.obstacles)


def test_two_inline_maps_have_two_labels() -> None:
    # Found from outside: both were "ascii", so items ("ascii vs astar8" twice), reasons
    # and runs.csv's instance column could not tell them apart.
    a, b = {"ascii": "S..\n..G"}, {"ascii": "S.#\n..G"}
    assert map_label(a) != map_label(b)
    assert map_label(a) == f"ascii {resolve_map(a).digest()[:6]}"
    assert map_label({"ascii": "S..\n..G\n"}) == map_label(a)  # the same map, the same name
