"""Tests of the NumPy/numba deep Q-network (audit/domains/gridworld/dqn.py)."""

from __future__ import annotations

import importlib
import json
import math
import os
import platform
import re
import subprocess
import sys
from dataclasses import asdict

import numpy as np
import pytest

from audit.domains.gridworld.dp import policy_iteration
from audit.domains.gridworld.dqn import (
    DQNConfig,
    adam_step,
    backward,
    dqn,
    encode_states,
    forward,
    init_params,
    layer_sizes,
    loss_and_grad,
    rollout_success,
    sparse_rows,
    unpack,
)
from audit.domains.gridworld.maps import GridMap, load_map
from audit.domains.gridworld.model import Rules, build_model

# the module, not the function of the same name a package may re-export
dqn_module = importlib.import_module("audit.domains.gridworld.dqn")

FREE_6 = GridMap.from_ascii(
    """
S.....
......
......
......
......
.....G
"""
)
SMALL = GridMap.from_ascii(
    """
S...
.#..
.#..
...G
"""
)


def _loss(theta, sizes, x, actions, target, loss, delta):
    """Return the scalar loss and dL/dtheta of a batch, through the NumPy reference."""
    layers = unpack(theta, sizes)
    q, acts = forward(layers, x)
    rows = np.arange(x.shape[0])
    value, g = loss_and_grad(q[rows, actions], target, loss, delta)
    dq = np.zeros_like(q)
    dq[rows, actions] = g
    grad = np.zeros_like(theta)
    backward(layers, acts, dq, unpack(grad, sizes))
    return value, grad


# ---------------------------------------------------------------------------- the network


@pytest.mark.parametrize("loss", ["mse", "huber"])
def test_gradients_match_central_differences(loss: str) -> None:
    rng = np.random.default_rng(7)
    sizes = layer_sizes(11, hidden=9)
    theta = init_params(sizes, rng)
    theta += rng.normal(0.0, 0.1, theta.shape)  # non-zero biases, so they are tested too
    x = rng.normal(size=(6, 11))
    actions = rng.integers(8, size=6)
    target = rng.normal(0.0, 2.0, size=6)  # some |td| above and some below the Huber δ
    _, analytic = _loss(theta, sizes, x, actions, target, loss, 1.0)
    numeric = np.zeros_like(theta)
    h = 1e-6
    for p in range(theta.size):
        up, down = theta.copy(), theta.copy()
        up[p] += h
        down[p] -= h
        numeric[p] = (_loss(up, sizes, x, actions, target, loss, 1.0)[0]
                      - _loss(down, sizes, x, actions, target, loss, 1.0)[0]) / (2 * h)
    scale = np.maximum(np.maximum(np.abs(analytic), np.abs(numeric)), 1e-8)
    rel = np.abs(analytic - numeric) / scale
    assert np.count_nonzero(analytic) > theta.size // 2
    assert rel.max() < 1e-5


def test_adam_step_matches_hand_computation() -> None:
    theta = np.array([1.0, -2.0, 0.5])
    m, v = np.zeros(3), np.zeros(3)
    grads = [np.array([0.5, -0.1, 0.0]), np.array([0.2, 0.3, -1.0])]
    lr, b1, b2, eps = 1e-3, 0.9, 0.999, 1e-8
    expect = theta.copy()
    hm, hv = np.zeros(3), np.zeros(3)
    for t, g in enumerate(grads, start=1):
        adam_step(theta, g, m, v, t, lr, b1, b2, eps)
        hm = b1 * hm + (1 - b1) * g  # Kingma & Ba, Algorithm 1
        hv = b2 * hv + (1 - b2) * g**2
        m_hat, v_hat = hm / (1 - b1**t), hv / (1 - b2**t)
        expect = expect - lr * m_hat / (np.sqrt(v_hat) + eps)
        np.testing.assert_allclose(theta, expect, rtol=1e-12, atol=1e-15)
    # first step is lr * sign(g) where g != 0 (m_hat / sqrt(v_hat) = ±1)
    first = np.array([1.0, -2.0, 0.5])
    adam_step(first, grads[0], np.zeros(3), np.zeros(3), 1, lr, b1, b2, eps)
    np.testing.assert_allclose(first - [1.0, -2.0, 0.5], [-lr, lr, 0.0], atol=1e-10)


def _update_inputs(dtype: str):
    """Return a model's sparse input and a random minibatch, with a network and a target."""
    model = build_model(load_map(1))
    feats = encode_states(model)
    fidx, fval = sparse_rows(feats)
    rng = np.random.default_rng(3)
    sizes = layer_sizes(feats.shape[1])
    theta, target = init_params(sizes, rng), init_params(sizes, rng)
    s, s2 = rng.integers(model.n_states - 1, size=(2, 64))
    a = rng.integers(8, size=64)
    r = -rng.random(64) * 3
    cont = np.where(rng.random(64) < 0.2, 0.0, 0.99)
    return model, feats, fidx, fval.astype(dtype), sizes, theta, target, s, s2, a, r, cont


def _hp(dtype: str) -> np.ndarray:
    return np.array([1e-3, 0.9, 0.999, 1e-8, 1.0, 0.0, 0.99, np.finfo(dtype).tiny])


# float64: the kernels equal the NumPy reference to rounding. float32: the stated tolerance
# (DQNConfig.dtype): three updates move the weights by ~3e-3 and stay within 1e-6 of the
# float64 reference's, relative to the largest weight (float32 resolves ~6e-8 of a weight).
@pytest.mark.parametrize(("dtype", "tolerance"), [("float64", 1e-14), ("float32", 1e-6)])
def test_compiled_update_equals_numpy_reference(dtype: str, tolerance: float) -> None:
    model, feats, fidx, fval, sizes, theta, target, s, s2, a, r, cont = _update_inputs(dtype)
    ref = theta.copy()
    ref_m, ref_v = np.zeros_like(ref), np.zeros_like(ref)
    ker, ker_target = theta.astype(dtype), target.astype(dtype)
    grad, ker_m, ker_v = np.zeros_like(ker), np.zeros_like(ker), np.zeros_like(ker)
    tq, _ = forward(unpack(target, sizes), feats[s2])
    y = r + cont * tq.max(axis=1)
    tmax = np.zeros(model.n_states, dtype)
    tstamp = np.full(model.n_states, -1, dtype=np.int64)
    for t in (1, 2, 3):
        _, g = _loss(ref, sizes, feats[s], a, y, "huber", 1.0)
        adam_step(ref, g, ref_m, ref_v, t, 1e-3)
        dqn_module._update_k(ker, ker_target, grad, ker_m, ker_v, t, np.array(sizes), fidx,
                             fval, s, a, r.astype(dtype), s2, cont.astype(dtype), _hp(dtype),
                             1, tmax, tstamp, 0)
    assert ker.dtype == np.dtype(dtype)
    assert np.abs(ref - theta).max() > 1e-3  # the steps did move the weights
    assert np.abs(ker - ref).max() <= tolerance * np.abs(ref).max()


def _fixed_order_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return a @ b summed in the kernels' stated order, one float32 operation at a time."""
    n_k = a.shape[1]
    out = np.zeros((a.shape[0], b.shape[1]), a.dtype)
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = a.dtype.type(0.0)
            for k in range(0, n_k - n_k % 8, 8):
                t = [a[i, k + q] * b[k + q, j] for q in range(8)]
                acc += ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]))
            for k in range(n_k - n_k % 8, n_k):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc
    return out


@pytest.mark.parametrize("shape", [(5, 16, 8), (3, 19, 7), (2, 4, 3), (1, 64, 64),
                                   (40, 64, 8), (17, 13, 5)])
def test_products_sum_in_the_stated_order(shape: tuple[int, int, int]) -> None:
    n, k, m = shape
    rng = np.random.default_rng(sum(shape))
    a = rng.standard_normal((n, k)).astype(np.float32)
    b = rng.standard_normal((k, m)).astype(np.float32)
    want = _fixed_order_product(a, b)
    out = np.empty((n, m), np.float32)
    dqn_module._matmul_k(a, b, out)
    assert np.array_equal(out, want)
    assert np.allclose(out, a.astype(np.float64) @ b, rtol=0, atol=1e-5)
    # The update's h1.T @ d2: the rows kernel on the transpose, the same stated order.
    at = np.ascontiguousarray(a.T)  # (k, n): at.T @ (k, m) is a @ (k, m)
    c = rng.standard_normal((k, m)).astype(np.float32)
    tn = np.empty((n, m), np.float32)
    dqn_module._matmul_rows_k(dqn_module._transpose_k(at), c, tn)
    assert np.array_equal(tn, _fixed_order_product(a, c))
    assert all(dqn_module._entry_k(a, i, b, j) == want[i, j]
               for i in range(n) for j in range(m))


# OpenBLAS picks its kernels by CPU, and OPENBLAS_CORETYPE forces another one: a run that
# went through BLAS would train a different network under it (it did: map 2, seed 1 took
# 24 076 steps with the Haswell kernel and 24 279 with the Sandy Bridge one).
_RUN = """
import hashlib
from audit.domains.gridworld.dqn import dqn
from audit.domains.gridworld.maps import GridMap
r = dqn(GridMap.from_ascii("S...\\n.#..\\n.#..\\n...G"), seed=11, episodes=40, slip=0.2)
print(hashlib.sha256(r.params.tobytes() + r.curve.tobytes()).hexdigest(), r.visits)
"""


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"),
                    reason="OpenBLAS core types named here are x86-64's")
def test_a_run_is_the_same_whatever_cpu_kernel_blas_picks() -> None:
    out = {}
    for core in ("Sandybridge", "Haswell", "Prescott"):
        env = {**os.environ, "OPENBLAS_CORETYPE": core, "OPENBLAS_NUM_THREADS": "1"}
        proc = subprocess.run([sys.executable, "-c", _RUN], env=env, capture_output=True,
                              text=True, check=True)
        out[core] = proc.stdout.split()
    assert len({tuple(v) for v in out.values()}) == 1, out


def test_target_values_are_reused_within_a_target_period() -> None:
    model, feats, fidx, fval, sizes, theta, target, s, s2, a, r, cont = _update_inputs("float64")
    tmax = np.zeros(model.n_states)
    tstamp = np.full(model.n_states, -1, dtype=np.int64)
    work = [np.zeros_like(theta) for _ in range(3)]
    dqn_module._update_k(theta.copy(), target, *work, 1, np.array(sizes), fidx, fval, s, a, r,
                         s2, cont, _hp("float64"), 1, tmax, tstamp, 7)
    live = cont != 0
    tq, _ = forward(unpack(target, sizes), feats[s2])
    np.testing.assert_allclose(tmax[s2[live]], tq.max(axis=1)[live], rtol=1e-13)
    assert (tstamp[s2[live]] == 7).all()
    assert (tstamp[s2[~live]] == -1).all()  # a terminal s' needs no bootstrap value
    # a stale value (an older version) is recomputed; a current one is reused as it is
    tmax[s2] = 1e9
    tstamp[s2[0]] = 6
    dqn_module._update_k(theta.copy(), target, *work, 1, np.array(sizes), fidx, fval, s, a, r,
                         s2, cont, _hp("float64"), 1, tmax, tstamp, 7)
    assert tmax[s2[0]] != 1e9 or not live[0]
    assert (tmax[s2[live & (s2 != s2[0])]] == 1e9).all()


def test_adam_flushes_subnormal_moments() -> None:
    # a weight whose gradient stays zero: its first moment decays by 0.9 per update and,
    # unflushed, would be subnormal (a microcode assist per operation) after ~800 updates
    theta = np.full(8, 0.5, dtype=np.float32)
    m = np.full(8, 1e-3, dtype=np.float32)
    v = np.full(8, 1e-6, dtype=np.float32)
    zero, f = np.zeros(8, dtype=np.float32), np.float32
    tiny = np.finfo(np.float32).tiny
    for _ in range(1000):
        dqn_module._adam_k(theta, zero, m, v, f(1e-3), f(0.9), f(0.999), f(0.1), f(0.001),
                           f(1e-8), f(tiny))
    assert not ((m != 0) & (np.abs(m) < tiny)).any()
    assert (m == 0).all() and (v > tiny).all()


def test_init_is_seeded_and_he_scaled() -> None:
    sizes = layer_sizes(200, hidden=64)
    a = init_params(sizes, np.random.default_rng(0))
    b = init_params(sizes, np.random.default_rng(0))
    assert np.array_equal(a, b)
    w1 = unpack(a, sizes)[0][0]
    assert w1.std() == pytest.approx(math.sqrt(2 / 200), rel=0.05)
    assert all(not bias.any() for _, bias in unpack(a, sizes))


# ---------------------------------------------------------------------------- state encoding


def test_onehot_encoding_is_cell_heading_phase() -> None:
    model = build_model(load_map(3, dynamic=True))
    feats = encode_states(model)
    period = model.grid.period
    assert feats.shape == (model.n_states, 100 + 9 + period)
    live = feats[:-1]
    assert np.array_equal(live.sum(axis=1), np.full(len(live), 3.0))
    state = model.encode(4, 2, 7, 5)
    assert np.flatnonzero(feats[state]).tolist() == [2 * 10 + 7, 100 + 5, 109 + 4]
    assert not feats[-1].any()  # the crash state


def test_coords_encoding() -> None:
    model = build_model(load_map(1))
    feats = encode_states(model, "coords")
    state = model.encode(0, 9, 3, 8)
    np.testing.assert_allclose(feats[state][:2], [1.0, 3 / 9])
    assert feats[state][2 + 8] == 1.0 and feats.shape[1] == 11


def test_encoding_never_reads_the_obstacle_map() -> None:
    free = GridMap.from_array(np.zeros((10, 10)), (0, 0), (9, 9))
    for encoding in ("onehot", "coords"):
        assert np.array_equal(encode_states(build_model(load_map(1)), encoding),
                              encode_states(build_model(free), encoding))


def test_sparse_rows_rebuild_the_dense_input() -> None:
    feats = encode_states(build_model(load_map(2)), "coords")
    idx, val = sparse_rows(feats)
    dense = np.zeros_like(feats)
    np.add.at(dense, (np.arange(len(feats))[:, None].repeat(idx.shape[1], 1), idx), val)
    assert np.array_equal(dense, feats)


# ---------------------------------------------------------------------------- training


def test_same_seed_same_run() -> None:
    a = dqn(SMALL, seed=11, episodes=40, slip=0.2)
    b = dqn(SMALL, seed=11, episodes=40, slip=0.2)
    assert np.array_equal(a.curve, b.curve)
    assert np.array_equal(a.params, b.params) and a.params.dtype == np.float32
    assert (a.visits, a.updates, a.path, a.success) == (b.visits, b.updates, b.path, b.success)
    strip = lambda d: {k: v for k, v in d.items() if k != "wall_time"}  # noqa: E731
    assert strip(a.to_metrics()) == strip(b.to_metrics())


def test_different_seeds_differ() -> None:
    a = dqn(SMALL, seed=1, episodes=40)
    b = dqn(SMALL, seed=2, episodes=40)
    assert not np.array_equal(a.params, b.params)
    assert not np.array_equal(a.curve, b.curve)


def test_learns_the_goal_on_an_obstacle_free_map() -> None:
    result = dqn(FREE_6, seed=0)  # the published budget: 1000 episodes
    best = policy_iteration(FREE_6)
    assert result.success == 1.0 and result.reached
    assert result.path[0] == FREE_6.start and result.path[-1] == FREE_6.goal
    assert result.distance == pytest.approx(best.distance)  # the diagonal, 5·√2
    assert result.turns == best.turns == 0
    assert result.episodes == 1000 and len(result.curve) == 1000
    # late episodes are near-greedy, so their return approaches the optimum (-7.5)
    assert np.median(result.curve[-100:]) == pytest.approx(-7.5)


def test_metrics_and_effort() -> None:
    result = dqn(SMALL, seed=0, episodes=20, max_steps=30)
    metrics = result.to_metrics()
    json.dumps(metrics)  # the registry stores it as JSON
    assert {"success", "distance", "turns", "visits", "path", "curve", "wall_time"} <= set(metrics)
    assert len(metrics["curve"]) == 20
    assert result.visits <= 20 * 30
    assert result.updates == result.visits - 63  # one update per step once a batch is stored
    assert result.wall_time > 0


def test_terminal_collisions_end_episodes() -> None:
    recoverable = dqn(SMALL, seed=5, episodes=30, collision="recoverable")
    terminal = dqn(SMALL, seed=5, episodes=30, collision="terminal")
    assert terminal.visits < recoverable.visits  # random early episodes crash quickly


def test_rollout_success_under_slip() -> None:
    model = build_model(FREE_6, Rules(slip=0.3))
    policy = policy_iteration(model).policy
    rng = np.random.default_rng(0)
    assert rollout_success(model, policy, 50, 144, rng) == 1.0
    stay = np.zeros(model.n_states, dtype=np.int64) + 6  # always north: into the wall
    assert rollout_success(model, stay, 50, 144, rng) == 0.0


def test_config_choices_cover_every_field() -> None:
    from audit.domains.gridworld.domain import config_choices

    choices = config_choices(DQNConfig(), "dqn")
    assert [c.name for c in choices] == [f"dqn.{n}" for n in DQNConfig.__dataclass_fields__]
    assert [c.value for c in choices] == list(asdict(DQNConfig()).values())
    published = {c.name for c in choices if c.reason.startswith("Published. ")}
    assert published == {f"dqn.{n}" for n in ("learning_rate", "epsilon_start", "epsilon_end",
                                               "epsilon_decay", "target_update", "memory",
                                               "hidden", "gamma")}
    assert all(c.reason.removeprefix("Published. ") and not c.alternatives for c in choices)


def test_public_names() -> None:
    for name in dqn_module.__all__:
        assert hasattr(dqn_module, name), name


# ---------------------------------------------------------------------------- bad inputs

MESSAGE = re.compile(r"^'\w+' must .+ \(got .*\)$")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"episodes": 0}, "episodes"),
        ({"episodes": 2.0}, "episodes"),
        ({"slip": 1.5}, "slip"),
        ({"collision": "bounce"}, "collision"),
        ({"turn_definition": "degrees"}, "turn_definition"),
        ({"batch_size": 0}, "batch_size"),
        ({"batch_size": 20_000}, "batch_size"),
        ({"learning_rate": -1e-3}, "learning_rate"),
        ({"learning_rate": float("nan")}, "learning_rate"),
        ({"gamma": 1.5}, "gamma"),
        ({"epsilon_decay": -0.1}, "epsilon_decay"),
        ({"adam_beta2": 1.0}, "adam_beta2"),
        ({"memory": "big"}, "memory"),
        ({"hidden": 0}, "hidden"),
        ({"max_steps": -5}, "max_steps"),
        ({"encoding": "pixels"}, "encoding"),
        ({"loss": "l1"}, "loss"),
        ({"init": "zeros"}, "init"),
        ({"dtype": "float16"}, "dtype"),
        ({"turn_penalty": -1.0}, "turn_penalty"),
        ({"dropout": 0.5}, "hyper"),
    ],
)
def test_bad_inputs_raise_value_error(kwargs: dict, field: str) -> None:
    args = {"seed": 0, "episodes": 1, **kwargs}
    with pytest.raises(ValueError, match=rf"^'{field}' must") as info:
        dqn(SMALL, **args)
    assert MESSAGE.match(str(info.value)), str(info.value)


def test_grid_must_be_a_map() -> None:
    with pytest.raises(ValueError, match=r"^'grid' must be a GridMap \(got str\)$"):
        dqn("map 1", seed=0)  # type: ignore[arg-type]
