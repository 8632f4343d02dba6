"""A deep Q-network on the grid world, in plain NumPy: the original study's second method.

The published configuration ([Re] paper §4) is 1000 episodes, Adam with learning rate
1e-3, ε decaying from 1.0 to 0.01 by ×0.995 per episode, a target network copied every 10
steps, a replay memory of 10 000 transitions, two fully connected hidden layers of 64 units
and discount 0.99. Everything else is unpublished and fixed once in `DQNConfig`, each value
with its reason (docs/dqn.md). The environment is the tabular `Model` used as a simulator:
the agent only ever sees sampled (s, a) -> (s', r, done), never the obstacle map.
"""

from __future__ import annotations

import itertools
import math
import numbers
import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
from numba import njit

from audit.domains.gridworld.dp import greedy_path
from audit.domains.gridworld.maps import Cell, GridMap
from audit.domains.gridworld.metrics import (
    TURN_DEFINITIONS,
    learner_metrics,
    path_distance,
    path_turns,
)
from audit.domains.gridworld.model import N_HEADINGS, Model, Rules, build_model

__all__ = [
    "ENCODINGS",
    "LOSSES",
    "DQNConfig",
    "DQNResult",
    "adam_step",
    "backward",
    "dqn",
    "encode_states",
    "forward",
    "greedy_policy",
    "init_params",
    "layer_sizes",
    "loss_and_grad",
    "network_policy",
    "rollout_success",
    "sparse_rows",
    "unpack",
]

from audit.domains.gridworld.dqnconfig import (
    ENCODINGS,
    INITS,
    LOSSES,
    N_ACTIONS,
    DQNConfig,
)

# ----------------------------------------------------------------------------- state encoding


def encode_states(model: Model, encoding: str = "onehot") -> np.ndarray:
    """Return the (S, n_in) float64 network input of every state index.

    ``"onehot"``: one-hot cell (rows*cols), one-hot previous heading (9, the last meaning
    "no move yet"), one-hot phase (period) only on a dynamic map. ``"coords"``: row and col
    scaled to [0, 1] in place of the cell one-hot. The absorbing crash state is all zeros;
    it is terminal, so its value never enters a target.
    """
    if encoding not in ENCODINGS:
        raise ValueError(f"'encoding' must be one of {ENCODINGS} (got {encoding!r})")
    n_rows, n_cols = model.grid.shape
    period = model.grid.period
    idx = np.arange(model.n_states - 1)
    heading = idx % N_HEADINGS
    rest = idx // N_HEADINGS
    col = rest % n_cols
    row = (rest // n_cols) % n_rows
    phase = rest // (n_cols * n_rows)
    n = len(idx)
    if encoding == "onehot":
        where = np.zeros((n, n_rows * n_cols))
        where[idx, row * n_cols + col] = 1.0
    else:
        # max(.., 1) keeps a one-row or one-column grid finite
        where = np.column_stack([row / max(n_rows - 1, 1), col / max(n_cols - 1, 1)])
    blocks = [where, np.eye(N_HEADINGS)[heading]]
    if period > 1:
        blocks.append(np.eye(period)[phase])
    feats = np.hstack(blocks)
    return np.vstack([feats, np.zeros((1, feats.shape[1]))])


# ----------------------------------------------------------------------------- the network


def layer_sizes(n_in: int, hidden: int = 64) -> tuple[int, int, int, int]:
    """Return the widths (n_in, hidden, hidden, 8) of the two-hidden-layer Q-network."""
    return (n_in, hidden, hidden, N_ACTIONS)


def _n_params(sizes: tuple[int, ...]) -> int:
    """Return the number of weights and biases of a dense network of these widths."""
    return sum(a * b + b for a, b in itertools.pairwise(sizes))


def unpack(theta: np.ndarray, sizes: tuple[int, ...]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Return [(W (n_i, n_o), b (n_o,)), ...] as views into the flat parameter vector.

    One flat vector lets Adam and the target copy touch every parameter in one operation.
    """
    layers, at = [], 0
    for n_i, n_o in itertools.pairwise(sizes):
        w = theta[at : at + n_i * n_o].reshape(n_i, n_o)
        at += n_i * n_o
        b = theta[at : at + n_o]
        at += n_o
        layers.append((w, b))
    return layers


def init_params(sizes: tuple[int, ...], rng: np.random.Generator, init: str = "he") -> np.ndarray:
    """Draw a flat parameter vector (n_params,): ReLU layers He or Glorot, output Glorot."""
    if init not in INITS:
        raise ValueError(f"'init' must be one of {INITS} (got {init!r})")
    theta = np.zeros(_n_params(sizes))
    layers = unpack(theta, sizes)
    for i, (w, _) in enumerate(layers):
        n_i, n_o = w.shape
        if init == "he" and i < len(layers) - 1:
            w[...] = rng.normal(0.0, math.sqrt(2.0 / n_i), size=w.shape)
        else:
            limit = math.sqrt(6.0 / (n_i + n_o))
            w[...] = rng.uniform(-limit, limit, size=w.shape)
    return theta


def forward(
    layers: list[tuple[np.ndarray, np.ndarray]], x: np.ndarray
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Return Q (B, 8) for inputs x (B, n_in), and the activations [x, h1, h2] for backward."""
    acts = [x]
    h = x
    for w, b in layers[:-1]:
        h = h @ w
        h += b
        np.maximum(h, 0.0, out=h)
        acts.append(h)
    w, b = layers[-1]
    q = h @ w
    q += b
    return q, acts


def backward(
    layers: list[tuple[np.ndarray, np.ndarray]],
    acts: list[np.ndarray],
    dq: np.ndarray,
    grads: list[tuple[np.ndarray, np.ndarray]],
) -> None:
    """Write dL/dW, dL/db into ``grads`` (views of a flat vector) given dL/dQ (B, 8)."""
    delta = dq
    for i in range(len(layers) - 1, -1, -1):
        gw, gb = grads[i]
        np.matmul(acts[i].T, delta, out=gw)
        np.sum(delta, axis=0, out=gb)
        if i:
            delta = delta @ layers[i][0].T
            delta *= acts[i] > 0.0  # ReLU: the gradient passes where the unit was active


def loss_and_grad(
    q_sa: np.ndarray, target: np.ndarray, loss: str, delta: float
) -> tuple[float, np.ndarray]:
    """Return the mean loss over the batch and its gradient (B,) with respect to q_sa (B,)."""
    td = q_sa - target
    n = td.shape[0]
    if loss == "mse":
        return float(0.5 * (td @ td) / n), td / n
    mag = np.abs(td)
    quad = np.minimum(mag, delta)
    value = float((0.5 * quad * quad + delta * (mag - quad)).sum() / n)
    return value, np.clip(td, -delta, delta) / n


def adam_step(
    theta: np.ndarray,
    grad: np.ndarray,
    m: np.ndarray,
    v: np.ndarray,
    t: int,
    lr: float,
    beta1: float = 0.9,
    beta2: float = 0.999,
    eps: float = 1e-8,
) -> None:
    """Apply Adam step ``t`` (1-based) in place to theta, m and v, all of shape (n_params,).

    Kingma & Ba, Algorithm 1, with the bias corrections folded into the step size as in
    their §2 (and PyTorch): theta -= lr * sqrt(1-b2^t)/(1-b1^t) * m / (sqrt(v) + eps').
    Here eps' = eps * sqrt(1-b2^t) so the update equals m_hat / (sqrt(v_hat) + eps) exactly.
    """
    m *= beta1
    m += (1.0 - beta1) * grad
    v *= beta2
    v += (1.0 - beta2) * (grad * grad)
    c2 = math.sqrt(1.0 - beta2**t)
    step = lr * c2 / (1.0 - beta1**t)
    theta -= step * m / (np.sqrt(v) + eps * c2)


# ----------------------------------------------------------------------------- evaluation


def greedy_policy(theta: np.ndarray, sizes: tuple[int, ...], feats: np.ndarray) -> np.ndarray:
    """Return the greedy action (S,) of every state under the network, one batched pass."""
    q, _ = forward(unpack(theta, sizes), feats)
    return q.argmax(axis=1)


def rollout_success(
    model: Model, policy: np.ndarray, n: int, max_steps: int, rng: np.random.Generator
) -> float:
    """Return the fraction of ``n`` rollouts of ``policy`` (S,) reaching the goal, under slip.

    All rollouts advance together, one vectorised step at a time; finished ones stay put.
    """
    state = np.full(n, model.start_state, dtype=np.int64)
    cum = np.cumsum(model.prob, axis=2)  # (S, 8, K)
    for _ in range(max_steps):
        live = ~model.terminal[state]
        if not live.any():
            break
        s, a = state[live], policy[state[live]]
        k = (rng.random(s.shape[0])[:, None] >= cum[s, a, :-1]).sum(axis=1)
        state[live] = model.next_state[s, a, k]
    return float(model.goal[state].mean())


# ----------------------------------------------------------------------------- results


@dataclass(frozen=True)
class DQNResult:
    """A DQN run: the greedy policy's success and path, the training effort and curve."""

    success: float  # fraction of greedy rollouts under the training slip reaching the goal
    distance: float  # Euclidean length of the noiseless greedy path (inf if it fails)
    turns: float  # turns of the noiseless greedy path (inf if it fails)
    path: list[Cell]
    reached: bool  # the noiseless greedy path reaches the goal
    visits: int  # environment steps taken during training
    updates: int  # gradient steps
    episodes: int
    curve: np.ndarray = field(repr=False)  # (episodes,) undiscounted return of each episode
    wall_time: float = 0.0  # s; the only field that is not a pure function of the seed
    params: np.ndarray = field(default=None, repr=False)  # (n_params,) the trained network

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return learner_metrics(
            self, updates=self.updates, episodes=self.episodes,
            final_return=float(self.curve[-1]) if len(self.curve) else float("nan"),
            wall_time=self.wall_time)


# ----------------------------------------------------------------------------- training


def _check_args(grid: Any, seed: Any, episodes: Any, turn_definition: Any) -> None:
    """Raise ValueError for arguments outside their domain, in the project's message form."""
    if not isinstance(grid, GridMap):
        raise ValueError(f"'grid' must be a GridMap (got {type(grid).__name__})")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"'seed' must be a non-negative integer (got {seed!r})")
    if isinstance(episodes, bool) or not isinstance(episodes, numbers.Integral) or episodes < 1:
        raise ValueError(f"'episodes' must be an integer >= 1 (got {episodes!r})")
    if turn_definition not in TURN_DEFINITIONS:
        raise ValueError(
            f"'turn_definition' must be one of {TURN_DEFINITIONS} (got {turn_definition!r})"
        )


def _split_hyper(hyper: dict[str, Any]) -> tuple[Rules, DQNConfig]:
    """Split keyword hyperparameters into reward/dynamics Rules and the DQNConfig."""
    rules, rest = Rules.from_params(hyper)
    names = {f.name for f in fields(DQNConfig)}
    unknown = sorted(set(rest) - names)
    if unknown:
        raise ValueError(
            f"'hyper' must name Rules or DQNConfig fields (got unknown {', '.join(unknown)})"
        )
    return rules, replace(DQNConfig(), **rest)


def sparse_rows(feats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (idx, val), each (S, n_active): each row's non-zero columns and their values.

    Rows with fewer non-zeros are padded with (0, 0.0), which contribute nothing. With the
    one-hot encoding a state has 2-3 active inputs, so the first layer is a sum of 2-3 rows
    of W1 rather than a (B, n_in) x (n_in, 64) product.
    """
    nonzero = feats != 0.0
    n_active = max(int(nonzero.sum(axis=1).max(initial=0)), 1)
    order = np.argsort(~nonzero, axis=1, kind="stable")[:, :n_active]  # non-zeros first
    val = np.take_along_axis(feats, order, axis=1)
    idx = np.where(val != 0.0, order, 0)
    return np.ascontiguousarray(idx, dtype=np.int64), np.ascontiguousarray(val)


# The training loop runs in compiled kernels, in the network's dtype (`DQNConfig.dtype`,
# float32 by default). Measured on map 1 (docs/dqn.md, benchmarks/README.md): the same loop
# over the NumPy functions above took ~360 µs per environment step, almost all of it call
# overhead; the float64 kernels before issue 19 took ~90 µs, most of it the four (64, 64) x
# (64, 64) BLAS products of each update. In float32 those products are ~2.5x faster (twice
# the SIMD lanes; now the kernels' own loops, below, not BLAS), and a bootstrap value
# max_a Q_target(s', a) is computed once per state per target period instead of once per
# sampled transition. The NumPy functions above stay as the float64 reference the kernels
# must match (tests/test_dqn.py).


@njit(cache=True, error_model="numpy")
def _views(theta, sizes):  # pragma: no cover - compiled
    n0, n1, n2, n3 = sizes[0], sizes[1], sizes[2], sizes[3]
    o = 0
    w1 = theta[o : o + n0 * n1].reshape((n0, n1))
    o += n0 * n1
    b1 = theta[o : o + n1]
    o += n1
    w2 = theta[o : o + n1 * n2].reshape((n1, n2))
    o += n1 * n2
    b2 = theta[o : o + n2]
    o += n2
    w3 = theta[o : o + n2 * n3].reshape((n2, n3))
    o += n2 * n3
    b3 = theta[o : o + n3]
    return w1, b1, w2, b2, w3, b3


@njit(cache=True, error_model="numpy")
def _hidden_k(theta, sizes, fidx, fval, states):  # pragma: no cover - compiled
    w1, b1, w2, b2, _, _ = _views(theta, sizes)
    n, n1 = states.shape[0], sizes[1]
    h1 = np.empty((n, n1), theta.dtype)
    # explicit loops: a row slice expression here would allocate a temporary per row
    for i in range(n):
        s = states[i]
        for c in range(n1):
            h1[i, c] = b1[c]
        for j in range(fidx.shape[1]):
            x = fval[s, j]
            if x != 0.0:
                f = fidx[s, j]
                for c in range(n1):
                    h1[i, c] += x * w1[f, c]
        for c in range(n1):
            if h1[i, c] < 0.0:  # (a comparison, not max(., 0.0): no float64 promotion)
                h1[i, c] = 0.0
    h2 = np.empty((n, sizes[2]), theta.dtype)
    _matmul_k(h1, w2, h2)
    for i in range(n):
        for c in range(h2.shape[1]):
            h2[i, c] += b2[c]
            if h2[i, c] < 0.0:
                h2[i, c] = 0.0
    return h1, h2


@njit(cache=True, error_model="numpy")
def _forward_k(theta, sizes, fidx, fval, states):  # pragma: no cover - compiled
    h1, h2 = _hidden_k(theta, sizes, fidx, fval, states)
    _, _, _, _, w3, b3 = _views(theta, sizes)
    q = np.empty((states.shape[0], sizes[3]), theta.dtype)
    _matmul_k(h2, w3, q)
    for i in range(q.shape[0]):
        for c in range(q.shape[1]):
            q[i, c] += b3[c]
    return q, h1, h2


# Explicit loops rather than slice assignments, array expressions and axis reductions: in
# numba 0.68 one `out[:, :] = x` alone costs ~4 s of cold compile (measured); a loop, 0.2 s.
@njit(cache=True, error_model="numpy")
def _colsum_k(a, out):  # pragma: no cover - compiled
    out.fill(0.0)
    for i in range(a.shape[0]):
        for c in range(a.shape[1]):
            out[c] += a[i, c]


@njit(cache=True, error_model="numpy")
def _transpose_k(a):  # pragma: no cover - compiled
    out = np.empty((a.shape[1], a.shape[0]), a.dtype)
    for i in range(a.shape[0]):
        for c in range(a.shape[1]):
            out[c, i] = a[i, c]
    return out


# The products are loops, not `@`: numba's `@` calls BLAS, whose kernel (chosen for the
# CPU it runs on) fixes the order of each sum, so the same seed trained a different
# network on another machine (measured: map 2, seed 1 took 24 076 steps with OpenBLAS's
# Haswell kernel and 24 279 with its Sandy Bridge one, and the library's DQN routes moved).
# Here the order is the code's: the terms of each entry in blocks of 8 consecutive k, each
# block a balanced tree of sums, the blocks (then any remainder) added in order. Without
# fastmath LLVM neither reorders nor fuses the operations, so a run is the same on every
# machine. The blocks keep the (64, 64) products at BLAS's speed (10.5 µs against sgemm's
# 11.0 µs measured; one term at a time, 22-25 µs: each add waited on the previous store).
@njit(cache=True, error_model="numpy")
def _block8(x0, x1, x2, x3, x4, x5, x6, x7, y0, y1, y2, y3, y4, y5, y6, y7
            ):  # pragma: no cover - compiled
    return (((x0 * y0 + x1 * y1) + (x2 * y2 + x3 * y3))
            + ((x4 * y4 + x5 * y5) + (x6 * y6 + x7 * y7)))


@njit(cache=True, error_model="numpy")
def _matmul_rows_k(a, b, out):  # pragma: no cover - compiled
    # out = a @ b: out[i, j] sums a[i, k] * b[k, j] over k in the order above; the loop
    # over j vectorises, so it is fast when b is wide
    n_k, n_j = a.shape[1], b.shape[1]
    k8 = n_k - n_k % 8
    for i in range(a.shape[0]):
        for j in range(n_j):
            out[i, j] = 0.0
        for k in range(0, k8, 8):
            x0, x1, x2, x3 = a[i, k], a[i, k + 1], a[i, k + 2], a[i, k + 3]
            x4, x5, x6, x7 = a[i, k + 4], a[i, k + 5], a[i, k + 6], a[i, k + 7]
            for j in range(n_j):
                out[i, j] += _block8(x0, x1, x2, x3, x4, x5, x6, x7, b[k, j], b[k + 1, j],
                                     b[k + 2, j], b[k + 3, j], b[k + 4, j], b[k + 5, j],
                                     b[k + 6, j], b[k + 7, j])
        for k in range(k8, n_k):
            x = a[i, k]
            for j in range(n_j):
                out[i, j] += x * b[k, j]


@njit(cache=True, error_model="numpy")
def _matmul_k(a, b, out):  # pragma: no cover - compiled
    # out = a @ b. A narrow b (the output layer's 8 actions) leaves the j loop too short to
    # vectorise (15.7 µs for (64, 64) x (64, 8), sgemm 3.8 µs), so many rows against a
    # narrow b go through the transposes, (b.T @ a.T).T: each entry is the same sum of the
    # same products in the same order (x * y == y * x exactly), so the result is identical.
    if b.shape[1] < 16 and a.shape[0] >= 16:
        out_t = np.empty((b.shape[1], a.shape[0]), a.dtype)
        _matmul_rows_k(_transpose_k(b), _transpose_k(a), out_t)
        for i in range(a.shape[0]):
            for j in range(b.shape[1]):
                out[i, j] = out_t[j, i]
    else:
        _matmul_rows_k(a, b, out)


@njit(cache=True, error_model="numpy")
def _entry_k(a, i, b, j):  # pragma: no cover - compiled
    # (a @ b)[i, j] alone, summed exactly as `_matmul_k` sums it
    n_k = a.shape[1]
    k8 = n_k - n_k % 8
    acc = a[i, 0] - a[i, 0]  # zero in the arrays' dtype
    for k in range(0, k8, 8):
        acc += _block8(a[i, k], a[i, k + 1], a[i, k + 2], a[i, k + 3], a[i, k + 4],
                       a[i, k + 5], a[i, k + 6], a[i, k + 7], b[k, j], b[k + 1, j],
                       b[k + 2, j], b[k + 3, j], b[k + 4, j], b[k + 5, j], b[k + 6, j],
                       b[k + 7, j])
    for k in range(k8, n_k):
        acc += a[i, k] * b[k, j]
    return acc


@njit(cache=True, error_model="numpy")
def _relu_back_k(delta, h):  # pragma: no cover - compiled
    for i in range(delta.shape[0]):
        for c in range(delta.shape[1]):
            if h[i, c] <= 0.0:
                delta[i, c] = 0.0


@njit(cache=True, error_model="numpy")
def _update_k(theta, target, grad, m, v, t, sizes, fidx, fval, s_b, a_b, r_b, s2_b, c_b,
              hp, huber, tmax, tstamp, version):  # pragma: no cover - compiled
    # hp = [lr, beta1, beta2, adam_eps, huber delta, clip, gamma, tiny] (float64). tmax (S,)
    # holds max_a Q_target(s, a) of each state whose tstamp equals the target's version:
    # the target is fixed between copies, so one evaluation per state and period suffices.
    n = s_b.shape[0]
    sc = np.empty(10, theta.dtype)  # scalars in the network's dtype (numba would promote
    beta1, beta2 = hp[1], hp[2]  # a float32 x float64 product to float64)
    c2 = np.sqrt(1.0 - beta2**t)
    sc[0], sc[1], sc[2] = hp[4], n, hp[0] * c2 / (1.0 - beta1**t)
    sc[3], sc[4], sc[5], sc[6], sc[7] = beta1, beta2, 1.0 - beta1, 1.0 - beta2, hp[3] * c2
    sc[9] = hp[7]  # the dtype's smallest normal number
    miss = np.empty(n, np.int64)
    n_miss = 0
    for i in range(n):
        s2 = s2_b[i]
        if c_b[i] != 0.0 and tstamp[s2] != version:  # a terminal s' needs no value
            tstamp[s2] = version
            miss[n_miss] = s2
            n_miss += 1
    if n_miss:
        q_next, _, _ = _forward_k(target, sizes, fidx, fval, miss[:n_miss])
        for i in range(n_miss):
            best = q_next[i, 0]
            for k in range(1, q_next.shape[1]):
                best = max(best, q_next[i, k])
            tmax[miss[i]] = best
    h1, h2 = _hidden_k(theta, sizes, fidx, fval, s_b)
    _, _, w2, _, w3, b3 = _views(theta, sizes)
    # The loss reads Q(s, a) of the taken action only: that one output of each row, summed
    # exactly as `_forward_k` sums it (an eighth of the output layer's work).
    qa = np.empty(n, theta.dtype)
    for i in range(n):
        qa[i] = _entry_k(h2, i, w3, a_b[i]) + b3[a_b[i]]
    delta, inv = sc[0], sc[1]
    # dL/dQ has one non-zero per row (the taken action): keep it as a vector
    dq = np.empty(n, theta.dtype)
    for i in range(n):
        y = r_b[i]
        if c_b[i] != 0.0:
            y = y + c_b[i] * tmax[s2_b[i]]
        td = qa[i] - y
        if huber:
            td = min(max(td, -delta), delta)
        dq[i] = td / inv
    g1, gb1, g2, gb2, g3, gb3 = _views(grad, sizes)
    g3.fill(0.0)
    gb3.fill(0.0)
    d2 = np.empty_like(h2)
    for i in range(n):
        a, g = a_b[i], dq[i]
        gb3[a] += g
        for c in range(h2.shape[1]):
            g3[c, a] += h2[i, c] * g
            d2[i, c] = g * w3[c, a]
            if not h2[i, c] > 0.0:
                d2[i, c] = 0.0
    _matmul_rows_k(_transpose_k(h1), d2, g2)  # h1.T @ d2, summed over the batch in order
    _colsum_k(d2, gb2)
    d1 = np.empty_like(h1)
    _matmul_k(d2, _transpose_k(w2), d1)
    _relu_back_k(d1, h1)
    _colsum_k(d1, gb1)
    g1.fill(0.0)
    for i in range(n):
        s = s_b[i]
        for j in range(fidx.shape[1]):
            x = fval[s, j]
            if x != 0.0:
                f = fidx[s, j]
                for c in range(g1.shape[1]):
                    g1[f, c] += x * d1[i, c]
    clip = hp[5]
    if clip > 0.0:
        total = 0.0  # the norm in float64, whatever the network's dtype
        for p in range(grad.shape[0]):
            total += float(grad[p]) * float(grad[p])
        norm = np.sqrt(total)
        if norm > clip:
            sc[8] = clip / norm
            for p in range(grad.shape[0]):
                grad[p] *= sc[8]
    _adam_k(theta, grad, m, v, sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[9])


# No NaN/inf/signed-zero assumptions let LLVM vectorise sqrt and division (4x faster,
# measured); they do not reassociate, so finite results equal `adam_step`'s to rounding.
# A first moment whose gradient stays zero (a cell no longer in the replay memory) decays
# by beta1 per update into the subnormal range after ~800 updates in float32, and every
# subnormal operation costs a microcode assist (measured: an update slowed from 53 to
# over 100 µs). It is flushed to zero below the smallest normal number `tiny`: a
# subnormal m would move a weight by under 1e-33, below the resolution of any weight
# larger than 1e-26 in magnitude.
@njit(cache=True, error_model="numpy", fastmath={"nnan", "ninf", "nsz"})
def _adam_k(theta, grad, m, v, step, beta1, beta2, one_b1, one_b2, eps_hat,
            tiny):  # pragma: no cover - compiled
    for p in range(theta.shape[0]):
        g = grad[p]
        mp = beta1 * m[p] + one_b1 * g
        mp = mp if abs(mp) >= tiny else tiny - tiny  # (zero in the array's dtype)
        vp = beta2 * v[p] + one_b2 * (g * g)
        m[p], v[p] = mp, vp
        theta[p] -= step * mp / (np.sqrt(vp) + eps_hat)


@njit(cache=True, error_model="numpy")
def _greedy_k(theta, sizes, fidx, fval, s):  # pragma: no cover - compiled
    states = np.empty(1, dtype=np.int64)
    states[0] = s
    q, _, _ = _forward_k(theta, sizes, fidx, fval, states)
    return np.argmax(q[0])


@njit(cache=True, error_model="numpy")
def _run_k(theta, target, grad, m, v, sizes, fidx, fval, next_state, reward, cum, terminal,
           mem_s, mem_a, mem_r, mem_s2, mem_c, uni, pos, ctr, fl, hp, ip, tmax,
           tstamp):  # pragma: no cover - compiled
    # ctr = [state, step in episode, env steps, updates, filled, target version]
    # fl = [epsilon, return]; ip = [batch, learning_starts, train_every, target_update,
    # max_steps, huber]
    batch, starts, every, t_upd, cap_steps, huber = ip[0], ip[1], ip[2], ip[3], ip[4], ip[5]
    cap = mem_s.shape[0]
    need = 3 + batch
    n_cut = cum.shape[2]
    b_s, b_a, b_s2 = np.empty(batch, np.int64), np.empty(batch, np.int64), np.empty(batch, np.int64)
    b_r, b_c = mem_r[:batch].copy(), mem_c[:batch].copy()  # the minibatch, in the net's dtype
    while True:
        if pos + need > uni.shape[0]:
            return pos, False
        s = ctr[0]
        u_eps, u_act, u_slip = uni[pos], uni[pos + 1], uni[pos + 2]
        # floor(u * 8) of a 53-bit uniform is exactly uniform over the 8 actions
        a = int(u_act * 8.0) if u_eps < fl[0] else _greedy_k(theta, sizes, fidx, fval, s)
        k = 0
        for j in range(n_cut):
            if u_slip >= cum[s, a, j]:
                k += 1
        s2 = next_state[s, a, k]
        r = reward[s, a, k]
        done = terminal[s2]
        slot = ctr[2] % cap
        mem_s[slot], mem_a[slot], mem_r[slot], mem_s2[slot] = s, a, r, s2
        mem_c[slot] = 0.0 if done else hp[6]
        ctr[2] += 1
        ctr[4] = min(ctr[4] + 1, cap)
        fl[1] += r  # the return in float64 from the model's rewards, whatever the dtype
        if ctr[4] >= max(starts, batch) and ctr[2] % every == 0:
            for i in range(batch):
                j = int(uni[pos + 3 + i] * ctr[4])
                b_s[i], b_a[i], b_r[i], b_s2[i], b_c[i] = (
                    mem_s[j], mem_a[j], mem_r[j], mem_s2[j], mem_c[j])
            ctr[3] += 1
            _update_k(theta, target, grad, m, v, ctr[3], sizes, fidx, fval, b_s, b_a, b_r,
                      b_s2, b_c, hp, huber, tmax, tstamp, ctr[5])
        if ctr[2] % t_upd == 0:
            for p in range(theta.shape[0]):
                target[p] = theta[p]
            ctr[5] += 1  # every cached bootstrap value is now stale
        pos += need  # a fixed draw count per step keeps the stream aligned whatever happens
        ctr[0] = s2
        ctr[1] += 1
        if done or ctr[1] >= cap_steps:
            return pos, True


def network_policy(theta: np.ndarray, sizes: tuple[int, ...], fidx: np.ndarray,
                   fval: np.ndarray) -> np.ndarray:
    """Return the greedy action (S,) of every state, computed by the kernel the agent acts with."""
    states = np.arange(fidx.shape[0], dtype=np.int64)
    q, _, _ = _forward_k(theta, np.array(sizes, dtype=np.int64), fidx, fval, states)
    return q.argmax(axis=1)


def dqn(
    grid: GridMap,
    *,
    seed: int,
    episodes: int = 1000,
    slip: float = 0.0,
    collision: str = "recoverable",
    turn_definition: str = "change",
    **hyper: Any,
) -> DQNResult:
    """Train a DQN on ``grid`` with the published configuration and evaluate its greedy policy.

    ``hyper`` may override any `DQNConfig` field or `Rules` field (reward constants, corner
    rule). One `np.random.Generator` seeded by ``seed`` drives everything: the weight init,
    then blocks of uniforms of which every environment step takes 3 + batch_size (the ε
    draw, the exploratory action, the slip outcome, the minibatch indices), then the
    evaluation rollouts.
    """
    started = time.perf_counter()
    _check_args(grid, seed, episodes, turn_definition)
    rules, cfg = _split_hyper(hyper)
    rules = replace(rules, slip=slip, collision=collision)
    model = build_model(grid, rules)
    rng = np.random.default_rng(int(seed))
    dtype = np.dtype(cfg.dtype)

    n_rows, n_cols = grid.shape
    max_steps = cfg.max_steps or 4 * n_rows * n_cols * grid.period
    feats = encode_states(model, cfg.encoding)  # (S, n_in)
    fidx, fval = sparse_rows(feats)
    fval = fval.astype(dtype)
    sizes = layer_sizes(feats.shape[1], cfg.hidden)
    theta = init_params(sizes, rng, cfg.init).astype(dtype)  # drawn in float64, then rounded
    target = theta.copy()
    grad, m, v = np.zeros_like(theta), np.zeros_like(theta), np.zeros_like(theta)

    cum = np.ascontiguousarray(np.cumsum(model.prob, axis=2)[:, :, :-1])  # (S, 8, K-1)
    memory = (np.zeros(cfg.memory, dtype=np.int64), np.zeros(cfg.memory, dtype=np.int64),
              np.zeros(cfg.memory, dtype), np.zeros(cfg.memory, dtype=np.int64),
              np.zeros(cfg.memory, dtype))
    ctr = np.zeros(6, dtype=np.int64)
    fl = np.array([cfg.epsilon_start, 0.0])
    hp = np.array([cfg.learning_rate, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps,
                   cfg.huber_delta, cfg.grad_clip, cfg.gamma, np.finfo(dtype).tiny])
    ip = np.array([cfg.batch_size, cfg.learning_starts, cfg.train_every, cfg.target_update,
                   max_steps, cfg.loss == "huber"], dtype=np.int64)
    sizes_arr = np.array(sizes, dtype=np.int64)
    tmax = np.zeros(model.n_states, dtype)
    tstamp = np.full(model.n_states, -1, dtype=np.int64)
    block = (3 + cfg.batch_size) * 512
    uni, pos = np.empty(0), 0
    curve = np.zeros(episodes)
    for episode in range(episodes):
        ctr[0], ctr[1], fl[1] = model.start_state, 0, 0.0
        while True:
            pos, ended = _run_k(theta, target, grad, m, v, sizes_arr, fidx, fval,
                                model.next_state, model.reward, cum, model.terminal, *memory,
                                uni, pos, ctr, fl, hp, ip, tmax, tstamp)
            if ended:
                break
            uni, pos = rng.random(block), 0
        curve[episode] = fl[1]
        fl[0] = max(cfg.epsilon_end, fl[0] * cfg.epsilon_decay)

    policy = network_policy(theta, sizes, fidx, fval)
    path, reached = greedy_path(model, policy, max_steps)
    if slip > 0:
        success = rollout_success(model, policy, cfg.eval_episodes, max_steps, rng)
    else:
        success = float(reached)  # deterministic execution: every rollout is this one
    return DQNResult(
        success=success,
        distance=path_distance(path) if reached else math.inf,
        turns=path_turns(path, turn_definition) if reached else math.inf,
        path=path,
        reached=reached,
        visits=int(ctr[2]),
        updates=int(ctr[3]),
        episodes=episodes,
        curve=curve,
        wall_time=time.perf_counter() - started,
        params=theta.copy(),
    )
