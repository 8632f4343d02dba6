"""Tests of the grid world's Q-learning: determinism, batching, the reference oracle, init."""

from __future__ import annotations

import hashlib
import math
from types import SimpleNamespace

import numpy as np
import pytest

from audit.domains.gridworld import qlearning
from audit.domains.gridworld.astar import heuristic
from audit.domains.gridworld.dp import greedy_path, policy_iteration
from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.model import HEADINGS, Rules, build_model
from audit.domains.gridworld.qlearning import (
    DEFAULTS,
    QLConfig,
    greedy_route,
    initial_table,
    learn,
    observation_index,
    q_learning,
    q_learning_batch,
)
from benchmarks.reference import initial_table_reference, q_learning_reference

SHORT = 120  # episodes: enough to exercise every branch, fast


def same(a: qlearning.QLResult, b: qlearning.QLResult) -> bool:
    """Return whether two results are identical, bit for bit."""
    return (
        np.array_equal(a.q, b.q)
        and np.array_equal(a.curve, b.curve)
        and np.array_equal(a.goal_hits, b.goal_hits)
        and (a.success, a.visits, a.path, a.reached) == (b.success, b.visits, b.path, b.reached)
        and (a.distance == b.distance or (math.isinf(a.distance) and math.isinf(b.distance)))
    )


def test_public_names() -> None:
    assert set(qlearning.__all__) <= set(dir(qlearning))
    assert "q_learning" in qlearning.__all__ and "q_learning_batch" in qlearning.__all__


@pytest.mark.parametrize("init", ["zero", "heuristic"])
def test_same_seed_same_result(init: str) -> None:
    grid = load_map(2)
    a = q_learning(grid, episodes=SHORT, seed=7, init=init, slip=0.2)
    b = q_learning(grid, episodes=SHORT, seed=7, init=init, slip=0.2)
    c = q_learning(grid, episodes=SHORT, seed=8, init=init, slip=0.2)
    assert same(a, b)
    assert not np.array_equal(a.q, c.q)


def test_no_global_random_state_used() -> None:
    np.random.seed(0)
    a = q_learning(load_map(1), episodes=SHORT, seed=3)
    np.random.seed(12345)
    np.random.random(100)
    b = q_learning(load_map(1), episodes=SHORT, seed=3)
    assert same(a, b)


@pytest.mark.parametrize("observation", ["state", "cell"])
def test_batch_equals_single_bit_for_bit(observation: str) -> None:
    grids = [load_map(1), load_map(3, dynamic=True), load_map(1), load_map(4)]
    seeds = [0, 1, 2, 0]
    kwargs = {"episodes": SHORT, "init": "heuristic", "slip": 0.1, "collision": "terminal",
              "observation": observation}
    batch = q_learning_batch(grids, seeds, **kwargs)
    threaded = q_learning_batch(grids, seeds, workers=2, **kwargs)
    for grid, seed, got, thr in zip(grids, seeds, batch, threaded, strict=True):
        single = q_learning(grid, seed=seed, **kwargs)
        assert same(single, got)
        assert same(single, thr)


@pytest.mark.parametrize(
    ("grid", "rules", "init", "observation"),
    [
        (load_map(2), Rules(), "zero", "state"),
        (load_map(3), Rules(slip=0.2), "heuristic", "state"),
        (load_map(4, dynamic=True), Rules(slip=0.3, collision="terminal"), "zero", "state"),
        (load_map(2), Rules(), "zero", "cell"),
        (load_map(3), Rules(slip=0.2), "heuristic", "cell"),
        (load_map(4, dynamic=True), Rules(slip=0.3, collision="terminal"), "zero", "cell"),
    ],
    ids=["deterministic", "slip", "dynamic-terminal", "cell-deterministic", "cell-slip",
         "cell-dynamic-terminal"],
)
def test_reference_equals_product(grid: GridMap, rules: Rules, init: str,
                                  observation: str) -> None:
    model = build_model(grid, rules)
    config = QLConfig(episodes=SHORT)
    product = learn(model, seed=5, init=init, config=config, observation=observation)
    ref = q_learning_reference(model, seed=5, init=init, config=config, observation=observation)
    assert product.visits == ref.visits
    assert np.array_equal(product.q, np.array(ref.q))
    assert np.array_equal(product.curve, np.array(ref.curve))
    assert np.array_equal(product.goal_hits, np.array(ref.goal_hits))
    assert product.success * config.eval_rollouts == ref.eval_hits


def _fingerprint(r: qlearning.QLResult) -> str:
    """Return a short hash of a result's table, curve, goal hits and evaluation."""
    h = hashlib.sha256()
    for a in (r.q, r.curve, r.goal_hits.astype(np.uint8)):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr((r.success, r.visits, r.path, r.reached)).encode())
    return h.hexdigest()[:16]


@pytest.mark.parametrize(
    ("number", "kwargs", "expected"),
    [
        (1, {"seed": 0, "init": "zero", "slip": 0.0}, "7b0f0e3d4b38543b"),
        (3, {"seed": 4, "init": "heuristic", "slip": 0.2, "collision": "terminal"},
         "d34659d3bdd544e8"),
        (2, {"seed": 1, "init": "zero", "slip": 0.1}, "f82b2595458e5011"),
    ],
)
def test_default_observation_results_are_unchanged(number: int, kwargs: dict,
                                                   expected: str) -> None:
    # Stored before the observation choice existed: the default must stay bit-identical.
    result = q_learning(load_map(number), episodes=300, **kwargs)
    assert result.observation == "state"
    assert _fingerprint(result) == expected
    assert _fingerprint(q_learning(load_map(number), episodes=300, observation="state",
                                   **kwargs)) == expected


def test_observation_index_maps_states_to_cells() -> None:
    grid = load_map(3, dynamic=True)
    model = build_model(grid)
    state = observation_index(grid.shape, grid.period, "state")
    cell = observation_index(grid.shape, grid.period, "cell")
    assert np.array_equal(state, np.arange(model.n_states))
    n_cells = grid.period * grid.shape[0] * grid.shape[1]
    assert cell.shape == (model.n_states,) and cell.max() == n_cells
    assert cell[model.crash_state] == n_cells and np.sum(cell == n_cells) == 1
    for s in np.random.default_rng(0).integers(0, model.n_states - 1, 50):
        phase, row, col, _ = model.decode(s)
        assert cell[s] == (phase * grid.shape[0] + row) * grid.shape[1] + col
        # every heading of the same (phase, cell) shares the row
        for h in range(9):
            assert cell[model.encode(phase, row, col, h)] == cell[s]


def test_cell_observation_table_and_result() -> None:
    grid = load_map(2)
    model = build_model(grid)
    cell_init = initial_table(grid, "heuristic", "cell")
    state_init = initial_table(grid, "heuristic")
    assert cell_init.shape == (101, 8)
    # the cell table is the state table with the heading collapsed
    obs = observation_index(grid.shape, grid.period, "cell")
    assert np.array_equal(cell_init[obs], state_init)
    assert np.array_equal(cell_init, np.array(
        initial_table_reference(grid.shape, grid.goal, grid.period, "heuristic", "cell")))
    r = learn(model, seed=2, init="heuristic", config=QLConfig(episodes=SHORT),
              observation="cell")
    assert r.q.shape == (101, 8) and r.observation == "cell"
    # the environment still charges the turn penalty: returns are those of the model
    assert r.path[0] == grid.start


def test_cell_observation_differs_from_state() -> None:
    a = q_learning(load_map(1), episodes=SHORT, seed=0)
    b = q_learning(load_map(1), episodes=SHORT, seed=0, observation="cell")
    assert a.q.shape[0] == 9 * (b.q.shape[0] - 1) + 1
    assert a.visits != b.visits


def test_heuristic_table_ignores_obstacles() -> None:
    open_map = GridMap(np.zeros((10, 10), bool), (0, 0), (9, 9))
    walls = load_map(1)  # same shape and goal, many obstacles
    assert np.array_equal(initial_table(open_map, "heuristic"), initial_table(walls, "heuristic"))
    # An object with no obstacle map at all is enough: the table cannot read one.
    stub = SimpleNamespace(shape=(10, 10), goal=(9, 9), period=1)
    assert np.array_equal(initial_table(stub, "heuristic"), initial_table(walls, "heuristic"))


def test_heuristic_table_is_minus_octile_of_the_resulting_cell() -> None:
    grid = load_map(3, dynamic=True)
    model = build_model(grid)
    table = initial_table(grid, "heuristic")
    assert table.shape == (model.n_states, 8)
    assert np.all(table[-1] == 0.0)  # crash state
    rng = np.random.default_rng(0)
    for state in rng.integers(0, model.n_states - 1, 50):
        row, col = model.cell_of_state[state]
        for a, (dr, dc) in enumerate(HEADINGS):
            cell = (min(max(row + dr, 0), 9), min(max(col + dc, 0), 9))
            assert table[state, a] == -heuristic(cell, grid.goal, 8)
    assert np.all(initial_table(grid, "zero") == 0.0)


def test_heuristic_init_learns_faster_at_a_small_budget() -> None:
    grids = [load_map(m) for m in (1, 2, 3, 4) for _ in range(4)]
    seeds = [s for _ in range(4) for s in range(4)]
    zero = q_learning_batch(grids, seeds, episodes=100, init="zero")
    heur = q_learning_batch(grids, seeds, episodes=100, init="heuristic")
    assert np.mean([r.success for r in heur]) > np.mean([r.success for r in zero])
    assert sum(r.visits for r in heur) < sum(r.visits for r in zero)


def test_long_training_finds_the_policy_iteration_route() -> None:
    result = q_learning(load_map(2), episodes=3000, seed=0, init="heuristic")
    pi = policy_iteration(load_map(2))
    assert result.reached and result.success == 1.0
    assert result.distance == pytest.approx(pi.distance)


def test_greedy_route_matches_dp_greedy_path() -> None:
    model = build_model(load_map(1))
    pi_policy = policy_iteration(model).policy
    assert greedy_route(model, pi_policy, 400) == greedy_path(model, pi_policy, 400)
    for seed in range(4):
        policy = learn(model, seed=seed, config=QLConfig(episodes=300)).q.argmax(axis=1)
        route, reached = greedy_route(model, policy, 400)
        path, ok = greedy_path(model, policy, 400)
        assert reached == ok
        if ok:
            assert route == path


def test_result_fields_and_metrics() -> None:
    r = q_learning(load_map(4), episodes=SHORT, seed=1, init="heuristic")
    assert 0.0 <= r.success <= 1.0
    assert r.curve.shape == (SHORT,) and r.goal_hits.shape == (SHORT,)
    assert r.visits == int(r.visits) > 0
    assert r.path[0] == (0, 0)
    m = r.to_metrics()
    for key in ("success", "distance", "turns", "visits", "episodes", "reached"):
        assert isinstance(m[key], int | float)
    assert len(m["curve"]) == SHORT and isinstance(m["path"], list)
    if not r.reached:
        assert math.isinf(r.distance) and math.isinf(r.turns)


def test_default_budget_is_the_config_episodes() -> None:
    r = q_learning(load_map(2), seed=0, step_cap_factor=1, episodes=None)
    assert r.episodes == DEFAULTS.episodes


def test_choices_name_config_fields_and_the_observation() -> None:
    pytest.importorskip("audit.registry")
    by_name = {c.name: c for c in qlearning.choices()}
    assert set(by_name) == set(QLConfig.__dataclass_fields__) | {"observation"}
    obs = by_name["observation"]
    assert obs.value == "state" and obs.alternatives == ("cell",)
    assert "policy iteration" in obs.reason and "Markov" in obs.reason


def test_registered_solver_passes_the_observation_through() -> None:
    from audit import plugins
    from audit.domains.gridworld.solvers import qlearning as solvers

    info = plugins.get_solver("q_learning")
    assert info.defaults["observation"] == "state"
    params = {"episodes": SHORT, "observation": "cell"}
    single = solvers.run_q_learning(load_map(2), seed=3, **params)
    direct = q_learning(load_map(2), seed=3, episodes=SHORT, observation="cell")
    assert single["visits"] == direct.visits and single["curve"] == direct.curve.tolist()
    (batched,) = solvers.batch_q_learning([load_map(2)], [3], **params)
    assert batched == single
    default = solvers.run_q_learning(load_map(2), seed=3, episodes=SHORT)
    assert default["visits"] == q_learning(load_map(2), seed=3, episodes=SHORT).visits


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"episodes": 0}, "episodes"),
        ({"episodes": 2.5}, "episodes"),
        ({"episodes": True}, "episodes"),
        ({"seed": -1}, "seed"),
        ({"seed": "1"}, "seed"),
        ({"init": "optimistic"}, "init"),
        ({"observation": "heading"}, "observation"),
        ({"slip": 1.5}, "slip"),
        ({"slip": -0.1}, "slip"),
        ({"collision": "sometimes"}, "collision"),
        ({"alpha": 0.0}, "alpha"),
        ({"gamma": 1.5}, "gamma"),
        ({"epsilon_decay": 0}, "epsilon_decay"),
        ({"epsilon_min": 2.0}, "epsilon_min"),
        ({"eval_rollouts": 0}, "eval_rollouts"),
        ({"step_cap_factor": -1}, "step_cap_factor"),
        ({"learning_rate": 0.1}, "hyper"),
    ],
)
def test_bad_inputs_raise_value_error(kwargs: dict, field: str) -> None:
    params = {"episodes": 5, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=rf"'{field}' must .* \(got "):
        q_learning(load_map(1), **params)


def test_batch_rejects_mismatched_seeds_and_workers() -> None:
    with pytest.raises(ValueError, match=r"'seeds' must .* \(got 1 for 2 grids\)"):
        q_learning_batch([load_map(1), load_map(2)], [0], episodes=5)
    with pytest.raises(ValueError, match=r"'workers' must .* \(got 0\)"):
        q_learning_batch([load_map(1)], [0], episodes=5, workers=0)
    with pytest.raises(ValueError, match=r"'grid' must be a GridMap \(got int\)"):
        q_learning_batch([1], [0], episodes=5)
