"""A Gymnasium environment over the grid-world model, so any Gymnasium agent can be audited."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.model import Model, Rules, build_model

__all__ = ["GridWorldEnv"]


class GridWorldEnv(gym.Env):
    """The grid world as a Gymnasium environment with eight actions.

    The observation is the model's discrete state index (phase, row, col, previous
    heading), so tabular agents can use it directly; ``decode`` recovers its parts. An
    episode terminates at the goal (or on a collision under the terminal reading) and is
    truncated after ``max_steps``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(
        self,
        grid: GridMap | None = None,
        rules: Rules | None = None,
        *,
        max_steps: int | None = None,
        render_mode: str | None = None,
    ) -> None:
        from audit.domains.gridworld.maps import load_map

        self.grid = grid if grid is not None else load_map(1)
        self.model: Model = build_model(self.grid, rules)
        self.max_steps = max_steps or 4 * self.grid.obstacles.size
        self.observation_space = spaces.Discrete(self.model.n_states)
        self.action_space = spaces.Discrete(8)
        self.render_mode = render_mode
        self._cum_prob = np.cumsum(self.model.prob, axis=2)
        self.state = self.model.start_state
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode at the map's start with no previous heading."""
        super().reset(seed=seed)
        self.state = self.model.start_state
        self.steps = 0
        return self.state, {"cell": self.grid.start}

    def step(self, action: int):
        """Apply one commanded heading; slip may fire a neighbouring one instead."""
        action = int(action)
        if not self.action_space.contains(action):
            raise ValueError(f"'action' must be in 0..7 (got {action!r})")
        u = self.np_random.random()
        k = int(np.searchsorted(self._cum_prob[self.state, action], u, side="right"))
        k = min(k, self._cum_prob.shape[2] - 1)
        reward = float(self.model.reward[self.state, action, k])
        self.state = int(self.model.next_state[self.state, action, k])
        self.steps += 1
        terminated = bool(self.model.terminal[self.state])
        truncated = not terminated and self.steps >= self.max_steps
        cell = tuple(int(x) for x in self.model.cell_of_state[self.state])
        info = {"cell": cell, "goal": bool(self.model.goal[self.state])}
        return self.state, reward, terminated, truncated, info

    def decode(self, state: int) -> tuple[int, int, int, int]:
        """Return (phase, row, col, previous heading) of an observation."""
        return self.model.decode(state)

    def render(self) -> str | None:
        """Return the map with the robot marked 'R' (render mode "ansi")."""
        if self.render_mode != "ansi":
            return None
        rows = [list(r) for r in self.grid.to_ascii().splitlines()]
        cell = self.model.cell_of_state[self.state]
        if cell[0] >= 0:
            rows[cell[0]][cell[1]] = "R"
        return "\n".join("".join(r) for r in rows)
