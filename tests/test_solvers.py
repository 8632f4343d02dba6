"""Tests of the grid world's registration: its plain-data copies agree with the learners."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import asdict

from audit.domains.gridworld import qlconfig, qlearning, solvers


def test_q_learning_defaults_are_the_config_defaults() -> None:
    assert asdict(qlearning.DEFAULTS) == solvers.QL_DEFAULTS
    assert list(solvers.QL_DEFAULTS) == list(qlearning.QLConfig.__dataclass_fields__)
    assert qlearning.QLConfig is qlconfig.QLConfig and qlearning.DEFAULTS is qlconfig.DEFAULTS


def test_domain_choices_include_every_q_learning_choice() -> None:
    names = [c.name for c in solvers.choices()]
    assert len(names) == len(set(names))
    assert qlearning.choices() == qlconfig.choices()
    assert set(c.name for c in qlearning.choices()) <= set(names)
    assert solvers.choices()[: len(solvers.CHOICES)] == list(solvers.CHOICES)


def test_listing_choices_does_not_import_numba() -> None:
    code = ("import sys; from audit import registry; d = registry.get_domain('gridworld'); "
            "d.choices(); registry.get_solver('q_learning'); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False", out.stderr


def test_every_learner_and_controller_value_is_listed_as_a_choice() -> None:
    from dataclasses import fields

    from audit.domains.gridworld.dqnconfig import DQNConfig
    from audit.domains.gridworld.solvers import choices
    from audit.domains.gridworld.trackingconfig import TrackingConfig

    names = {c.name for c in choices()}
    assert {f"dqn.{f.name}" for f in fields(DQNConfig)} <= names
    assert {f"tracking.{f.name}" for f in fields(TrackingConfig)} <= names
    assert all(c.reason for c in choices())


def test_tracking_solver_starts_from_the_requested_offset() -> None:
    from audit.domains.gridworld.maps import load_map
    from audit.registry import get_solver

    info = get_solver("tracking")
    still = info.fn(load_map(2), seed=None, **info.defaults)
    moved = info.fn(load_map(2), seed=None, **{**info.defaults, "start_dx": 0.1,
                                                "start_dy": -0.1})
    assert still["peak_error"] < 1e-6
    assert 0.14 <= moved["peak_error"] < 0.15 and moved["reached"] == 1.0
