"""Variant planning and capabilities: what the engine plans and the checks read.

A claim's comparison whose method and baseline differ in a declared capability (actions,
model, information) gets a *matched baseline* variant; with `--sensitivity` a claim gets
one variant per alternative of each unstated choice of its domains. The engine plans the
variants' runs (its planner is passed in: anything with `with_params(rc, claim, name,
override)`), the checks turn their verdicts into findings. Both read this module; neither
reads the other for it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from audit import plugins
from audit.claims import blocks

__all__ = [
    "Variant",
    "capabilities",
    "capability_differences",
    "contrast_of",
    "matched_override",
    "mismatched_capabilities",
    "plan_variants",
]


@dataclass
class Variant:
    """The claim re-evaluated with some conditions replaced (matched baseline, a choice)."""

    kind: str  # "matched_baseline" | "fragile_spec"
    label: str
    replace: list[dict[str, Any]]  # per block: sample name -> engine.ResolvedCondition
    meta: dict[str, Any] = field(default_factory=dict)
    blocks: list[int] | None = None  # block indexes evaluated; None: all


def capabilities(rc: Any) -> dict[str, Any]:
    """Return the declared capabilities of a resolved condition's solver with its params."""
    try:
        return dict(rc.info.capabilities(dict(rc.params)) or {})
    except Exception:  # a capabilities function that cannot answer declares nothing
        return {}


def capability_differences(method: Any, baseline: Any) -> dict[str, tuple[Any, Any]]:
    """Return capability -> (method's, baseline's) for every capability that differs."""
    cm, cb = capabilities(method), capabilities(baseline)
    return {k: (cm.get(k), cb.get(k)) for k in sorted(set(cm) | set(cb))
            if cm.get(k) != cb.get(k)}


def mismatched_capabilities(method: Any, baseline: Any, contrast: Iterable[str] = ()
                            ) -> dict[str, tuple[Any, Any]]:
    """Return the capability differences that make a comparison unfair, as (method's, baseline's).

    Not a difference the claim compares on purpose (its `contrast`, e.g. `[model]` for a
    learner against a planner), and none when method and baseline are one solver under
    different parameters: that comparison is an ablation of those parameters (A*(4)
    against A*(8) is about the action set), so matching them would compare it with itself.
    """
    if method.solver == baseline.solver:
        return {}
    on_purpose = set(contrast)
    return {k: v for k, v in capability_differences(method, baseline).items()
            if k not in on_purpose}


def contrast_of(claim: Any) -> tuple[str, ...]:
    """Return the capabilities a claim compares on purpose (its `contrast`)."""
    return tuple(getattr(claim, "contrast", None) or ())


def matched_override(method: Any, baseline: Any, contrast: Iterable[str] = ()
                     ) -> dict[str, Any] | None:
    """Return the baseline parameters that match the method's capabilities, or None.

    Only the mismatched capabilities are matched: never the claim's contrast, never an
    ablation's parameters.
    """
    diffs = mismatched_capabilities(method, baseline, contrast)
    override = {k: m for k, (m, _) in diffs.items()
                if k in baseline.info.defaults and m is not None}
    if not override:
        return None
    trial = type(baseline)(**{**baseline.__dict__, "params": {**baseline.params, **override}})
    after = capabilities(trial)
    if any(after.get(k) != v for k, v in override.items()):
        return None  # the parameter exists but does not control that capability
    return override


def plan_variants(cp: Any, planner: Any, *, sensitivity: bool = False) -> list[Any]:
    """Return the variants a claim needs: matched baselines, and choices under --sensitivity."""
    claim = cp.claim.spec
    out: list[Any] = []
    claim_blocks = blocks(claim)
    for i, (label, block) in enumerate(claim_blocks):
        if block.kind != "comparison":
            continue
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        method = cp.samples[i][block.method]
        replace, meta = {}, {}
        for name in names:
            base = cp.samples[i][name]
            override = matched_override(method, base, contrast_of(claim))
            if override is None:
                continue
            replace[name] = planner.with_params(base, claim, f"{name} (matched)", override)
            meta[name] = {"solver": base.solver, "override": override}
        if replace:
            per_block = [replace if j == i else {} for j in range(len(claim_blocks))]
            out.append(Variant("matched_baseline", f"{label}: matched baseline", per_block,
                               {"block": label, "baselines": meta}, blocks=[i]))
    if sensitivity:
        out.extend(_choice_variants(cp, planner))
    return out


def _choice_variants(cp: Any, planner: Any) -> list[Any]:
    """Return one variant per (unstated choice, alternative) the claim's solvers accept."""
    claim = cp.claim.spec
    claim_blocks = blocks(claim)
    domains = sorted({rc.info.domain for per in cp.samples for rc in per.values()})
    out = []
    for dname in domains:
        for choice in plugins.get_domain(dname).choices():
            for alt in choice.alternatives:
                per_block: list[dict[str, Any]] = []
                for (_, block), conds in zip(claim_blocks, cp.samples, strict=True):
                    swapped = {}
                    for sname, rc in conds.items():
                        pinned = choice.name in rc.pinned or (
                            block.kind == "sensitivity" and block.parameter == choice.name)
                        if choice.name in rc.info.defaults and not pinned:
                            swapped[sname] = planner.with_params(rc, claim, rc.name,
                                                                 {choice.name: alt})
                    per_block.append(swapped)
                if any(per_block):
                    out.append(Variant("fragile_spec", f"{choice.name}={alt!r}", per_block,
                                       {"choice": choice.name, "value": choice.value,
                                        "alternative": alt, "reason": choice.reason}))
    return out
