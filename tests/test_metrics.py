from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from audit.domains.gridworld.metrics import heading_indices, path_distance, path_turns


def test_distance_counts_diagonals_as_sqrt2():
    assert path_distance([(0, 0), (1, 1), (1, 2)]) == pytest.approx(1 + math.sqrt(2))
    assert path_distance([(0, 0)]) == 0.0


@pytest.mark.parametrize(
    ("path", "change", "angle"),
    [
        ([(0, 0), (0, 1), (0, 2)], 0, 0),
        ([(0, 0), (0, 1), (1, 2)], 1, 0.5),
        ([(0, 0), (0, 1), (1, 1)], 1, 1.0),
        ([(0, 0), (0, 1), (0, 0)], 1, 2.0),
        ([(0, 0), (1, 1), (2, 0), (3, 1)], 2, 2.0),
        ([(0, 0), (0, 1)], 0, 0),
    ],
)
def test_turn_definitions(path, change, angle):
    assert path_turns(path) == change
    assert path_turns(path, "angle") == angle


def test_bad_turn_definition():
    with pytest.raises(ValueError, match="'turn_definition' must be one of"):
        path_turns([(0, 0), (0, 1)], "weighted")


moves = st.sampled_from([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)])


@given(st.lists(moves, min_size=1, max_size=40))
def test_turn_invariants(steps):
    path = [(0, 0)]
    for dr, dc in steps:
        path.append((path[-1][0] + dr, path[-1][1] + dc))
    turns = path_turns(path)
    assert 0 <= turns <= len(steps) - 1
    # an angle-weighted count is never below half the change count (45° minimum)
    assert path_turns(path, "angle") >= turns / 2
    assert len(heading_indices(path)) == len(steps)
    assert path_distance(path) >= len(steps)
