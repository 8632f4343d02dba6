"""Tests of the grid world's registration: its plain-data copies agree with the learners."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import asdict

from audit.domains.gridworld import domain, qlconfig, qlearning
from audit.domains.gridworld.solvers import dp as dp_solvers
from audit.domains.gridworld.solvers import qlearning as ql_solvers


def test_q_learning_defaults_are_the_config_defaults() -> None:
    assert asdict(qlearning.DEFAULTS) == ql_solvers.QL_DEFAULTS
    assert list(ql_solvers.QL_DEFAULTS) == list(qlearning.QLConfig.__dataclass_fields__)
    assert qlearning.QLConfig is qlconfig.QLConfig and qlearning.DEFAULTS is qlconfig.DEFAULTS


def test_domain_choices_include_every_q_learning_choice() -> None:
    names = [c.name for c in domain.choices()]
    assert len(names) == len(set(names))
    assert qlearning.choices() == qlconfig.choices()
    assert set(c.name for c in qlearning.choices()) <= set(names)
    assert domain.choices()[: len(domain.CHOICES)] == list(domain.CHOICES)


def test_listing_choices_does_not_import_numba() -> None:
    code = ("import sys; from audit import plugins; d = plugins.get_domain('gridworld'); "
            "d.choices(); plugins.get_solver('q_learning'); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False", out.stderr


def test_every_learner_and_controller_value_is_listed_as_a_choice() -> None:
    from dataclasses import fields

    from audit.domains.gridworld.domain import choices
    from audit.domains.gridworld.dqnconfig import DQNConfig
    from audit.domains.gridworld.trackingconfig import TrackingConfig

    names = {c.name for c in choices()}
    assert {f"dqn.{f.name}" for f in fields(DQNConfig)} <= names
    assert {f"tracking.{f.name}" for f in fields(TrackingConfig)} <= names
    assert all(c.reason for c in choices())


def test_tracking_solver_starts_from_the_requested_offset() -> None:
    from audit.domains.gridworld.maps import load_map
    from audit.plugins import get_solver

    info = get_solver("tracking")
    still = info.fn(load_map(2), seed=None, **info.defaults)
    moved = info.fn(load_map(2), seed=None, **{**info.defaults, "start_dx": 0.1,
                                                "start_dy": -0.1})
    assert still["peak_error"] < 1e-6
    assert 0.14 <= moved["peak_error"] < 0.15 and moved["reached"] == 1.0



def test_a_planner_without_a_route_is_a_run_that_never_reaches_the_goal() -> None:
    # Crashing at once (terminal, penalty 10) beats every route when the goal pays nothing:
    # before, the run raised, was never cached and hid a flip of --sensitivity as an error.
    import math

    from audit.domains.gridworld.maps import load_map
    from audit.plugins import get_solver

    info = get_solver("tracking")
    params = {**info.defaults, "collision": "terminal", "goal_reward": 0.0}
    out = info.fn(load_map(1), seed=None, **params)
    assert out["reached"] == 0.0 and out["time_to_goal"] == math.inf
    assert math.isinf(out["path_distance"]) and math.isnan(out["mean_error"])
    tracked = info.fn(load_map(1), seed=None, **info.defaults)
    assert set(out) == set(tracked)

# ---- declarations ------------------------------------------------------------------------

import math  # noqa: E402

import pytest  # noqa: E402

from audit import plugins  # noqa: E402
from audit.domains.gridworld.maps import GridMap, check_map_spec, load_map  # noqa: E402
from audit.domains.gridworld.model import Rules, blocked_moves  # noqa: E402
from audit.domains.gridworld.trackingconfig import TrackingConfig  # noqa: E402

GRID_SOLVERS = sorted(n for n, i in plugins.solvers().items() if i.domain == "gridworld")
# Finite probes around every declared bound; NaN and inf are checked apart.
PROBES = (-2.0, -1.0, -0.5, -1e-9, 0.0, 1e-9, 0.5, 0.99, 1.0, 1.0 + 1e-9, 1.5, 2.0, 10.0)


def _accepts(build, name: str, value: object) -> bool:
    """Return whether the code (a config or Rules constructor) accepts `name=value`."""
    try:
        build(**{name: value})
    except ValueError:
        return False
    return True


def test_every_grid_solver_declares_its_parameters_and_metrics() -> None:
    assert len(GRID_SOLVERS) == 8
    for name in GRID_SOLVERS:
        info = plugins.get_solver(name)
        # Declared, not derived from defaults: every parameter says what it is.
        assert info.params and all(p.description for p in info.params), name
        assert info.metric_info and all(m.description for m in info.metric_info), name
        assert len({p.name for p in info.params}) == len(info.params), name


@pytest.mark.parametrize(("build", "fields"), [
    (qlconfig.QLConfig, ("gamma", "alpha", "epsilon_start", "epsilon_decay", "epsilon_min",
                         "step_cap_factor", "eval_rollouts")),
    (Rules, ("slip", "turn_penalty", "collision_penalty", "goal_reward")),
    (TrackingConfig, ("v_max", "omega_max", "a_max", "alpha_max")),
], ids=["QLConfig", "Rules", "TrackingConfig"])
def test_declared_ranges_are_the_code_s_own(build, fields) -> None:
    # The oracle is the code's own validation: a finite value is declared valid exactly
    # when the configuration the solver builds accepts it (never a tuned range).
    params = {p.name: p for n in GRID_SOLVERS for p in plugins.get_solver(n).params}
    for name in fields:
        param = params[name]
        probes = [int(v) for v in PROBES if v == int(v)] if param.type is int else PROBES
        for value in probes:
            if name == "epsilon_min" and value > 1.0:
                continue  # the config also requires epsilon_min <= epsilon_start (1.0)
            declared = param.check(value) is None
            code = _accepts(build, name, value)
            if name == "epsilon_start" and 0 <= value < qlconfig.DEFAULTS.epsilon_min:
                code = True  # refused only against the default floor, a cross-field rule
            assert declared == code, (name, value, declared, code)


def test_no_non_finite_number_is_ever_valid() -> None:
    for name in GRID_SOLVERS:
        for param in plugins.get_solver(name).params:
            for value in (math.nan, math.inf, -math.inf):
                assert param.check(value) is not None, (name, param.name, value)


def test_declared_choices_are_the_code_s_constants() -> None:
    from audit.domains.gridworld import execution, metrics, model
    from audit.domains.gridworld.astar import TIE_BREAKS
    from audit.domains.gridworld.dp import DEFAULT_THETA

    params = {p.name: p for n in GRID_SOLVERS for p in plugins.get_solver(n).params}
    assert params["corner"].choices == model.CORNER_RULES
    assert params["collision"].choices == model.COLLISIONS
    assert params["turn_penalty_mode"].choices == model.TURN_PENALTY_MODES
    assert params["turn_definition"].choices == metrics.TURN_DEFINITIONS
    assert params["tie_break"].choices == TIE_BREAKS
    assert params["strategy"].choices == execution.STRATEGIES
    assert params["trigger"].choices == execution.TRIGGERS
    assert params["init"].choices == qlearning.INITS
    assert params["observation"].choices == qlearning.OBSERVATIONS
    assert params["theta"].default == DEFAULT_THETA == dp_solvers.DEFAULT_THETA
    assert params["actions"].choices == (4, 8)


def test_an_unknown_corner_rule_is_refused_by_the_code_not_run_loose() -> None:
    # `corner: strcit` used to fall through to the loose rule.
    from audit.domains.gridworld.astar import astar

    grid = load_map(1)
    with pytest.raises(ValueError, match="'corner' must be one of"):
        blocked_moves(grid, "strcit")
    with pytest.raises(ValueError, match="'corner' must be one of"):
        astar(grid, 8, corner="strcit")
    for rule in ("strict", "loose", "free"):  # the known rules still work, and differ
        assert blocked_moves(grid, rule).shape == (1, *grid.shape, 8)
    assert blocked_moves(grid, "strict").sum() > blocked_moves(grid, "loose").sum()


@pytest.mark.parametrize(("solver", "params", "needle"), [
    ("astar", {"corner": "strcit"}, "'corner' must be one of"),
    ("astar", {"actions": 6}, "'actions' must be one of 4, 8"),
    ("policy_iteration", {"theta": 0.0}, "'theta' must be a number in (0, inf)"),
    ("policy_iteration", {"gamma": math.nan}, "'gamma' must be a number in [0, 1]"),
    ("tracking", {"start_dx": 5.0}, "'start_dx' must be a number in [-0.5, 0.5]"),
    ("astar_under_slip", {"trials": 0}, "'trials' must be an integer in [1, inf)"),
    ("q_learning", {"nope": 1}, "'nope' must be a parameter"),
])
def test_every_solver_refuses_what_its_declaration_refuses(solver, params, needle) -> None:
    info = plugins.get_solver(solver)
    with pytest.raises(ValueError) as exc:
        info.fn(load_map(1), seed=0, **{**info.defaults, **params})
    assert needle in str(exc.value)


def test_the_q_learning_batch_is_checked_too() -> None:
    info = plugins.get_solver("q_learning")
    with pytest.raises(ValueError, match="'alpha' must be"):
        info.batch([load_map(1)], [0], **{**info.defaults, "alpha": 0.0})


@pytest.mark.parametrize(("spec", "problem"), [
    ({"ascii": "\n".join(["S" + "." * 989] + ["." * 990] * 988 + ["." * 989 + "G"])},
     "990x990"),
    ({"ascii": {"text": "S" + "." * 200 + "\n" + "." * 200 + "G"}}, "2x201"),
    ({"random": {"size": 201, "density": 0.2, "seed": 0}}, "201"),
    ({"random": {"size": 1.5}}, "1.5"),
    ({"scaled": {"map": 1, "size": 9}}, "9"),
    ({"scaled": {"map": 1, "size": True}}, "True"),
])
def test_map_specs_over_the_bound_are_refused_without_building(spec, problem) -> None:
    (found,) = check_map_spec(spec)
    assert found[1].endswith(problem) or problem in found[1], found


@pytest.mark.parametrize("spec", [1, "2", {"ascii": "S.\n.G"}, {"random": {"size": 200}},
                                  {"scaled": {"map": 1, "size": 200}}, {"builtin": {"map": 3}},
                                  {"nonsense": 1}, [1, 2]])
def test_map_specs_within_the_bound_pass_the_cheap_check(spec) -> None:
    assert check_map_spec(spec) == []


def test_the_bound_is_the_largest_map_policy_iteration_is_allowed() -> None:
    from audit.domains.gridworld.maps import MAX_SIDE, resolve_map

    grid = resolve_map({"random": {"size": MAX_SIDE, "density": 0.0, "seed": 0}})
    assert isinstance(grid, GridMap) and grid.shape == (MAX_SIDE, MAX_SIDE)
    assert plugins.get_domain("gridworld").check_instance is check_map_spec


@pytest.mark.parametrize("solver", GRID_SOLVERS)
def test_declared_metrics_are_what_the_solver_returns_with_their_kinds(solver) -> None:
    info = plugins.get_solver(solver)
    fast = {"episodes": 3} if solver in ("q_learning", "dqn") else {}
    fast |= {"trials": 2} if solver == "astar_under_slip" else {}
    out = info.fn(load_map(1), seed=0, **{**info.defaults, **fast})
    for metric in info.metric_info:
        assert metric.name in out, metric.name
        value = float(out[metric.name])
        if metric.kind == "binary":
            assert value in (0.0, 1.0), (metric.name, value)
        elif metric.kind == "count":
            assert value >= 0 and value == int(value), (metric.name, value)


def test_docs_list_the_declared_bounds() -> None:
    # docs/claims.md's table of the grid world's parameters is the declaration, as text.
    from pathlib import Path

    docs = (Path(__file__).resolve().parents[1] / "docs" / "claims.md").read_text("utf-8")
    table = docs.split("<!-- gridworld-params")[1].split("<!-- /gridworld-params -->")[0]
    rows: dict[tuple[str, str, str], list[str]] = {}
    for name in GRID_SOLVERS:
        for p in plugins.get_solver(name).params:
            rows.setdefault((p.name, p.expected(), p.unit or "-"), []).append(name)
    expected = [f"| `{n}` | {e} | {u} | {', '.join(s)} |" for (n, e, u), s in sorted(rows.items())]
    assert [line for line in table.splitlines() if line.startswith("| `")] == expected
