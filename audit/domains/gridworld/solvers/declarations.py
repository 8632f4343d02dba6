"""What every grid-world solver declares alike: the model's rules as parameters, metrics, checks.

Imports only the modules every solver's code imports anyway (the map, the model, the path
metrics) and the plugin API, so that it adds nothing to any solver's code fingerprint.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Mapping
from typing import Any

from audit.domains.gridworld.maps import GridMap
from audit.domains.gridworld.metrics import TURN_DEFINITIONS, path_turns
from audit.domains.gridworld.model import COLLISIONS, CORNER_RULES, TURN_PENALTY_MODES, Rules
from audit.plugins import Metric, Param, SolverInfo, check_params

__all__ = [
    "ACTIONS",
    "CELL",
    "COLLISION",
    "CORNER",
    "DISTANCE",
    "DOMAIN",
    "EPISODES_RUN",
    "EXPANDED",
    "GAMMA",
    "MAX_EPISODES",
    "RATE",
    "REACHED",
    "RULE_DEFAULTS",
    "RULE_PARAMS",
    "SLIP",
    "SUCCESS",
    "TURNS",
    "TURN_DEF",
    "VISITS",
    "capabilities",
    "declare",
    "effort",
    "per_episode",
    "rules_from",
    "turns_rescorer",
    "with_effort",
]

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

#: Episodes beyond this are refused as a resource limit (a run of hours), not a validity bound.
MAX_EPISODES = 1_000_000
CELL = "cells"  # path lengths: the [Re] paper's unit, a cell side of 1

# How a finished route's turns are counted: no solver plans or trains by it, so it changes
# the turns metric only (the planners' and learners' routes are the same either way).
TURN_DEF = Param("turn_definition", str, "change", "How turns are counted: one per change "
                 "of heading ('change', [Re] §5.2) or weighted by angle in 90° units ('angle')",
                 choices=TURN_DEFINITIONS, affects=("turns",))
# Published for the original study's policy iteration; Q-learning declares its own default
# (qlconfig's, equal today) on the same declaration.
GAMMA = Param("gamma", float, 0.99, "Discount factor (published: 0.99)", low=0.0, high=1.0)
ACTIONS = Param("actions", int, 8, "Action set: 4 (cardinal) or 8 (with diagonals)",
                choices=(4, 8))
CORNER = next(p for p in RULE_PARAMS if p.name == "corner")
SLIP = next(p for p in RULE_PARAMS if p.name == "slip")
COLLISION = next(p for p in RULE_PARAMS if p.name == "collision")

DISTANCE = Metric("distance", "continuous", CELL, "Euclidean length of the path (inf if none)")
TURNS = Metric("turns", "continuous", None, "Turns along the path, by turn_definition (inf if "
               "none)")
SUCCESS = Metric("success", "binary", None, "The path reaches the goal (1) or not (0)")
RATE = Metric("success", "fraction", "fraction", "Fraction of evaluation rollouts (or "
              "trials) reaching the goal")
REACHED = Metric("reached", "binary", None, "The noiseless greedy path reaches the goal")
EXPANDED = Metric("expanded", "count", "nodes", "A* nodes expanded")
VISITS = Metric("visits", "count", "steps", "Environment steps during training")
EPISODES_RUN = Metric("episodes", "count", "episodes", "Training episodes run")


def turns_rescorer(reached: str) -> Callable[[Mapping[str, Any], Mapping[str, Any]], dict]:
    """Return the `rescore` of turn_definition: a finished route's turns counted another way.

    Every solver counts its route's turns the same way at the end (`path_turns` of the
    route it returns, infinite when the route misses the goal), so the route alone gives
    the turns under either definition; `reached` names the metric that says it arrived.
    """

    def rescore(metrics: Mapping[str, Any], params: Mapping[str, Any]) -> dict:
        path = metrics["path"]
        cells = json.loads(path) if isinstance(path, str) else path
        turns = (path_turns(cells, params.get("turn_definition", TURN_DEF.default))
                 if metrics[reached] else math.inf)
        return {"turns": turns}

    return rescore


def effort(unit: str, kind: str = "count") -> Metric:
    """Return §5.3's hardware-independent effort metric, in the solver's own unit."""
    return Metric("effort", kind, unit, "Hardware-independent effort ([Re] §5.3)")


def with_effort(metrics: dict, key: str) -> dict:
    """Add §5.3's hardware-independent effort (visits or expanded nodes) under one name."""
    return {**metrics, "effort": metrics[key]}


def rules_from(params: Mapping[str, Any], *, leave: tuple[str, ...] = ()) -> Rules:
    """Return the model Rules named by a solver's parameters (less those in ``leave``)."""
    return Rules(**{k: params[k] for k in RULE_DEFAULTS if k in params and k not in leave})


def capabilities(actions: int | str, model: str,
                 information: str = "full-map") -> Callable[[Mapping[str, Any]], dict]:
    """Return a capabilities function with fixed values (the action set may be a param)."""

    def of(params: Mapping[str, Any]) -> dict[str, Any]:
        acts = params.get("actions", 8) if actions == "param" else actions
        # The corner rule is the world's: a solver without the parameter (the DQN) lives
        # under the default, so a comparison with one that takes another is unmatched.
        return {"actions": int(acts), "model": model, "information": information,
                "corner": params.get("corner", RULE_DEFAULTS["corner"])}

    return of


def per_episode(seconds: float, default_episodes: int) -> Callable[[Mapping[str, Any]], float]:
    """Return a cost estimate proportional to a run's training episodes."""

    def cost(params: Mapping[str, Any]) -> float:
        return seconds * float(params.get("episodes", default_episodes))

    return cost


ParamRules = Callable[[Mapping[str, Any]], list[tuple[str, str, str]]]


def _refuse(declared: tuple[Param, ...], params: Mapping[str, Any],
            rules: ParamRules | None = None) -> None:
    """Raise ValueError for the first parameter outside its declaration or its rules."""
    problems = check_params(declared, params)
    if not problems and rules is not None:
        problems = list(rules({**{p.name: p.default for p in declared}, **params}))
    if problems:
        name, expected, got = problems[0]
        raise ValueError(f"'{name}' must be {expected} (got {got})")


def _checked(fn: Callable[..., dict], declared: tuple[Param, ...],
             rules: ParamRules | None = None) -> Callable[..., dict]:
    """Return `fn` refusing any parameter value its declaration refuses (never a fallback)."""

    @functools.wraps(fn)
    def run(grid: GridMap, *, seed: int | None = None, **params: Any) -> dict:
        _refuse(declared, params, rules)
        return fn(grid, seed=seed, **params)

    return run


def _checked_batch(fn: Callable[..., list[dict]], declared: tuple[Param, ...],
                   rules: ParamRules | None = None) -> Callable[..., list[dict]]:
    """Return the batch `fn` refusing what its declaration refuses."""

    @functools.wraps(fn)
    def run(grids: list[GridMap], seeds: list[int], **params: Any) -> list[dict]:
        _refuse(declared, params, rules)
        return fn(grids, seeds, **params)

    return run


def declare(name: str, fn: Callable[..., dict], declared: tuple[Param, ...],
            metrics: tuple[Metric, ...], **info: Any) -> SolverInfo:
    """Return one grid-world solver's SolverInfo, its callables checked by its declarations.

    The wrappers keep `fn`'s name and module (`functools.wraps`), so the engine keys the
    runs by the module that defines `fn`, the one whose imports are the solver's code.
    """
    batch = info.pop("batch", None)
    rules = info.get("check_params")  # the same rules at run time as at validation
    return SolverInfo(
        name=name, fn=_checked(fn, declared, rules), domain=DOMAIN, params=declared,
        metric_info=metrics, batch=_checked_batch(batch, declared, rules) if batch else None,
        **info,
    )
