"""The grid-world MDP: eight headings, the reward model and the full transition arrays."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from typing import Any

import numpy as np

from audit.domains.gridworld.maps import GridMap

__all__ = [
    "CARDINAL",
    "COLLISIONS",
    "CORNER_RULES",
    "HEADINGS",
    "NO_HEADING",
    "Model",
    "Rules",
    "build_model",
]

# Heading k moves by HEADINGS[k] = (d_row, d_col); consecutive headings are 45° apart, so
# the ±45° slip of §7.4 is k ± 1 (mod 8) and the four-action set is the even headings.
HEADINGS = np.array(
    [(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], dtype=np.int64
)
CARDINAL = np.array([0, 2, 4, 6])
NO_HEADING = 8  # the previous heading before the first move
N_HEADINGS = 9
COLLISIONS = ("recoverable", "terminal")
CORNER_RULES = ("strict", "loose", "free")
TURN_PENALTY_MODES = ("flat", "angle")


@dataclass(frozen=True)
class Rules:
    """The reward model and dynamics; every unpublished value has its reason in solvers.CHOICES."""

    cardinal_cost: float = 1.0  # published: -1 per cardinal move
    diagonal_cost: float = 1.5  # published: -1.5 per diagonal move
    turn_penalty: float = 0.5  # unpublished: half a cardinal move, the published reward's step
    collision_penalty: float = 10.0  # unpublished: ten moves, dominates any single move
    goal_reward: float = 0.0  # unpublished: the text lists no goal term; reaching it ends costs
    collision: str = "recoverable"  # unpublished (§5.2): penalty and a wasted step
    slip: float = 0.0  # §7.4: a neighbouring heading (±45°) fires instead, with this probability
    corner: str = "free"  # unpublished: a move checks only its target cell (docs/maps.md)
    turn_penalty_mode: str = "flat"  # unpublished: every change of heading costs the same

    def __post_init__(self) -> None:
        if self.collision not in COLLISIONS:
            raise ValueError(f"'collision' must be one of {COLLISIONS} (got {self.collision!r})")
        if self.corner not in CORNER_RULES:
            raise ValueError(f"'corner' must be one of {CORNER_RULES} (got {self.corner!r})")
        if self.turn_penalty_mode not in TURN_PENALTY_MODES:
            raise ValueError(
                f"'turn_penalty_mode' must be one of {TURN_PENALTY_MODES} "
                f"(got {self.turn_penalty_mode!r})"
            )
        if not 0.0 <= self.slip <= 1.0:
            raise ValueError(f"'slip' must be in [0, 1] (got {self.slip!r})")
        for name in ("cardinal_cost", "diagonal_cost", "turn_penalty", "collision_penalty"):
            if getattr(self, name) < 0:
                raise ValueError(f"'{name}' must be >= 0 (got {getattr(self, name)!r})")

    @classmethod
    def from_params(cls, params: dict[str, Any]) -> tuple[Rules, dict[str, Any]]:
        """Split ``params`` into Rules fields and the rest."""
        names = {f.name for f in fields(cls)}
        mine = {k: v for k, v in params.items() if k in names}
        rest = {k: v for k, v in params.items() if k not in names}
        return replace(cls(), **mine), rest


def blocked_moves(grid: GridMap, corner: str) -> np.ndarray:
    """Return ``blocked[phase, row, col, heading]``: a move from the cell collides.

    A move collides when it leaves the grid, enters a cell blocked at the next phase
    (static or dynamic obstacle), swaps cells with the dynamic obstacle, or, for a diagonal
    move, clips an obstacle's corner under the ``corner`` rule ("strict": either orthogonal
    neighbour blocked; "loose": both blocked; "free": never).
    """
    if corner not in CORNER_RULES:
        # Anything but "strict" and "free" used to fall through to the loose rule.
        raise ValueError(f"'corner' must be one of {CORNER_RULES} (got {corner!r})")
    n_rows, n_cols = grid.shape
    period = grid.period
    rows, cols = np.meshgrid(np.arange(n_rows), np.arange(n_cols), indexing="ij")
    out = np.zeros((period, n_rows, n_cols, 8), dtype=bool)
    pad = 1
    for phase in range(period):
        nxt = np.pad(grid.blocked_at(phase + 1), pad, constant_values=True)
        here_dyn = np.zeros((n_rows + 2, n_cols + 2), dtype=bool)
        next_dyn = np.zeros_like(here_dyn)
        if grid.dynamic:
            here_dyn[tuple(np.add(grid.dynamic[phase % period], pad))] = True
            next_dyn[tuple(np.add(grid.dynamic[(phase + 1) % period], pad))] = True
        for k, (dr, dc) in enumerate(HEADINGS):
            tr, tc = rows + dr + pad, cols + dc + pad
            hit = nxt[tr, tc]
            # swapping places with the moving obstacle is a collision too
            hit |= here_dyn[tr, tc] & next_dyn[rows + pad, cols + pad]
            if dr != 0 and dc != 0 and corner != "free":
                side_a, side_b = nxt[rows + dr + pad, cols + pad], nxt[rows + pad, cols + dc + pad]
                hit |= (side_a | side_b) if corner == "strict" else (side_a & side_b)
            out[phase, :, :, k] = hit
    return out


@dataclass(frozen=True, eq=False)
class Model:
    """The full tabular model of one map under one set of rules.

    State ``s`` encodes (phase, row, col, previous heading) as
    ``((phase * rows + row) * cols + col) * 9 + heading``; the last state is the absorbing
    crash state of the terminal-collision reading. Arrays have shape ``(S, 8, K)``: K
    outcomes per action (the commanded heading, then ±45° under slip).
    """

    grid: GridMap
    rules: Rules
    next_state: np.ndarray = field(repr=False)  # (S, 8, K) int64
    prob: np.ndarray = field(repr=False)  # (S, 8, K) float64
    reward: np.ndarray = field(repr=False)  # (S, 8, K) float64
    terminal: np.ndarray = field(repr=False)  # (S,) bool: goal, crash, or an obstacle cell
    goal: np.ndarray = field(repr=False)  # (S,) bool: the goal cell
    start_state: int = 0

    @property
    def n_states(self) -> int:
        """Return S, the number of states including the crash state."""
        return int(self.terminal.shape[0])

    @property
    def crash_state(self) -> int:
        """Return the index of the absorbing crash state."""
        return self.n_states - 1

    def encode(self, phase: int, row: int, col: int, heading: int) -> int:
        """Return the state index of (phase, row, col, previous heading)."""
        n_rows, n_cols = self.grid.shape
        return ((phase * n_rows + row) * n_cols + col) * N_HEADINGS + heading

    def decode(self, state: int) -> tuple[int, int, int, int]:
        """Return (phase, row, col, previous heading) of a state index."""
        n_rows, n_cols = self.grid.shape
        rest, heading = divmod(int(state), N_HEADINGS)
        rest, col = divmod(rest, n_cols)
        phase, row = divmod(rest, n_rows)
        return phase, row, col, heading

    @cached_property
    def cell_of_state(self) -> np.ndarray:
        """Return the (S, 2) array of each state's (row, col); the crash state gets (-1, -1)."""
        n_rows, n_cols = self.grid.shape
        idx = np.arange(self.n_states - 1)
        rest = idx // N_HEADINGS
        cells = np.stack([(rest // n_cols) % n_rows, rest % n_cols], axis=1)
        return np.vstack([cells, [[-1, -1]]])


def build_model(grid: GridMap, rules: Rules | None = None) -> Model:
    """Build the transition, reward and terminal arrays of ``grid`` under ``rules``."""
    rules = rules or Rules()
    n_rows, n_cols = grid.shape
    period = grid.period
    n_states = period * n_rows * n_cols * N_HEADINGS + 1
    crash = n_states - 1

    phase, row, col, prev = (
        a.ravel()
        for a in np.meshgrid(
            np.arange(period),
            np.arange(n_rows),
            np.arange(n_cols),
            np.arange(N_HEADINGS),
            indexing="ij",
        )
    )
    blocked = blocked_moves(grid, rules.corner)

    if rules.slip > 0:
        offsets, weights = (
            np.array([0, 1, -1]),
            np.array([1 - rules.slip, rules.slip / 2, rules.slip / 2]),
        )
    else:
        offsets, weights = np.array([0]), np.array([1.0])
    actions = np.arange(8)
    executed = (actions[:, None] + offsets[None, :]) % 8  # (8, K)

    # Broadcast everything to (S-1, 8, K).
    ph, r, c, h = (a[:, None, None] for a in (phase, row, col, prev))
    e = executed[None, :, :]
    hit = blocked[ph, r, c, e]
    nr, nc = r + HEADINGS[e, 0], c + HEADINGS[e, 1]
    nphase = (ph + 1) % period
    moved_state = ((nphase * n_rows + nr) * n_cols + nc) * N_HEADINGS + e
    stay_state = ((nphase * n_rows + r) * n_cols + c) * N_HEADINGS + h
    crashed = crash if rules.collision == "terminal" else stay_state
    next_state = np.where(hit, crashed, moved_state)

    diagonal = (e % 2) == 1
    move_cost = np.where(diagonal, rules.diagonal_cost, rules.cardinal_cost)
    turn = np.abs(e - h) % 8
    turn = np.minimum(turn, 8 - turn)
    if rules.turn_penalty_mode == "flat":
        turn_cost = np.where((h != NO_HEADING) & (turn != 0), rules.turn_penalty, 0.0)
    else:  # proportional to the angle, one penalty per 90°
        turn_cost = np.where(h != NO_HEADING, rules.turn_penalty * turn / 2.0, 0.0)
    reward = np.where(hit, -rules.collision_penalty, -(move_cost + turn_cost))
    goal_flat = grid.goal[0] * n_cols + grid.goal[1]
    reaches_goal = ~hit & ((nr * n_cols + nc) == goal_flat)
    reward = reward + np.where(reaches_goal, rules.goal_reward, 0.0)

    # Collapse duplicate outcomes? Not needed: K <= 3 and the sums stay exact.
    prob = np.broadcast_to(weights[None, None, :], next_state.shape).astype(np.float64)

    is_goal = (row == grid.goal[0]) & (col == grid.goal[1])
    on_obstacle = grid.obstacles[row, col]
    terminal = np.concatenate([is_goal | on_obstacle, [True]])
    goal = np.concatenate([is_goal, [False]])

    # The crash state (and terminal states generally) loop onto themselves with no reward.
    k = len(offsets)
    next_state = np.concatenate([next_state, np.full((1, 8, k), crash)], axis=0).astype(np.int64)
    prob = np.concatenate([prob, np.broadcast_to(weights, (1, 8, k))], axis=0)
    reward = np.concatenate([reward, np.zeros((1, 8, k))], axis=0)
    start = ((0 * n_rows + grid.start[0]) * n_cols + grid.start[1]) * N_HEADINGS + NO_HEADING
    for arr in (next_state, prob, reward, terminal, goal):
        arr.setflags(write=False)
    return Model(grid, rules, next_state, prob, reward, terminal, goal, int(start))
