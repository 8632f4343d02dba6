"""Tests for audit.domains.gridworld.execution: A* under slip and optimistic replanning."""

from __future__ import annotations

import numpy as np
import pytest

from audit.domains.gridworld import execution
from audit.domains.gridworld.astar import astar
from audit.domains.gridworld.execution import astar_under_slip, optimistic_replanning
from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.metrics import path_distance

MAPS = [load_map(m) for m in (1, 2, 3, 4)]
DYNAMIC = [load_map(m, dynamic=True) for m in (3, 4)]
# A moving obstacle patrolling the middle row, right across the diagonal route.
CROSSING = GridMap.from_ascii(
    "S.....\n......\n......\n......\n......\n.....G",
    dynamic=[(2, c) for c in (0, 1, 2, 3, 4, 5, 4, 3, 2, 1)],
    name="crossing",
)


def test_public_names() -> None:
    assert set(execution.__all__) <= set(dir(execution))


@pytest.mark.parametrize("grid", MAPS + DYNAMIC, ids=lambda g: g.name)
def test_replanning_reaches_the_goal_at_slip_03_in_every_trial(grid: GridMap) -> None:
    result = astar_under_slip(grid, slip=0.3, strategy="replan", seed=0, trials=20)
    assert result.success == 1.0
    assert result.successes.all()


def test_plan_once_degrades_with_slip() -> None:
    rates = {
        slip: np.mean([astar_under_slip(g, slip=slip, strategy="plan_once", seed=1,
                                        trials=40).success for g in MAPS])
        for slip in (0.0, 0.1, 0.3)
    }
    assert rates[0.0] == 1.0
    assert rates[0.0] > rates[0.1] > rates[0.3]


@pytest.mark.parametrize("grid", MAPS, ids=lambda g: g.name)
def test_without_slip_both_strategies_drive_the_astar_route(grid: GridMap) -> None:
    plan = astar(grid, 8)
    once = astar_under_slip(grid, slip=0.0, strategy="plan_once", seed=0, trials=3)
    replan = astar_under_slip(grid, slip=0.0, strategy="replan", seed=0, trials=3)
    assert once.path == plan.path
    assert once.expanded == plan.expanded
    # Replanning may take another route of the same length (ties), paying one search
    # from each cell it drives through.
    assert path_distance(replan.path) == pytest.approx(plan.distance)
    per_step = sum(astar(grid, 8, start=cell).expanded for cell in replan.path[:-1])
    assert replan.expanded == per_step
    assert once.steps == len(plan.path) - 1 and replan.steps == len(replan.path) - 1


def test_slip_runs_are_a_pure_function_of_the_seed() -> None:
    a = astar_under_slip(MAPS[0], slip=0.2, strategy="plan_once", seed=4, trials=30)
    b = astar_under_slip(MAPS[0], slip=0.2, strategy="plan_once", seed=4, trials=30)
    c = astar_under_slip(MAPS[0], slip=0.2, strategy="replan", seed=4, trials=30)
    d = astar_under_slip(MAPS[0], slip=0.2, strategy="replan", seed=4, trials=30)
    assert np.array_equal(a.successes, b.successes) and a.path == b.path
    assert np.array_equal(c.expansions, d.expansions) and c.path == d.path


@pytest.mark.parametrize("grid", MAPS + DYNAMIC + [CROSSING], ids=lambda g: g.name)
def test_optimistic_replanning_reaches_the_goal(grid: GridMap) -> None:
    result = optimistic_replanning(grid, sensor_range=1)
    assert result.success
    assert result.path[0] == grid.start and result.path[-1] == grid.goal
    assert result.expanded > 0 and result.replans >= 1
    assert all(not grid.obstacles[c] for c in result.path)


def test_optimistic_replanning_senses_the_moving_obstacle() -> None:
    blind = optimistic_replanning(CROSSING, sensor_range=1)
    static = optimistic_replanning(GridMap(CROSSING.obstacles, CROSSING.start, CROSSING.goal))
    assert blind.success and static.success
    assert blind.replans > static.replans  # it replanned around the moving obstacle


def test_full_sensor_range_gives_the_astar_route() -> None:
    grid = MAPS[0]
    result = optimistic_replanning(grid, sensor_range=10)
    plan = astar(grid, 8)
    assert result.path == plan.path and result.expanded == plan.expanded
    assert result.replans == 1


@pytest.mark.parametrize("grid", MAPS, ids=lambda g: g.name)
def test_optimistic_variants(grid: GridMap) -> None:
    blocked = optimistic_replanning(grid)
    every = optimistic_replanning(grid, trigger="every_step")
    touch = optimistic_replanning(grid, sensor_range=0)
    slippy = optimistic_replanning(grid, slip=0.2, seed=3)
    assert every.success and touch.success and slippy.success
    assert every.expanded >= blocked.expanded
    assert touch.collisions > 0  # at range 0 obstacles are found by bumping into them
    assert optimistic_replanning(grid, slip=0.2, seed=3).path == slippy.path


def test_metrics_dicts() -> None:
    m = astar_under_slip(MAPS[1], slip=0.1, seed=0, trials=2).to_metrics()
    assert {"success", "expanded", "steps", "trials", "path"} <= set(m)
    m = optimistic_replanning(MAPS[1]).to_metrics()
    assert {"success", "expanded", "replans", "distance", "turns", "path"} <= set(m)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"slip": 1.5}, "slip"),
        ({"slip": "0.1"}, "slip"),
        ({"strategy": "hope"}, "strategy"),
        ({"trials": 0}, "trials"),
        ({"seed": -2}, "seed"),
        ({"max_steps": 0}, "max_steps"),
    ],
)
def test_astar_under_slip_bad_inputs(kwargs: dict, field: str) -> None:
    params = {"slip": 0.1, "seed": 0, "trials": 2, **kwargs}
    with pytest.raises(ValueError, match=rf"'{field}' must .* \(got "):
        astar_under_slip(MAPS[0], **params)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"sensor_range": -1}, "sensor_range"),
        ({"sensor_range": 1.5}, "sensor_range"),
        ({"trigger": "sometimes"}, "trigger"),
        ({"slip": -0.5}, "slip"),
        ({"seed": -1}, "seed"),
    ],
)
def test_optimistic_replanning_bad_inputs(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=rf"'{field}' must .* \(got "):
        optimistic_replanning(MAPS[0], **kwargs)


def test_the_executions_unstated_values_are_listed_choices() -> None:
    # Found from outside: the 20 trials per run and the 4 x cells step cap of an execution
    # decided replanning's success at slip 1 (steps 400, success 0) yet the report's
    # "Unstated choices in force" named neither.
    from audit import plugins

    listed = {c.name: c for c in plugins.choices("gridworld")}
    assert listed["trials"].value == 20 and listed["trials"].solvers == ("astar_under_slip",)
    assert listed["astar_under_slip.max_steps"].value == "4 × cells"
    grid = load_map(1)
    capped = astar_under_slip(grid, slip=1.0, strategy="replan", seed=0, trials=2)
    assert capped.steps == 4 * grid.obstacles.size
