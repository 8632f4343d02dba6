"""A synthetic plugin for the findings' precision tests (tests/test_findings_precision.py).

Registered through the plugin API (`audit.plugins`), as a third party's package would be.
Its instances are `{level: x}` (a shift of every score); its four solvers make each finding
kind easy to provoke or to avoid on purpose:

* `synth_learner`, stochastic: `score` ~ Normal(mean + level, sd), `success` ~ Bernoulli(p),
  `noise` ~ Normal(0, 1); with `seeded: false` it ignores its seed (every run the same);
  the unstated choice `mode` ('calm', or 'wild': success with 1 - p) is a parameter.
* `synth_patchy`, stochastic: `score` ~ Normal(mean + level, 1) on level-0 instances and
  exactly mean + level on the others (a metric that varies on some instances only);
* `synth_brittle`, deterministic: synth_planner's score with 4 actions; with 8 its runs
  raise (a matched baseline that cannot be evaluated);
* `synth_planner`, deterministic: `score` = mean + level.

Both declare capabilities from their parameters: `actions` (4 or 8) and `model`.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from audit.plugins import Choice, DomainInfo, Fitted, Metric, Param, SolverInfo, hookimpl

DOMAIN = "synth"


def load_instance(spec: Any) -> dict[str, float]:
    """Return an instance spec checked: {level: x}."""
    if (not isinstance(spec, dict) or set(spec) != {"level"} or isinstance(spec["level"], bool)
            or not isinstance(spec["level"], int | float)):
        raise ValueError(f"'instance' must be {{level: x}} (got {spec!r})")
    return {"level": float(spec["level"])}


def instance_digest(inst: dict[str, float]) -> str:
    """Return the content hash of an instance."""
    return hashlib.sha256(json.dumps(inst, sort_keys=True).encode()).hexdigest()


def instance_label(spec: Any) -> str:
    """Return a short label: 'level 1'."""
    return f"level {load_instance(spec)['level']:g}"


def synth_learner(inst: dict[str, float], *, seed: int | None, mean: float = 0.0,
                  sd: float = 1.0, p: float = 0.5, seeded: bool = True, actions: int = 8,
                  model: str = "model-free", mode: str = "calm") -> dict[str, Any]:
    """Return a normal score, a Bernoulli success and a noise draw from the run's seed."""
    import numpy as np

    rng = np.random.default_rng(seed if seeded else 0)
    q = p if mode == "calm" else 1.0 - p
    return {"score": float(rng.normal(mean + inst["level"], sd)),
            "success": bool(rng.random() < q), "noise": float(rng.normal())}


def synth_patchy(inst: dict[str, float], *, seed: int | None, mean: float = 0.0
                 ) -> dict[str, Any]:
    """Return synth_learner's score with sd 1 on level-0 instances and sd 0 on the others."""
    import numpy as np

    rng = np.random.default_rng(seed)
    sd = 1.0 if inst["level"] < 1 else 0.0
    return {"score": float(rng.normal(mean + inst["level"], sd)), "noise": float(rng.normal())}


def synth_brittle(inst: dict[str, float], *, seed: int | None, mean: float = 0.0,
                  actions: int = 4, model: str = "model-based") -> dict[str, Any]:
    """Return synth_planner's score with 4 actions; fail with 8 (a run that raises)."""
    if actions == 8:
        raise ValueError("synth_brittle plans with 4 actions only")
    return {"score": mean + inst["level"]}


def synth_planner(inst: dict[str, float], *, seed: int | None, mean: float = 0.0,
                  actions: int = 4, model: str = "model-based") -> dict[str, Any]:
    """Return the score without noise."""
    return {"score": mean + inst["level"]}


def _capabilities(params: dict[str, Any]) -> dict[str, Any]:
    return {"actions": int(params["actions"]), "model": params["model"]}


_MODELS = ("model-free", "model-based")
# The parameters of the two deterministic planners (their capabilities read them).
_PLANNER_PARAMS = (Param("mean", float, 0.0, "Score"),
                   Param("actions", int, 4, "Declared action set", choices=(4, 8)),
                   Param("model", str, "model-based", "Declared model use", choices=_MODELS))


@hookimpl
def audit_add_domains() -> list[DomainInfo]:
    """Return the synthetic domain, with its one unstated choice."""
    return [DomainInfo(
        DOMAIN, load_instance, instance_digest, instance_label,
        choices=lambda: [Choice("mode", "calm", "the synthetic paper does not say",
                                ("wild",))],
        default_seeds=10, example_instance={"level": 0},
        # Level 7 was "reconstructed" to give the planner's published score 7.
        fitted=(Fitted("synth_planner", "score", ({"level": 7},), {"mean": 0.0},
                       "the synthetic paper's Table 1"),))]


@hookimpl
def audit_add_solvers() -> list[SolverInfo]:
    """Return the synthetic learner and planner."""
    return [
        SolverInfo(
            "synth_learner", synth_learner, DOMAIN, deterministic=False,
            capabilities=_capabilities,
            params=(Param("mean", float, 0.0, "Mean score"),
                    Param("sd", float, 1.0, "Score sd", low=0.0),
                    Param("p", float, 0.5, "Success probability", low=0.0, high=1.0),
                    Param("seeded", bool, True, "Draw from the run's seed (or ignore it)"),
                    Param("actions", int, 8, "Declared action set", choices=(4, 8)),
                    Param("model", str, "model-free", "Declared model use", choices=_MODELS),
                    Param("mode", str, "calm", "The unstated choice", choices=("calm", "wild"))),
            metric_info=(Metric("score"), Metric("success", kind="binary"), Metric("noise")),
            description="Synthetic stochastic solver (precision tests)"),
        SolverInfo(
            "synth_patchy", synth_patchy, DOMAIN, deterministic=False,
            params=(Param("mean", float, 0.0, "Mean score"),),
            metric_info=(Metric("score"), Metric("noise")),
            description="Synthetic stochastic solver whose score varies on level 0 only"),
        SolverInfo(
            "synth_brittle", synth_brittle, DOMAIN, deterministic=True,
            capabilities=_capabilities,
            params=_PLANNER_PARAMS,
            metric_info=(Metric("score"),),
            description="Synthetic deterministic solver whose 8-action runs fail"),
        SolverInfo(
            "synth_planner", synth_planner, DOMAIN, deterministic=True,
            capabilities=_capabilities,
            params=_PLANNER_PARAMS,
            metric_info=(Metric("score"),),
            description="Synthetic deterministic solver (precision tests)"),
    ]
