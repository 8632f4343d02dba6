"""The grid-world domain as the plugin API sees it: instances, and the choices left open.

The domain's ``DomainInfo`` (how a claim's ``maps:`` entries become maps, how a map is
named and hashed, what a spec may not be) and every choice the [Re] paper and the
original study leave open, each fixed once with its reason. The solvers are declared in
``audit.domains.gridworld.solvers``; ``plugin.py`` registers both.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from audit.domains.gridworld.maps import check_map_spec, map_label, resolve_map
from audit.domains.gridworld.solvers.declarations import DOMAIN, RULE_DEFAULTS
from audit.plugins import Choice, DomainInfo, Fitted

__all__ = ["CHOICES", "DOMAIN_INFO", "choices", "config_choices"]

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
        "trials",
        20,
        "Unstated (the [Re] paper, §7.4, reports success rates under slip): 20 executions "
        "per run make a run's success a fraction in steps of 5 %; the seeds of a claim "
        "average over runs, and the interval is that of a clustered proportion.",
        solvers=("astar_under_slip",),
    ),
    Choice(
        "astar_under_slip.max_steps",
        "4 × cells",
        "Unstated: an execution under slip stops after 4 × rows × cols steps (400 on a "
        "10×10 map) and counts as a failure, the horizon every grid-world solver shares "
        "(policy iteration's greedy path, Q-learning's episode cap, the DQN's).",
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
    """Return the grid world's unstated choices in force (learners' hyperparameters included).

    The DQN's and the tracking controller's fixed values are configuration records, not
    solver parameters, so they are listed without alternatives; the tracking claims vary
    the robot's limits explicitly instead (re-s2-faster-across-limits).
    """
    # The configuration modules, not the learners: the choices are plain data, and listing
    # them must not cost a Numba import (a warm `audit verify` would pay it for nothing).
    from audit.domains.gridworld.dqnconfig import DQNConfig
    from audit.domains.gridworld.qlconfig import choices as ql_choices
    from audit.domains.gridworld.trackingconfig import TrackingConfig

    return [*CHOICES, *ql_choices(), *config_choices(DQNConfig(), "dqn"),
            *config_choices(TrackingConfig(), "tracking")]


def config_choices(config: Any, prefix: str) -> list[Choice]:
    """Return a configuration record's fields as choices `prefix.field`, without alternatives.

    Each field's metadata gives its `reason`, and optionally whether it is `published`
    (said first) and its `unit` (said last).
    """
    out = []
    for f in fields(config):
        meta = f.metadata
        reason = ("Published. " if meta.get("published") else "") + meta["reason"]
        if meta.get("unit"):
            reason += f" ({meta['unit']})"
        out.append(Choice(f"{prefix}.{f.name}", getattr(config, f.name), reason))
    return out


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
    # The four maps were rebuilt to give Table 1's A* path lengths under the corner rule in
    # force (docs/maps.md): those lengths hold by construction.
    fitted=tuple(Fitted("astar", "distance", (1, 2, 3, 4), {"actions": actions,
                                                             "corner": "free"},
                        "Table 1's A* lengths, docs/maps.md") for actions in (4, 8)),
)
