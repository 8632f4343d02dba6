"""Today's (float64, BLAS) DQN training loop, frozen as the benchmark's plain reference.

A verbatim copy of the compiled training kernels of ``audit/domains/gridworld/dqn.py`` as
they were before issue 19 (float64 throughout, the four (64, 64) x (64, 64) products of
each update done by BLAS through numba's ``@``), driven by the same seed protocol: one
``np.random.Generator(seed)`` for the weight init, then blocks of ``3 + batch_size``
uniforms per environment step, then the evaluation rollouts. It shares the product's
pure functions (encoding, initialisation, evaluation) and is kept only so that
``benchmarks/cases_dqn.py`` can time today's implementation against the product side by
side, in one process. It is not the product: nothing in ``audit/`` imports it.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

import numpy as np
from numba import njit

from audit.domains.gridworld.dp import greedy_path
from audit.domains.gridworld.dqn import (
    DQNResult,
    _check_args,
    _split_hyper,
    encode_states,
    greedy_policy,
    init_params,
    layer_sizes,
    rollout_success,
    sparse_rows,
)
from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.metrics import path_distance, path_turns
from audit.domains.gridworld.model import build_model

__all__ = ["dqn_reference"]


# The training loop runs in compiled kernels. Measured on map 1 (docs/dqn.md): the same loop
# over the NumPy functions above took ~360 µs per environment step, mostly call overhead on
# arrays this small and a dense first layer; the kernels take ~110 µs, most of it the four
# (64, 64) x (64, 64) BLAS products of each update. The NumPy functions stay as the tested
# reference the kernels must match (tests/test_dqn.py).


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
def _forward_k(theta, sizes, fidx, fval, states):  # pragma: no cover - compiled
    w1, b1, w2, b2, w3, b3 = _views(theta, sizes)
    n, n1 = states.shape[0], sizes[1]
    h1 = np.empty((n, n1))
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
            h1[i, c] = max(h1[i, c], 0.0)
    h2 = h1 @ w2
    for i in range(n):
        for c in range(h2.shape[1]):
            h2[i, c] = max(h2[i, c] + b2[c], 0.0)
    q = h2 @ w3
    for i in range(n):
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
    out = np.empty((a.shape[1], a.shape[0]))
    for i in range(a.shape[0]):
        for c in range(a.shape[1]):
            out[c, i] = a[i, c]
    return out


@njit(cache=True, error_model="numpy")
def _copy_k(src, dst):  # pragma: no cover - compiled
    for i in range(src.shape[0]):
        for c in range(src.shape[1]):
            dst[i, c] = src[i, c]


@njit(cache=True, error_model="numpy")
def _relu_back_k(delta, h):  # pragma: no cover - compiled
    for i in range(delta.shape[0]):
        for c in range(delta.shape[1]):
            if h[i, c] <= 0.0:
                delta[i, c] = 0.0


@njit(cache=True, error_model="numpy")
def _update_k(theta, target, grad, m, v, t, sizes, fidx, fval, s_b, a_b, r_b, s2_b, c_b,
              hp, huber):  # pragma: no cover - compiled
    lr, beta1, beta2, adam_eps, delta, clip = hp[0], hp[1], hp[2], hp[3], hp[4], hp[5]
    n = s_b.shape[0]
    q_next, _, _ = _forward_k(target, sizes, fidx, fval, s2_b)
    q, h1, h2 = _forward_k(theta, sizes, fidx, fval, s_b)
    # dL/dQ has one non-zero per row (the taken action): keep it as a vector
    dq = np.empty(n)
    for i in range(n):
        best = q_next[i, 0]
        for k in range(1, q_next.shape[1]):
            best = max(best, q_next[i, k])
        td = q[i, a_b[i]] - (r_b[i] + c_b[i] * best)
        if huber:
            td = min(max(td, -delta), delta)
        dq[i] = td / n
    _, _, w2, _, w3, _ = _views(theta, sizes)
    g1, gb1, g2, gb2, g3, gb3 = _views(grad, sizes)
    g3.fill(0.0)
    gb3.fill(0.0)
    d2 = np.empty_like(h2)
    for i in range(n):
        a, g = a_b[i], dq[i]
        gb3[a] += g
        for c in range(h2.shape[1]):
            g3[c, a] += h2[i, c] * g
            d2[i, c] = g * w3[c, a] if h2[i, c] > 0.0 else 0.0
    # Only C-contiguous (n, k) @ (k, m) products, the one specialisation forward compiles
    # too: every other layout combination of `@` costs seconds of cold compile.
    _copy_k(_transpose_k(h1) @ d2, g2)
    _colsum_k(d2, gb2)
    d1 = d2 @ _transpose_k(w2)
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
    if clip > 0.0:
        total = 0.0
        for p in range(grad.shape[0]):
            total += grad[p] * grad[p]
        norm = np.sqrt(total)
        if norm > clip:
            for p in range(grad.shape[0]):
                grad[p] *= clip / norm
    c2 = np.sqrt(1.0 - beta2**t)
    _adam_k(theta, grad, m, v, lr * c2 / (1.0 - beta1**t), beta1, beta2, adam_eps * c2)


# No NaN/inf/signed-zero assumptions let LLVM vectorise sqrt and division (4x faster,
# measured); they do not reassociate, so finite results equal `adam_step`'s to rounding.
@njit(cache=True, error_model="numpy", fastmath={"nnan", "ninf", "nsz"})
def _adam_k(theta, grad, m, v, step, beta1, beta2, eps_hat):  # pragma: no cover - compiled
    for p in range(theta.shape[0]):
        g = grad[p]
        mp = beta1 * m[p] + (1.0 - beta1) * g
        vp = beta2 * v[p] + (1.0 - beta2) * (g * g)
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
           mem_s, mem_a, mem_r, mem_s2, mem_c, uni, pos, ctr, fl, hp, ip):  # pragma: no cover
    # ctr = [state, step in episode, env steps, updates, filled]; fl = [epsilon, return]
    # ip = [batch, learning_starts, train_every, target_update, max_steps, huber]
    batch, starts, every, t_upd, cap_steps, huber = ip[0], ip[1], ip[2], ip[3], ip[4], ip[5]
    cap = mem_s.shape[0]
    need = 3 + batch
    gamma = hp[6]
    n_cut = cum.shape[2]
    b_s, b_a, b_s2 = np.empty(batch, np.int64), np.empty(batch, np.int64), np.empty(batch, np.int64)
    b_r, b_c = np.empty(batch), np.empty(batch)  # the minibatch, gathered from the memory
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
        mem_c[slot] = 0.0 if done else gamma
        ctr[2] += 1
        ctr[4] = min(ctr[4] + 1, cap)
        fl[1] += r
        if ctr[4] >= max(starts, batch) and ctr[2] % every == 0:
            for i in range(batch):
                j = int(uni[pos + 3 + i] * ctr[4])
                b_s[i], b_a[i], b_r[i], b_s2[i], b_c[i] = (
                    mem_s[j], mem_a[j], mem_r[j], mem_s2[j], mem_c[j])
            ctr[3] += 1
            _update_k(theta, target, grad, m, v, ctr[3], sizes, fidx, fval, b_s, b_a, b_r,
                      b_s2, b_c, hp, huber)
        if ctr[2] % t_upd == 0:
            for p in range(theta.shape[0]):
                target[p] = theta[p]
        pos += need  # a fixed draw count per step keeps the stream aligned whatever happens
        ctr[0] = s2
        ctr[1] += 1
        if done or ctr[1] >= cap_steps:
            return pos, True


def dqn_reference(
    grid: GridMap,
    *,
    seed: int,
    episodes: int = 1000,
    slip: float = 0.0,
    collision: str = "recoverable",
    turn_definition: str = "change",
    **hyper: Any,
) -> DQNResult:
    """Train and evaluate a DQN exactly as ``dqn`` did before issue 19 (float64, BLAS).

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

    n_rows, n_cols = grid.shape
    max_steps = cfg.max_steps or 4 * n_rows * n_cols * grid.period
    feats = encode_states(model, cfg.encoding)  # (S, n_in)
    fidx, fval = sparse_rows(feats)
    sizes = layer_sizes(feats.shape[1], cfg.hidden)
    theta = init_params(sizes, rng, cfg.init)
    target = theta.copy()
    grad, m, v = np.zeros_like(theta), np.zeros_like(theta), np.zeros_like(theta)

    cum = np.ascontiguousarray(np.cumsum(model.prob, axis=2)[:, :, :-1])  # (S, 8, K-1)
    memory = (np.zeros(cfg.memory, dtype=np.int64), np.zeros(cfg.memory, dtype=np.int64),
              np.zeros(cfg.memory), np.zeros(cfg.memory, dtype=np.int64), np.zeros(cfg.memory))
    ctr = np.zeros(5, dtype=np.int64)
    fl = np.array([cfg.epsilon_start, 0.0])
    hp = np.array([cfg.learning_rate, cfg.adam_beta1, cfg.adam_beta2, cfg.adam_eps,
                   cfg.huber_delta, cfg.grad_clip, cfg.gamma])
    ip = np.array([cfg.batch_size, cfg.learning_starts, cfg.train_every, cfg.target_update,
                   max_steps, cfg.loss == "huber"], dtype=np.int64)
    sizes_arr = np.array(sizes, dtype=np.int64)
    block = (3 + cfg.batch_size) * 512
    uni, pos = np.empty(0), 0
    curve = np.zeros(episodes)
    for episode in range(episodes):
        ctr[0], ctr[1], fl[1] = model.start_state, 0, 0.0
        while True:
            pos, ended = _run_k(theta, target, grad, m, v, sizes_arr, fidx, fval,
                                model.next_state, model.reward, cum, model.terminal, *memory,
                                uni, pos, ctr, fl, hp, ip)
            if ended:
                break
            uni, pos = rng.random(block), 0
        curve[episode] = fl[1]
        fl[0] = max(cfg.epsilon_end, fl[0] * cfg.epsilon_decay)

    policy = greedy_policy(theta, sizes, feats)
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
