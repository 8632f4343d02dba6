"""Evaluation: each claim's verdict and evidence from its runs, in isolation, cached by content.

`evaluate_claim` turns a claim's blocks into samples of its runs' metrics and hands each
block to `audit.verdict`; `evaluate_all` evaluates every claim of a plan (an exception gives
that claim `error`, the others go on), runs its per-claim checks, and serves or stores the
result in the claim-result cache (`claim_result_key` names everything a result depends on).
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
import warnings
from collections.abc import Iterator
from typing import Any

from audit import __version__
from audit.cache import Cache, code_fingerprint, digest, module_of, to_jsonable
from audit.claims import blocks
from audit.errors import AuditError, ClaimTimeout, EvaluationError, RunFailed
from audit.messages import described
from audit.plan import ClaimPlan, Plan, ResolvedCondition, capabilities
from audit.progress import ClaimEvaluated, ProgressFn

__all__ = [
    "RESULT_CACHE_FORMAT",
    "STATS_STREAM",
    "claim_result_key",
    "evaluate_all",
    "evaluate_claim",
    "quiet_libraries",
]


def _sample(rc: ResolvedCondition, metric: str, results: dict[str, dict[str, Any]],
            missing: str = "error") -> Any:
    """Return a condition's metric values as a CellSample (runs must have succeeded).

    With ``missing="drop"`` a map whose runs all lack a finite value is left out (its runs
    counted as dropped) instead of making the claim an error.
    """
    import numpy as np

    from audit.verdict import CellSample

    values, ids, labels, dropped, seen_metric = [], [], [], 0, False
    for label, keys in zip(rc.labels, rc.keys, strict=True):
        vals, map_ids = [], []
        for k in keys:
            res = results[k]
            if res["error"] is not None:
                raise RunFailed(f"run {k[:16]} ({rc.solver} on {label}, seed "
                                f"{_seed_text(rc, keys, k)}) failed: {res['error']}")
            v = res["metrics"].get(metric)
            seen_metric = seen_metric or metric in res["metrics"]
            if isinstance(v, bool):
                v = float(v)
            if isinstance(v, int | float) and math.isfinite(v):
                vals.append(float(v))
                map_ids.append(k[:16])
            else:
                dropped += 1
        if not vals:
            if not seen_metric:
                raise EvaluationError(f"'metric' must be returned by {rc.solver} "
                                      f"(got no {metric!r} in its runs)")
            if missing == "drop":
                continue
            raise EvaluationError(f"'{metric}' must be finite in some run on {label} "
                                  f"(got none of {len(keys)})")
        values.append(np.asarray(vals))
        ids.append(map_ids)
        labels.append(label)
    if not values:
        raise EvaluationError(f"'{metric}' must be finite in some run of {rc.name} "
                              f"(got none on any map)")
    declared = rc.info.metric(metric)
    return CellSample(rc.name, rc.info.deterministic, labels, values, ids,
                      [list(rc.seeds) for _ in labels], dropped,
                      declared.kind if declared is not None else "continuous")


def _seed_text(rc: ResolvedCondition, keys: list[str], key: str) -> str:
    """Return the seed of a run key in a condition, as text."""
    return str(rc.seeds[keys.index(key)])


def _outcome_dict(label: str, block: Any, outcome: Any) -> dict[str, Any]:
    """Return the ClaimResult fields an Outcome fills."""
    return {"label": label, "kind": block.kind, "verdict": outcome.verdict,
            "observed": outcome.observed, "published": outcome.published, "band": outcome.band,
            "tolerance": outcome.tolerance, "evidence": outcome.evidence,
            "items": outcome.items, "reason": outcome.reason, "metric": block.metric}


def evaluate_claim(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                   replace: list[dict[str, ResolvedCondition]] | None = None,
                   only: list[int] | None = None) -> list[dict[str, Any]]:
    """Evaluate a claim's blocks from run results; return one outcome dict per block."""
    from audit.verdict import evaluate_block

    claim = cp.claim.spec
    parts = blocks(claim)
    out = []
    for i, (label, block) in enumerate(parts):
        if only is not None and i not in only:
            continue
        conds = {**cp.samples[i], **(replace[i] if replace else {})}
        try:
            missing = getattr(block, "missing", "error")
            samples = {name: _sample(rc, block.metric, results, missing)
                       for name, rc in conds.items()}
            # The statistics' stream comes from the evidence (the samples and the block's
            # expectation), never from the claim's id: `verdict.evidence_rng`.
            outcome = evaluate_block(block, samples)
        except EvaluationError as exc:
            if len(parts) == 1:
                raise
            # One part of an all-of claim that cannot be evaluated must not hide a part
            # that decides the claim; `combine` weighs the error against the others.
            out.append(_error_part(label, block, str(exc)))
            continue
        out.append(_outcome_dict(label, block, outcome))
    if len(parts) > 1 and only is None:
        from audit.verdict import adjust_parts

        adjust_parts(out)
    return out


def _error_part(label: str, block: Any, message: str) -> dict[str, Any]:
    """Return the outcome dict of a part that could not be evaluated."""
    return {"label": label, "kind": block.kind, "verdict": "error", "observed": None,
            "published": None, "band": None, "tolerance": None, "evidence": {}, "items": [],
            "reason": message, "metric": block.metric}


def _claim_result(cp: ClaimPlan, *, plan_obj: Plan) -> dict[str, Any]:
    """Return the ClaimResult skeleton of a claim (before its verdict)."""
    from audit.verdict import expected_of

    lc, claim = cp.claim, cp.claim.spec
    expected, reason = expected_of(claim)
    run_ids = [k[:16] for k in cp.run_keys()]
    return {
        "id": claim.id, "title": claim.title, "kind": claim.kind, "file": lc.file,
        "line": lc.line, "yaml": lc.yaml,
        "source": {"paper": claim.source.paper, "location": claim.source.location},
        "statement": claim.statement, "tags": list(claim.tags),
        "verdict": None, "expected_verdict": expected, "expected_reason": reason,
        "as_expected": False, "observed": None, "published": None, "band": None,
        "tolerance": None, "metric": claim.metric,
        "unit": claim.unit, "evidence": {}, "items": [], "findings": [], "runs": run_ids,
        "figures": [f.model_dump() for f in claim.figures], "error": None, "reason": "",
        "conditions": {
            name: {"solver": c.solver, "label": c.label, "params": c.params,
                   "instances": [to_jsonable(m) for m in c.instances]}
            for name, c in claim.conditions.items()
        },
    }


def _fill(result: dict[str, Any], parts: list[dict[str, Any]], kind: str) -> None:
    """Fill a ClaimResult from its block outcomes (one for simple claims, many for `all`)."""
    from audit.verdict import combine

    if kind != "all":
        p = parts[0]
        for k in ("verdict", "observed", "published", "band", "tolerance", "evidence", "items",
                  "reason"):
            result[k] = p[k]
        result["metric"] = p["metric"] or result["metric"]
        return
    result["verdict"] = combine([p["verdict"] for p in parts])
    result["evidence"] = {
        "parts": parts,
        "deterministic": all(p["evidence"].get("deterministic", True) for p in parts),
        "seeds_run": min((p["evidence"]["seeds_run"] for p in parts
                          if p["evidence"].get("seeds_run") is not None), default=None),
        "n": sum(p["evidence"].get("n") or 0 for p in parts),
    }
    result["items"] = [{**it, "part": p["label"]} for p in parts for it in p["items"]]
    result["reason"] = "; ".join(f"{p['label']}: {p['verdict']}" for p in parts)
    if result["verdict"] == "error":
        result["error"] = "; ".join(f"{p['label']}: {p['reason']}" for p in parts
                                    if p["verdict"] == "error")


def _timeout_error(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                   timeout: float | None) -> str | None:
    """Return why a claim exceeded its time limit, or None."""
    if not timeout:
        return None
    total = sum(results[k]["seconds"] for k in cp.run_keys(variants=False) if k in results)
    if total > timeout:
        return (f"ClaimTimeout: 'runs' must finish within {timeout:g} s per claim "
                f"(got {total:.3g} s)")
    return None


def _evaluate_all(plan_obj: Plan, results: dict[str, dict[str, Any]],
                  timeout: float | None) -> list[dict[str, Any]]:
    """Evaluate every claim in isolation; return its ClaimResult."""
    return [_evaluate_one(cp, plan_obj, results, timeout)[0] for cp in plan_obj.claims]


def _evaluate_one(cp: ClaimPlan, plan_obj: Plan, results: dict[str, dict[str, Any]],
                  timeout: float | None) -> tuple[dict[str, Any], bool]:
    """Evaluate one claim in isolation; return (its ClaimResult, whether it may be cached).

    A result is not cached when an unexpected exception (not an AuditError) made it an
    error: that may not happen again.
    """
    res = _claim_result(cp, plan_obj=plan_obj)
    cacheable = True
    try:
        if cp.error:
            raise RunFailed(cp.error)
        err = _timeout_error(cp, results, timeout)
        if err:
            raise ClaimTimeout(err)
        parts = evaluate_claim(cp, results)
        _fill(res, parts, cp.claim.spec.kind)
        _evaluate_variants(cp, results, res)
    except Exception as exc:  # isolation: this claim errs, the others go on
        msg = str(exc) if isinstance(exc, AuditError) else described(exc)
        cacheable = isinstance(exc, AuditError)
        res.update({"verdict": "error", "error": msg, "reason": msg})
    res["as_expected"] = res["verdict"] == res["expected_verdict"]
    return res, cacheable


def _evaluate_variants(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                       res: dict[str, Any]) -> None:
    """Evaluate a claim's variants and store them in its evidence."""
    from audit.verdict import combine

    for v in cp.variants:
        entry: dict[str, Any] = {"label": v.label, **v.meta}
        try:
            parts = evaluate_claim(cp, results, v.replace, v.blocks)
            entry["verdict"] = combine([p["verdict"] for p in parts])
            entry["parts"] = [{k: p[k] for k in ("label", "verdict", "observed", "band",
                                                 "reason", "items")}
                              | {"ci": p["evidence"].get("ci")} for p in parts]
            if len(parts) == 1:
                entry.update({k: parts[0][k] for k in ("observed", "band", "reason", "items")})
                entry["ci"] = parts[0]["evidence"].get("ci")
        except Exception as exc:
            entry.update({"verdict": "error", "error": str(exc) if isinstance(exc, AuditError)
                          else described(exc)})
        if v.kind == "matched_baseline":
            res["evidence"].setdefault("matched_baseline", []).append(entry)
        else:
            res["evidence"].setdefault("sensitivity", []).append(entry)


# --------------------------------------------------------------------------- claim-result cache

# A claim's result is a pure function of its spec, its runs' outcomes (named by their run
# keys: the run cache rests on the same premise), the random streams of the statistics and
# the code that evaluates it; the key below names all of them, so a warm verification with
# unchanged claims and runs skips the statistics (and their imports) entirely. The one
# cross-claim step, multiple-testing adjustment, is not cached: `checks.run_checks` redoes
# it from the cached per-claim parts on every verification.
RESULT_CACHE_FORMAT = 1
# How the statistics draw random numbers (`verdict.evidence_rng`): SHA-256 of the block's
# expectation and test settings and of its samples' values seeds a SeedSequence for NumPy's
# default generator. Change it with `evidence_rng`.
STATS_STREAM = "sha256(block expectation, sample values) -> SeedSequence -> PCG64"
# The ClaimResult fields evaluation fills; the others come from the claim file, every time.
_EVALUATED = ("verdict", "observed", "published", "band", "tolerance", "metric", "evidence",
              "items", "reason", "error")
# The modules whose code decides a claim's result (a result cached by other code is stale);
# `code_fingerprint` adds the core modules they import. The solvers' code is named by the
# run keys, the per-claim checks' by their modules.
_EVALUATOR_MODULES = ("audit.evaluation", "audit.verdict", "audit.stats", "audit.checks")
_STATS_PACKAGES = ("numpy", "scipy", "statsmodels", "pingouin")


def _evaluator_fingerprint() -> dict[str, Any]:
    """Return the fingerprint of the evaluating code and the statistics stack's versions."""
    from importlib.metadata import PackageNotFoundError, version

    from audit import checks

    global _PACKAGES
    if _PACKAGES is None:
        _PACKAGES = {}
        for name in _STATS_PACKAGES:
            try:
                _PACKAGES[name] = version(name)
            except PackageNotFoundError:
                _PACKAGES[name] = None
    # A plugin may register checks after the first verification: name their modules anew.
    fns, family = checks.all_checks()  # the plugins' checks too
    modules = {*_EVALUATOR_MODULES, *(module_of(fn) for kind, fn in fns.items()
                                      if kind not in family)}
    return {"code": code_fingerprint(*sorted(modules)), "packages": _PACKAGES}


_PACKAGES: dict[str, str | None] | None = None


@functools.cache
def _claim_entry_model() -> Any:
    """Return the pydantic model of a cached claim result (built on first use)."""
    from typing import Annotated, Literal

    from pydantic import BaseModel, ConfigDict, Field

    from audit.verdict import VERDICTS

    Verdict = Literal[VERDICTS]  # type: ignore[valid-type]
    Number = float | None
    Pair = Annotated[list[Number], Field(min_length=2, max_length=2)]
    strict = ConfigDict(strict=True, extra="allow")

    class Evidence(BaseModel):
        # Only what the checks and the report read; the rest is passed through as it is.
        model_config = strict
        ci: Pair | None = None
        p_value: Number = None
        p_adjusted: dict[str, Any] | None = None
        n: int | None = None
        seeds_run: int | None = None
        seeds_needed: int | None = None
        deterministic: bool | None = None
        parts: list[Part] | None = None

    class Part(BaseModel):
        model_config = strict
        label: str
        verdict: Verdict
        evidence: Evidence = Field(default_factory=Evidence)

    class Evaluated(BaseModel):
        model_config = ConfigDict(strict=True, extra="forbid")
        verdict: Verdict
        observed: Number
        published: Number | list[Number]
        band: Pair | None
        tolerance: dict[str, Any] | None
        metric: str | None
        evidence: Evidence
        items: list[dict[str, Any]]
        reason: str
        error: str | None

    class Finding(BaseModel):
        model_config = strict
        kind: str
        message: str

    class Entry(BaseModel):
        model_config = ConfigDict(strict=True, extra="forbid")
        result: Evaluated
        findings: dict[str, list[Finding]]

    Evidence.model_rebuild(_types_namespace={"Part": Part})
    assert set(Evaluated.model_fields) == set(_EVALUATED)
    return Entry


def _check_claim_entry(payload: dict[str, Any]) -> None:
    """Raise ValueError unless a cached payload is a claim result `verify` can serve."""
    _claim_entry_model().model_validate(payload)


def _layout(rc: ResolvedCondition) -> list[Any]:
    """Return what evaluation reads of a resolved condition besides its runs' outcomes."""
    return [rc.name, rc.solver, rc.info.deterministic, rc.labels, rc.seeds, rc.keys,
            capabilities(rc)]


def claim_result_key(cp: ClaimPlan, results: dict[str, dict[str, Any]], *,
                     sensitivity: bool, timeout: float | None) -> str:
    """Return the content address of a claim's evaluated result (see RESULT_CACHE_FORMAT)."""
    from audit import checks

    fns, family = checks.all_checks()
    keys = cp.run_keys()
    return digest({
        "kind": "claim-result", "format": RESULT_CACHE_FORMAT, "audit_version": __version__,
        "claim": cp.claim.spec.model_dump(mode="json"),
        "runs": sorted(keys),
        "blocks": [{n: _layout(rc) for n, rc in per.items()} for per in cp.samples],
        "variants": [[v.kind, v.label, v.meta, v.blocks,
                      [{n: _layout(rc) for n, rc in per.items()} for per in v.replace]]
                     for v in cp.variants],
        "stream": STATS_STREAM, "evaluator": _evaluator_fingerprint(),
        "checks": [k for k in fns if k not in family],
        "sensitivity": sensitivity, "timeout": timeout,
        # A time limit compares the runs' recorded seconds, so they count too.
        "seconds": sum(results[k]["seconds"] for k in keys) if timeout else None,
    })


def evaluate_all(plan_obj: Plan, results: dict[str, dict[str, Any]], timeout: float | None,
                     ctx: Any, memo: Cache, *, sensitivity: bool,
                     on_progress: ProgressFn | None = None,
                     ) -> tuple[list[dict[str, Any]], list[dict[str, list[Any]]]]:
    """Return every ClaimResult and its per-claim findings, from `memo` where it has them."""
    from audit import checks

    out, own = [], []
    for index, cp in enumerate(plan_obj.claims, 1):
        started = time.perf_counter()
        key = None
        if memo.enabled and cp.error is None and all(
                k in results and results[k]["error"] is None for k in cp.run_keys()):
            key = claim_result_key(cp, results, sensitivity=sensitivity, timeout=timeout)
        hit = memo.get(key, _check_claim_entry) if key else None
        if hit is not None:
            res = _claim_result(cp, plan_obj=plan_obj)
            res.update(hit["result"])
            res["as_expected"] = res["verdict"] == res["expected_verdict"]
            findings = hit["findings"]
        else:
            res, cacheable = _evaluate_one(cp, plan_obj, results, timeout)
            findings = checks.claim_findings(res, ctx)
            if key and cacheable:
                memo.put(key, {"result": {k: res[k] for k in _EVALUATED},
                               "findings": findings})
        out.append(res)
        own.append(findings)
        if on_progress:
            computed = sum(results[k]["seconds"] for k in cp.run_keys()
                           if k in results and not results[k]["cache_hit"])
            on_progress(ClaimEvaluated(
                cp.claim.id, res["verdict"], res["expected_verdict"], res["as_expected"],
                time.perf_counter() - started + computed, index, len(plan_obj.claims),
                cached=hit is not None))
    return out, own


@contextlib.contextmanager
def quiet_libraries() -> Iterator[None]:
    """Silence the numerical libraries' warnings while claims are evaluated.

    NumPy's empty-slice and degrees-of-freedom RuntimeWarnings and statsmodels' power-solver
    warnings describe inputs the statistics already handle (a constant sample, a root the
    solver cannot bracket) and say so in the evidence; printed, they only alarm the user.
    Scoped to the evaluation, so a library user's own filters are left as they were.
    """
    with warnings.catch_warnings(), _np_errstate():
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.filterwarnings("ignore", module=r"(numpy|scipy|statsmodels|pingouin)(\.|$)")
        yield


def _np_errstate() -> Any:
    """Return NumPy's errstate ignoring floating-point notes (a nan is handled downstream)."""
    import numpy as np

    return np.errstate(all="ignore")

