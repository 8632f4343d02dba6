"""Plain-Python reference implementations: the benchmarks' baselines and the tests' oracles.

Straightforward loops over Python lists, no vectorisation, no compilation. They follow
the product's arithmetic term for term and consume the same random streams, so on the
same model and seed they give bit-for-bit the product's results:

* ``q_learning_reference`` ↔ ``audit.domains.gridworld.qlearning.learn``
* ``evaluate_policy_reference`` ↔ ``audit.domains.gridworld.dp.evaluate_policy``
* ``policy_iteration_reference`` ↔ ``audit.domains.gridworld.dp.policy_iteration``
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from audit.domains.gridworld.model import Model
from audit.domains.gridworld.qlearning import DEFAULTS, QLConfig

__all__ = [
    "QLReference",
    "evaluate_policy_reference",
    "initial_table_reference",
    "observation_reference",
    "policy_iteration_reference",
    "q_learning_reference",
]

_HEADINGS = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)]


class _Uniforms:
    """Hand out a generator's uniforms one by one, drawn in chunks (the same stream)."""

    def __init__(self, rng: np.random.Generator, chunk: int = 4096) -> None:
        self.rng, self.chunk = rng, chunk
        self.buffer: list[float] = []
        self.pos = 0

    def next(self) -> float:
        """Return the stream's next uniform in [0, 1)."""
        if self.pos == len(self.buffer):
            # Generator.random(n) yields the same doubles as n scalar calls, in order.
            self.buffer, self.pos = self.rng.random(self.chunk).tolist(), 0
        value = self.buffer[self.pos]
        self.pos += 1
        return value


@dataclass
class QLReference:
    """What the reference learner returns: table, effort, curve and evaluation."""

    q: list[list[float]]
    visits: int
    curve: list[float]
    goal_hits: list[bool]
    eval_hits: int
    policy: list[int]  # greedy action per observation (a row of q)


def initial_table_reference(shape: tuple[int, int], goal: tuple[int, int], period: int,
                            init: str, observation: str = "state") -> list[list[float]]:
    """Return the initial Q table (O, 8) as lists, by explicit loops over observations."""
    n_rows, n_cols = shape
    per_cell = 9 if observation == "state" else 1  # "cell": one row per (phase, cell)
    table = []
    for index in range(period * n_rows * n_cols * per_cell):
        rest = index // per_cell
        row, col = (rest // n_cols) % n_rows, rest % n_cols
        entries = []
        for dr, dc in _HEADINGS:
            if init == "zero":
                entries.append(0.0)
                continue
            r = min(max(row + dr, 0), n_rows - 1)
            c = min(max(col + dc, 0), n_cols - 1)
            d_row, d_col = abs(r - goal[0]), abs(c - goal[1])
            entries.append(-((math.sqrt(2.0) - 1.0) * min(d_row, d_col) + max(d_row, d_col)))
        table.append(entries)
    table.append([0.0] * 8)  # the crash state
    return table


def observation_reference(model: Model, observation: str = "state") -> list[int]:
    """Return the Q-table row of each model state: itself, or its (phase, cell) index."""
    n = model.n_states
    if observation == "state":
        return list(range(n))
    crash_row = (n - 1) // 9
    return [s // 9 if s < n - 1 else crash_row for s in range(n)]


def _outcome(probs: list[float], u: float) -> int:
    """Return the first outcome whose cumulative probability exceeds u (else the last)."""
    acc = 0.0
    for k in range(len(probs) - 1):
        acc += probs[k]
        if u < acc:
            return k
    return len(probs) - 1


def q_learning_reference(model: Model, *, seed: int, init: str = "zero",
                         config: QLConfig = DEFAULTS,
                         observation: str = "state") -> QLReference:
    """Train and evaluate ε-greedy tabular Q-learning with plain loops (the product's rules).

    The environment steps through model states; the table is read and written at each
    state's observation row (``observation_reference``).
    """
    next_state = model.next_state.tolist()
    prob = model.prob.tolist()
    reward = model.reward.tolist()
    terminal = model.terminal.tolist()
    goal = model.goal.tolist()
    train_seq, eval_seq = np.random.SeedSequence(seed).spawn(2)
    draw = _Uniforms(np.random.default_rng(train_seq))
    grid = model.grid
    q = initial_table_reference(grid.shape, grid.goal, grid.period, init, observation)
    obs = observation_reference(model, observation)
    cap = config.step_cap_factor * grid.shape[0] * grid.shape[1]
    eps = config.epsilon_start
    visits = 0
    curve, goal_hits = [], []
    for _ in range(config.episodes):
        s = model.start_state
        total, hit = 0.0, False
        for _ in range(cap):
            u_explore, u_action, u_outcome = draw.next(), draw.next(), draw.next()
            row = q[obs[s]]
            if u_explore < eps:
                a = int(u_action * 8)
            else:
                best = max(row)
                tied = [b for b in range(8) if row[b] == best]
                a = tied[min(int(u_action * len(tied)), len(tied) - 1)]
            k = _outcome(prob[s][a], u_outcome)
            s2, r = next_state[s][a][k], reward[s][a][k]
            done = terminal[s2]
            visits += 1
            total += r
            target = r if done else r + config.gamma * max(q[obs[s2]])
            row[a] += config.alpha * (target - row[a])
            s = s2
            if done:
                hit = goal[s2]
                break
        curve.append(total)
        goal_hits.append(hit)
        eps = max(config.epsilon_min, eps * config.epsilon_decay)
    policy = [row.index(max(row)) for row in q]
    draw = _Uniforms(np.random.default_rng(eval_seq))
    eval_hits = 0
    for _ in range(config.eval_rollouts):
        s = model.start_state
        for _ in range(cap):
            a = policy[obs[s]]
            s = next_state[s][a][_outcome(prob[s][a], draw.next())]
            if terminal[s]:
                eval_hits += goal[s]
                break
    return QLReference(q, visits, curve, goal_hits, eval_hits, policy)


def evaluate_policy_reference(model: Model, policy: list[int], gamma: float, theta: float,
                              values: list[float] | None = None,
                              max_sweeps: int = 100_000) -> tuple[list[float], int]:
    """Run synchronous policy-evaluation sweeps with loops; return (values, sweeps)."""
    n = model.n_states
    terminal = model.terminal.tolist()
    nxt = [model.next_state[s, policy[s]].tolist() for s in range(n)]
    prob = [model.prob[s, policy[s]].tolist() for s in range(n)]
    rew_rows = [model.reward[s, policy[s]].tolist() for s in range(n)]
    rew = []
    for p_row, r_row in zip(prob, rew_rows, strict=True):
        acc = p_row[0] * r_row[0]
        for p, r in zip(p_row[1:], r_row[1:], strict=True):
            acc += p * r
        rew.append(acc)
    v = [0.0] * n if values is None else [0.0 if t else x for x, t in zip(values, terminal,
                                                                              strict=True)]
    for sweep in range(1, max_sweeps + 1):
        new = [0.0] * n
        delta = 0.0
        for s in range(n):
            if terminal[s]:
                continue
            acc = prob[s][0] * v[nxt[s][0]]
            for k in range(1, len(nxt[s])):
                acc += prob[s][k] * v[nxt[s][k]]
            new[s] = rew[s] + gamma * acc
            delta = max(delta, abs(new[s] - v[s]))
        v = new
        if delta < theta:
            return v, sweep
    return v, max_sweeps


def policy_iteration_reference(model: Model, gamma: float = 0.99, theta: float = 1e-6,
                               max_iterations: int = 1000) -> tuple[list[float], list[int], int]:
    """Run policy iteration with loops (dp's rules); return values, policy, sweeps."""
    n = model.n_states
    terminal = model.terminal.tolist()
    next_state, prob, reward = (a.tolist() for a in (model.next_state, model.prob, model.reward))
    policy = [0] * n
    values = [0.0] * n
    sweeps = 0
    for _ in range(max_iterations):
        values, count = evaluate_policy_reference(model, policy, gamma, theta, values)
        sweeps += count
        cont = [0.0 if t else x for x, t in zip(values, terminal, strict=True)]
        new_policy = []
        for s in range(n):
            q = []
            for a in range(8):
                acc = prob[s][a][0] * (reward[s][a][0] + gamma * cont[next_state[s][a][0]])
                for k in range(1, len(prob[s][a])):
                    acc += prob[s][a][k] * (reward[s][a][k] + gamma * cont[next_state[s][a][k]])
                q.append(acc)
            best = q.index(max(q))
            # keep the old action when it is within 1e-9 of the best (dp._greedy's rule)
            new_policy.append(policy[s] if q[policy[s]] >= q[best] - 1e-9 else best)
        if new_policy == policy:
            return values, policy, sweeps
        policy = new_policy
    return values, policy, sweeps
