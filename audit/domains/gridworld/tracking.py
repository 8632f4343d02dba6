"""Track a grid path with a differential-drive robot under a Lyapunov tracking controller.

The original study follows its planned paths with a Lyapunov-based trajectory-tracking
controller whose gains and limits it does not state; the [Re] paper (§2) motivates turn
reduction by the cost of "deceleration, rotation and reacceleration" at each direction
change. This module measures that cost: it turns a grid path into a time-parameterised
reference, tracks it with the law of Kanayama, Kimura, Miyazaki and Noguchi (1990), "A
stable tracking control method for an autonomous mobile robot", Proc. IEEE ICRA,
pp. 384-389, on a bounded unicycle, and reports time to goal, tracking error, heading
change and an effort proxy (the integral of squared angular acceleration, rad^2/s^3).

Frame: a cell ``(row, col)`` has its centre at ``x = col + 0.5``, ``y = row + 0.5`` (m);
``theta`` is measured from +x towards +y. Drawn with row 0 at the top (as maps are),
positive ``theta`` therefore turns clockwise on screen; nothing here depends on that.

Model: the kinematic unicycle ``x' = v cos(theta)``, ``y' = v sin(theta)``,
``theta' = omega``. Inputs are held constant over each step ``dt`` (zero-order hold, as a
digital controller applies them) and the state is integrated *exactly* for constant
inputs (a circular arc, or a line when ``omega`` is zero), so the only discretisation is
the hold itself. The bounds ``|v| <= v_max``, ``|omega| <= omega_max`` hold for every
step's input, and the acceleration bounds hold for the step-to-step change of input:
``|v_k - v_{k-1}| <= a_max dt`` and ``|omega_k - omega_{k-1}| <= alpha_max dt``
(with ``v_{-1} = omega_{-1} = 0``: the robot starts at rest).

See docs/tracking.md for the reference's speed profile and the choice of every constant.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numba import njit

__all__ = [
    "Reference",
    "TrackingConfig",
    "TrackingResult",
    "lyapunov",
    "reference_from_path",
    "simulate",
    "track_path",
    "track_with_params",
    "tracking_errors",
    "validate_path",
]


from audit.domains.gridworld.trackingconfig import TrackingConfig

# --------------------------------------------------------------------------- path input


def validate_path(path: Sequence[Sequence[int]] | np.ndarray) -> np.ndarray:
    """Check a grid path and return it as an int array of shape (n, 2) of (row, col)."""
    if isinstance(path, np.ndarray):
        if path.ndim != 2 or path.shape[1] != 2 or path.shape[0] == 0:
            raise ValueError(
                f"'path' must be a non-empty array of shape (n, 2) (got shape {path.shape})"
            )
        if not np.issubdtype(path.dtype, np.integer):
            raise ValueError(f"'path' must hold integer cells (got dtype {path.dtype})")
        cells = path.astype(np.int64)
    else:
        if isinstance(path, str | bytes) or not isinstance(path, Sequence) or len(path) == 0:
            raise ValueError(
                f"'path' must be a non-empty sequence of (row, col) cells (got {path!r})"
            )
        rows = []
        for i, cell in enumerate(path):
            ok = (
                isinstance(cell, Sequence | np.ndarray)
                and not isinstance(cell, str | bytes)
                and len(cell) == 2
                and all(isinstance(c, numbers.Integral) and not isinstance(c, bool) for c in cell)
            )
            if not ok:
                raise ValueError(
                    f"'path[{i}]' must be a (row, col) pair of integers (got {cell!r})"
                )
            rows.append((int(cell[0]), int(cell[1])))
        cells = np.array(rows, dtype=np.int64).reshape(-1, 2)
    steps = np.abs(np.diff(cells, axis=0)).max(axis=1) if len(cells) > 1 else np.ones(0)
    bad = np.flatnonzero(steps != 1)
    if bad.size:
        i = int(bad[0]) + 1
        raise ValueError(
            f"'path[{i}]' must be one 8-connected move from path[{i - 1}] "
            f"(got {tuple(cells[i].tolist())!r} after {tuple(cells[i - 1].tolist())!r})"
        )
    return cells


def _waypoints(cells: np.ndarray) -> np.ndarray:
    """Merge collinear moves of cells (n, 2) into corner waypoints (m, 2) as (x, y) in m."""
    moves = np.diff(cells, axis=0)
    # A waypoint is kept where the move direction changes; 8-connected moves are unit
    # steps in each axis, so equal move vectors are exactly the collinear ones.
    change = np.flatnonzero(np.any(moves[1:] != moves[:-1], axis=1)) + 1
    keep = np.concatenate(([0], change, [len(cells) - 1])) if len(cells) > 1 else np.array([0])
    corners = cells[keep]
    return np.column_stack((corners[:, 1] + 0.5, corners[:, 0] + 0.5)).astype(float)


# ---------------------------------------------------------------------- reference profile


def _trapezoid_duration(distance: np.ndarray, v_peak: float, acc: float) -> np.ndarray:
    """Return the rest-to-rest time (k,) of a trapezoidal profile over distances (k,)."""
    ramp = v_peak * v_peak / acc  # distance spent accelerating plus decelerating
    return np.where(
        distance >= ramp, distance / v_peak + v_peak / acc, 2.0 * np.sqrt(distance / acc)
    )


def _trapezoid_progress(
    tau: np.ndarray, distance: np.ndarray, v_peak: float, acc: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return distance covered and speed at phase times tau (n,) for distances (n,)."""
    v_top = np.minimum(v_peak, np.sqrt(distance * acc))  # triangular when too short
    t_ramp = v_top / acc
    total = np.where(v_top > 0, distance / np.where(v_top > 0, v_top, 1.0) + t_ramp, 0.0)
    tau = np.clip(tau, 0.0, total)
    late = np.maximum(total - tau, 0.0)
    s = np.where(
        tau < t_ramp,
        0.5 * acc * tau**2,
        np.where(late < t_ramp, distance - 0.5 * acc * late**2, v_top * (tau - 0.5 * t_ramp)),
    )
    speed = np.where(tau < t_ramp, acc * tau, np.where(late < t_ramp, acc * late, v_top))
    return np.clip(s, 0.0, distance), speed


@dataclass(frozen=True)
class Reference:
    """Hold a reference trajectory sampled at t_k = k dt; every array has shape (n,)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray  # unwrapped, so its differences are the true rotation
    v: np.ndarray  # instantaneous reference speed
    omega: np.ndarray  # instantaneous reference turn rate
    v_ff: np.ndarray  # mean speed over [t_k, t_k + dt]: the feedforward applied at step k
    omega_ff: np.ndarray  # mean turn rate over [t_k, t_k + dt]
    duration: float  # time at which the reference comes to rest at the goal
    final_start: float  # start of the last motion phase; the goal cannot be reached earlier
    length: float  # path length, m
    turns: int  # waypoints with a heading change
    heading_change: float  # sum of absolute heading changes at waypoints, rad


def reference_from_path(
    path: Sequence[Sequence[int]] | np.ndarray,
    config: TrackingConfig | None = None,
    *,
    horizon: float | None = None,
) -> Reference:
    """Build the stop-rotate-go reference for a grid path, sampled to a horizon (s)."""
    config = TrackingConfig() if config is None else config
    wp = _waypoints(validate_path(path))
    seg = np.diff(wp, axis=0)  # (m-1, 2)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    headings = np.arctan2(seg[:, 1], seg[:, 0]) if len(seg) else np.zeros(1)
    # Shortest rotation at each corner; a reversal (exactly pi) turns positively.
    turn = np.diff(headings)
    turn = np.where(np.isclose(np.abs(turn), np.pi), np.pi, np.angle(np.exp(1j * turn)))
    theta_at = headings[0] + np.concatenate(([0.0], np.cumsum(turn)))  # unwrapped (m-1,)

    v_ref, a_ref = config.headroom * config.v_max, config.headroom * config.a_max
    w_ref, al_ref = config.headroom * config.omega_max, config.headroom * config.alpha_max
    # Phases alternate: translate segment 0, rotate at corner 1, translate segment 1, ...
    t_move = _trapezoid_duration(lengths, v_ref, a_ref)
    t_turn = _trapezoid_duration(np.abs(turn), w_ref, al_ref)
    n_seg = len(lengths)
    durations = np.zeros(max(2 * n_seg - 1, 1))
    durations[0::2][:n_seg] = t_move
    durations[1::2] = t_turn
    starts = np.concatenate(([0.0], np.cumsum(durations)))
    duration = float(starts[-1])
    final_start = float(starts[-2])

    horizon = duration + config.settle_time if horizon is None else horizon
    n = math.ceil(horizon / config.dt - 1e-9) + 1
    # One extra sample so the mean velocity over the last step is defined.
    t_all = np.arange(n + 1) * config.dt
    phase = np.clip(np.searchsorted(starts, t_all, side="right") - 1, 0, len(durations) - 1)
    tau = t_all - starts[phase]
    seg_of = phase // 2
    is_turn = (phase % 2 == 1) if n_seg else np.zeros(len(t_all), bool)

    x = np.full(len(t_all), wp[0, 0])
    y = np.full(len(t_all), wp[0, 1])
    theta = np.full(len(t_all), float(headings[0]))
    v = np.zeros(len(t_all))
    omega = np.zeros(len(t_all))
    arc = np.zeros(len(t_all))
    if n_seg:
        move = ~is_turn
        s, sd = _trapezoid_progress(tau[move], lengths[seg_of[move]], v_ref, a_ref)
        k = seg_of[move]
        x[move] = wp[k, 0] + s * np.cos(headings[k])
        y[move] = wp[k, 1] + s * np.sin(headings[k])
        theta[move] = theta_at[k]
        v[move] = sd
        arc[move] = np.concatenate(([0.0], np.cumsum(lengths)))[k] + s
        if is_turn.any():
            c = seg_of[is_turn]  # rotation after segment c, at waypoint c + 1
            ang, ad = _trapezoid_progress(tau[is_turn], np.abs(turn[c]), w_ref, al_ref)
            sign = np.sign(turn[c])
            x[is_turn] = wp[c + 1, 0]
            y[is_turn] = wp[c + 1, 1]
            theta[is_turn] = theta_at[c] + sign * ang
            omega[is_turn] = sign * ad
            arc[is_turn] = np.cumsum(lengths)[c]
    v_ff, omega_ff = np.diff(arc) / config.dt, np.diff(theta) / config.dt
    for a in (t_all, x, y, theta, v, omega, v_ff, omega_ff):
        a.flags.writeable = False  # references are shared by results; keep them immutable
    return Reference(
        t=t_all[:n],
        x=x[:n],
        y=y[:n],
        theta=theta[:n],
        v=v[:n],
        omega=omega[:n],
        v_ff=v_ff,
        omega_ff=omega_ff,
        duration=duration,
        final_start=final_start,
        length=float(lengths.sum()),
        turns=int(np.count_nonzero(np.abs(turn) > 1e-12)),
        heading_change=float(np.abs(turn).sum()),
    )


# ------------------------------------------------------------------ controller and loop


def tracking_errors(pose: np.ndarray, ref_pose: np.ndarray) -> np.ndarray:
    """Return robot-frame errors (n, 3) (e_x, e_y, e_theta) of poses (n, 3) vs references (n, 3)."""
    pose, ref_pose = np.asarray(pose, float), np.asarray(ref_pose, float)
    if pose.shape != ref_pose.shape or pose.shape[-1] != 3:
        raise ValueError(
            f"'pose' and 'ref_pose' must have equal shapes (..., 3) "
            f"(got {pose.shape} and {ref_pose.shape})"
        )
    dx, dy = ref_pose[..., 0] - pose[..., 0], ref_pose[..., 1] - pose[..., 1]
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    e_theta = np.angle(np.exp(1j * (ref_pose[..., 2] - pose[..., 2])))
    return np.stack((c * dx + s * dy, -s * dx + c * dy, e_theta), axis=-1)


def lyapunov(errors: np.ndarray, k_y: float) -> np.ndarray:
    """Return V = (e_x^2 + e_y^2)/2 + (1 - cos e_theta)/k_y (...,) for errors (..., 3).

    This is the candidate of Kanayama et al. (1990); along the unsaturated closed loop
    dV/dt = -k_x e_x^2 - v_r k_theta sin^2(e_theta) / k_y <= 0 whenever v_r >= 0.
    """
    errors = np.asarray(errors, float)
    if errors.shape[-1:] != (3,):
        raise ValueError(f"'errors' must have shape (..., 3) (got {errors.shape})")
    if not (math.isfinite(k_y) and k_y > 0):
        raise ValueError(f"'k_y' must be finite and > 0 (got {k_y!r})")
    return 0.5 * (errors[..., 0] ** 2 + errors[..., 1] ** 2) + (1.0 - np.cos(errors[..., 2])) / k_y


def _closed_loop(
    xr: np.ndarray,
    yr: np.ndarray,
    thr: np.ndarray,
    vff: np.ndarray,
    wff: np.ndarray,
    x0: float,
    y0: float,
    th0: float,
    gains: np.ndarray,
    limits: np.ndarray,
    stop: np.ndarray,
    k_final: int,
    out: np.ndarray,
) -> int:
    """Run the closed loop, writing (x, y, theta, v, omega) rows into out (n, 5); return steps.

    The control law is that of Kanayama, Kimura, Miyazaki and Noguchi (1990), "A stable
    tracking control method for an autonomous mobile robot", Proc. IEEE ICRA, pp. 384-389:
    with e = R(theta)^T (p_r - p) and e_theta = theta_r - theta,
        v     = v_r cos(e_theta) + k_x e_x
        omega = omega_r + v_r (k_y e_y + k_theta sin(e_theta)),
    then clipped to the speed bounds and rate-limited to the acceleration bounds.
    gains = (k_x, k_y, k_theta); limits = (v_max, omega_max, a_max*dt, alpha_max*dt, dt);
    stop = (goal_x, goal_y, goal_tolerance, stop_speed, stop_rate). Row k of out holds
    the state at t_k and the input applied over [t_k, t_k + dt]. The loop ends at the
    first step k >= k_final where the robot is at the goal and stopped, or at the horizon.
    """
    k_x, k_y, k_th = gains[0], gains[1], gains[2]
    v_max, w_max, dv_max, dw_max, dt = limits[0], limits[1], limits[2], limits[3], limits[4]
    gx, gy, tol, v_stop, w_stop = stop[0], stop[1], stop[2], stop[3], stop[4]
    x, y, th = x0, y0, th0
    v_prev, w_prev = 0.0, 0.0
    n = xr.shape[0]
    for k in range(n):
        c, s = math.cos(th), math.sin(th)
        dx, dy = xr[k] - x, yr[k] - y
        ex, ey = c * dx + s * dy, -s * dx + c * dy
        eth = thr[k] - th
        vr, wr = vff[k], wff[k]
        v = vr * math.cos(eth) + k_x * ex
        w = wr + vr * (k_y * ey + k_th * math.sin(eth))
        # Saturate: rate limit about the previous input, then the magnitude bound. The
        # previous input already lies within the magnitude bound, so both hold together.
        v = min(max(v, v_prev - dv_max), v_prev + dv_max)
        v = min(max(v, -v_max), v_max)
        w = min(max(w, w_prev - dw_max), w_prev + dw_max)
        w = min(max(w, -w_max), w_max)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3], out[k, 4] = x, y, th, v, w
        if (
            k >= k_final
            and math.hypot(x - gx, y - gy) <= tol
            and abs(v) <= v_stop
            and abs(w) <= w_stop
        ):
            return k + 1
        # Exact integration of the unicycle for inputs held over the step.
        dth = w * dt
        if abs(dth) > 1e-9:
            r = v / w
            x += r * (math.sin(th + dth) - s)
            y -= r * (math.cos(th + dth) - c)
        else:  # second-order series of the arc; exact to rounding for tiny rotations
            x += v * dt * (c - 0.5 * dth * s)
            y += v * dt * (s + 0.5 * dth * c)
        th += dth
        v_prev, w_prev = v, w
    return n


# Compiled once per machine (cache=True); the plain function stays as the reference.
_closed_loop_jit = njit(cache=True)(_closed_loop)


def simulate(
    reference: Reference,
    config: TrackingConfig | None = None,
    start: tuple[float, float, float] | None = None,
    *,
    compiled: bool = True,
) -> tuple[np.ndarray, int]:
    """Track a reference from a start pose; return rows (n, 5) of (x, y, theta, v, omega) and n.

    The start pose defaults to the reference's first pose; the robot starts at rest.
    Only the first n rows are filled: the loop stops once the goal is reached.
    """
    config = TrackingConfig() if config is None else config
    x0, y0, th0 = (reference.x[0], reference.y[0], reference.theta[0]) if start is None else start
    out = np.zeros((len(reference.t), 5))
    k_final = math.ceil(reference.final_start / config.dt - 1e-9)
    loop = _closed_loop_jit if compiled else _closed_loop
    n = loop(
        reference.x,
        reference.y,
        reference.theta,
        reference.v_ff,
        reference.omega_ff,
        float(x0),
        float(y0),
        float(th0),
        np.array([config.k_x, config.k_y, config.k_theta]),
        np.array(
            [
                config.v_max,
                config.omega_max,
                config.a_max * config.dt,
                config.alpha_max * config.dt,
                config.dt,
            ]
        ),
        np.array(
            [
                reference.x[-1],
                reference.y[-1],
                config.goal_tolerance,
                config.stop_speed,
                config.stop_rate,
            ]
        ),
        k_final,
        out,
    )
    return out, int(n)


# ----------------------------------------------------------------------------- results


@dataclass(frozen=True)
class TrackingResult:
    """Hold the metrics and the sampled trajectories (n,) of one tracked path."""

    time_to_goal: float  # s; first time at the goal and stopped, else the horizon cap
    peak_error: float  # m; max ||p_r - p|| over the run
    mean_error: float  # m; mean ||p_r - p|| over the run's samples
    heading_change: float  # rad; sum over steps of |theta_{k+1} - theta_k|
    effort: float  # rad^2/s^3; sum over steps of ((omega_k - omega_{k-1}) / dt)^2 dt
    reached: bool
    length: float  # m; length of the grid path
    turns: int  # heading changes of the grid path after merging collinear moves
    reference_time: float  # s; time the reference takes to come to rest at the goal
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    x_ref: np.ndarray
    y_ref: np.ndarray
    theta_ref: np.ndarray
    v_ref: np.ndarray
    omega_ref: np.ndarray

    @property
    def errors(self) -> np.ndarray:
        """Return the robot-frame tracking errors (n, 3) (e_x, e_y, e_theta)."""
        return tracking_errors(
            np.column_stack((self.x, self.y, self.theta)),
            np.column_stack((self.x_ref, self.y_ref, self.theta_ref)),
        )

    def to_metrics(self) -> dict[str, float]:
        """Return the scalar metrics keyed by name (reached as 1.0 or 0.0)."""
        return {
            "time_to_goal": self.time_to_goal,
            "peak_error": self.peak_error,
            "mean_error": self.mean_error,
            "heading_change": self.heading_change,
            "effort": self.effort,
            "reached": float(self.reached),
            "length": self.length,
            "turns": float(self.turns),
            "reference_time": self.reference_time,
        }


def _start_pose(perturbation: Any) -> tuple[float, float, float]:
    """Check a start perturbation (dx, dy, dtheta) and return it as floats."""
    ok = (
        isinstance(perturbation, Sequence | np.ndarray)
        and len(perturbation) == 3
        and all(
            isinstance(p, numbers.Real) and not isinstance(p, bool) and math.isfinite(p)
            for p in perturbation
        )
    )
    if not ok:
        raise ValueError(
            f"'start_perturbation' must be three finite numbers (dx, dy, dtheta) "
            f"(got {perturbation!r})"
        )
    return float(perturbation[0]), float(perturbation[1]), float(perturbation[2])


def track_path(
    path: Sequence[Sequence[int]] | np.ndarray,
    config: TrackingConfig = TrackingConfig(),  # noqa: B008  (frozen: one shared default is safe)
    *,
    start_perturbation: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> TrackingResult:
    """Track a grid path of (row, col) cells and return its metrics and trajectories.

    The reference stops, rotates in place and re-accelerates at every heading change;
    the controller is Kanayama et al. (1990, ICRA) saturated to the config's bounds. The
    robot starts at rest at the first cell's centre facing along the first move, offset
    by start_perturbation = (dx, dy, dtheta) in the world frame (m, m, rad).
    """
    if not isinstance(config, TrackingConfig):
        raise ValueError(f"'config' must be a TrackingConfig (got {config!r})")
    dx, dy, dth = _start_pose(start_perturbation)
    ref = reference_from_path(path, config)
    out, n = simulate(ref, config, (ref.x[0] + dx, ref.y[0] + dy, ref.theta[0] + dth))
    out = out[:n]
    reached = n < len(ref.t) or _at_goal(out[-1], ref, config)
    out.flags.writeable = False  # the result is frozen; so are the arrays it shares
    x, y, th, v, w = out.T
    err = np.hypot(ref.x[:n] - x, ref.y[:n] - y)
    # Effort counts the jump from rest into the first input too (omega_{-1} = 0).
    dw = np.diff(w, prepend=0.0) / config.dt
    return TrackingResult(
        time_to_goal=float(ref.t[n - 1]),
        peak_error=float(err.max()),
        mean_error=float(err.mean()),
        heading_change=float(np.abs(w[:-1]).sum() * config.dt),
        effort=float(np.sum(dw[: n - 1] ** 2) * config.dt) if n > 1 else 0.0,
        reached=bool(reached),
        length=ref.length,
        turns=ref.turns,
        reference_time=ref.duration,
        t=ref.t[:n],
        x=x,
        y=y,
        theta=th,
        v=v,
        omega=w,
        x_ref=ref.x[:n],
        y_ref=ref.y[:n],
        theta_ref=ref.theta[:n],
        v_ref=ref.v[:n],
        omega_ref=ref.omega[:n],
    )


START_OFFSETS = ("start_dx", "start_dy", "start_dtheta")


def track_with_params(path: Sequence[Sequence[int]] | np.ndarray, params: Mapping[str, Any]
                      ) -> TrackingResult:
    """Track a path under a `tracking` run's parameters, as the solver does.

    The controller's limits are the parameters that are `TrackingConfig` fields; the start
    pose is offset by `start_dx`, `start_dy`, `start_dtheta` (0 when absent). The solver and
    the tracking figure both call this, so the figure redraws exactly what the run measured.
    """
    names = {f.name for f in fields(TrackingConfig)}
    config = TrackingConfig(**{k: float(v) for k, v in params.items() if k in names})
    offset = tuple(float(params.get(k, 0.0)) for k in START_OFFSETS)
    return track_path(path, config, start_perturbation=offset)


def _at_goal(row: np.ndarray, ref: Reference, config: TrackingConfig) -> bool:
    """Tell whether a final state row (5,) is at the goal and stopped."""
    return bool(
        ref.t[-1] >= ref.final_start
        and math.hypot(row[0] - ref.x[-1], row[1] - ref.y[-1]) <= config.goal_tolerance
        and abs(row[3]) <= config.stop_speed
        and abs(row[4]) <= config.stop_rate
    )
