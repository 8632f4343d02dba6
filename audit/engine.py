"""The engine: plan runs from claims, execute them, evaluate each claim, run the checks.

`verify` is the pipeline, one stage after the other and data flowing one way:
`audit.plan` (claims -> deduplicated run requests), `audit.execution` (cache look-up, then
in-process, joblib or Dask), `audit.results` (the runs table), `audit.evaluation` (each claim
in isolation, its per-claim checks, the claim-result cache), `audit.checks` (the family-wide
step) and `audit.results` again (the results document of docs/architecture.md).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from datetime import UTC, datetime
from typing import Any

from audit import __version__
from audit import results as results_doc
from audit.cache import Cache
from audit.claims import LoadedClaim
from audit.evaluation import EarlyEvaluation, evaluate_all, quiet_libraries
from audit.execution import execute, resolve_jobs
from audit.plan import SEED_STREAM, Plan, plan, run_seed
from audit.progress import ClaimEvaluated, ProgressEvent, ProgressFn, RunsProgress
from audit.results import CacheStats, Calibration, Results, Seeds
from audit.table import RunsTable

__all__ = [
    "SEED_STREAM",
    "ClaimEvaluated",
    "ProgressEvent",
    "RunsProgress",
    "run_seed",
    "verify",
]


def verify(
    claims: Sequence[LoadedClaim],
    *,
    cache: Cache | None = None,
    jobs: int | None = None,
    seeds: int | None = None,
    scheduler: str | None = None,
    sensitivity: bool = False,
    timeout: float | None = None,
    on_progress: ProgressFn | None = None,
    ship_plugins: bool = False,
    on_figures: Callable[[dict[str, Any]], None] | None = None,
) -> tuple[Results, RunsTable]:
    """Plan, execute and evaluate claims; return (the typed results, the runs table).

    With `on_figures`, the figure stage runs after the evaluation and the checks
    (`audit.figures.draw`, its SVG kept in the cache's `figures` folder) and `on_figures`
    receives its claim id -> rendered figures, which the report takes apart from the results.
    """
    from audit import checks

    start = time.perf_counter()
    cache = cache if cache is not None else Cache()
    damaged = cache.damaged  # the cache may have served earlier verifications
    plan_obj = plan(claims, seeds=seeds, sensitivity=sensitivity)
    if on_progress:
        on_progress = _claims_progress(plan_obj, on_progress)
    memo = cache.child("results")
    # Each claim is evaluated as soon as its runs are done, while the workers run the rest.
    early = EarlyEvaluation(plan_obj, timeout, memo, sensitivity=sensitivity)
    records = execute(plan_obj.requests, plan_obj.maps, cache=cache, jobs=jobs,
                      scheduler=scheduler, timeout=timeout, on_progress=on_progress,
                      ship_plugins=ship_plugins, on_records=early.ready)
    runs = results_doc.build_runs_table(plan_obj, records)
    ctx = checks.CheckContext(runs=runs, plan=plan_obj)
    with quiet_libraries():
        claim_results, own = evaluate_all(plan_obj, records, timeout, ctx, memo,
                                          sensitivity=sensitivity, on_progress=on_progress,
                                          early=early)
        # The one cross-claim step, on every verification (a cached result holds none of it):
        # adjust p across the family, then attach every check's findings.
        claim_results = checks.adjust_family(claim_results)
        findings = checks.run_checks(claim_results, ctx, own)
    claim_results = [replace(r, findings=f) for r, f in zip(claim_results, findings, strict=True)]
    if on_figures is not None:  # before `out`, whose damaged count includes figure entries
        from audit.figures import draw

        # On the run workers' cores (a Dask cluster's workers draw none: local ones only).
        workers = 1 if scheduler else resolve_jobs(jobs)
        on_figures(draw(plan_obj, records, claim_results, cache=cache.child("figures"),
                        workers=workers))
    out = Results(
        audit_version=__version__,
        created=datetime.now(UTC).isoformat(timespec="seconds"),
        wall_time_s=time.perf_counter() - start,
        environment=results_doc.environment(claims),
        papers=tuple(sorted({c.source.paper for c in claim_results})),
        seeds=Seeds(default=results_doc.default_seeds(plan_obj), override=seeds,
                    used=tuple(results_doc.seeds_used(plan_obj))),
        choices=results_doc.choices(plan_obj),
        summary=results_doc.summary(claim_results),
        claims=tuple(claim_results),
        cache=CacheStats(hits=sum(1 for r in records.values() if r.cache_hit),
                         misses=sum(1 for r in records.values() if not r.cache_hit),
                         # Unusable run and claim-result entries met, recomputed and replaced.
                         damaged=cache.damaged - damaged, disabled=not cache.enabled),
        sensitivity=sensitivity,
        calibration=_calibration(),
    )
    return out, runs


def _calibration() -> Calibration | None:
    """Return the statistics' measured calibration (docs/statistics.md), if recorded."""
    from audit.verdict import calibration_summary

    recorded = calibration_summary()
    if recorded is None:
        return None
    try:  # a file the benchmarks write: fields this version does not know are left out
        return Calibration.from_json(results_doc.sanitize(recorded), lenient=True)
    except ValueError:
        return None


def _claims_progress(plan_obj: Plan, on_progress: ProgressFn) -> ProgressFn:
    """Return a callback that adds to each RunsProgress the claims whose runs are running."""
    left = {cp.claim.id: set(cp.run_keys()) for cp in plan_obj.claims}
    order = list(left)

    def forward(event: ProgressEvent) -> None:
        if isinstance(event, RunsProgress):
            for keys in left.values():
                keys.difference_update(event.finished)
            event = RunsProgress(event.done, event.total, event.finished,
                                 tuple((c, len(left[c])) for c in order if left[c]))
        on_progress(event)

    return forward

