"""The tracking controller's limits, gains and tolerances, each with its unit and reason.

Kept apart from ``tracking.py`` so that listing the choices (which every report does) needs
no Numba import.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields
from typing import Any

__all__ = ["TrackingConfig"]


def _reason(default: float, unit: str, reason: str) -> Any:
    """Declare a config field whose unit and reason travel with it into the report."""
    return field(default=default, metadata={"unit": unit, "reason": reason})


@dataclass(frozen=True)
class TrackingConfig:
    """Fix every limit, gain and tolerance of the tracking evaluation in one place."""

    v_max: float = _reason(
        0.5,
        "m/s",
        "Typical cruise limit of a small indoor differential-drive robot; a 1 m cell takes "
        "2 s, so turn overheads (about 1-2 s each) are of the same order as a cell.",
    )
    omega_max: float = _reason(
        math.pi / 2,
        "rad/s",
        "A quarter turn per second, a common limit for small differential-drive robots.",
    )
    a_max: float = _reason(
        0.5,
        "m/s^2",
        "Reaches v_max in 1 s over 0.25 m, well inside one cell, so every straight run "
        "of a grid path can reach cruise speed.",
    )
    alpha_max: float = _reason(
        math.pi,
        "rad/s^2",
        "Reaches omega_max in 0.5 s, so a 90-degree point turn is speed-limited, not "
        "only acceleration-limited; same time scale as a_max.",
    )
    dt: float = _reason(
        0.01,
        "s",
        "100 Hz, a usual rate for a wheel-velocity control loop; the step-change bound "
        "a_max*dt = 5 mm/s keeps the zero-order hold smooth.",
    )
    headroom: float = _reason(
        0.8,
        "1",
        "The reference uses this fraction of each of the four bounds so the feedback "
        "terms keep authority on the cruise; at 1.0 any correction would saturate.",
    )
    k_x: float = _reason(
        2.0,
        "1/s",
        "Along-track error decays with time constant 1/k_x = 0.5 s; a 0.1 m error asks "
        "0.2 m/s, inside the 20 % speed headroom of the default bounds.",
    )
    k_y: float = _reason(
        16.0,
        "1/m^2",
        "Linearised cross-track dynamics e_y'' + k_theta e_y' + k_y e_y = 0 per metre "
        "travelled: a spatial natural frequency sqrt(k_y) = 4 /m settles in about one cell.",
    )
    k_theta: float = _reason(
        8.0,
        "1/m",
        "Critical damping of the linearised cross-track dynamics: k_theta = 2 sqrt(k_y).",
    )
    goal_tolerance: float = _reason(
        0.05,
        "m",
        "5 % of a cell: the robot is unambiguously at the goal cell's centre.",
    )
    stop_speed: float = _reason(
        0.02,
        "m/s",
        "'Stopped' means |v| at most this (4 % of v_max); exact zero is never reached "
        "by a feedback law acting on a residual error.",
    )
    stop_rate: float = _reason(
        0.05,
        "rad/s",
        "'Stopped' means |omega| at most this (about 3 % of omega_max).",
    )
    settle_time: float = _reason(
        10.0,
        "s",
        "Time allowed after the reference ends before the run is capped and counted "
        "as not reached; time_to_goal is then the cap.",
    )

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"'{f.name}' must be a real number (got {value!r})")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"'{f.name}' must be finite and > 0 (got {value!r})")
        if self.headroom > 1:
            raise ValueError(f"'headroom' must be in (0, 1] (got {self.headroom!r})")

