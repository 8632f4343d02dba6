"""The cliff-walking plugin: dynamics equal Gymnasium's, learners equal a plain-Python
reference stepping ``gymnasium.make("CliffWalking-v1")``, registration by entry point only.
"""

from __future__ import annotations

import json
import re
from importlib.metadata import entry_points
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from audit import plugins
from audit.domains.cliffwalking import config
from audit.domains.cliffwalking.model import CliffMap, build_model, load_map
from audit.domains.cliffwalking.td import epsilon_schedule, td_control, td_control_batch

ROOT = Path(__file__).resolve().parents[1]
ENV_ID = "CliffWalking-v1"
METHODS = config.METHODS


def _gym_env() -> gym.Env:
    """Return Gymnasium's cliff, not slippery, as the book's."""
    return gym.make(ENV_ID, is_slippery=False)


# ------------------------------------------------------------------------------ dynamics


def test_env_id_is_the_installed_gymnasiums() -> None:
    assert ENV_ID in gym.registry


def test_model_equals_gymnasium_P_for_every_state_and_action() -> None:
    env = _gym_env()
    P = env.unwrapped.P
    model = build_model(CliffMap())
    assert len(P) == model.next_state.shape[0] == 48
    for s in range(48):
        assert sorted(P[s]) == [0, 1, 2, 3]
        for a in range(4):
            ((prob, s2, r, done),) = P[s][a]  # deterministic: exactly one outcome
            assert prob == 1.0
            assert (model.next_state[s, a], model.reward[s, a], model.terminal[s, a]) == (
                int(s2), float(r), bool(done)), (s, a)
    assert model.start == int(env.reset(seed=0)[0]) == 36


def _reference(method: str, seed: int, episodes: int, alpha: float = 0.5,
               epsilon: float = 0.1, tie_first: bool = False) -> tuple[list[float], np.ndarray]:
    """Train in plain Python, stepping gymnasium.make's env, with td's random contract."""
    env = _gym_env()
    rng = np.random.default_rng(seed)
    q = np.zeros((48, 4))

    def select(s: int) -> int:
        u = rng.random()
        if u < epsilon:
            return min(int(u / epsilon * 4), 3)
        ties = np.flatnonzero(q[s] == q[s].max())
        pick = 0 if tie_first or ties.size == 1 else min(
            int((u - epsilon) / (1 - epsilon) * ties.size), ties.size - 1)
        return int(ties[pick])

    returns = []
    for _ in range(episodes):
        s, _ = env.reset(seed=seed)
        a = select(s)
        total = 0.0
        while True:
            s2, r, terminated, truncated, _ = env.step(a)
            total += r
            assert not truncated
            if terminated:
                q[s, a] += alpha * (r - q[s, a])
                break
            if method == "sarsa":
                a2 = select(s2)
                target = r + q[s2, a2]
            elif method == "q_learning":
                target = r + q[s2].max()
            else:
                target = r + (1 - epsilon) * q[s2].max() + epsilon * q[s2].mean()
            q[s, a] += alpha * (target - q[s, a])
            if method != "sarsa":
                a2 = select(s2)
            s, a = s2, a2
        returns.append(total)
    return returns, q


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("tie_break", config.TIE_BREAKS)
def test_fast_path_equals_a_seeded_gymnasium_episode_loop(method: str, tie_break: str) -> None:
    ref_returns, ref_q = _reference(method, seed=7, episodes=30,
                                    tie_first=tie_break == "first")
    run = td_control(CliffMap(), method=method, seed=7, episodes=30, tie_break=tie_break)
    np.testing.assert_array_equal(run.returns, ref_returns)
    np.testing.assert_allclose(run.q, ref_q, rtol=0, atol=1e-9)


def test_batch_equals_single_runs_and_seeds_reproduce() -> None:
    grid = CliffMap()
    batch = td_control_batch(grid, [0, 1, 2], method="sarsa", episodes=50)
    for seed, run in zip([0, 1, 2], batch, strict=True):
        one = td_control(grid, method="sarsa", seed=seed, episodes=50)
        assert one.to_metrics() == run.to_metrics()
    assert batch[0].to_metrics() != batch[1].to_metrics()


def test_qlearning_learns_the_edge_route_and_expected_sarsa_a_safe_one() -> None:
    ql = td_control(CliffMap(), method="q_learning", seed=0).to_metrics()
    assert (ql["greedy_return"], ql["greedy_steps"], ql["edge_cells"]) == (-13.0, 13, 10)
    es = td_control(CliffMap(), method="expected_sarsa", seed=0).to_metrics()
    assert es["reached"] == 1.0 and es["edge_cells"] == 0 and es["greedy_steps"] > 13


@settings(max_examples=25, deadline=None)
@given(eps=st.floats(0.0, 1.0), episodes=st.integers(1, 300),
       schedule=st.sampled_from(config.DECAY_SCHEDULES))
def test_decay_schedules_fall_from_epsilon_and_never_go_negative(
        eps: float, episodes: int, schedule: str) -> None:
    e = epsilon_schedule(eps, episodes, True, schedule)
    assert e.shape == (episodes,) and e[0] == pytest.approx(eps)
    assert np.all(e >= 0) and np.all(np.diff(e) <= 1e-15)
    if schedule == "linear" and episodes > 1:
        assert e[-1] == pytest.approx(0.0)
    np.testing.assert_array_equal(epsilon_schedule(eps, episodes, False, schedule), eps)


@pytest.mark.parametrize(("params", "field"), [
    ({"alpha": 0.0}, "alpha"), ({"alpha": 1.5}, "alpha"), ({"epsilon": -0.1}, "epsilon"),
    ({"gamma": 2.0}, "gamma"), ({"episodes": 0}, "episodes"), ({"window": 2.5}, "window"),
    ({"tie_break": "last"}, "tie_break"), ({"epsilon_decay": True, "decay_schedule": "x"},
                                           "decay_schedule"),
])
def test_bad_parameters_are_one_line_errors(params: dict, field: str) -> None:
    with pytest.raises(ValueError, match=rf"^'{field}' must be "):
        td_control(CliffMap(), method="sarsa", seed=0, episodes=params.pop("episodes", 5),
                   **params)


@pytest.mark.parametrize("spec", ["Cliff", 1, {"ascii": "S.G"}, None])
def test_unknown_instances_are_refused(spec: object) -> None:
    with pytest.raises(ValueError, match=r"^'map' must be one of \['cliff'\]"):
        load_map(spec)


# ------------------------------------------------------------------------------ plugin


def test_registered_through_the_entry_point_only() -> None:
    eps = {ep.name: ep.value for ep in entry_points(group=plugins.ENTRY_POINT_GROUP)}
    assert eps.get("cliffwalking") == "audit.domains.cliffwalking.plugin"
    assert plugins.load().get_plugin("cliffwalking") is not None
    assert plugins.get_domain("cliffwalking").default_seeds == config.RUNS
    for name in ("cliff_sarsa", "cliff_q_learning", "cliff_expected_sarsa"):
        info = plugins.get_solver(name)
        assert info.domain == "cliffwalking" and info.batch is not None
        assert {p.name for p in info.params} == set(config.DEFAULTS)
        assert all(p.description for p in info.params)
    assert {"cliff_curves", "cliff_paths"} <= set(plugins.figures())
    names = {c.name for c in plugins.get_domain("cliffwalking").choices()}
    assert {"q_init", "tie_break", "window", "decay_schedule", "runs",
            "curve.smoothing", "alpha"} <= names


def test_the_core_never_names_the_domain() -> None:
    core = [p for p in (ROOT / "audit").rglob("*") if p.is_file()
            and "domains" not in p.relative_to(ROOT / "audit").parts
            and p.suffix in (".py", ".j2", ".toml", ".md")]
    pattern = re.compile(r"cliff|sutton|barto", re.I)
    assert core and not [str(p) for p in core if pattern.search(p.read_text())]


# ------------------------------------------------------------------------------ claims


def _claims() -> list[dict]:
    out = []
    for path in sorted((ROOT / "claims" / "sutton-barto").glob("*.yaml")):
        doc = yaml.safe_load(path.read_text())
        out.extend(doc if isinstance(doc, list) else [doc])
    return out


def test_claims_quote_the_book_and_use_the_fixed_numbers_of_runs() -> None:
    claims = _claims()
    assert len(claims) >= 5
    for c in claims:
        assert c["id"].startswith("sb-") and "sutton-barto" in c["tags"]
        assert c["source"]["location"] and c["statement"].strip()
        episodes = {(cond.get("params") or {}).get("episodes", config.DEFAULTS["episodes"])
                    for cond in c["conditions"].values()}
        decays = {(cond.get("params") or {}).get("epsilon_decay", False)
                  for cond in c["conditions"].values()}
        if episodes == {100_000}:
            assert c["seeds"] == config.ASYMPTOTIC_RUNS, c["id"]
        else:
            assert c["seeds"] == config.RUNS, c["id"]
        if decays == {True}:
            assert episodes == {config.DECAY_EPISODES}, c["id"]
        for cond in c["conditions"].values():
            assert cond["maps"] == ["cliff"]


def test_figures_draw_each_condition_from_its_runs() -> None:
    from audit.domains.cliffwalking.figures import curves_figure, paths_figure
    from audit.drawing import FigureError
    from audit.figures import FigureCondition, FigureInput, FigureInstance, FigureResult, FigureRun

    def condition(name: str, solver: str, method: str, label: str) -> FigureCondition:
        runs = []
        for seed in range(3):
            m = td_control(CliffMap(), method=method, seed=seed, episodes=60).to_metrics()
            runs.append(FigureRun(f"{solver}{seed}", seed, None, 0.01,
                                  {"greedy_return": m["greedy_return"]},
                                  {"curve": json.dumps(m["curve"]),
                                   "path": json.dumps(m["path"])}))
        return FigureCondition("x", name, label, solver, False,
                               {**config.DEFAULTS, "episodes": 60},
                               (FigureInstance("cliff", "cliff", "d", CliffMap(), tuple(runs)),))

    result = FigureResult("all", None, None, None, None, None, None, None, (), {})
    # No part need read a condition: each is drawn from the runs the plan gave it, in the
    # claim's order.
    conds = (condition("q", "cliff_q_learning", "q_learning", "Q-learning"),
             condition("s", "cliff_sarsa", "sarsa", "Sarsa"))
    figure = FigureInput("x", "cliff_paths", {}, conds, result)
    for fn in (curves_figure, paths_figure):
        fig = fn(figure)
        labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert labels[0].startswith("Q-learning") and labels[1].startswith("Sarsa")
    empty = FigureInput("x", "cliff_curves", {}, (), result)
    with pytest.raises(FigureError, match="no runs"):
        curves_figure(empty)


def test_plugin_batch_equals_one_run_at_a_time() -> None:
    from audit.domains.cliffwalking import solvers

    grids, seeds = [CliffMap()] * 4, [3, 0, 3, 9]
    batch = solvers.batch_expected_sarsa(grids, seeds, episodes=40, alpha=0.9)
    assert batch == [solvers.run_expected_sarsa(g, seed=s, episodes=40, alpha=0.9)
                     for g, s in zip(grids, seeds, strict=True)]
    assert batch[0] == batch[2]
