from __future__ import annotations

import numpy as np
import pytest

from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.model import NO_HEADING, Rules, build_model


def test_probabilities_sum_to_one():
    for slip in (0.0, 0.2):
        model = build_model(load_map(1), Rules(slip=slip))
        assert np.allclose(model.prob.sum(axis=2), 1.0)
        assert model.next_state.min() >= 0 and model.next_state.max() < model.n_states


def test_published_move_costs_and_turn_penalty():
    grid = GridMap.from_ascii("S...\n....\n....\n...G")
    model = build_model(grid, Rules())
    s = model.encode(0, 1, 1, NO_HEADING)
    assert model.reward[s, 0, 0] == -1.0  # cardinal, no previous heading
    assert model.reward[s, 1, 0] == -1.5  # diagonal
    s_east = model.encode(0, 1, 1, 0)
    assert model.reward[s_east, 0, 0] == -1.0  # no change of heading
    assert model.reward[s_east, 2, 0] == -1.5  # turn: -1 - 0.5
    assert model.reward[s_east, 1, 0] == -2.0  # diagonal with a turn


def test_collision_readings():
    grid = GridMap.from_ascii("S.\n.G")
    north = 6
    for collision, expect_crash in (("recoverable", False), ("terminal", True)):
        model = build_model(grid, Rules(collision=collision))
        s = model.start_state
        nxt = model.next_state[s, north, 0]
        assert model.reward[s, north, 0] == -10.0
        assert (nxt == model.crash_state) == expect_crash
        if not expect_crash:
            assert model.decode(nxt)[1:3] == (0, 0)


def test_slip_fires_neighbouring_headings():
    model = build_model(GridMap.from_ascii("S...\n....\n....\n...G"), Rules(slip=0.3))
    s = model.encode(0, 1, 1, NO_HEADING)
    cells = [model.decode(x)[1:3] for x in model.next_state[s, 0]]
    assert cells == [(1, 2), (2, 2), (0, 2)]
    assert np.allclose(model.prob[s, 0], [0.7, 0.15, 0.15])


def test_goal_and_crash_are_terminal():
    model = build_model(load_map(1), Rules(collision="terminal"))
    assert model.terminal[model.crash_state]
    assert model.goal.sum() == 9  # one goal state per previous heading
    assert model.terminal[model.goal].all()


def test_encode_decode_round_trip():
    model = build_model(load_map(3, dynamic=True))
    for s in (0, 17, 1234, model.n_states - 2):
        assert model.encode(*model.decode(s)) == s


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"collision": "bounce"}, "'collision'"),
        ({"corner": "x"}, "'corner'"),
        ({"slip": 1.5}, "'slip'"),
        ({"turn_penalty": -1}, "'turn_penalty'"),
        ({"turn_penalty_mode": "sq"}, "'turn_penalty_mode'"),
    ],
)
def test_bad_rules(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Rules(**kwargs)


def test_rules_from_params_splits():
    rules, rest = Rules.from_params({"slip": 0.1, "episodes": 3})
    assert rules.slip == 0.1 and rest == {"episodes": 3}
