from __future__ import annotations

import warnings

import pytest
from gymnasium.utils.env_checker import check_env

from audit.domains.gridworld.env import GridWorldEnv
from audit.domains.gridworld.maps import load_map
from audit.domains.gridworld.model import Rules


@pytest.mark.parametrize("rules", [Rules(), Rules(slip=0.2), Rules(collision="terminal")])
def test_passes_gymnasiums_checker(rules):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(GridWorldEnv(load_map(1), rules, render_mode="ansi"), skip_render_check=False)


def test_follows_astar_path_to_the_goal():
    from audit.domains.gridworld.astar import astar
    from audit.domains.gridworld.metrics import heading_indices

    grid = load_map(2)
    env = GridWorldEnv(grid)
    env.reset(seed=0)
    path = astar(grid, 8).path
    total = 0.0
    for heading in heading_indices(path):
        _, reward, terminated, truncated, info = env.step(int(heading))
        total += reward
    assert terminated and info["goal"] and not truncated
    assert total < 0


def test_seeded_slip_is_reproducible():
    def rollout(seed):
        env = GridWorldEnv(load_map(1), Rules(slip=0.4))
        env.reset(seed=seed)
        return [env.step(0)[0] for _ in range(20)]

    assert rollout(1) == rollout(1)


def test_rejects_bad_action():
    env = GridWorldEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"'action' must be in 0\.\.7"):
        env.step(9)


def test_truncates_after_max_steps():
    env = GridWorldEnv(load_map(1), max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        *_, truncated, _ = env.step(6)  # north into the wall, recoverable
    assert truncated
