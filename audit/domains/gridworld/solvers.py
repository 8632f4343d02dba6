"""Register the grid world's solvers, domain and unstated choices with the engine's registry.

This is the only module of the domain that knows the registry exists; everything else in
``audit.domains.gridworld`` is plain functions over maps and arrays.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from audit.domains.gridworld.maps import GridMap, map_label, resolve_map
from audit.domains.gridworld.model import Rules
from audit.registry import Choice, DomainInfo, SolverInfo, register_domain, register_solver

__all__ = ["CHOICES", "RULE_DEFAULTS", "choices"]

DOMAIN = "gridworld"

# The Rules fields every model-based or learning solver accepts as parameters, with
# model.Rules's defaults (the published move costs are not parameters).
RULE_DEFAULTS: dict[str, Any] = {
    name: getattr(Rules(), name)
    for name in ("collision", "slip", "corner", "turn_penalty", "collision_penalty",
                 "goal_reward", "turn_penalty_mode")
}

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

register_domain(
    DomainInfo(
        name=DOMAIN,
        load_map=resolve_map,
        map_digest=lambda grid: grid.digest(),
        map_label=map_label,
        choices=choices,
    )
)

_A = {"tie_break": "low_h", "corner": "free", "turn_definition": "change"}
register_solver(
    SolverInfo(
        name="astar",
        fn=run_astar,
        domain=DOMAIN,
        deterministic=True,
        capabilities=_capabilities("param", "model-based"),
        metrics=("distance", "turns", "expanded", "success"),
        defaults={"actions": 8, **_A},
        description="A* with 4 (Manhattan) or 8 (octile) actions, unit/√2 costs",
    )
)
_DP = {"gamma": 0.99, "turn_definition": "change", **RULE_DEFAULTS}
register_solver(
    SolverInfo(
        name="policy_iteration",
        fn=run_policy_iteration,
        domain=DOMAIN,
        deterministic=True,
        capabilities=_capabilities(8, "model-based"),
        metrics=("distance", "turns", "success", "sweeps", "iterations"),
        defaults={**_DP, "theta": 1e-6},
        description="Policy iteration over the full transition model (the original study's method)",
    )
)
register_solver(
    SolverInfo(
        name="value_iteration",
        fn=run_value_iteration,
        domain=DOMAIN,
        deterministic=True,
        capabilities=_capabilities(8, "model-based"),
        metrics=("distance", "turns", "success", "sweeps", "iterations"),
        defaults=_DP,
        description="Value iteration over the full model (policy iteration's cross-check)",
    )
)
register_solver(
    SolverInfo(
        name="tracking",
        fn=run_tracking,
        domain=DOMAIN,
        deterministic=True,
        capabilities=lambda p: {
            "actions": int(p.get("actions", 8)),
            "model": "model-based",
            "information": "full-map",
        },
        metrics=(
            "time_to_goal",
            "peak_error",
            "mean_error",
            "heading_change",
            "effort",
            "reached",
            "path_distance",
            "path_turns",
        ),
        defaults={
            "planner": "policy_iteration",
            "actions": 8,
            **RULE_DEFAULTS,
            "v_max": 0.5,
            "omega_max": 1.5707963267948966,
            "a_max": 0.5,
            "alpha_max": 3.141592653589793,
            # the robot's start offset from the first cell's centre (m, m, rad)
            "start_dx": 0.0,
            "start_dy": 0.0,
            "start_dtheta": 0.0,
        },
        description="A planner's path tracked by a Lyapunov (Kanayama) controller on a unicycle",
    )
)
register_solver(SolverInfo(
    name="q_learning", fn=run_q_learning, domain=DOMAIN, deterministic=False,
    capabilities=_capabilities(8, "model-free"),
    metrics=("success", "distance", "turns", "reached", "visits", "episodes", "train_success",
             "effort"),
    defaults={**QL_DEFAULTS, "init": "zero", "observation": "state", "turn_definition": "change",
              **RULE_DEFAULTS},
    batch=batch_q_learning,
    description="Tabular Q-learning on the policy-iteration state and reward (the [Re] §7.2)",
))
register_solver(SolverInfo(
    name="astar_under_slip", fn=run_astar_under_slip, domain=DOMAIN, deterministic=False,
    capabilities=_capabilities(8, "model-based"),
    metrics=("success", "expanded", "steps", "trials", "effort"),
    defaults={"slip": 0.0, "strategy": "replan", "trials": 20, "corner": "free"},
    description="A*(8) executed under slip: planned once, or replanned after every step",
))
register_solver(SolverInfo(
    name="optimistic_replanning", fn=run_optimistic_replanning, domain=DOMAIN,
    deterministic=True,
    capabilities=_capabilities(8, "model-based", "unknown-map"),
    metrics=("success", "expanded", "replans", "steps", "collisions", "distance", "turns",
             "effort"),
    defaults={"sensor_range": 1, "trigger": "blocked", "corner": "free"},
    description="A*(8) on an unknown map: unseen cells assumed free, replan on discovery",
))
register_solver(SolverInfo(
    name="dqn", fn=run_dqn, domain=DOMAIN, deterministic=False,
    capabilities=_capabilities(8, "model-free"),
    metrics=("success", "distance", "turns", "reached", "visits", "updates", "episodes",
             "final_return", "effort"),
    defaults={"episodes": 1000, "slip": 0.0, "collision": "recoverable",
              "turn_definition": "change"},
    description="The original study's deep Q-network (NumPy, two hidden layers of 64)",
))
from audit.domains.gridworld import figures as _figures  # noqa: E402,F401  registers the domain's figures
