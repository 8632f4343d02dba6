from __future__ import annotations

import numpy as np
import pytest

from audit.domains.gridworld.astar import astar
from audit.domains.gridworld.dp import policy_iteration, value_iteration
from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.model import Rules


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_policy_iteration_is_optimal_like_astar8(number):
    grid = load_map(number)
    pi = policy_iteration(grid)
    assert pi.success
    assert pi.distance == pytest.approx(astar(grid, 8).distance)
    assert pi.turns <= astar(grid, 8).turns
    assert pi.sweeps > pi.iterations >= 1


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_value_iteration_reaches_policy_iterations_values(number):
    grid = load_map(number)
    pi = policy_iteration(grid, theta=1e-10)
    vi = value_iteration(grid)
    assert np.abs(pi.values - vi.values).max() < 1e-6
    assert vi.distance == pytest.approx(pi.distance) and vi.turns == pi.turns


def test_value_iteration_under_slip_matches_policy_iteration():
    grid = load_map(2)
    rules = Rules(slip=0.2)
    pi = policy_iteration(grid, rules=rules, theta=1e-10)
    vi = value_iteration(grid, rules=rules)
    assert np.abs(pi.values - vi.values).max() < 1e-6


def test_policy_iteration_is_deterministic():
    a, b = policy_iteration(load_map(1)), policy_iteration(load_map(1))
    assert a.sweeps == b.sweeps and np.array_equal(a.policy, b.policy)


def test_threshold_changes_sweeps_only():
    grid = load_map(4)
    loose, tight = policy_iteration(grid, theta=1e-3), policy_iteration(grid, theta=1e-9)
    assert loose.sweeps < tight.sweeps
    assert loose.distance == pytest.approx(tight.distance)


def test_dynamic_obstacle_in_the_state():
    grid = load_map(4, dynamic=True)
    result = policy_iteration(grid)
    assert result.success
    for t, cell in enumerate(result.path):
        assert not grid.blocked_at(t)[cell]


def test_unreachable_goal_reports_failure():
    grid = GridMap.from_ascii("S#.\n.#.\n.#G")
    result = policy_iteration(grid)
    assert not result.success and result.distance == float("inf")
