"""Path metrics: Euclidean distance, turns (two definitions), and the metrics dicts of results."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["TURN_DEFINITIONS", "heading_indices", "learner_metrics", "path_distance",
           "path_turns", "route"]

TURN_DEFINITIONS = ("change", "angle")


def _steps(path: Sequence[Sequence[int]]) -> np.ndarray:
    """Return the (n-1, 2) array of moves of an (n, 2) path."""
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    return np.diff(cells, axis=0)


def path_distance(path: Sequence[Sequence[int]]) -> float:
    """Return the Euclidean length of a path of cells, cell side 1."""
    steps = _steps(path)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum())


def heading_indices(path: Sequence[Sequence[int]]) -> np.ndarray:
    """Return each move's heading as an index 0-7 (45° apart, counter-clockwise from east)."""
    steps = _steps(path)
    # atan2 on (row, col) deltas; rows grow downwards, so headings run clockwise on screen,
    # which does not matter for turn counting: only differences between headings are used.
    angles = np.arctan2(steps[:, 0], steps[:, 1])
    return np.round(angles / (np.pi / 4)).astype(np.int64) % 8


def path_turns(path: Sequence[Sequence[int]], definition: str = "change") -> float:
    """Count turns along a path.

    ``"change"`` (the [Re] paper's definition, §5.2): one per change of heading between two
    consecutive moves. ``"angle"``: the heading change weighted by its angle, in units of
    90°, so a 45° change counts 0.5 and a reversal 2.
    """
    if definition not in TURN_DEFINITIONS:
        raise ValueError(
            f"'turn_definition' must be one of {TURN_DEFINITIONS} (got {definition!r})"
        )
    headings = heading_indices(path)
    if len(headings) < 2:
        return 0.0
    delta = np.abs(np.diff(headings)) % 8
    delta = np.minimum(delta, 8 - delta)  # smallest rotation, in 45° units
    if definition == "change":
        return float(np.count_nonzero(delta))
    return float(delta.sum() / 2.0)


def route(path: Sequence[Sequence[int]]) -> list[list[int]]:
    """Return a path of cells as JSON-ready ``[row, col]`` lists (a run's ``path`` output)."""
    return [list(c) for c in path]


def learner_metrics(result: Any, **more: Any) -> dict[str, Any]:
    """Return a learner's metrics dict: greedy success and route, training effort, curve.

    ``result`` has ``success``, ``distance``, ``turns``, ``reached``, ``visits``, ``path``
    and ``curve`` (the (episodes,) return of each training episode); ``more`` adds the
    learner's own scalars after the effort, in their order.
    """
    return {
        "success": result.success,
        "distance": result.distance,
        "turns": result.turns,
        "reached": float(result.reached),
        "visits": result.visits,
        **more,
        "path": route(result.path),
        "curve": np.asarray(result.curve, dtype=np.float64).tolist(),
    }
