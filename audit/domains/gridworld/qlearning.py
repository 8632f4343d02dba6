"""Tabular Q-learning over the policy-iteration MDP, used as a simulator ([Re] paper §7.2–§8).

The learner sees the model only through ``_step`` (state, action, uniform -> next state,
reward, done): it never reads the obstacle map. What it observes of the model state is an
unstated choice (``observation``): the whole state, as policy iteration's (the default), or
the (phase, cell) only, with the previous heading hidden (``observation_index``).

The training and evaluation loops are compiled with numba and draw every random number
from a ``numpy.random.Generator`` passed in, so a plain-Python loop consuming the same
generator (``benchmarks/reference.py``) gives bit-for-bit the same table, curve and
evaluation.

Random-number contract (the reference implements the same one):

* ``SeedSequence(seed).spawn(2)`` gives the training and the evaluation stream.
* Each training step draws exactly three uniforms, in this order: explore?, which action
  (a random action when exploring, else which of the tied greedy actions), which outcome.
* Each evaluation step draws exactly one uniform: which outcome.
* An outcome ``k`` is the first with ``u < prob[s, a, 0] + ... + prob[s, a, k]`` (the last
  one if rounding leaves ``u`` above the sum).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numba import njit

from audit.domains.gridworld.maps import Cell, GridMap
from audit.domains.gridworld.metrics import learner_metrics, path_distance, path_turns
from audit.domains.gridworld.model import HEADINGS, N_HEADINGS, Model, Rules, build_model

# Re-exported: the configuration and choices are plain data, kept where Numba is not needed.
from audit.domains.gridworld.qlconfig import (
    DEFAULTS,
    INITS,
    OBSERVATIONS,
    QLConfig,
    _check_positive_int,
    _check_range,
    choices,
)

__all__ = [
    "DEFAULTS",
    "INITS",
    "OBSERVATIONS",
    "QLConfig",
    "QLResult",
    "choices",
    "episode_cap",
    "greedy_route",
    "initial_table",
    "learn",
    "observation_index",
    "q_learning",
    "q_learning_batch",
]

SQRT2 = math.sqrt(2.0)


# ---- validation -------------------------------------------------------------------------


def _positive_int(name: str, value: Any) -> int:
    """Return ``value`` as an int, or raise unless it is an integer >= 1."""
    _check_positive_int(name, value)
    return int(value)


def _check_seed(seed: Any) -> int:
    """Return ``seed`` as an int, or raise unless it is a non-negative integer."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"'seed' must be a non-negative integer (got {seed!r})")
    return int(seed)




@dataclass(frozen=True, eq=False)
class QLResult:
    """A Q-learning run: evaluation success, greedy path, effort and learning curve."""

    success: float  # fraction of greedy rollouts under the training slip reaching the goal
    distance: float  # noiseless greedy path length (inf if it does not reach the goal)
    turns: float  # noiseless greedy path turns (inf if it does not reach the goal)
    path: list[Cell]
    reached: bool  # the noiseless greedy path reaches the goal
    visits: int  # environment steps during training
    episodes: int
    seed: int
    curve: np.ndarray = field(repr=False)  # (episodes,) undiscounted return per episode
    goal_hits: np.ndarray = field(repr=False)  # (episodes,) bool: the episode reached the goal
    q: np.ndarray = field(repr=False)  # (O, 8) learned table, one row per observation
    observation: str = "state"  # what the table is indexed by (OBSERVATIONS)

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return learner_metrics(self, episodes=self.episodes,
                               train_success=float(self.goal_hits.mean()))


def _config(episodes: Any, hyper: dict[str, Any]) -> QLConfig:
    """Return the defaults overridden by ``hyper`` (and ``episodes`` unless None)."""
    names = {f.name for f in fields(QLConfig)}
    unknown = sorted(set(hyper) - names)
    if unknown:
        raise ValueError(
            f"'hyper' must name QLConfig fields {sorted(names)} (got {unknown[0]!r})"
        )
    if episodes is not None:
        hyper = {**hyper, "episodes": episodes}
    return replace(DEFAULTS, **hyper)


# ---- pure helpers -----------------------------------------------------------------------


def episode_cap(shape: tuple[int, int], config: QLConfig = DEFAULTS) -> int:
    """Return the episode step cap: ``step_cap_factor`` × rows × cols."""
    return int(config.step_cap_factor * shape[0] * shape[1])


def _check_observation(observation: Any) -> str:
    """Return ``observation``, or raise unless it is one of OBSERVATIONS."""
    if observation not in OBSERVATIONS:
        raise ValueError(f"'observation' must be one of {OBSERVATIONS} (got {observation!r})")
    return observation


def _per_cell(observation: str) -> int:
    """Return how many model states per (phase, cell) one observation row covers."""
    return N_HEADINGS if observation == "state" else 1


def observation_index(shape: tuple[int, int], period: int, observation: str) -> np.ndarray:
    """Return ``obs`` (S,) int64: the Q-table row the learner reads in each model state.

    ``"state"``: the state itself (O = S). ``"cell"``: ``(phase * rows + row) * cols + col``,
    the previous heading dropped (O = period × rows × cols + 1); the crash state keeps a row
    of its own, the last. The model still carries the heading and charges the turn penalty.
    """
    _check_observation(observation)
    n_rows, n_cols = shape
    n_states = period * n_rows * n_cols * N_HEADINGS + 1
    index = np.arange(n_states, dtype=np.int64)
    if observation == "state":
        return index
    # The state index is ((phase * rows + row) * cols + col) * 9 + heading (model.Model).
    index //= N_HEADINGS
    index[-1] = period * n_rows * n_cols
    return index


def initial_table(grid: Any, init: str, observation: str = "state") -> np.ndarray:
    """Return the initial Q table, shape (O, 8), using only the grid's shape, goal and period.

    ``"heuristic"``: ``Q[o, a]`` is minus the octile distance from the cell heading ``a``
    leads to from observation ``o``'s cell (clipped to the grid, obstacles ignored) to the
    goal; the crash state's row is 0. Only ``grid.shape``, ``grid.goal`` and ``grid.period``
    are read, so the learner stays model-free. O is the number of observations
    (``observation_index``): S for ``"state"``, period × rows × cols + 1 for ``"cell"``.
    """
    if init not in INITS:
        raise ValueError(f"'init' must be one of {INITS} (got {init!r})")
    per_cell = _per_cell(_check_observation(observation))
    n_rows, n_cols = grid.shape
    n_obs = grid.period * n_rows * n_cols * per_cell + 1
    q = np.zeros((n_obs, 8))
    if init == "zero":
        return q
    # A row index is ((phase * rows + row) * cols + col) * per_cell (+ heading for "state").
    rest = np.arange(n_obs - 1) // per_cell
    row, col = (rest // n_cols) % n_rows, rest % n_cols
    to_row = np.clip(row[:, None] + HEADINGS[None, :, 0], 0, n_rows - 1)  # (S-1, 8)
    to_col = np.clip(col[:, None] + HEADINGS[None, :, 1], 0, n_cols - 1)
    d_row, d_col = np.abs(to_row - grid.goal[0]), np.abs(to_col - grid.goal[1])
    # Same arithmetic as astar.heuristic, so the table equals it cell for cell.
    octile = (SQRT2 - 1.0) * np.minimum(d_row, d_col) + np.maximum(d_row, d_col)
    q[:-1] = -octile
    return q


# ---- compiled kernels -------------------------------------------------------------------


@njit(cache=True)
def _outcome(prob: np.ndarray, s: int, a: int, u: float) -> int:
    """Return the outcome index k of action a in state s for the uniform u."""
    n_out = prob.shape[2]
    acc = 0.0
    for k in range(n_out - 1):
        acc += prob[s, a, k]
        if u < acc:
            return k
    return n_out - 1


@njit(cache=True)
def _step(next_state, prob, reward, terminal, s, a, u):  # pragma: no cover - compiled
    """Sample one transition: return (next state, reward, done)."""
    k = _outcome(prob, s, a, u)
    s2 = next_state[s, a, k]
    return s2, reward[s, a, k], terminal[s2]


@njit(cache=True, nogil=True)
def _train(next_state, prob, reward, terminal, goal, start, obs, q, episodes, cap, alpha,
           gamma, eps_start, eps_decay, eps_min, rng, curve, goal_hits):  # pragma: no cover
    """Run ε-greedy Q-learning in place on ``q`` (O, 8); return the environment steps.

    The environment moves between model states; the learner reads and writes the row
    ``obs[s]`` (S,) of the state it is in. ``curve`` (episodes,) receives each episode's
    undiscounted return and ``goal_hits`` (episodes,) whether it reached the goal.
    """
    n_actions = q.shape[1]
    visits = 0
    eps = eps_start
    for episode in range(episodes):
        s = start
        total = 0.0
        hit = False
        for _ in range(cap):
            u_explore = rng.random()
            u_action = rng.random()
            u_outcome = rng.random()
            o = obs[s]
            if u_explore < eps:
                a = int(u_action * n_actions)
            else:
                # Greedy with ties broken uniformly: a fixed first-index rule would bias a
                # zero table towards heading 0 for the whole early phase. The maximum, the
                # first index holding it and the tie count are selects, not branches: which
                # action leads is data a branch predictor cannot learn (the same action and
                # count as the branching loop; a step 1.25x faster, measured).
                best = q[o, 0]
                for b in range(1, n_actions):
                    v = q[o, b]
                    best = v if v > best else best
                a = n_actions
                n_ties = 0
                for b in range(n_actions - 1, -1, -1):
                    tie = q[o, b] == best
                    n_ties += tie
                    a = b if tie else a
                if n_ties > 1:
                    pick = min(int(u_action * n_ties), n_ties - 1)
                    for b in range(n_actions):
                        if q[o, b] == best:
                            if pick == 0:
                                a = b
                                break
                            pick -= 1
            s2, r, done = _step(next_state, prob, reward, terminal, s, a, u_outcome)
            visits += 1
            total += r
            if done:
                target = r
            else:
                o2 = obs[s2]
                nxt = q[o2, 0]
                for b in range(1, n_actions):
                    v = q[o2, b]
                    nxt = v if v > nxt else nxt
                target = r + gamma * nxt
            q[o, a] += alpha * (target - q[o, a])
            s = s2
            if done:
                hit = goal[s2]
                break
        curve[episode] = total
        goal_hits[episode] = hit
        eps = max(eps_min, eps * eps_decay)
    return visits


@njit(cache=True, nogil=True)
def _greedy_states(next_state, terminal, start, policy, cap):  # pragma: no cover - compiled
    """Return the states (n,) the policy visits from ``start`` with no slip.

    Stops at a terminal state, after ``cap`` steps, or on revisiting a state: the commanded
    outcome is deterministic, so a revisit is a cycle that can never reach the goal.
    """
    seen = np.zeros(next_state.shape[0], dtype=np.bool_)
    out = np.empty(cap + 1, dtype=np.int64)
    s = start
    out[0] = s
    n = 1
    seen[s] = True
    for _ in range(cap):
        if terminal[s]:
            break
        s = next_state[s, policy[s], 0]
        out[n] = s
        n += 1
        if seen[s]:
            break
        seen[s] = True
    return out[:n]


def greedy_route(model: Model, policy: np.ndarray, max_steps: int) -> tuple[list[Cell], bool]:
    """Return (cells driven, reached goal) following ``policy`` (S,) with no slip.

    The compiled equivalent of ``dp.greedy_path`` (same path, same verdict), which stops
    early on a cycle instead of walking it until ``max_steps``.
    """
    states = _greedy_states(model.next_state, model.terminal, model.start_state, policy,
                            max_steps)
    cells = model.cell_of_state[states]  # (n, 2); the crash state maps to (-1, -1)
    last = int(states[-1])
    if last == model.crash_state:
        cells = cells[:-1]
    keep = np.ones(len(cells), dtype=bool)
    keep[1:] = np.any(cells[1:] != cells[:-1], axis=1)  # a collision leaves the cell
    path = [(int(r), int(c)) for r, c in cells[keep]]
    return path, bool(model.goal[last])


@njit(cache=True, nogil=True)
def _evaluate(next_state, prob, reward, terminal, goal, start, policy, cap, rollouts,
              rng):  # pragma: no cover - compiled
    """Return how many of ``rollouts`` greedy rollouts of ``policy`` (S,) reach the goal."""
    successes = 0
    for _ in range(rollouts):
        s = start
        for _ in range(cap):
            s, _, done = _step(next_state, prob, reward, terminal, s, policy[s], rng.random())
            if done:
                if goal[s]:
                    successes += 1
                break
    return successes


# ---- public API -------------------------------------------------------------------------


def learn(
    model: Model,
    *,
    seed: int,
    init: str = "zero",
    config: QLConfig = DEFAULTS,
    turn_definition: str = "change",
    observation: str = "state",
) -> QLResult:
    """Train on a built model (the simulator) and evaluate the greedy policy.

    ``observation`` is what the Q table is indexed by: the model state (``"state"``) or
    the (phase, cell) alone (``"cell"``); training, heuristic initialisation and the greedy
    policy all go through the same ``observation_index``.
    """
    seed = _check_seed(seed)
    train_seq, eval_seq = np.random.SeedSequence(seed).spawn(2)
    q = initial_table(model.grid, init, observation)
    obs = observation_index(model.grid.shape, model.grid.period, observation)
    cap = episode_cap(model.grid.shape, config)
    curve = np.zeros(config.episodes)
    goal_hits = np.zeros(config.episodes, dtype=np.bool_)
    arrays = (model.next_state, model.prob, model.reward, model.terminal, model.goal,
              model.start_state)
    visits = _train(
        *arrays, obs, q, int(config.episodes), cap, float(config.alpha), float(config.gamma),
        float(config.epsilon_start), float(config.epsilon_decay), float(config.epsilon_min),
        np.random.default_rng(train_seq), curve, goal_hits,
    )
    # Evaluation acts greedily with first-index ties: a fixed, deterministic policy, read
    # through the same observation in every model state.
    policy = q.argmax(axis=1)[obs]
    hits = _evaluate(*arrays, policy, cap, int(config.eval_rollouts),
                     np.random.default_rng(eval_seq))
    path, reached = greedy_route(model, policy, cap)
    q.setflags(write=False)
    return QLResult(
        success=hits / config.eval_rollouts,
        distance=path_distance(path) if reached else math.inf,
        turns=path_turns(path, turn_definition) if reached else math.inf,
        path=path,
        reached=bool(reached),
        visits=int(visits),
        episodes=int(config.episodes),
        seed=seed,
        curve=curve,
        goal_hits=goal_hits,
        q=q,
        observation=observation,
    )


def _rules(slip: Any, collision: Any, rules: Rules | None) -> Rules:
    """Return ``rules`` (default Rules()) with slip and collision set, validated."""
    _check_range("slip", slip, 0.0, 1.0)
    return replace(rules or Rules(), slip=float(slip), collision=collision)


def q_learning(
    grid: GridMap,
    *,
    episodes: int | None = None,
    seed: int,
    init: str = "zero",
    slip: float = 0.0,
    collision: str = "recoverable",
    rules: Rules | None = None,
    turn_definition: str = "change",
    observation: str = "state",
    **hyper: Any,
) -> QLResult:
    """Learn the map by tabular Q-learning with the policy-iteration state and reward.

    ``episodes=None`` uses the default budget (``QLConfig.episodes``); ``hyper`` overrides
    other ``QLConfig`` fields. ``rules`` sets the remaining reward constants (slip and
    collision come from the keywords). ``observation`` is what the learner's table is
    indexed by: ``"state"`` (policy iteration's state, the default) or ``"cell"`` (the
    previous heading hidden; the environment still charges the turn penalty). The result
    is a pure function of the arguments.
    """
    return q_learning_batch([grid], [seed], episodes=episodes, init=init, slip=slip,
                            collision=collision, rules=rules, turn_definition=turn_definition,
                            observation=observation, **hyper)[0]


def q_learning_batch(
    grids: Sequence[GridMap],
    seeds: Sequence[int],
    *,
    episodes: int | None = None,
    init: str = "zero",
    slip: float = 0.0,
    collision: str = "recoverable",
    rules: Rules | None = None,
    turn_definition: str = "change",
    observation: str = "state",
    workers: int = 1,
    **hyper: Any,
) -> list[QLResult]:
    """Run q_learning on each (grid, seed) pair, building each distinct map's model once.

    Equals ``[q_learning(g, seed=s, ...) for g, s in zip(grids, seeds)]`` exactly: every
    pair runs the same compiled kernels on its own generators; only model building is shared.
    ``workers > 1`` runs pairs on that many threads (the kernels release the GIL); the
    results do not depend on it. Leave it at 1 inside process pools.
    """
    grids, seeds = list(grids), list(seeds)
    if len(grids) != len(seeds):
        raise ValueError(
            f"'seeds' must have one seed per grid (got {len(seeds)} for {len(grids)} grids)"
        )
    if init not in INITS:
        raise ValueError(f"'init' must be one of {INITS} (got {init!r})")
    _check_observation(observation)
    config = _config(episodes, hyper)
    the_rules = _rules(slip, collision, rules)
    for seed in seeds:
        _check_seed(seed)
    workers = _positive_int("workers", workers)
    models: dict[str, Model] = {}
    pairs = []
    for grid, seed in zip(grids, seeds, strict=True):
        if not isinstance(grid, GridMap):
            raise ValueError(f"'grid' must be a GridMap (got {type(grid).__name__})")
        key = grid.digest()
        if key not in models:
            models[key] = build_model(grid, the_rules)
        pairs.append((models[key], seed))

    def run(pair: tuple[Model, int]) -> QLResult:
        return learn(pair[0], seed=pair[1], init=init, config=config,
                     turn_definition=turn_definition, observation=observation)

    if workers == 1 or len(pairs) < 2:
        return [run(p) for p in pairs]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run, pairs))
