"""Declare the grid world's solvers, domain and unstated choices for the plugin API.

This module and ``plugin.py`` (the hook implementations, found through the ``audit.plugins``
entry point) are the only modules of the domain that know the plugin API exists; everything
else in ``audit.domains.gridworld`` is plain functions over maps and arrays.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from typing import Any

from audit.domains.gridworld.astar import TIE_BREAKS
from audit.domains.gridworld.execution import STRATEGIES, TRIGGERS
from audit.domains.gridworld.maps import GridMap, check_map_spec, map_label, resolve_map
from audit.domains.gridworld.metrics import TURN_DEFINITIONS
from audit.domains.gridworld.model import COLLISIONS, CORNER_RULES, TURN_PENALTY_MODES, Rules
from audit.domains.gridworld.qlconfig import INITS, OBSERVATIONS
from audit.domains.gridworld.trackingconfig import TrackingConfig
from audit.params import Metric, Param, check_params
from audit.plugins import Choice, DomainInfo, SolverInfo

__all__ = ["CHOICES", "DOMAIN_INFO", "MAX_EPISODES", "RULE_DEFAULTS", "RULE_PARAMS", "SOLVERS",
           "choices"]

# Unpublished policy-evaluation threshold (dp.DEFAULT_THETA, repeated so that registering
# needs no Numba import; tests/test_solvers.py checks the two agree).
DEFAULT_THETA = 1e-6

DOMAIN = "gridworld"

# The Rules fields every model-based or learning solver accepts as parameters, declared
# with model.Rules's defaults and validity (the published move costs are not parameters).
_RULES = Rules()
RULE_PARAMS: tuple[Param, ...] = (
    Param("collision", str, _RULES.collision, "What a collision does: the penalty and a wasted "
          "step ('recoverable'), or the end of the episode ('terminal')", choices=COLLISIONS),
    Param("slip", float, _RULES.slip, "Probability that a neighbouring heading (±45°) fires "
          "instead of the commanded one ([Re] §7.4)", low=0.0, high=1.0),
    Param("corner", str, _RULES.corner, "Diagonal moves past an obstacle's corner: blocked if "
          "either side is ('strict'), if both are ('loose'), never ('free')",
          choices=CORNER_RULES),
    Param("turn_penalty", float, _RULES.turn_penalty, "Reward cost of a change of heading",
          low=0.0),
    Param("collision_penalty", float, _RULES.collision_penalty, "Reward cost of a collision",
          low=0.0),
    Param("goal_reward", float, _RULES.goal_reward, "Reward for reaching the goal"),
    Param("turn_penalty_mode", str, _RULES.turn_penalty_mode, "Every change of heading costs "
          "the same ('flat'), or in proportion to its angle ('angle')",
          choices=TURN_PENALTY_MODES),
)
RULE_DEFAULTS: dict[str, Any] = {p.name: p.default for p in RULE_PARAMS}

# Every choice the papers leave open, fixed once here with its reason; the report lists
# them. `name` is the solver parameter it sets; `--sensitivity` tries each alternative in
# turn. The values in force are model.Rules's, read from RULE_DEFAULTS.
CHOICES: tuple[Choice, ...] = (
    Choice(
        "turn_penalty",
        RULE_DEFAULTS["turn_penalty"],
        "The original publishes a direction-change term but not its size; half a cardinal "
        "move is the smallest step of the published reward scale (-1, -1.5).",
        (0.25, 1.0),
    ),
    Choice(
        "collision_penalty",
        RULE_DEFAULTS["collision_penalty"],
        "Unpublished size of the collision penalty; ten moves' cost dominates any single "
        "move while keeping values well scaled.",
        (5.0, 100.0),
    ),
    Choice(
        "goal_reward",
        RULE_DEFAULTS["goal_reward"],
        "The published reward lists movement, collision and direction terms only; reaching "
        "the goal ends the costs, which is the incentive. No term is added.",
        (10.0, 100.0),
    ),
    Choice(
        "collision",
        RULE_DEFAULTS["collision"],
        "Unstated (the [Re] paper, §5.2): a collision costs the penalty and a wasted step; the "
        "[Re] paper evaluates both readings (§7.3).",
        ("terminal",),
    ),
    Choice(
        "corner",
        RULE_DEFAULTS["corner"],
        "Unstated: a diagonal move checks only its target cell. The simplest reading, and "
        "the one under which two-bar layouts reproduce Table 1's A*(4) 24.00 / A*(8) 18.73 "
        "pair (the strict rule cannot, docs/maps.md).",
        ("loose", "strict"),
    ),
    Choice(
        "turn_penalty_mode",
        RULE_DEFAULTS["turn_penalty_mode"],
        "Unstated: every change of heading costs the same, matching the [Re] paper's turn "
        "definition (a change of heading).",
        ("angle",),
    ),
    Choice(
        "turn_definition",
        "change",
        "The [Re] paper's definition (§5.2): one turn per change of heading between "
        "consecutive moves; it notes angle weighting would give other counts.",
        ("angle",),
    ),
    Choice(
        "theta",
        1e-6,
        "Unpublished policy-evaluation threshold (max |dV|); 1e-6 is the customary small "
        "threshold of textbook policy iteration.",
        (1e-3, 1e-9),
    ),
    Choice(
        "trigger",
        "blocked",
        "Unstated replanning trigger on an unknown map: replan when the remaining plan is "
        "believed blocked, the [Re] paper's 'upon discovering an obstacle, record it and "
        "replan' (§7.5).",
        ("every_step",),
    ),
    Choice(
        "tie_break",
        "low_h",
        "Unpublished A* tie-breaking: among equal f, the node nearer the goal first, then "
        "insertion order.",
        ("high_h", "fifo"),
    ),
)


def choices() -> list[Choice]:
    """Return the grid world's unstated choices in force (learners' hyperparameters included)."""
    # qlconfig, not qlearning: the choices are plain data, and listing them must not cost
    # a Numba import (a warm `audit verify` would pay it for nothing).
    from audit.domains.gridworld.qlconfig import choices as ql_choices

    return list(CHOICES) + list(ql_choices()) + _config_choices()


def _config_choices() -> list[Choice]:
    """Return the DQN's and the tracking controller's fixed values, listed but not varied.

    They are configuration records, not solver parameters, so they carry no alternatives;
    the tracking claims vary the robot's limits explicitly instead (re-s2-faster-across-limits).
    """
    from audit.domains.gridworld.dqnconfig import config_choices as dqn_choices
    from audit.domains.gridworld.trackingconfig import config_choices as tracking_choices

    out = [Choice(f"dqn.{c['name']}", c["value"],
                  ("Published. " if c["published"] else "") + c["reason"])
           for c in dqn_choices()]
    out += [Choice(f"tracking.{c['name']}", c["value"], f"{c['reason']} ({c['unit']})")
            for c in tracking_choices()]
    return out


def _ql_defaults() -> dict[str, Any]:
    """Return Q-learning's default hyperparameters as plain data, in field order."""
    from dataclasses import asdict

    from audit.domains.gridworld.qlconfig import DEFAULTS

    return asdict(DEFAULTS)


def _rules_from(params: Mapping[str, Any], *, leave: tuple[str, ...] = ()) -> Rules:
    """Return the model Rules named by a solver's parameters (less those in ``leave``)."""
    return Rules(**{k: params[k] for k in RULE_DEFAULTS if k in params and k not in leave})


def _capabilities(actions: int | str, model: str, information: str = "full-map"):
    """Return a capabilities function with fixed values (the action set may be a param)."""

    def capabilities(params: Mapping[str, Any]) -> dict[str, Any]:
        acts = params.get("actions", 8) if actions == "param" else actions
        return {"actions": int(acts), "model": model, "information": information}

    return capabilities


# ---- solvers -----------------------------------------------------------------------------


def run_astar(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run A* (4 or 8 actions) and return its metrics."""
    from audit.domains.gridworld.astar import astar

    metrics = astar(
        grid,
        int(params.get("actions", 8)),
        tie_break=params.get("tie_break", "low_h"),
        corner=params.get("corner", "free"),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()
    return _with_effort(metrics, "expanded")


def run_policy_iteration(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run policy iteration over the full model and return its metrics."""
    from audit.domains.gridworld.dp import policy_iteration

    metrics = policy_iteration(
        grid,
        float(params.get("gamma", 0.99)),
        theta=float(params.get("theta", 1e-6)),
        rules=_rules_from(params),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()
    return _with_effort(metrics, "sweeps")


def run_value_iteration(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Run value iteration over the full model and return its metrics."""
    from audit.domains.gridworld.dp import value_iteration

    return value_iteration(
        grid,
        float(params.get("gamma", 0.99)),
        rules=_rules_from(params),
        turn_definition=params.get("turn_definition", "change"),
    ).to_metrics()


def _ql_kwargs(params: Mapping[str, Any]) -> dict[str, Any]:
    """Split q_learning's parameters into its keywords, Rules and QLConfig overrides."""
    # slip and collision are q_learning's own keywords; the rest of Rules goes in `rules`.
    hyper = {k: params[k] for k in QL_HYPER if k in params}
    return {
        "episodes": int(params.get("episodes", QL_DEFAULTS["episodes"])),
        "init": params.get("init", "zero"),
        "slip": float(params.get("slip", 0.0)),
        "collision": params.get("collision", "recoverable"),
        "rules": _rules_from(params, leave=("slip", "collision")),
        "turn_definition": params.get("turn_definition", "change"),
        "observation": params.get("observation", "state"),
        **hyper,
    }


def _with_effort(metrics: dict, key: str) -> dict:
    """Add §5.3's hardware-independent effort (visits or expanded nodes) under one name."""
    return {**metrics, "effort": metrics[key]}


def run_q_learning(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train tabular Q-learning and return its evaluation metrics."""
    from audit.domains.gridworld.qlearning import q_learning

    result = q_learning(grid, seed=int(seed or 0), **_ql_kwargs(params))
    return _with_effort(result.to_metrics(), "visits")


def batch_q_learning(grids: list[GridMap], seeds: list[int], **params: Any) -> list[dict]:
    """Train many (map, seed) pairs at once; equal to run_q_learning on each."""
    from audit.domains.gridworld.qlearning import q_learning_batch

    results = q_learning_batch(grids, [int(s or 0) for s in seeds], **_ql_kwargs(params))
    return [_with_effort(r.to_metrics(), "visits") for r in results]


def run_astar_under_slip(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Execute A*(8) under slip, planning once or replanning every step."""
    from audit.domains.gridworld.execution import astar_under_slip

    result = astar_under_slip(
        grid,
        slip=float(params.get("slip", 0.0)),
        strategy=params.get("strategy", "replan"),
        seed=int(seed or 0),
        trials=int(params.get("trials", 20)),
        corner=params.get("corner", "free"),
    )
    return _with_effort(result.to_metrics(), "expanded")


def run_optimistic_replanning(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Drive an initially unknown map, assuming unseen cells free, replanning on discovery."""
    from audit.domains.gridworld.execution import optimistic_replanning

    result = optimistic_replanning(
        grid,
        sensor_range=int(params.get("sensor_range", 1)),
        trigger=params.get("trigger", "blocked"),
        corner=params.get("corner", "free"),
    )
    return _with_effort(result.to_metrics(), "expanded")


def run_dqn(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Train the original study's deep Q-network and return its evaluation metrics."""
    from audit.domains.gridworld.dqn import dqn

    result = dqn(
        grid,
        seed=int(seed or 0),
        episodes=int(params.get("episodes", 1000)),
        slip=float(params.get("slip", 0.0)),
        collision=params.get("collision", "recoverable"),
        turn_definition=params.get("turn_definition", "change"),
    )
    return _with_effort(result.to_metrics(), "visits")


def run_tracking(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
    """Plan with ``planner`` and track its path with the Lyapunov controller."""
    from dataclasses import fields

    from audit.domains.gridworld.tracking import TrackingConfig, track_path

    planner = params.get("planner", "policy_iteration")
    planners = {"policy_iteration": run_policy_iteration, "astar": run_astar}
    if planner not in planners:
        raise ValueError(f"'planner' must be one of {sorted(planners)} (got {planner!r})")
    plan_params = {
        k: v
        for k, v in params.items()
        if k in RULE_DEFAULTS or k in ("actions", "gamma", "theta", "tie_break", "turn_definition")
    }
    planned = planners[planner](grid, seed=seed, **plan_params)
    if not planned["success"]:
        raise ValueError(f"'planner' {planner} found no path to track")
    names = {f.name for f in fields(TrackingConfig)}
    config = TrackingConfig(**{k: float(v) for k, v in params.items() if k in names})
    offset = tuple(float(params.get(k, 0.0)) for k in ("start_dx", "start_dy", "start_dtheta"))
    tracked = track_path(planned["path"], config, start_perturbation=offset)
    out = {f"path_{k}": planned[k] for k in ("distance", "turns")}
    return {**tracked.to_metrics(), **out, "path": planned["path"]}


# Q-learning's defaults, from its Numba-free configuration module (registering costs no
# Numba import); tests/test_solvers.py checks they are qlearning.QLConfig's.
QL_DEFAULTS: dict[str, Any] = _ql_defaults()
QL_HYPER = tuple(k for k in QL_DEFAULTS if k != "episodes")

# ---- declarations ------------------------------------------------------------------------
# Every parameter of every solver, declared once: validation, `audit solve`, `audit solvers`
# and the starter claim read these, and each solver refuses a value outside them. The
# ranges are those the code accepts (model.Rules, qlconfig.QLConfig, trackingconfig,
# execution's checks); the only upper bounds not of that kind are marked as resource limits.

#: Episodes beyond this are refused as a resource limit (a run of hours), not a validity bound.
MAX_EPISODES = 1_000_000
_CELL = "cells"  # path lengths: the [Re] paper's unit, a cell side of 1


_TURN_DEF = Param("turn_definition", str, "change", "How turns are counted: one per change "
                  "of heading ('change', [Re] §5.2) or weighted by angle in 90° units ('angle')",
                  choices=TURN_DEFINITIONS)
_GAMMA = Param("gamma", float, QL_DEFAULTS["gamma"], "Discount factor (published: 0.99)",
               low=0.0, high=1.0)
_THETA = Param("theta", float, DEFAULT_THETA, "Policy-evaluation stopping threshold on "
               "max |ΔV|", low=0.0, low_open=True)
_ACTIONS = Param("actions", int, 8, "Action set: 4 (cardinal) or 8 (with diagonals)",
                 choices=(4, 8))
_CORNER = next(p for p in RULE_PARAMS if p.name == "corner")
_SLIP = next(p for p in RULE_PARAMS if p.name == "slip")
_COLLISION = next(p for p in RULE_PARAMS if p.name == "collision")
_EPISODES = Param("episodes", int, QL_DEFAULTS["episodes"], "Training episodes (at most "
                  f"{MAX_EPISODES:,}, a resource limit)", low=1, high=MAX_EPISODES)

ASTAR_PARAMS: tuple[Param, ...] = (
    _ACTIONS,
    Param("tie_break", str, "low_h", "Among equal f: the node nearer the goal first ('low_h'), "
          "the farther ('high_h'), or insertion order ('fifo')", choices=TIE_BREAKS),
    _CORNER,
    _TURN_DEF,
)
VI_PARAMS: tuple[Param, ...] = (_GAMMA, _TURN_DEF, *RULE_PARAMS)
PI_PARAMS: tuple[Param, ...] = (*VI_PARAMS, _THETA)
QL_PARAMS: tuple[Param, ...] = (
    _GAMMA,
    Param("alpha", float, QL_DEFAULTS["alpha"], "Learning rate (constant step size)",
          low=0.0, high=1.0, low_open=True),
    Param("epsilon_start", float, QL_DEFAULTS["epsilon_start"], "Initial exploration rate ε",
          low=0.0, high=1.0),
    Param("epsilon_decay", float, QL_DEFAULTS["epsilon_decay"], "Factor applied to ε after "
          "each episode", low=0.0, high=1.0, low_open=True),
    Param("epsilon_min", float, QL_DEFAULTS["epsilon_min"], "Floor of ε (at most "
          "epsilon_start)", low=0.0, high=1.0),
    _EPISODES,
    Param("step_cap_factor", int, QL_DEFAULTS["step_cap_factor"], "Episode step cap as a "
          "multiple of the number of cells", low=1),
    Param("eval_rollouts", int, QL_DEFAULTS["eval_rollouts"], "Greedy rollouts under the "
          "training slip that estimate success", low=1),
    Param("init", str, "zero", "Q-table initialisation: zeros, or minus the A*(8) cost-to-go "
          "('heuristic')", choices=INITS),
    Param("observation", str, "state", "What the table is indexed by: policy iteration's "
          "state, or the cell only", choices=OBSERVATIONS),
    _TURN_DEF,
    *RULE_PARAMS,
)
SLIP_PARAMS: tuple[Param, ...] = (
    _SLIP,
    Param("strategy", str, "replan", "Plan once and execute open-loop ('plan_once'), or replan "
          "before every step ('replan')", choices=STRATEGIES),
    Param("trials", int, 20, "Executions per run; success is the fraction that reach the goal",
          low=1),
    _CORNER,
)
REPLAN_PARAMS: tuple[Param, ...] = (
    Param("sensor_range", int, 1, "Chebyshev radius the robot senses, in cells", low=0,
          unit=_CELL),
    Param("trigger", str, "blocked", "Replan when the plan is believed blocked ('blocked') or "
          "before every step ('every_step')", choices=TRIGGERS),
    _CORNER,
)
DQN_PARAMS: tuple[Param, ...] = (
    Param("episodes", int, 1000, "Training episodes (published: 1000; at most "
          f"{MAX_EPISODES:,}, a resource limit)", low=1, high=MAX_EPISODES),
    _SLIP,
    _COLLISION,
    _TURN_DEF,
)
_TRACK = TrackingConfig()
TRACKING_PARAMS: tuple[Param, ...] = (
    Param("planner", str, "policy_iteration", "The planner whose path is tracked",
          choices=("policy_iteration", "astar")),
    _ACTIONS,
    *RULE_PARAMS,
    Param("v_max", float, _TRACK.v_max, "Speed limit", low=0.0, low_open=True, unit="m/s"),
    Param("omega_max", float, _TRACK.omega_max, "Turn-rate limit", low=0.0, low_open=True,
          unit="rad/s"),
    Param("a_max", float, _TRACK.a_max, "Acceleration limit", low=0.0, low_open=True,
          unit="m/s^2"),
    Param("alpha_max", float, _TRACK.alpha_max, "Angular-acceleration limit", low=0.0,
          low_open=True, unit="rad/s^2"),
    # The start offset keeps the robot inside its first cell (side 1 m) and its heading
    # within a half turn: beyond either it would start in another cell or another heading.
    Param("start_dx", float, 0.0, "Start offset from the first cell's centre along x",
          low=-0.5, high=0.5, unit="m"),
    Param("start_dy", float, 0.0, "Start offset from the first cell's centre along y",
          low=-0.5, high=0.5, unit="m"),
    Param("start_dtheta", float, 0.0, "Start heading offset", low=-math.pi, high=math.pi,
          unit="rad"),
)

_DISTANCE = Metric("distance", "continuous", _CELL, "Euclidean length of the path (inf if none)")
_TURNS = Metric("turns", "continuous", None, "Turns along the path, by turn_definition (inf if "
                "none)")
_SUCCESS = Metric("success", "binary", None, "The path reaches the goal (1) or not (0)")
_RATE = Metric("success", "continuous", "fraction", "Fraction of evaluation rollouts (or "
               "trials) reaching the goal")
_REACHED = Metric("reached", "binary", None, "The noiseless greedy path reaches the goal")
_EXPANDED = Metric("expanded", "count", "nodes", "A* nodes expanded")
_SWEEPS = Metric("sweeps", "count", "sweeps", "Value sweeps over all states")
_ITERATIONS = Metric("iterations", "count", None, "Policy-improvement iterations")
_VISITS = Metric("visits", "count", "steps", "Environment steps during training")
_EPISODES_RUN = Metric("episodes", "count", "episodes", "Training episodes run")


def _effort(unit: str, kind: str = "count") -> Metric:
    """Return §5.3's hardware-independent effort metric, in the solver's own unit."""
    return Metric("effort", kind, unit, "Hardware-independent effort ([Re] §5.3)")


ASTAR_METRICS = (_DISTANCE, _TURNS, _EXPANDED, _SUCCESS, _effort("nodes"))
DP_METRICS = (_DISTANCE, _TURNS, _SUCCESS, _SWEEPS, _ITERATIONS)
PI_METRICS = (*DP_METRICS, _effort("sweeps"))
QL_METRICS = (_RATE, _DISTANCE, _TURNS, _REACHED, _VISITS, _EPISODES_RUN,
              Metric("train_success", "continuous", "fraction",
                     "Fraction of training episodes that reached the goal"),
              _effort("steps"))
SLIP_METRICS = (_RATE,
                Metric("expanded", "continuous", "nodes", "A* nodes expanded per trial (mean)"),
                Metric("steps", "continuous", "steps", "Executed steps per trial (mean)"),
                Metric("trials", "count", None, "Executions run"),
                _effort("nodes", "continuous"))
REPLAN_METRICS = (_SUCCESS, _EXPANDED,
                  Metric("replans", "count", None, "A* calls"),
                  Metric("steps", "count", "steps", "Executed steps (a collision wastes one)"),
                  Metric("collisions", "count", None, "Collisions on the way"),
                  _DISTANCE, _TURNS, _effort("nodes"))
DQN_METRICS = (_RATE, _DISTANCE, _TURNS, _REACHED, _VISITS,
               Metric("updates", "count", None, "Gradient steps"),
               _EPISODES_RUN,
               Metric("final_return", "continuous", None, "Undiscounted return of the last "
                      "training episode"),
               _effort("steps"))
TRACKING_METRICS = (
    Metric("time_to_goal", "continuous", "s", "Time until the robot stops at the goal (or the "
           "cap)"),
    Metric("peak_error", "continuous", "m", "Largest distance from the reference"),
    Metric("mean_error", "continuous", "m", "Mean distance from the reference"),
    Metric("heading_change", "continuous", "rad", "Total rotation commanded"),
    Metric("effort", "continuous", "rad^2/s^3", "Control effort: the integral of the squared "
           "turn-rate change"),
    Metric("reached", "binary", None, "The robot stopped at the goal before the cap"),
    Metric("path_distance", "continuous", "m", "Length of the planned path (cell side 1 m)"),
    Metric("path_turns", "continuous", None, "Turns of the planned path"),
)


def _refuse(declared: tuple[Param, ...], params: Mapping[str, Any]) -> None:
    """Raise ValueError for the first parameter outside its declaration."""
    problems = check_params(declared, params)
    if problems:
        name, expected, got = problems[0]
        raise ValueError(f"'{name}' must be {expected} (got {got})")


def _checked(fn: Callable[..., dict], declared: tuple[Param, ...]) -> Callable[..., dict]:
    """Return `fn` refusing any parameter value its declaration refuses (never a fallback)."""

    @functools.wraps(fn)
    def run(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
        _refuse(declared, params)
        return fn(grid, seed=seed, **params)

    return run


def _checked_batch(fn: Callable[..., list[dict]],
                   declared: tuple[Param, ...]) -> Callable[..., list[dict]]:
    """Return the batch `fn` refusing what its declaration refuses."""

    @functools.wraps(fn)
    def run(grids: list[GridMap], seeds: list[int], **params: Any) -> list[dict]:
        _refuse(declared, params)
        return fn(grids, seeds, **params)

    return run


#: Every solver of the domain, in the order `audit new` and `audit solvers` show them.
SOLVERS: list[SolverInfo] = []


def _declare(info: SolverInfo) -> SolverInfo:
    """Add a solver to SOLVERS (the plugin hook returns them) and return it."""
    SOLVERS.append(info)
    return info


# Scheduling estimates (SolverInfo.cost), measured on the 2-core development machine in a
# cold `audit verify claims/` (benchmarks/README.md): a float32 DQN run of 1000 episodes
# takes about 1.1 s, a 1000-episode Q-learning run on a 10x10 map about 15 ms. They order
# the work only; no result depends on them.
DQN_SECONDS_PER_EPISODE = 1.1e-3
QL_SECONDS_PER_EPISODE = 1.5e-5


def _per_episode(seconds: float, default_episodes: int) -> Callable[[Mapping[str, Any]], float]:
    """Return a cost estimate proportional to a run's training episodes."""

    def cost(params: Mapping[str, Any]) -> float:
        return seconds * float(params.get("episodes", default_episodes))

    return cost


def _solver(name: str, fn: Callable[..., dict], declared: tuple[Param, ...],
            metrics: tuple[Metric, ...], **info: Any) -> SolverInfo:
    """Declare one grid-world solver with its declarations, its callables checked by them."""
    batch = info.pop("batch", None)
    return _declare(SolverInfo(
        name=name, fn=_checked(fn, declared), domain=DOMAIN, params=declared,
        metric_info=metrics, batch=_checked_batch(batch, declared) if batch else None, **info,
    ))


DOMAIN_INFO = DomainInfo(
    name=DOMAIN,
    load_map=resolve_map,
    map_digest=lambda grid: grid.digest(),
    map_label=map_label,
    choices=choices,
    check_instance=check_map_spec,
    example_instance=1,
    # The [Re] paper's protocol: 15 seeds per map (overridable per claim, condition or CLI).
    default_seeds=15,
    packages=("numba", "gymnasium"),
    description="The [Re] paper's 10x10 grid world: maps, planners and learners",
)

_solver("astar", run_astar, ASTAR_PARAMS, ASTAR_METRICS, deterministic=True,
        capabilities=_capabilities("param", "model-based"),
        description="A* with 4 (Manhattan) or 8 (octile) actions, unit/√2 costs")
_solver("policy_iteration", run_policy_iteration, PI_PARAMS, PI_METRICS, deterministic=True,
        capabilities=_capabilities(8, "model-based"),
        description="Policy iteration over the full transition model (the original study's "
        "method)")
_solver("value_iteration", run_value_iteration, VI_PARAMS, DP_METRICS, deterministic=True,
        capabilities=_capabilities(8, "model-based"),
        description="Value iteration over the full model (policy iteration's cross-check)")
_solver("tracking", run_tracking, TRACKING_PARAMS, TRACKING_METRICS, deterministic=True,
        capabilities=_capabilities("param", "model-based"),
        description="A planner's path tracked by a Lyapunov (Kanayama) controller on a unicycle")
_solver("q_learning", run_q_learning, QL_PARAMS, QL_METRICS, deterministic=False,
        capabilities=_capabilities(8, "model-free"), batch=batch_q_learning,
        cost=_per_episode(QL_SECONDS_PER_EPISODE, QL_DEFAULTS["episodes"]),
        description="Tabular Q-learning on the policy-iteration state and reward (the [Re] §7.2)")
_solver("astar_under_slip", run_astar_under_slip, SLIP_PARAMS, SLIP_METRICS,
        deterministic=False, capabilities=_capabilities(8, "model-based"),
        description="A*(8) executed under slip: planned once, or replanned after every step")
_solver("optimistic_replanning", run_optimistic_replanning, REPLAN_PARAMS, REPLAN_METRICS,
        deterministic=True, capabilities=_capabilities(8, "model-based", "unknown-map"),
        description="A*(8) on an unknown map: unseen cells assumed free, replan on discovery")
_solver("dqn", run_dqn, DQN_PARAMS, DQN_METRICS, deterministic=False,
        capabilities=_capabilities(8, "model-free"),
        cost=_per_episode(DQN_SECONDS_PER_EPISODE, 1000),
        description="The original study's deep Q-network (NumPy, two hidden layers of 64)")
