"""Model-based solvers: policy iteration and value iteration over the full transition arrays."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from audit.domains.gridworld.maps import Cell, GridMap
from audit.domains.gridworld.metrics import path_distance, path_turns, route
from audit.domains.gridworld.model import Model, Rules, build_model

__all__ = [
    "DEFAULT_THETA",
    "DPResult",
    "evaluate_policy",
    "greedy_path",
    "policy_iteration",
    "q_values",
    "value_iteration",
]

# Unpublished: the policy-evaluation stopping threshold (max |ΔV| over states). 1e-6 is the
# customary "small θ" of textbook policy iteration; it is one of the declared unstated
# choices (solvers.CHOICES), with 1e-3 and 1e-9 as its alternatives.
DEFAULT_THETA = 1e-6
MAX_SWEEPS = 100_000


@dataclass(frozen=True)
class DPResult:
    """A dynamic-programming result: values, policy, greedy path and effort."""

    path: list[Cell]
    distance: float
    turns: float
    success: bool
    sweeps: int
    iterations: int
    wall_time: float
    values: np.ndarray = field(repr=False)
    policy: np.ndarray = field(repr=False)

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return {
            "distance": self.distance,
            "turns": self.turns,
            "success": float(self.success),
            "sweeps": self.sweeps,
            "iterations": self.iterations,
            "path": route(self.path),
        }


def q_values(model: Model, values: np.ndarray, gamma: float) -> np.ndarray:
    """Return Q(s, a) of shape (S, 8) for state values ``values`` of shape (S,)."""
    cont = np.where(model.terminal, 0.0, values)  # terminal states are worth nothing after
    backed = model.reward + gamma * cont[model.next_state]  # (S, 8, K)
    return (model.prob * backed).sum(axis=2)


def evaluate_policy(
    model: Model,
    policy: np.ndarray,
    gamma: float,
    theta: float,
    values: np.ndarray | None = None,
    max_sweeps: int = MAX_SWEEPS,
) -> tuple[np.ndarray, int]:
    """Iterate synchronous policy-evaluation sweeps until max |ΔV| < theta.

    ``policy`` has shape (S,) (an action per state); returns the values (S,) and the number
    of sweeps. Synchronous (Jacobi) sweeps keep each one a handful of vectorised array
    operations; terminal states stay at 0.
    """
    states = np.arange(model.n_states)
    nxt = model.next_state[states, policy]  # (S, K)
    rew = (model.prob[states, policy] * model.reward[states, policy]).sum(axis=1)  # (S,)
    prob = model.prob[states, policy]  # (S, K)
    live = ~model.terminal
    v = np.zeros(model.n_states) if values is None else values.copy()
    v[~live] = 0.0
    # Thousands of sweeps of a few microseconds each: compiled, the loop costs ~1 ms where
    # NumPy's per-call overhead cost ~50 ms; the arithmetic is the same, term for term.
    sweeps = _sweeps(nxt, prob, rew, live, v, float(gamma), float(theta), int(max_sweeps))
    return v, sweeps


@njit(cache=True)
def _sweeps(nxt, prob, rew, live, v, gamma, theta, max_sweeps):  # pragma: no cover - compiled
    """Run Jacobi sweeps on ``v`` (S,) in place until max |ΔV| < theta; return the count.

    Bit for bit the NumPy expression ``where(live, rew + gamma * (prob * v[nxt]).sum(1), 0)``:
    the K terms are summed left to right, as NumPy's reduction over a short axis does.
    Terminal states stay 0, so only live states are swept, from compacted copies of their
    rows (contiguous, 4x faster than indexing the full arrays); two buffers swap roles.
    """
    states = np.flatnonzero(live)
    n_live, n_out = states.size, nxt.shape[1]
    nxt_l, prob_l, rew_l = nxt[states], prob[states], rew[states]  # (n, K), (n, K), (n,)
    cur = v.copy()
    new = v.copy()  # terminal entries are 0 in both and never written
    for sweep in range(1, max_sweeps + 1):
        delta = 0.0
        for i in range(n_live):
            acc = prob_l[i, 0] * cur[nxt_l[i, 0]]
            for k in range(1, n_out):
                acc += prob_l[i, k] * cur[nxt_l[i, k]]
            value = rew_l[i] + gamma * acc
            s = states[i]
            diff = abs(value - cur[s])
            delta = diff if diff > delta else delta
            new[s] = value
        cur, new = new, cur
        if delta < theta:
            v[:] = cur
            return sweep
    v[:] = cur
    return max_sweeps


def _greedy(q: np.ndarray, old: np.ndarray | None = None, tol: float = 1e-9) -> np.ndarray:
    """Return argmax actions, keeping the old action where it is within ``tol`` of the best."""
    best = q.argmax(axis=1)
    if old is None:
        return best
    rows = np.arange(q.shape[0])
    keep = q[rows, old] >= q[rows, best] - tol  # avoids flip-flopping between equal actions
    return np.where(keep, old, best)


def greedy_path(
    model: Model, policy: np.ndarray, max_steps: int | None = None
) -> tuple[list[Cell], bool]:
    """Follow ``policy`` from the start with the commanded heading always executing."""
    n_rows, n_cols = model.grid.shape
    max_steps = max_steps or 4 * n_rows * n_cols * model.grid.period
    state = model.start_state
    path = [model.grid.start]
    for _ in range(max_steps):
        if model.goal[state]:
            return path, True
        if model.terminal[state]:
            return path, False
        nxt = int(model.next_state[state, policy[state], 0])
        if nxt == model.crash_state:
            return path, False
        cell = tuple(int(x) for x in model.cell_of_state[nxt])
        if cell != path[-1]:
            path.append(cell)
        state = nxt
    return path, bool(model.goal[state])


def _finish(model: Model, values, policy, sweeps, iterations, started, turn_definition) -> DPResult:
    path, success = greedy_path(model, policy)
    return DPResult(
        path=path,
        distance=path_distance(path) if success else float("inf"),
        turns=path_turns(path, turn_definition) if success else float("inf"),
        success=success,
        sweeps=sweeps,
        iterations=iterations,
        wall_time=time.perf_counter() - started,
        values=values,
        policy=policy,
    )


def policy_iteration(
    grid: GridMap | Model,
    gamma: float = 0.99,
    *,
    theta: float = DEFAULT_THETA,
    rules: Rules | None = None,
    turn_definition: str = "change",
    max_iterations: int = 1000,
) -> DPResult:
    """Solve the map by policy iteration (Sutton & Barto §4.3), counting evaluation sweeps.

    The initial policy is action 0 (east) everywhere; each evaluation starts from the
    previous values, as in the textbook algorithm, so ``sweeps`` sums over iterations.
    """
    started = time.perf_counter()
    model = grid if isinstance(grid, Model) else build_model(grid, rules)
    policy = np.zeros(model.n_states, dtype=np.int64)
    values = np.zeros(model.n_states)
    sweeps = 0
    for iteration in range(1, max_iterations + 1):
        values, n = evaluate_policy(model, policy, gamma, theta, values)
        sweeps += n
        new_policy = _greedy(q_values(model, values, gamma), policy)
        if np.array_equal(new_policy, policy):
            return _finish(model, values, policy, sweeps, iteration, started, turn_definition)
        policy = new_policy
    return _finish(model, values, policy, sweeps, max_iterations, started, turn_definition)


def value_iteration(
    grid: GridMap | Model,
    gamma: float = 0.99,
    *,
    theta: float = 1e-10,
    rules: Rules | None = None,
    turn_definition: str = "change",
    max_sweeps: int = MAX_SWEEPS,
) -> DPResult:
    """Solve the map by value iteration; the cross-check of policy iteration."""
    started = time.perf_counter()
    model = grid if isinstance(grid, Model) else build_model(grid, rules)
    values = np.zeros(model.n_states)
    sweeps = 0
    while sweeps < max_sweeps:
        sweeps += 1
        new = np.where(model.terminal, 0.0, q_values(model, values, gamma).max(axis=1))
        delta = np.abs(new - values).max()
        values = new
        if delta < theta:
            break
    policy = _greedy(q_values(model, values, gamma))
    return _finish(model, values, policy, sweeps, sweeps, started, turn_definition)
