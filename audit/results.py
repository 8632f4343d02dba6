"""Typed results: claim results, their evidence and findings, run records, results.json.

Every stage after execution hands the next frozen dataclasses from this module: a run's
outcome (`RunRecord`), one claim's verdict with everything that shows why (`ClaimResult`:
its `Evidence`, per-item values `Item`, the parts of an all-of claim `Part`, the variants
re-evaluated with a matched baseline or another unstated choice `VariantResult`), the
checks' `Finding`s, and the whole verification (`Results`: environment, seeds, choices,
summary, claims, cache counts). A record is never modified: a later stage makes a new one
(`dataclasses.replace`), so the checks see the results they are given and return findings.

One codec serialises every record (`audit.records`: `to_json`, `from_json`): fields in
declaration order, sparse records (evidence, items, tolerances, variants, findings) without
their unset fields, and a strict reader that refuses an unknown field, a missing one or a
value of the wrong type with one line naming it (`'claims[3].evidence.ci' must be ...`).
results.json carries `RESULTS_FORMAT`; `Results.from_json` also reads the previous format
(1), upgrading it.
The claim-result cache stores and restores its entries through the same codec.

The module also builds the outputs around the claims: the runs table (`build_runs_table`, an
`audit.table.RunsTable`), the environment, the choices, the seed counts and the summary, and
writes results.json with runs.csv where no report is wanted (`write_results`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import platform
import sys
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Literal

from audit import plugins
from audit.cache import canonical_json, encode_plain, to_jsonable
from audit.errors import UnknownNameError, UsageError
from audit.messages import described, show
from audit.records import Record, as_json, decode, record_fields
from audit.table import RunsTable

if TYPE_CHECKING:
    from audit.claims import LoadedClaim
    from audit.plan import Plan

__all__ = [
    "EVALUATED",
    "RESULTS_FORMAT",
    "CacheStats",
    "Calibration",
    "ChangeStatus",
    "ChoiceRecord",
    "ClaimChange",
    "ClaimResult",
    "Comparison",
    "ConditionRecord",
    "Effect",
    "EncodedJSON",
    "Environment",
    "Equivalence",
    "Evidence",
    "FigureRequest",
    "Finding",
    "Item",
    "MatchedBaseline",
    "PAdjusted",
    "Part",
    "Results",
    "Rounding",
    "RunRecord",
    "Seeds",
    "Source",
    "Summary",
    "Tolerance",
    "VariantPart",
    "VariantResult",
    "Verdict",
    "as_json",
    "build_runs_table",
    "choices",
    "default_seeds",
    "environment",
    "is_scalar",
    "load_results",
    "results_text",
    "sanitize",
    "seeds_used",
    "summary",
    "write_results",
]

#: The version of results.json's shape. 2: typed records (sparse evidence and items, findings
#: with a severity, variants' choice reasons apart from their outcome's reason); 1 is still read.
RESULTS_FORMAT = 2
_READABLE_FORMATS = (1, 2)

Verdict = Literal["reproduced", "not reproduced", "inconclusive", "error"]
Severity = Literal["high", "low"]
ChangeStatus = Literal["regressed", "fixed", "changed", "added", "removed"]
#: An interval or a band: (lo, hi), None for an open or undefined end.
Pair = tuple[float | None, float | None]
#: A published value: a number, or the range [lo, hi] a paper gives.
Published = float | tuple[float, float]


# --------------------------------------------------------------------------- findings

@dataclass(frozen=True, kw_only=True)
class Finding(Record):
    """An audit finding about one claim: what a check found, and whether it questions the verdict.

    `severity` "high": the finding questions the verdict (a matched baseline or an unstated
    choice flips it, p's interval straddles alpha); "low": it qualifies how sure the verdict
    is; None: not said (results of format 1, a plugin's check).
    """

    kind: str
    message: str
    severity: Severity | None = None
    _sparse: ClassVar[bool] = True


# --------------------------------------------------------------------------- one block's outcome

@dataclass(frozen=True, kw_only=True)
class Rounding(Record):
    """The roundings a consistency claim allows: of its items and of the published value."""

    decimals: int
    published_decimals: int


@dataclass(frozen=True, kw_only=True)
class Tolerance(Record):
    """How far from the published value the band reaches, and why (`reason`)."""

    absolute: float | None = None
    relative: float | None = None  # a fraction of the published value
    range: tuple[float, float] | None = None  # a published range, widened by the above
    rounding: Rounding | None = None
    reason: str | None = None
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class Item(Record):
    """One per-item value of a claim: a map's aggregate, one comparison unit, a published item."""

    label: str
    map: str | None = None  # the instance's label
    seed: int | None = None
    condition: str | None = None
    value: float | None = None
    n: int | None = None  # runs aggregated
    sd: float | None = None  # their seed-to-seed sd
    setting: Any = None  # a sensitivity claim: the parameter's value
    ci: Pair | None = None  # a comparison required of every item: its own interval
    ci_method: str | None = None
    verdict: Verdict | None = None
    p_outside: float | None = None
    alpha_outside: float | None = None
    p_outside_holm: float | None = None
    holm_note: str | None = None
    part: str | None = None  # the part of an all-of claim it belongs to
    extra: Mapping[str, Any] = field(default_factory=dict)  # an earlier format's other fields
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class Effect(Record):
    """A standardised effect: its value and what it divides by what."""

    name: str
    value: float | None


@dataclass(frozen=True, kw_only=True)
class Equivalence(Record):
    """The equivalence test of an expected 'not significant' (stratified TOST)."""

    test: str
    margin: float
    p_value: float | None
    df: float | None = None


@dataclass(frozen=True, kw_only=True)
class PAdjusted(Record):
    """A significance p-value adjusted across the verification's family of tests."""

    holm: float | None
    bh: float | None
    family_size: int | None = None  # None: not recorded (results of format 1)


@dataclass(frozen=True, kw_only=True)
class MatchedBaseline(Record):
    """A baseline re-run with the parameters that match the method's capabilities."""

    solver: str
    override: Mapping[str, Any]


@dataclass(frozen=True, kw_only=True)
class VariantPart(Record):
    """What a variant shows of one part it re-evaluated."""

    label: str
    verdict: Verdict
    observed: float | None = None
    band: Pair | None = None
    reason: str = ""
    items: tuple[Item, ...] = ()
    ci: Pair | None = None
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class VariantResult(Record):
    """A claim re-evaluated with a matched baseline, or under another unstated choice.

    With one part re-evaluated, its observed value, band, reason, items and interval are
    the variant's own too.
    """

    label: str
    verdict: Verdict
    parts: tuple[VariantPart, ...] = ()
    observed: float | None = None
    band: Pair | None = None
    reason: str = ""
    items: tuple[Item, ...] = ()
    ci: Pair | None = None
    error: str | None = None
    # A matched baseline: the part re-run, and each baseline's matching parameters.
    block: str | None = None
    baselines: Mapping[str, MatchedBaseline] | None = None
    # An unstated choice (--sensitivity): its name, the value in force, the alternative tried.
    choice: str | None = None
    value: Any = None
    alternative: Any = None
    choice_reason: str | None = None
    # Whether the alternative re-ran a stochastic condition on seeds of its own (else it
    # re-scored the claim's runs or re-ran deterministic ones); None: not recorded.
    fresh_seeds: bool | None = None
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class Evidence(Record):
    """Everything that shows why a block got its verdict; which fields are set depends on its kind.

    The fields are grouped as the report lists them: the sample, the estimate and its
    interval, what a comparison or a sensitivity claim computes, the permutation test, the
    band decision as a test, effect and power, and for an all-of claim its parts. `extra`
    keeps what results of an earlier format recorded that this version does not model.
    """

    # the sample
    deterministic: bool | None = None
    seeds_run: int | None = None  # the fewest runs on any instance
    seeds_by_condition: Mapping[str, int] | None = None  # where conditions' seeds differ
    n: int | None = None
    dropped_runs: int | None = None  # runs without a finite value, every condition's
    # The largest share of one condition's runs dropped, and that condition: a share pooled
    # over the conditions would hide one that lost a third of its runs.
    dropped_share: float | None = None
    dropped_condition: str | None = None
    # continuous | count | binary | fraction, or "<declared>, every run 0 or 1: as binary"
    metric_kind: str | None = None
    # the estimate and its interval
    aggregate: float | None = None
    ci: Pair | None = None
    ci_level: float | None = None
    ci_method: str | None = None
    ci_resamples: int | None = None  # a resampled interval: the resamples drawn
    ci_mc_error: float | None = None  # and its endpoints' largest Monte-Carlo half-range
    exact: bool | None = None  # a deterministic value, compared with the band directly
    # a comparison: how method and baseline are compared
    difference: str | None = None
    per: str | None = None
    require: str | None = None
    # a sensitivity claim: the parameter, its two settings and the least difference
    parameter: str | None = None
    settings: tuple[Any, ...] | None = None
    min_difference: float | None = None
    aggregate_x: float | None = None
    aggregate_y: float | None = None
    # a significance claim: the stratified permutation test
    statistic: float | None = None
    statistic_name: str | None = None
    strata: int | None = None
    p_value: float | None = None
    p_kind: str | None = None  # which test's p: permutation | mid-p | the larger of two | Welch's
    p_permutation: float | None = None  # the permutation test's p, where one was run
    p_welch: float | None = None  # Welch's t-test's p, where one was run
    welch_df: float | None = None  # its Welch-Satterthwaite degrees of freedom
    p_mc_se: float | None = None
    p_interval: Pair | None = None  # p's Monte-Carlo interval at p_level
    p_level: float | None = None
    permutations: int | None = None
    permutations_tried: tuple[int, ...] | None = None
    exact_test: bool | None = None
    alpha: float | None = None
    alternative: str | None = None
    unstable_p: bool | None = None
    significant: bool | None = None
    caveat: str | None = None  # why the p-value did not decide: "but no margin is stated"
    mean_a: float | None = None
    mean_b: float | None = None
    p_adjusted: PAdjusted | None = None  # set across the verification (checks.adjust_family)
    # the band decision read as a test of "the truth is outside the band"
    band_test: str | None = None
    p_outside: float | None = None
    alpha_outside: float | None = None
    p_outside_holm: float | None = None  # a part of an all-of claim, Holm across the parts
    # effect and power, at the effect of interest (never the observed one)
    sd: float | None = None  # pooled within-instance sd of the stochastic runs
    observed_effect: Effect | None = None
    equivalence: Equivalence | None = None
    effect_size: Effect | None = None
    power: float | None = None
    seeds_needed: int | None = None
    power_target: float | None = None
    power_effect: str | None = None
    # a comparison's means, as run
    mean_method: float | None = None
    mean_baseline: float | None = None
    # a consistency claim: interval arithmetic over the published roundings
    interval: str | None = None
    check: str | None = None
    # an all-of claim's parts; the variants of a claim
    parts: tuple[Part, ...] = ()
    matched_baseline: tuple[VariantResult, ...] = ()
    sensitivity: tuple[VariantResult, ...] = ()
    extra: Mapping[str, Any] = field(default_factory=dict)
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class Part(Record):
    """One block of a claim evaluated: a part of an all-of claim, or a claim's only block."""

    label: str
    kind: str
    verdict: Verdict
    observed: float | None = None
    published: Published | None = None
    band: Pair | None = None
    tolerance: Tolerance | None = None
    evidence: Evidence = field(default_factory=Evidence)
    items: tuple[Item, ...] = ()
    reason: str = ""
    metric: str | None = None
    holm_note: str | None = None  # set where Holm across the parts moved its verdict


# --------------------------------------------------------------------------- a claim's result

@dataclass(frozen=True, kw_only=True)
class Source(Record):
    """Where a claim is published."""

    paper: str = ""
    location: str = ""


@dataclass(frozen=True, kw_only=True)
class ConditionRecord(Record):
    """A claim file's condition as written: solver, label, parameters, instance specs."""

    solver: str
    label: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    instances: tuple[Any, ...] = ()


@dataclass(frozen=True, kw_only=True)
class FigureRequest(Record):
    """A figure a claim asks the report to draw."""

    kind: str
    options: Mapping[str, Any] = field(default_factory=dict)


#: The fields of a ClaimResult that evaluation decides (the others come from the claim file).
EVALUATED = ("verdict", "observed", "published", "band", "tolerance", "metric", "evidence",
             "items", "reason", "error")


@dataclass(frozen=True, kw_only=True)
class ClaimResult(Record):
    """One claim's verdict, its expected outcome, the evidence and the findings about it."""

    id: str
    title: str = ""
    kind: str = ""
    file: str = ""
    line: int = 0
    yaml: str = ""  # the claim file's text
    source: Source = field(default_factory=Source)
    statement: str = ""
    tags: tuple[str, ...] = ()
    verdict: Verdict
    expected_verdict: Verdict = "reproduced"
    expected_reason: str | None = None
    as_expected: bool = False
    observed: float | None = None
    published: Published | None = None
    band: Pair | None = None
    tolerance: Tolerance | None = None
    metric: str | None = None
    unit: str | None = None
    evidence: Evidence = field(default_factory=Evidence)
    items: tuple[Item, ...] = ()
    findings: tuple[Finding, ...] = ()
    runs: tuple[str, ...] = ()  # the run ids of the runs table it read
    figures: tuple[FigureRequest, ...] = ()
    error: str | None = None
    reason: str = ""
    # None: not recorded (results of format 1 written before conditions were).
    conditions: Mapping[str, ConditionRecord] | None = None

    def evaluated_json(self) -> dict[str, Any]:
        """Return the fields evaluation decided (`EVALUATED`) as JSON data."""
        return {name: as_json(getattr(self, name)) for name in EVALUATED}

    def with_evaluated(self, data: Any) -> ClaimResult:
        """Return this result with the evaluated fields read from `evaluated_json()` data.

        Exactly those fields must be given; `as_expected` follows from the verdict read.
        """
        if not isinstance(data, Mapping) or set(data) != set(EVALUATED):
            got = sorted(data) if isinstance(data, Mapping) else show(data, 40)
            raise ValueError(f"'result' must hold exactly {list(EVALUATED)} (got {got})")
        hints = record_fields(ClaimResult)
        values = {name: decode(hints[name], data[name], name) for name in EVALUATED}
        return dataclasses.replace(self, **values,
                                   as_expected=values["verdict"] == self.expected_verdict)


# --------------------------------------------------------------------------- the verification

@dataclass(frozen=True, kw_only=True)
class Environment(Record):
    """The versions and machine facts a verification's numbers depend on."""

    python: str | None = None
    platform: str | None = None
    machine: str | None = None
    cpu_count: int | None = None
    git_commit: str | None = None  # of the claims' repository; '+': uncommitted claim edits
    packages: Mapping[str, str | None] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class Seeds(Record):
    """Seeds per instance: each domain's default, the --seeds override, the counts run."""

    default: Mapping[str, int] = field(default_factory=dict)
    override: int | None = None
    used: tuple[int, ...] = ()


@dataclass(frozen=True, kw_only=True)
class ChoiceRecord(Record):
    """An unstated choice in force during the verification, with its reason."""

    domain: str | None = None
    name: str
    value: Any = None
    reason: str = ""
    alternatives: tuple[Any, ...] = ()
    # The claims whose own conditions set the parameter otherwise (the value is not theirs).
    set_by: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class Summary(Record):
    """Verdict counts, how many were as expected, and the findings by kind."""

    counts: Mapping[str, int] = field(default_factory=dict)
    as_expected: int = 0
    unexpected: int = 0
    findings: Mapping[str, int] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class CacheStats(Record):
    """Runs served from the cache, runs computed, and unusable cache entries recomputed."""

    hits: int = 0
    misses: int = 0
    damaged: int = 0
    disabled: bool = False  # `--no-cache`: nothing was read or written


@dataclass(frozen=True, kw_only=True)
class Calibration(Record):
    """The statistics' measured calibration (`python -m benchmarks.calibration --write`)."""

    false_positives: float | None = None
    false_positives_range: Pair | None = None
    coverage: float | None = None
    coverage_range: Pair | None = None
    cells: int | None = None
    cells_met: int | None = None
    reps: int | None = None
    command: str | None = None
    doc: str | None = None
    _sparse: ClassVar[bool] = True


@dataclass(frozen=True, kw_only=True)
class ClaimChange(Record):
    """One claim that differs between two verifications (`audit diff`, `--compare-to`)."""

    id: str
    status: ChangeStatus
    old_verdict: Verdict | None = None
    new_verdict: Verdict | None = None
    old_as_expected: bool | None = None
    new_as_expected: bool | None = None
    old_observed: float | None = None
    new_observed: float | None = None

    @property
    def regressed(self) -> bool:
        """Return whether the claim was as expected before and is not now.

        A claim added with an unexpected verdict counts too: a gate that let it through
        would pass a verification holding a claim that fails.
        """
        return self.status == "regressed" or (self.status == "added"
                                              and self.new_as_expected is False)


@dataclass(frozen=True, kw_only=True)
class Comparison(Record):
    """What changed since an earlier verification (`audit verify --compare-to OLD`)."""

    source: str
    created: str | None = None
    changed: int = 0
    regressed: int = 0
    removed: int = 0
    changes: tuple[ClaimChange, ...] = ()


@dataclass(frozen=True, kw_only=True)
class Results(Record):
    """A whole verification: what ran, where, with which seeds and choices, and every claim."""

    audit_version: str = ""
    created: str | None = None  # ISO 8601
    wall_time_s: float | None = None
    environment: Environment = field(default_factory=Environment)
    papers: tuple[str, ...] = ()
    seeds: Seeds = field(default_factory=Seeds)
    choices: tuple[ChoiceRecord, ...] = ()
    summary: Summary = field(default_factory=Summary)
    claims: tuple[ClaimResult, ...] = ()
    cache: CacheStats = field(default_factory=CacheStats)
    sensitivity: bool = False
    calibration: Calibration | None = None
    compared_to: Comparison | None = None

    def to_json(self) -> dict[str, Any]:
        """Return results.json's document: the format first, then the fields in order."""
        return {"format": RESULTS_FORMAT, **as_json(self)}

    @classmethod
    def from_json(cls, data: Any, *, lenient: bool = False) -> Results:
        """Return the results of a results.json document of format 2, or 1 (upgraded)."""
        if not isinstance(data, Mapping):
            raise ValueError(f"'results' must be an object (got {show(data, 40)})")
        fmt = data.get("format", 1)
        if fmt not in _READABLE_FORMATS:
            raise ValueError(f"'format' must be one of {list(_READABLE_FORMATS)} "
                             f"(got {fmt!r}: written by another version of audit)")
        body = {k: v for k, v in data.items() if k != "format"}
        if fmt == 1:
            return decode(cls, _upgrade_1(body), lenient=True)
        return decode(cls, body, lenient=lenient)


def _upgrade_1(data: Mapping[str, Any]) -> dict[str, Any]:
    """Return a format-1 document in format 2's shape (the lenient reader does the rest).

    Format 1 wrote one seed count as the default where format 2 keeps one per domain, an
    empty object for a p-value not yet adjusted, and a variant's choice reason under
    `reason`; its unknown evidence fields are kept in `extra`, other unknown fields dropped.
    """
    out = dict(data)
    seeds = out.get("seeds")
    if isinstance(seeds, Mapping) and isinstance(seeds.get("default"), int):
        out["seeds"] = {**seeds, "default": {"*": seeds["default"]}}
    if isinstance(out.get("claims"), list):
        out["claims"] = [_upgrade_claim_1(c) for c in out["claims"]]
    return out


def _upgrade_claim_1(claim: Any) -> Any:
    """Return a format-1 claim result (or a part) with its evidence in format 2's shape."""
    if not isinstance(claim, Mapping):
        return claim
    out = dict(claim)
    ev = out.get("evidence")
    if isinstance(ev, Mapping):
        ev = {k: v for k, v in ev.items() if v is not None}  # format 1 wrote unset as null
        if ev.get("p_adjusted") == {}:
            del ev["p_adjusted"]
        if isinstance(ev.get("parts"), list):
            ev["parts"] = [_upgrade_claim_1(p) for p in ev["parts"]]
        for kind in ("matched_baseline", "sensitivity"):
            if isinstance(ev.get(kind), list):
                ev[kind] = [_upgrade_variant_1(v) for v in ev[kind]]
        out["evidence"] = ev
    if out.get("tolerance") == {}:
        out["tolerance"] = None
    return out


def _upgrade_variant_1(entry: Any) -> Any:
    """Return a format-1 variant entry with a choice's reason under `choice_reason`."""
    if not isinstance(entry, Mapping) or "choice" not in entry:
        return entry
    out = dict(entry)
    # One part re-evaluated: `reason` was that part's; else (several, or an error) the choice's.
    if len(out.get("parts") or ()) != 1 and "reason" in out:
        out["choice_reason"] = out.pop("reason")
    return out


def load_results(path: str | Path) -> Results:
    """Read a results.json, or the one inside a report folder; raise UsageError if unusable."""
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"'{path}' must be a results.json or a report folder holding one "
                         f"(got nothing at {p})") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UsageError(f"'{path}' must be a readable results.json (got "
                         f"{described(exc)})") from None
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
        raise UsageError(f"'{path}' must be an audit results.json with a 'claims' list "
                         f"(got {type(data).__name__})")
    try:
        return Results.from_json(data)
    except ValueError as exc:
        raise UsageError(f"'{path}' must be an audit results.json ({exc})") from None


# --------------------------------------------------------------------------- run records

class EncodedJSON(str):
    """A non-scalar metric (a path, a learning curve) held as its compact JSON text.

    The runs table and the run cache store non-scalars as JSON text, so they are encoded
    once, in the worker that made them, and never parsed again by the engine.
    """

    __slots__ = ()


def is_scalar(value: Any) -> bool:
    """Return whether a metric value is a runs-table column of its own."""
    return (isinstance(value, bool | int | float) or value is None) and not isinstance(
        value, EncodedJSON)


@dataclass(frozen=True)
class RunRecord:
    """The outcome of one run: its metrics (None if it failed) or why it failed.

    `checksum` names the stored outcome exactly (the run cache's checksum of its entry), so
    what is drawn from it can be cached; None when the outcome was not stored.
    """

    metrics: Mapping[str, Any] | None
    error: str | None
    seconds: float
    cache_hit: bool
    checksum: str | None = None


# --------------------------------------------------------------------------- outputs

def build_runs_table(plan_obj: Plan, records: Mapping[str, RunRecord]) -> RunsTable:
    """Return the tidy runs table: one row per run, one column per scalar metric."""
    by_key = plan_obj.claim_ids_by_key()
    n = len(plan_obj.requests)
    # Built once, column by column (a list per column, never a dict per row).
    cols: dict[str, list[Any]] = {c: [] for c in _BASE_COLUMNS}
    metric_cols: dict[str, list[Any]] = {}
    scalar_cols: dict[str, None] = {}
    json_cols: dict[str, None] = {}
    # The table's content apart from `cache_hit`: each row's run key, labels and the checksum
    # of its stored outcome. Figures drawn from the table are cached under it (None: unknown).
    content: Any = hashlib.sha256()
    params_json: dict[int, str] = {}  # the requests of one condition share one params dict
    missing = RunRecord(None, "not run", 0.0, False)
    for i, (key, req) in enumerate(plan_obj.requests.items()):
        res = records.get(key, missing)
        if id(req.params) not in params_json:
            params_json[id(req.params)] = canonical_json(req.params)
        claim_ids = ";".join(sorted(set(by_key.get(key, ()))))
        cols["run_id"].append(req.run_id)
        cols["claim_ids"].append(claim_ids)
        cols["solver"].append(req.solver)
        cols["instance"].append(req.map_label)
        cols["params"].append(params_json[id(req.params)])
        cols["seed"].append(req.seed)
        cols["cache_hit"].append(bool(res.cache_hit))
        cols["instance_digest"].append(req.map_digest)
        cols["seconds"].append(float(res.seconds))
        cols["error"].append(res.error)
        checksum = res.checksum
        if content is not None and (checksum is not None or res.metrics is None):
            # canonical_json of these plain strings (and None), without its generic walk
            content.update(encode_plain([key, claim_ids, req.map_label, res.error, checksum])
                           .encode("ascii") + b"\n")
        else:
            content = None
        for name, value in (res.metrics or {}).items():
            col = metric_cols.get(name)
            if col is None:
                col = metric_cols[name] = [_ABSENT] * n
            if type(value) in _SCALAR_TYPES or is_scalar(value):
                scalar_cols.setdefault(name, None)
                col[i] = value
            else:
                json_cols.setdefault(name, None)
                col[i] = (str(value) if isinstance(value, EncodedJSON)
                          else json.dumps(value, separators=(",", ":")))
    # One column per metric, whatever its values: a metric that is JSON text in some runs
    # (a declared number returned as "high") and a number in others is one scalar column,
    # the JSON text in its cells (the claims reading it say which run is wrong); one that
    # is JSON text or null is a non-scalar output with gaps. Listed among both, it was
    # written twice, each copy holding every run's value.
    for name in [n for n in json_cols if n in scalar_cols]:
        if any(type(v) is not str and v is not None and v is not _ABSENT
               for v in metric_cols[name]):
            del json_cols[name]
        else:
            del scalar_cols[name]
    data: dict[str, Any] = dict(cols)
    for name, values in metric_cols.items():
        if name in cols:  # a metric named like a base column overrides it where it is given
            data[name] = [b if v is _ABSENT else v for b, v in zip(cols[name], values,
                                                                      strict=True)]
        else:
            data[name] = [math.nan if v is _ABSENT else v for v in values]
    # `instance`: the label of the instance the run used (a map, a task, a dataset).
    # Non-scalar outputs (JSON text) last, in the order solvers first returned them.
    columns = [*_BASE_COLUMNS, *sorted(c for c in scalar_cols if c not in cols), *json_cols]
    return RunsTable.build(data, columns, integer=("seed",), json_columns=json_cols,
                           content_digest=None if content is None else content.hexdigest())


_BASE_COLUMNS = ("run_id", "claim_ids", "solver", "instance", "params", "seed", "cache_hit",
                 "instance_digest", "seconds", "error")
_ABSENT = object()  # a run without this metric (NaN in the table: a gap)
_SCALAR_TYPES = frozenset({float, int, bool, type(None)})  # is_scalar's common case, by type


def sanitize(value: Any) -> Any:
    """Return `value` as strict JSON data: NumPy made plain, NaN and infinities as None."""
    return _finite_only(to_jsonable(value))


def _finite_only(value: Any) -> Any:
    """Return JSON data with NaN and infinities replaced by None (one pass, no copying twice)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_only(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_only(v) for v in value]
    return value


def environment(claims: Sequence[LoadedClaim] = ()) -> Environment:
    """Return the versions and machine facts a result depends on."""
    from importlib.metadata import PackageNotFoundError, version

    packages = {}
    core = ("audit", "numpy", "scipy", "pandas", "statsmodels", "pingouin", "pydantic",
            "pyyaml", "joblib", "dask", "distributed", "pluggy")
    # The plugins say which packages their results depend on (DomainInfo.packages).
    for name in dict.fromkeys([*core, *plugins.packages()]):
        try:
            packages[name] = version(name)
        except PackageNotFoundError:
            packages[name] = None
    return Environment(python=sys.version.split()[0], platform=platform.platform(),
                       machine=platform.machine(), cpu_count=os.cpu_count(),
                       git_commit=_git_commit(_claims_folder(claims)), packages=packages)


def _claims_folder(claims: Sequence[LoadedClaim]) -> Path:
    """Return the folder holding every claim file (the current folder if none)."""
    folders = {str(Path(c.file).resolve().parent) for c in claims}
    return Path(os.path.commonpath(sorted(folders))) if folders else Path.cwd()


def _git_commit(folder: Path) -> str | None:
    """Return the commit the claims were verified at, '+' marking uncommitted claim edits.

    It is the claims' repository that a reader needs (the package may be installed from
    site-packages, where there is no repository to ask).
    """
    import subprocess

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(["git", *args], capture_output=True, text=True, timeout=5,
                                 cwd=folder, check=False)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if not commit:
        return None
    return commit + ("+" if git("status", "--porcelain", "--", ".") else "")


def choices(plan_obj: Plan) -> tuple[ChoiceRecord, ...]:
    """Return the unstated choices in force for the solvers the verification ran.

    A choice belongs to the solvers that have its parameter and whose choice it is
    (`Choice.applies_to`), or, for a setting of a solver's own configuration named
    `solver.setting` (the DQN's optimiser, the robot's gains), to that solver; one that
    belongs to none (a domain's protocol: runs per curve, smoothing) is always in force.
    A choice is listed when one of its solvers ran, or it belongs to none.
    """
    used: dict[str, dict[str, Any]] = {}  # domain -> solver name -> its SolverInfo
    for cp in plan_obj.claims:
        for per in cp.samples:
            for rc in per.values():
                used.setdefault(rc.info.domain, {})[rc.info.name] = rc.info
    out = []
    for name in sorted(used):
        try:
            declared = plugins.choices(name)
        except UnknownNameError:
            continue
        mine = [i for i in plugins.solvers().values() if i.domain == name]
        for c in declared:
            owners = {i.name for i in mine
                      if (i.param(c.name) is not None and c.applies_to(i.name))
                      or c.name.split(".", 1)[0] == i.name}
            if owners and not owners & set(used[name]):
                continue  # the choice of solvers this verification did not run
            set_by = sorted({cp.claim.id for cp in plan_obj.claims for per in cp.samples
                             for rc in per.values()
                             if rc.info.name in owners and c.name in rc.pinned
                             and rc.params.get(c.name) != c.value})
            # A plugin's values may be NumPy scalars or non-finite: made plain JSON first.
            out.append(ChoiceRecord.from_json(sanitize(
                {"domain": name, "name": c.name, "value": c.value, "reason": c.reason,
                 "alternatives": list(c.alternatives), "set_by": set_by})))
    return tuple(out)


def seeds_used(plan_obj: Plan) -> list[int]:
    """Return the distinct seed counts per instance of the stochastic conditions run."""
    return sorted({len(rc.seeds) for cp in plan_obj.claims for per in cp.samples
                   for rc in per.values() if not rc.info.deterministic})


def default_seeds(plan_obj: Plan) -> dict[str, int]:
    """Return, per domain of the verification, the seeds per instance it runs by default."""
    names = sorted({rc.info.domain for cp in plan_obj.claims for per in cp.samples
                    for rc in per.values()})
    return {name: plugins.default_seeds(name) for name in names}


def summary(claims: Sequence[ClaimResult]) -> Summary:
    """Return verdict counts, expected/unexpected counts and finding counts."""
    counts = {v: 0 for v in typing.get_args(Verdict)}
    findings: dict[str, int] = {}
    for c in claims:
        counts[c.verdict] = counts.get(c.verdict, 0) + 1
        for f in c.findings:
            findings[f.kind] = findings.get(f.kind, 0) + 1
    expected = sum(1 for c in claims if c.as_expected)
    return Summary(counts=counts, as_expected=expected, unexpected=len(claims) - expected,
                   findings=findings)



def write_results(results: Results, runs: RunsTable, out_dir: str | Path) -> list[Path]:
    """Write results.json and runs.csv into `out_dir` (the fallback without the report)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "results.json", out / "runs.csv"]
    paths[0].write_text(results_text(results), encoding="utf-8")
    paths[1].write_text(runs.to_csv(), encoding="utf-8", newline="")  # "\n", as the report's
    return paths


def results_text(results: Results) -> str:
    """Return results.json's text: strict JSON (no NaN), UTF-8 claim text kept readable."""
    return json.dumps(results.to_json(), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
