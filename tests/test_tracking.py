"""Tests for audit.domains.gridworld.tracking: model, reference, Kanayama controller and metrics."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from audit.domains.gridworld import tracking
from audit.domains.gridworld.tracking import (
    TrackingConfig,
    lyapunov,
    reference_from_path,
    simulate,
    track_path,
    tracking_errors,
)

# Unsaturated conditions for the Lyapunov test: the reference uses 20 % of bounds that are
# far above anything the controller asks for, so the closed loop is the textbook one and
# dV/dt <= 0 must hold; the test also checks that no bound was touched.
UNSATURATED = TrackingConfig(v_max=2.0, omega_max=20.0, a_max=100.0, alpha_max=1000.0, headroom=0.2)
STRAIGHT = [(0, c) for c in range(10)]
PERTURBATIONS = [
    (0.1, -0.15, 0.3),
    (-0.2, 0.2, -0.5),
    (0.0, 0.3, 0.0),
    (0.05, 0.0, 1.0),
    (0.0, 0.0, -1.2),
]


def _staircase(n_moves: int, first: tuple[int, int], second: tuple[int, int]) -> list:
    """Return a path from (0, 0) alternating two moves, n_moves in all."""
    cells = [(0, 0)]
    for i in range(n_moves):
        dr, dc = first if i % 2 == 0 else second
        cells.append((cells[-1][0] + dr, cells[-1][1] + dc))
    return cells


def _run(path: list, start: tuple[float, float, float], config: TrackingConfig) -> tuple:
    """Return closed-loop rows (n, 5) and the reference poses (n, 3) from a perturbed start."""
    ref = reference_from_path(path, config)
    pose0 = (ref.x[0] + start[0], ref.y[0] + start[1], ref.theta[0] + start[2])
    out, n = simulate(ref, config, pose0)
    return out[:n], np.column_stack((ref.x, ref.y, ref.theta))[:n]


# ------------------------------------------------------------------------ public surface


def test_all_names_exist_and_are_public() -> None:
    assert sorted(tracking.__all__) == tracking.__all__
    for name in tracking.__all__:
        assert hasattr(tracking, name), name
        assert not name.startswith("_")


def test_config_is_frozen_and_every_choice_has_a_unit_and_reason() -> None:
    config = TrackingConfig()
    with pytest.raises(AttributeError):
        config.v_max = 1.0  # type: ignore[misc]
    from audit.domains.gridworld.domain import config_choices

    choices = config_choices(replace(config, v_max=0.75), "tracking")
    assert {c.name for c in choices} >= {f"tracking.{n}" for n in
                                         ("v_max", "omega_max", "a_max", "alpha_max", "dt")}
    assert next(c.value for c in choices if c.name == "tracking.v_max") == 0.75
    assert next(c.reason for c in choices if c.name == "tracking.v_max").endswith("(m/s)")
    assert all(c.reason and c.reason.endswith(")") for c in choices)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"v_max": -0.5}, "'v_max' must be finite and > 0 (got -0.5)"),
        ({"dt": 0.0}, "'dt' must be finite and > 0"),
        ({"a_max": math.nan}, "'a_max' must be finite and > 0"),
        ({"k_y": "16"}, "'k_y' must be a real number (got '16')"),
        ({"headroom": 1.5}, "'headroom' must be in (0, 1] (got 1.5)"),
    ],
)
def test_bad_config_raises(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        TrackingConfig(**kwargs)


# ------------------------------------------------------------------------------ bad paths


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ([], r"'path' must be a non-empty sequence of \(row, col\) cells \(got \[\]\)"),
        (None, r"'path' must be a non-empty sequence"),
        ("ab", r"'path' must be a non-empty sequence"),
        ([(0, 0), (0, 2)], r"'path\[1\]' must be one 8-connected move from path\[0\]"),
        ([(0, 0), (1, 1), (3, 3)], r"'path\[2\]' must be one 8-connected move .*\(3, 3\)"),
        ([(0, 0), (0, 0)], r"'path\[1\]' must be one 8-connected move"),
        ([(0.5, 1)], r"'path\[0\]' must be a \(row, col\) pair of integers \(got \(0.5, 1\)\)"),
        ([(0, 0), (1.0, 1)], r"'path\[1\]' must be a \(row, col\) pair of integers"),
        ([(0, 0), (0, "1")], r"'path\[1\]' must be a \(row, col\) pair of integers"),
        ([(True, 0)], r"'path\[0\]' must be a \(row, col\) pair of integers"),
        ([(0, 0, 0)], r"'path\[0\]' must be a \(row, col\) pair of integers"),
        ([5], r"'path\[0\]' must be a \(row, col\) pair of integers"),
        (np.zeros((0, 2), int), r"'path' must be a non-empty array of shape \(n, 2\)"),
        (np.array([[0.0, 0.0]]), r"'path' must hold integer cells \(got dtype float64\)"),
        (np.array([[0, 0], [2, 0]]), r"'path\[1\]' must be one 8-connected move"),
    ],
)
def test_bad_paths_raise_value_error(path: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        track_path(path)  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [(0.0, 0.0), (0.0, 0.0, math.inf), "abc", None, (0, 0, True)])
def test_bad_start_perturbation_raises(bad: object) -> None:
    with pytest.raises(ValueError, match=r"'start_perturbation' must be three finite numbers"):
        track_path(STRAIGHT, start_perturbation=bad)  # type: ignore[arg-type]


def test_bad_lyapunov_inputs_raise() -> None:
    with pytest.raises(ValueError, match=r"'errors' must have shape \(\.\.\., 3\)"):
        lyapunov(np.zeros((4, 2)), 16.0)
    with pytest.raises(ValueError, match=r"'k_y' must be finite and > 0"):
        lyapunov(np.zeros(3), 0.0)


def test_accepts_lists_tuples_and_int_arrays_alike() -> None:
    as_lists = track_path([[0, 0], [1, 1], [1, 2]]).to_metrics()
    as_array = track_path(np.array([[0, 0], [1, 1], [1, 2]], dtype=np.int32)).to_metrics()
    assert as_lists == as_array


# ------------------------------------------------------------------------------ reference


def test_collinear_moves_merge_and_the_reference_time_is_the_documented_profile() -> None:
    config = TrackingConfig()
    path = [(0, c) for c in range(10)] + [(r, 9) for r in range(1, 10)]
    ref = reference_from_path(path, config)
    assert (ref.turns, ref.length) == (1, 18.0)
    v, a = config.headroom * config.v_max, config.headroom * config.a_max
    w, al = config.headroom * config.omega_max, config.headroom * config.alpha_max
    straight = 9.0 / v + v / a  # trapezoid: 9 m is longer than the ramp distance v^2/a
    turn = (math.pi / 2) / w + w / al
    assert ref.duration == pytest.approx(2 * straight + turn)
    # The merged run of nine cells never stops in its interior.
    inside = (ref.t > v / a) & (ref.t < straight - v / a)
    assert np.all(ref.v[inside] == pytest.approx(v))
    assert (ref.x[-1], ref.y[-1]) == (9.5, 9.5)


def test_short_segments_use_a_triangular_profile() -> None:
    config = TrackingConfig(v_max=2.0, a_max=0.5)  # ramp distance 3.2 m > 1 m
    ref = reference_from_path([(0, 0), (0, 1)], config)
    assert ref.duration == pytest.approx(2 * math.sqrt(1.0 / (0.8 * 0.5)))
    assert ref.v.max() < config.headroom * config.v_max


def test_a_reversal_rotates_half_a_turn() -> None:
    ref = reference_from_path([(0, 0), (0, 1), (0, 0)])
    assert ref.turns == 1
    assert ref.heading_change == pytest.approx(math.pi)
    assert ref.theta[-1] - ref.theta[0] == pytest.approx(math.pi)


def test_single_cell_path_is_reached_at_once() -> None:
    result = track_path([(3, 4)])
    assert result.reached
    assert result.time_to_goal == 0.0
    assert result.effort == 0.0 and result.heading_change == 0.0


# ---------------------------------------------------------------------- Lyapunov, tracking


def test_lyapunov_matches_its_formula() -> None:
    errors = np.array([[0.3, -0.4, 0.0], [0.0, 0.0, math.pi]])
    np.testing.assert_allclose(lyapunov(errors, 4.0), [0.125, 0.5])


def test_tracking_errors_are_in_the_robot_frame() -> None:
    # Robot at the origin facing +y; the reference 1 m ahead of it along +y.
    e = tracking_errors(np.array([[0.0, 0.0, math.pi / 2]]), np.array([[0.0, 1.0, math.pi / 2]]))
    np.testing.assert_allclose(e, [[1.0, 0.0, 0.0]], atol=1e-12)


@pytest.mark.parametrize("start", PERTURBATIONS)
def test_lyapunov_is_non_increasing_on_a_straight_reference(start: tuple) -> None:
    rows, ref_pose = _run(STRAIGHT, start, UNSATURATED)
    # Unsaturated: no input touched a speed or acceleration bound.
    dt = UNSATURATED.dt
    assert np.abs(rows[:, 3]).max() < UNSATURATED.v_max
    assert np.abs(rows[:, 4]).max() < UNSATURATED.omega_max
    assert np.abs(np.diff(rows[:, 3], prepend=0.0)).max() < UNSATURATED.a_max * dt
    assert np.abs(np.diff(rows[:, 4], prepend=0.0)).max() < UNSATURATED.alpha_max * dt
    v = lyapunov(tracking_errors(rows[:, :3], ref_pose), UNSATURATED.k_y)
    # dV/dt <= 0 in continuous time; the zero-order hold adds O(dt^2) per step.
    assert np.diff(v).max() <= 1e-9
    assert v[-1] < 1e-12 * max(v[0], 1.0)


@pytest.mark.parametrize("start", PERTURBATIONS)
def test_a_straight_path_converges_under_the_default_bounds(start: tuple) -> None:
    result = track_path(STRAIGHT, start_perturbation=start)
    assert result.reached
    err = np.hypot(result.x_ref - result.x, result.y_ref - result.y)
    assert err[0] == pytest.approx(math.hypot(start[0], start[1]))
    assert err[-1] < 1e-3
    assert abs(math.remainder(result.theta[-1] - result.theta_ref[-1], 2 * math.pi)) < 1e-3
    assert result.peak_error == pytest.approx(max(err[0], err.max()))


def test_an_unperturbed_robot_follows_the_reference_exactly() -> None:
    result = track_path([(0, 0), (1, 1), (2, 2), (2, 3), (3, 3), (4, 4)])
    assert result.peak_error < 1e-9
    assert result.reached
    # The stop tolerance lets the goal count a few steps before the reference rests.
    assert result.reference_time - 0.1 <= result.time_to_goal <= result.reference_time


def test_compiled_and_plain_loops_agree() -> None:
    ref = reference_from_path(_staircase(6, (0, 1), (1, 1)))
    start = (ref.x[0] + 0.1, ref.y[0] - 0.1, ref.theta[0] + 0.2)
    fast, n_fast = simulate(ref, start=start)
    slow, n_slow = simulate(ref, start=start, compiled=False)
    assert n_fast == n_slow
    np.testing.assert_allclose(fast[:n_fast], slow[:n_slow], rtol=1e-12, atol=1e-12)


def test_a_run_that_cannot_settle_is_capped_and_not_reached() -> None:
    # A 0.8 m lateral offset is not removed within a 1 m run, and once v_r = 0 nothing can
    # remove it (Kanayama's law steers only through v_r), so the run hits the cap.
    config = TrackingConfig(settle_time=2.0)
    result = track_path([(0, 0), (0, 1)], config, start_perturbation=(0.0, 0.8, 0.0))
    assert not result.reached
    assert result.time_to_goal == pytest.approx(result.reference_time + 2.0, abs=config.dt)


# ------------------------------------------------------------------------- bounds (Hypothesis)

MOVES = [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)]


@st.composite
def grid_paths(draw: st.DrawFn, max_moves: int = 8) -> list[tuple[int, int]]:
    """Draw an 8-connected random walk from (0, 0)."""
    moves = draw(st.lists(st.sampled_from(MOVES), min_size=1, max_size=max_moves))
    cells = [(0, 0)]
    for dr, dc in moves:
        cells.append((cells[-1][0] + dr, cells[-1][1] + dc))
    return cells


perturbations = st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.6, 0.6))
configs = st.builds(
    TrackingConfig,
    v_max=st.floats(0.2, 1.0),
    omega_max=st.floats(0.5, 3.0),
    a_max=st.floats(0.2, 2.0),
    alpha_max=st.floats(1.0, 6.0),
)


@settings(max_examples=60, deadline=None)
@given(path=grid_paths(), start=perturbations, config=configs)
def test_speed_and_acceleration_bounds_are_never_exceeded(
    path: list, start: tuple, config: TrackingConfig
) -> None:
    result = track_path(path, config, start_perturbation=start)
    eps = 1e-9
    assert np.abs(result.v).max() <= config.v_max + eps
    assert np.abs(result.omega).max() <= config.omega_max + eps
    # The robot starts at rest, so the first input is a change from zero too.
    accel = np.abs(np.diff(result.v, prepend=0.0)) / config.dt
    alpha = np.abs(np.diff(result.omega, prepend=0.0)) / config.dt
    assert accel.max() <= config.a_max + eps
    assert alpha.max() <= config.alpha_max + eps
    # The reference itself stays inside the headroom fraction of the bounds.
    assert np.abs(result.v_ref).max() <= config.headroom * config.v_max + eps
    assert np.abs(result.omega_ref).max() <= config.headroom * config.omega_max + eps


# -------------------------------------------------------------------------- metrics sanity

# Pairs of equally long paths between the same cells; the second turns more often.
EQUAL_LENGTH_PAIRS = {
    "cardinal L vs staircase": (
        [(0, c) for c in range(10)] + [(r, 9) for r in range(1, 10)],
        _staircase(18, (0, 1), (1, 0)),
    ),
    "diagonal-then-straight vs alternating": (
        [(i, i) for i in range(5)] + [(4, c) for c in range(5, 9)],
        _staircase(8, (1, 1), (0, 1)),
    ),
}


@pytest.mark.parametrize("pair", EQUAL_LENGTH_PAIRS.values(), ids=EQUAL_LENGTH_PAIRS.keys())
def test_more_heading_changes_at_equal_length_take_longer(pair: tuple) -> None:
    few, many = (track_path(p) for p in pair)
    assert few.length == pytest.approx(many.length)
    assert few.turns < many.turns
    assert few.reached and many.reached
    assert few.time_to_goal < many.time_to_goal
    assert few.effort < many.effort
    assert few.heading_change < many.heading_change


def test_to_metrics_holds_only_float_scalars() -> None:
    metrics = track_path(STRAIGHT).to_metrics()
    assert set(metrics) >= {
        "time_to_goal",
        "peak_error",
        "mean_error",
        "heading_change",
        "effort",
        "reached",
    }
    assert all(type(v) is float for v in metrics.values())


def test_heading_change_and_effort_of_a_single_right_angle() -> None:
    config = TrackingConfig()
    result = track_path([(0, 0), (0, 1), (1, 1)], config)
    assert result.heading_change == pytest.approx(math.pi / 2, abs=1e-9)
    # Bang-coast-bang rotation: |alpha| = headroom*alpha_max for 2*omega/alpha seconds.
    al = config.headroom * config.alpha_max
    ramp = 2 * (config.headroom * config.omega_max) / al
    assert result.effort == pytest.approx(al**2 * ramp, rel=0.02)
