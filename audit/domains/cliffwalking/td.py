"""Tabular Sarsa, Q-learning and Expected Sarsa on the cliff, compiled with Numba.

The learners see the task only through the model arrays of ``model.build_model`` (checked
against Gymnasium's ``CliffWalking-v1`` in the tests). Every random number comes from the
``numpy.random.Generator`` built from the run's seed (``np.random.default_rng(seed)``),
so a run is reproducible from its seed alone, and a plain-Python loop drawing the same
numbers (``tests/test_cliffwalking.py``) reproduces it exactly.

Random-number contract: each action selection draws one uniform ``u``: ``u < epsilon``
explores, and ``u / epsilon`` picks one of the four actions; otherwise
``(u - epsilon) / (1 - epsilon)`` picks one of the tied greedy actions (the first of them
under ``tie_break="first"``). Given the branch, each rescaled value is uniform on [0, 1).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from audit.domains.cliffwalking.config import DECAY_SCHEDULES, DEFAULTS, METHODS, TIE_BREAKS
from audit.domains.cliffwalking.model import CliffMap, build_model, edge_cells, path_cells

__all__ = ["CURVE_POINTS", "TDResult", "epsilon_schedule", "greedy_states", "td_control",
           "td_control_batch"]

#: Most points of the `curve` a run returns (longer runs are averaged in blocks).
CURVE_POINTS = 500


@njit(cache=True)
def _select(q, s, eps, tie_first, rng):  # pragma: no cover - compiled
    """Return an epsilon-greedy action of state s, from one uniform u.

    u < eps explores, and u / eps, uniform on [0, 1) given that, picks one of the four
    actions; otherwise (u - eps) / (1 - eps), uniform given that, picks one of the tied
    greedy actions (or the first of them under tie_break "first").
    """
    u = rng.random()
    n_a = q.shape[1]
    if u < eps:
        return min(int(u / eps * n_a), n_a - 1)
    best = q[s, 0]
    for a in range(1, n_a):
        if q[s, a] > best:
            best = q[s, a]
    ties = 0
    for a in range(n_a):
        if q[s, a] == best:
            ties += 1
    pick = 0 if tie_first or ties == 1 else min(int((u - eps) / (1.0 - eps) * ties), ties - 1)
    for a in range(n_a):
        if q[s, a] == best:
            if pick == 0:
                return a
            pick -= 1
    return n_a - 1


@njit(cache=True)
def _expected(q, s, eps):  # pragma: no cover - compiled
    """Return the value of state s under the epsilon-greedy policy of q.

    The greedy share 1 - eps goes to the tied greedy actions, which all have the maximum
    value, so the expectation is the same under either tie-breaking rule.
    """
    n_a = q.shape[1]
    best = q[s, 0]
    total = 0.0
    for a in range(n_a):
        total += q[s, a]
        if q[s, a] > best:
            best = q[s, a]
    return (1.0 - eps) * best + eps * total / n_a


@njit(cache=True, nogil=True)
def _train(next_state, reward, terminal, start, method, alpha, gamma, eps_by_episode,
           tie_first, max_steps, q, returns, lengths, rng):  # pragma: no cover - compiled
    """Train q in place for len(eps_by_episode) episodes; return the truncated count."""
    truncated = 0
    for k in range(eps_by_episode.size):
        eps = eps_by_episode[k]
        s = start
        a = _select(q, s, eps, tie_first, rng)
        total = 0.0
        steps = 0
        while True:
            s2 = next_state[s, a]
            r = reward[s, a]
            done = terminal[s, a]
            total += r
            steps += 1
            if done:
                q[s, a] += alpha * (r - q[s, a])
                break
            if method == 0:  # Sarsa: the action actually taken next
                a2 = _select(q, s2, eps, tie_first, rng)
                target = r + gamma * q[s2, a2]
            elif method == 1:  # Q-learning: the greedy action's value
                best = q[s2, 0]
                for b in range(1, q.shape[1]):
                    if q[s2, b] > best:
                        best = q[s2, b]
                target = r + gamma * best
            else:  # Expected Sarsa: the epsilon-greedy policy's expectation
                target = r + gamma * _expected(q, s2, eps)
            q[s, a] += alpha * (target - q[s, a])
            if method != 0:
                a2 = _select(q, s2, eps, tie_first, rng)
            s = s2
            a = a2
            if steps >= max_steps:
                truncated += 1
                break
        returns[k] = total
        lengths[k] = steps
    return truncated


def epsilon_schedule(epsilon: float, episodes: int, decay: bool, schedule: str) -> np.ndarray:
    """Return epsilon per episode, shape (episodes,): constant, or decaying to zero."""
    if not decay:
        return np.full(episodes, float(epsilon))
    k = np.arange(episodes, dtype=np.float64)
    if schedule == "linear":  # epsilon at the first episode, 0 at the last
        return epsilon * (1.0 - k / max(episodes - 1, 1))
    if schedule == "inverse":  # GLIE: epsilon / k in episode k = 1, 2, ...
        return epsilon / (k + 1.0)
    raise ValueError(f"'decay_schedule' must be one of {list(DECAY_SCHEDULES)} "
                     f"(got {schedule!r})")


def greedy_states(next_state: np.ndarray, terminal: np.ndarray, start: int,
                  q: np.ndarray) -> tuple[list[int], bool]:
    """Follow the greedy policy (first of tied actions) from start: (states, reached).

    A deterministic policy that has not reached the goal within n_states steps loops.
    """
    states, s = [start], start
    for _ in range(next_state.shape[0]):
        a = int(np.argmax(q[s]))
        states.append(int(next_state[s, a]))
        if terminal[s, a]:
            return states, True
        s = states[-1]
    return states, False


@dataclass(frozen=True, eq=False)
class TDResult:
    """One training run: per-episode returns, the learned table and its greedy path."""

    method: str
    seed: int
    returns: np.ndarray = field(repr=False)  # (episodes,) sum of rewards per episode
    lengths: np.ndarray = field(repr=False)  # (episodes,) steps per episode
    q: np.ndarray = field(repr=False)  # (n_states, 4)
    path: list[list[int]]  # greedy path from the start, [row, col] cells
    greedy_return: float
    reached: bool
    edge: int  # greedy-path cells on the cliff's edge
    truncated: int
    window: int

    def to_metrics(self) -> dict[str, Any]:
        """Return the solver-registry metrics dict."""
        w = min(self.window, self.returns.size)
        return {
            "greedy_return": self.greedy_return,
            "greedy_steps": len(self.path) - 1,
            "reached": float(self.reached),
            "edge_cells": self.edge,
            "safe_route": float(self.reached and self.edge == 0),
            "mean_return": float(self.returns.mean()),
            "late_return": float(self.returns[-w:].mean()),
            "steps": int(self.lengths.sum()),
            "truncated": self.truncated,
            "path": self.path,
            "curve": _blocks(self.returns).tolist(),
        }


def _blocks(returns: np.ndarray) -> np.ndarray:
    """Return the returns averaged in equal blocks so at most CURVE_POINTS remain."""
    size = math.ceil(returns.size / CURVE_POINTS)
    if size == 1:
        return returns.copy()
    n = returns.size // size * size
    return returns[:n].reshape(-1, size).mean(axis=1)


def _check(params: dict[str, Any]) -> None:
    """Raise a one-line ValueError for a parameter outside its declared range."""
    if params["method"] not in METHODS:
        raise ValueError(f"'method' must be one of {list(METHODS)} (got {params['method']!r})")
    if params["tie_break"] not in TIE_BREAKS:
        raise ValueError(f"'tie_break' must be one of {list(TIE_BREAKS)} "
                         f"(got {params['tie_break']!r})")
    if not 0.0 < params["alpha"] <= 1.0:
        raise ValueError(f"'alpha' must be in (0, 1] (got {params['alpha']!r})")
    for name in ("epsilon", "gamma"):
        if not 0.0 <= params[name] <= 1.0:
            raise ValueError(f"'{name}' must be in [0, 1] (got {params[name]!r})")
    for name in ("episodes", "window", "max_steps"):
        if isinstance(params[name], bool) or int(params[name]) != params[name] \
                or params[name] < 1:
            raise ValueError(f"'{name}' must be a positive integer (got {params[name]!r})")


def td_control(grid: CliffMap, *, method: str, seed: int, **params: Any) -> TDResult:
    """Train one learner (`method` of METHODS) from `seed` and return its run."""
    return td_control_batch(grid, [seed], method=method, **params)[0]


def td_control_batch(grid: CliffMap, seeds: Sequence[int], *, method: str,
                     **params: Any) -> list[TDResult]:
    """Train one learner per seed on one grid (model built once); equal to td_control each."""
    p = {**DEFAULTS, **params, "method": method}
    _check(p)
    model = build_model(grid)
    episodes = int(p["episodes"])
    eps = epsilon_schedule(float(p["epsilon"]), episodes, bool(p["epsilon_decay"]),
                           str(p["decay_schedule"]))
    code = METHODS.index(method)
    start, goal = model.start, grid.index(grid.goal)

    def one(seed: int) -> TDResult:
        rng = np.random.default_rng(seed)
        q = np.full((grid.n_states, 4), float(p["q_init"]))
        q[goal] = 0.0  # Q(terminal, ·) = 0, as the book's boxes require
        returns = np.empty(episodes)
        lengths = np.empty(episodes, dtype=np.int64)
        truncated = _train(model.next_state, model.reward, model.terminal, start, code,
                           float(p["alpha"]), float(p["gamma"]), eps,
                           p["tie_break"] == "first", int(p["max_steps"]), q, returns,
                           lengths, rng)
        states, reached = greedy_states(model.next_state, model.terminal, start, q)
        greedy_return = float(sum(model.reward[s, int(np.argmax(q[s]))] for s in states[:-1]))
        cells = path_cells(grid, states)
        return TDResult(method, int(seed), returns, lengths, q, cells, greedy_return,
                        reached, edge_cells(grid, cells), int(truncated), int(p["window"]))

    seeds = [int(s) for s in seeds]
    threads = min(len(seeds), os.cpu_count() or 1)
    if threads < 2:
        return [one(s) for s in seeds]
    # The compiled loop releases the GIL (nogil): a batch of seeds trains on every core,
    # so one long group (Sarsa at alpha 1 over 100 000 episodes) does not hold a worker
    # while the others idle. Each seed has its own generator: results do not depend on it.
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=threads) as pool:
        return list(pool.map(one, seeds))
