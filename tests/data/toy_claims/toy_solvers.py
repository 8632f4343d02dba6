"""Toy solvers and a toy domain that exercise the engine without the grid world.

Imported by tests/conftest.py (and by subprocess tests through `--plugin toy_solvers`).
Map specs are ints 1..4 or `{"offset": x}`; a map shifts every score by its offset.
"""

from __future__ import annotations

import hashlib
import json
import time
from typing import Any

import numpy as np

from audit.registry import (
    Choice,
    DomainInfo,
    SolverInfo,
    register_domain,
    register_solver,
    solver_factory,
)

__all__ = ["load_map", "map_digest", "map_label"]


def load_map(spec: Any) -> dict[str, Any]:
    """Return a toy map: a dict with an id and an offset."""
    if isinstance(spec, bool):
        raise ValueError(f"'map' must be 1..4 or {{offset: x}} (got {spec!r})")
    if isinstance(spec, int):
        if not 1 <= spec <= 4:
            raise ValueError(f"'map' must be between 1 and 4 (got {spec!r})")
        return {"id": spec, "offset": float(spec - 1)}
    if (isinstance(spec, dict) and set(spec) == {"offset"}
            and isinstance(spec["offset"], int | float)):
        return {"id": 100 + int(spec["offset"] * 1000) % 1000, "offset": float(spec["offset"])}
    raise ValueError(f"'map' must be 1..4 or {{offset: x}} (got {spec!r})")


def map_digest(m: dict[str, Any]) -> str:
    """Return the content hash of a toy map."""
    return hashlib.sha256(json.dumps(m, sort_keys=True).encode()).hexdigest()


def map_label(spec: Any) -> str:
    """Return a short label of a toy map spec."""
    return f"map {spec}" if isinstance(spec, int) else f"offset {spec['offset']}"


def choices() -> list[Choice]:
    """Return the toy domain's unstated choice: the mode of the stochastic solvers."""
    return [Choice("mode", "calm", "the toy paper does not say", ("wild",))]


def _rng(map_obj: dict[str, Any], seed: int | None) -> np.random.Generator:
    # One stream per (map, seed): a run's numbers never depend on which claims share it.
    return np.random.default_rng([int(map_obj["id"]), int(seed or 0)])


def toy_const(map_obj: dict[str, Any], *, seed: int | None, value: float = 10.0,
              actions: int = 4, undefined_on: int = 0) -> dict[str, Any]:
    """Return a deterministic score: value + offset, 25 % more with 4 actions (NaN on a map)."""
    score = (value + map_obj["offset"]) * (1.25 if actions == 4 else 1.0)
    if map_obj["id"] == undefined_on:
        score = float("nan")
    return {"score": score, "turns": int(map_obj["id"]) + (2 if actions == 8 else 0),
            "path": [[0, 0], [1, 1]]}


def toy_normal(map_obj: dict[str, Any], *, seed: int | None, mean: float = 0.0,
               sd: float = 1.0, mode: str = "calm") -> dict[str, Any]:
    """Return a normal score with the given mean (+ offset) and sd."""
    rng = _rng(map_obj, seed)
    spread = sd if mode == "calm" else 3 * sd
    return {"score": float(rng.normal(mean + map_obj["offset"], spread)),
            "success": bool(rng.random() < 0.5)}


def toy_normal_batch(maps: list[dict[str, Any]], seeds: list[int], **params: Any) -> list[dict]:
    """Return toy_normal for many runs at once (equal to the loop, as the contract says)."""
    return [toy_normal(m, seed=s, **params) for m, s in zip(maps, seeds, strict=True)]


def toy_bernoulli(map_obj: dict[str, Any], *, seed: int | None, p: float = 0.5,
                  mode: str = "calm") -> dict[str, Any]:
    """Return a success drawn with probability p (1 - p in the wild mode)."""
    rng = _rng(map_obj, seed)
    q = p if mode == "calm" else 1.0 - p
    return {"success": bool(rng.random() < q)}


def toy_fail(map_obj: dict[str, Any], *, seed: int | None, when: str = "always") -> dict:
    """Raise: a solver that always fails."""
    raise RuntimeError("toy solver failed on purpose")


def toy_slow(map_obj: dict[str, Any], *, seed: int | None, seconds: float = 0.5,
             done_file: str = "") -> dict:
    """Sleep, then return a score (and touch `done_file`): a solver that takes its time."""
    time.sleep(seconds)
    if done_file:
        with open(done_file, "w", encoding="ascii") as fh:
            fh.write("finished\n")
    return {"score": 1.0}


def _actions(params: dict[str, Any]) -> dict[str, Any]:
    return {"actions": params.get("actions", 4), "model": "model-based",
            "information": "full-map"}


def _stochastic(params: dict[str, Any]) -> dict[str, Any]:
    return {"actions": 8, "model": "model-free", "information": "full-map"}


register_domain(DomainInfo("toy", load_map, map_digest, map_label, choices,
                           default_seeds=15, example_instance=1))
for _info in (
    SolverInfo("toy_const", toy_const, "toy", True, _actions, ("score", "turns"),
               {"value": 10.0, "actions": 4, "undefined_on": 0}),
    SolverInfo("toy_normal", toy_normal, "toy", False, _stochastic, ("score", "success"),
               {"mean": 0.0, "sd": 1.0, "mode": "calm"}, batch=toy_normal_batch),
    SolverInfo("toy_bernoulli", toy_bernoulli, "toy", False, _stochastic, ("success",),
               {"p": 0.5, "mode": "calm"}),
    SolverInfo("toy_fail", toy_fail, "toy", False, _stochastic, ("score",), {"when": "always"}),
    SolverInfo("toy_slow", toy_slow, "toy", True, _actions, ("score",),
               {"seconds": 0.5, "done_file": ""}),
):
    register_solver(_info, replace=True)


@solver_factory
def plugin_solver() -> SolverInfo:
    """Return a solver for the `toy_solvers:plugin_solver` plugin reference."""
    return SolverInfo("toy_plugin", toy_const, "toy", True, _actions, ("score", "turns"),
                      {"value": 10.0, "actions": 4})


def toy_exit(map_obj: dict[str, Any], *, seed: int | None, code: int = 3,
             hard: bool = False) -> dict:
    """End the process: sys.exit, or os._exit (`hard`, kills a worker outright)."""
    import os
    import sys

    if hard:
        os._exit(code)
    sys.exit(code)


def toy_garbage(map_obj: dict[str, Any], *, seed: int | None, kind: str = "list") -> Any:
    """Return something that is not a metrics dict (or a dict of NaN scores)."""
    if kind == "nan":
        return {"score": float("nan")}
    return [1, 2, 3]


for _info in (
    SolverInfo("toy_exit", toy_exit, "toy", True, _actions, ("score",),
               {"code": 3, "hard": False}),
    SolverInfo("toy_garbage", toy_garbage, "toy", True, _actions, ("score",), {"kind": "list"}),
):
    register_solver(_info, replace=True)


def toy_seedless(map_obj: dict[str, Any], *, seed: int | None, value: float = 3.0) -> dict:
    """Return the same numbers whatever the seed: a stochastic solver that ignores its seed."""
    return {"score": value + map_obj["offset"], "turns": 2}


register_solver(SolverInfo("toy_seedless", toy_seedless, "toy", False, _stochastic,
                           ("score", "turns"), {"value": 3.0}), replace=True)

# The same scores as toy_const under another name: a second solver, so comparing the two is
# not an ablation of one solver's parameters (tests of `baseline_mismatch`).
register_solver(SolverInfo("toy_planner", toy_const, "toy", True, _actions, ("score", "turns"),
                           {"value": 10.0, "actions": 4, "undefined_on": 0}), replace=True)
