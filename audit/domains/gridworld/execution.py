"""Planning under unreliable execution and on unknown maps ([Re] paper §7.4, §7.5).

Both executors drive the robot through the same ``Model`` the learners use (recoverable
collisions: the penalty and a wasted step), so slip and collisions mean the same thing
for A* as for Q-learning: the commanded heading fires with probability 1 − slip, each
neighbouring heading (±45°) with slip / 2. Every step draws exactly one uniform from the
run's generator, whatever the strategy, so strategies see comparable noise.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, replace
from functools import lru_cache
from itertools import pairwise
from typing import Any

import numpy as np

from audit.domains.gridworld.astar import AStarResult, astar
from audit.domains.gridworld.maps import Cell, GridMap
from audit.domains.gridworld.metrics import path_distance, path_turns, route
from audit.domains.gridworld.model import HEADINGS, Model, Rules, build_model

__all__ = [
    "STRATEGIES",
    "TRIGGERS",
    "ReplanResult",
    "SlipResult",
    "astar_under_slip",
    "optimistic_replanning",
]

STRATEGIES = ("plan_once", "replan")
TRIGGERS = ("blocked", "every_step")
# (d_row, d_col) -> heading index, to turn an A* path into commanded actions.
_HEADING_OF = {(int(dr), int(dc)): k for k, (dr, dc) in enumerate(HEADINGS)}


@dataclass(frozen=True, eq=False)
class SlipResult:
    """A* executed under slip over many trials: success rate and planning effort."""

    success: float  # fraction of trials reaching the goal within the step cap
    expanded: float  # nodes expanded per trial (summed over replans), mean over trials
    steps: float  # executed steps per trial, mean over trials
    trials: int
    strategy: str
    slip: float
    path: list[Cell]  # the first trial's driven path
    successes: np.ndarray = field(repr=False)  # (trials,) bool
    expansions: np.ndarray = field(repr=False)  # (trials,) int

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return {
            "success": self.success,
            "expanded": self.expanded,
            "steps": self.steps,
            "trials": self.trials,
            "path": route(self.path),
        }


@dataclass(frozen=True, eq=False)
class ReplanResult:
    """Optimistic replanning on an initially unknown map: outcome, effort, driven path."""

    success: bool
    expanded: int  # nodes expanded over all replans
    replans: int  # A* calls
    steps: int  # executed steps (a collision counts as a wasted step)
    collisions: int
    path: list[Cell]  # cells driven, start to end
    distance: float  # Euclidean length of the driven path
    turns: float  # turns along the driven path

    def to_metrics(self) -> dict:
        """Return the solver-registry metrics dict."""
        return {
            "success": float(self.success),
            "expanded": self.expanded,
            "replans": self.replans,
            "steps": self.steps,
            "collisions": self.collisions,
            "distance": self.distance,
            "turns": self.turns,
            "path": route(self.path),
        }


# ---- helpers ----------------------------------------------------------------------------


def _check_int(name: str, value: Any, low: int) -> int:
    """Return ``value`` as an int, or raise unless it is an integer >= ``low``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"'{name}' must be an integer >= {low} (got {value!r})")
    return int(value)


def _check_slip(slip: Any) -> float:
    """Return ``slip`` as a float, or raise unless it is in [0, 1]."""
    if isinstance(slip, bool) or not isinstance(slip, numbers.Real) or not 0.0 <= slip <= 1.0:
        raise ValueError(f"'slip' must be in [0, 1] (got {slip!r})")
    return float(slip)


def _outcome(model: Model, state: int, action: int, u: float) -> int:
    """Return the outcome index for uniform ``u`` (the rule of qlearning's kernel)."""
    probs = model.prob[state, action]
    acc = 0.0
    for k in range(len(probs) - 1):
        acc += probs[k]
        if u < acc:
            return k
    return len(probs) - 1


def _headings(path: list[Cell]) -> list[int]:
    """Return the commanded headings that drive along ``path`` (n cells -> n-1 headings)."""
    return [_HEADING_OF[(b[0] - a[0], b[1] - a[1])] for a, b in pairwise(path)]


def _model(grid: GridMap, slip: float, corner: str) -> Model:
    """Return the execution model: the given slip, recoverable collisions."""
    return build_model(grid, replace(Rules(), slip=slip, collision="recoverable", corner=corner))


# ---- A* under slip ----------------------------------------------------------------------


@lru_cache(maxsize=32)
def _plan_memo(digest: str, corner: str) -> dict[tuple[int, int, int], AStarResult]:
    """Return the memo of A* results for one map content and corner rule.

    A* is deterministic in (cell, phase), so memoising changes no count (each replan still
    adds its expansions), only the time: trials, seeds and strategies on one map revisit
    the same few cells.
    """
    return {}


def astar_under_slip(
    grid: GridMap,
    *,
    slip: float,
    strategy: str = "replan",
    seed: int,
    trials: int = 20,
    corner: str = "free",
    max_steps: int | None = None,
) -> SlipResult:
    """Execute A*(8) under slip: open-loop (``plan_once``) or replanning after every step.

    ``plan_once`` plans from the start and commands the planned headings in order,
    whatever happens; the trial fails if the goal is not reached when they run out.
    ``replan`` plans from the actual cell and phase before every step. Each trial is capped
    at ``max_steps`` (default 4 × cells) steps.
    """
    slip = _check_slip(slip)
    if strategy not in STRATEGIES:
        raise ValueError(f"'strategy' must be one of {STRATEGIES} (got {strategy!r})")
    trials = _check_int("trials", trials, 1)
    seed = _check_int("seed", seed, 0)
    cap = 4 * grid.obstacles.size if max_steps is None else _check_int("max_steps", max_steps, 1)
    model = _model(grid, slip, corner)
    rng = np.random.default_rng(seed)
    memo = _plan_memo(grid.digest(), corner)

    def plan(row: int, col: int, phase: int) -> AStarResult:
        key = (row, col, phase)
        if key not in memo:
            memo[key] = astar(grid, 8, start=(row, col), phase=phase, corner=corner)
        return memo[key]

    successes = np.zeros(trials, dtype=bool)
    expansions = np.zeros(trials, dtype=np.int64)
    steps = np.zeros(trials, dtype=np.int64)
    first_path: list[Cell] = []
    for trial in range(trials):
        state = model.start_state
        driven = [grid.start]
        if strategy == "plan_once":
            once = plan(*grid.start, 0)
            commands = _headings(once.path)
            expansions[trial] = once.expanded
        for t in range(cap):
            if model.goal[state]:
                break
            phase, row, col, _ = model.decode(state)
            if strategy == "replan":
                result = plan(row, col, phase)
                expansions[trial] += result.expanded
                if not result.success:
                    break
                action = _headings(result.path[:2])[0]
            else:
                if t >= len(commands):
                    break
                action = commands[t]
            state = int(model.next_state[state, action, _outcome(model, state, action,
                                                                 rng.random())])
            steps[trial] += 1
            cell = tuple(int(x) for x in model.cell_of_state[state])
            if cell != driven[-1]:
                driven.append(cell)
        successes[trial] = bool(model.goal[state])
        if trial == 0:
            first_path = driven
    return SlipResult(
        success=float(successes.mean()),
        expanded=float(expansions.mean()),
        steps=float(steps.mean()),
        trials=trials,
        strategy=strategy,
        slip=slip,
        path=first_path,
        successes=successes,
        expansions=expansions,
    )


# ---- optimistic replanning on an unknown map ---------------------------------------------


def _sense(belief: np.ndarray, truth: np.ndarray, cell: Cell, sensor_range: int) -> None:
    """Overwrite ``belief`` (rows, cols) with ``truth`` within Chebyshev ``sensor_range``.

    The latest observation wins, so a cell where the moving obstacle was seen is believed
    free again once it is seen empty.
    """
    r0, r1 = max(cell[0] - sensor_range, 0), cell[0] + sensor_range + 1
    c0, c1 = max(cell[1] - sensor_range, 0), cell[1] + sensor_range + 1
    belief[r0:r1, c0:c1] = truth[r0:r1, c0:c1]


def optimistic_replanning(
    grid: GridMap,
    *,
    sensor_range: int = 1,
    seed: int | None = None,
    slip: float = 0.0,
    trigger: str = "blocked",
    corner: str = "free",
    max_steps: int | None = None,
) -> ReplanResult:
    """Drive to the goal on an unknown map, assuming unobserved cells free ([Re] §7.5).

    The robot senses every cell within Chebyshev ``sensor_range`` (static obstacles and
    the moving obstacle where it is now), plans A*(8) on what it believes, takes one step,
    senses again, and replans when a cell of its remaining plan is believed blocked or it
    is not where the plan expected (slip, collision); ``trigger="every_step"`` replans
    before every step instead (the effort of §7.4's replanner). A collision (e.g. with the moving
    obstacle stepping in) is recoverable and marks the bumped cell blocked. ``seed`` drives
    the slip draws. It fails if the believed map has no route or after ``max_steps``
    (default 4 × cells) steps.
    """
    sensor_range = _check_int("sensor_range", sensor_range, 0)
    slip = _check_slip(slip)
    if trigger not in TRIGGERS:
        raise ValueError(f"'trigger' must be one of {TRIGGERS} (got {trigger!r})")
    if seed is not None:
        seed = _check_int("seed", seed, 0)
    cap = 4 * grid.obstacles.size if max_steps is None else _check_int("max_steps", max_steps, 1)
    model = _model(grid, slip, corner)
    rng = np.random.default_rng(seed if seed is not None else 0)
    belief = np.zeros(grid.shape, dtype=bool)
    state = model.start_state
    cell: Cell = grid.start
    _sense(belief, grid.blocked_at(0), cell, sensor_range)
    driven = [cell]
    plan: list[Cell] = []  # remaining cells of the current plan, the next one first
    expanded = replans = steps = collisions = 0
    for _ in range(cap):
        if model.goal[state]:
            break
        if trigger == "every_step" or not plan or belief[tuple(np.array(plan).T)].any():
            # The robot's own cell is free (it stands there); the goal is never blocked.
            believed = belief.copy()
            believed[cell] = believed[grid.goal] = False
            result = astar(GridMap(believed, cell, grid.goal), 8, corner=corner)
            expanded += result.expanded
            replans += 1
            if not result.success:
                break
            plan = list(result.path[1:])
        target = plan[0]
        action = _HEADING_OF[(target[0] - cell[0], target[1] - cell[1])]
        state = int(model.next_state[state, action, _outcome(model, state, action,
                                                             rng.random())])
        steps += 1
        phase, row, col, _ = model.decode(state)
        if (row, col) == cell:
            collisions += 1
            # A bump is a contact observation of the commanded cell (under slip a guess;
            # sensing overwrites it when sensor_range >= 1); it matters at range 0.
            belief[target] = True
            plan = []
        else:
            cell = (row, col)
            driven.append(cell)
            plan = plan[1:] if cell == target else []
        _sense(belief, grid.blocked_at(phase), cell, sensor_range)
    success = bool(model.goal[state])
    return ReplanResult(
        success=success,
        expanded=expanded,
        replans=replans,
        steps=steps,
        collisions=collisions,
        path=driven,
        distance=path_distance(driven),
        turns=path_turns(driven) if len(driven) > 2 else 0.0,
    )
