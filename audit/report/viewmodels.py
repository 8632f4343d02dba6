"""View-models: the typed results and the runs table turned into what the templates display.

Templates receive only these dataclasses, with every number already formatted, so the
formats (HTML, Markdown, JUnit) agree on what a value looks like and templates hold no logic
beyond layout. Figures arrive finished from the figure stage (`audit.figures`), as
`RenderedFigure`s apart from the results: the report draws nothing, and imports neither
matplotlib nor a domain. View-models carry no markup: a figure's SVG (possibly read from
the cache folder, so untrusted) reaches the page only as a `data:` URI of an `<img>`,
where it can neither run script nor navigate.
"""

from __future__ import annotations

import base64
import json
import math
import numbers
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from audit.cache import damaged_text
from audit.results import (
    RESULTS_FORMAT,
    ClaimChange,
    ClaimResult,
    Evidence,
    PAdjusted,
    Part,
    Results,
    Seeds,
    Tolerance,
    VariantResult,
)
from audit.table import BOOL, FLOAT64, INT64, NULLABLE_INT, UINT64, RunsTable, as_table

if TYPE_CHECKING:
    from audit.figures import RenderedFigure

__all__ = [
    "FINDING_LABELS",
    "STATISTICS_FILE",
    "VERDICTS",
    "Badge",
    "ChoiceVM",
    "ClaimRowVM",
    "ClaimVM",
    "EvidenceRow",
    "FigureVM",
    "FindingCountVM",
    "FindingVM",
    "HeaderVM",
    "MetaItem",
    "ReportVM",
    "SummaryVM",
    "TableVM",
    "VerdictCountVM",
    "badge_for",
    "build_report",
    "calibration_document",
    "claim_why",
    "fmt_band",
    "fmt_ci",
    "fmt_claim_band",
    "fmt_duration",
    "fmt_interval",
    "fmt_num",
    "fmt_value",
    "questions_verdict",
    "svg_data_uri",
]

VERDICTS = ("reproduced", "not reproduced", "inconclusive", "error")
_VERDICT_CSS = {"reproduced": "ok", "not reproduced": "bad", "inconclusive": "warn", "error": "err"}
_VERDICT_ICON = {"reproduced": "🟢", "not reproduced": "🔴", "inconclusive": "🟡", "error": "⚪"}

# Ordered by how much a reader should care: a finding that changes what a claim means comes
# before one that only qualifies how sure we are.
FINDING_LABELS: dict[str, str] = {
    "baseline_mismatch": "baseline mismatch",
    "fragile_spec": "fragile specification",
    "sensitivity_error": "alternative not evaluated",
    "fitted_target": "fitted by construction",
    "effect_within_seed_variation": "effect within seed variation",
    "underpowered": "underpowered",
    "unstable_p": "unstable p-value",
    "multiple_testing": "multiple testing",
    "zero_variance": "zero variance",
}
_FINDING_RANK = {kind: rank for rank, kind in enumerate(FINDING_LABELS)}
TOP_FINDINGS = 6
# A finding questions its claim's verdict when a check says so (severity "high": a matched
# baseline or an unstated choice that flips it, a p whose interval straddles alpha, a
# significance that Holm or BH reverses). Results written before checks gave a severity:
# these kinds exist only when the verdict flips.
_FLIPS_VERDICT = frozenset({"fragile_spec", "multiple_testing"})
MAX_TABLE_ROWS = 200
# Columns of the runs table that are bookkeeping rather than something to read per claim.
# The claim ids column, and any non-scalar output (a route, a curve: JSON text the engine
# lists in `RunsTable.json_columns`), are not table cells.
_RUN_HIDDEN = frozenset({"claim_ids"})
_ITEM_COLUMNS = ("label", "map", "seed", "condition", "value")


# --------------------------------------------------------------------------- formatting


def _is_missing(x: Any) -> bool:
    """Return True for None and NaN (an empty CSV cell)."""
    return x is None or (isinstance(x, float) and math.isnan(x))


# Thousands are grouped with a narrow no-break space (SI, ISO 80000-1), never a comma: in
# "[192,603, 192,858]" or "(5,475, band ...)" a comma separated both digits and numbers
# (found from outside).
_GROUP = "\u202f"


def fmt_num(x: Any, digits: int = 4) -> str:
    """Format a number for display: integers exactly, floats to `digits` significant digits."""
    text = _fmt_num(x, digits)
    return text.replace(",", _GROUP) if isinstance(x, int | float) or hasattr(x, "item") \
        else text


def _fmt_num(x: Any, digits: int) -> str:
    """Return fmt_num's text with Python's comma grouping."""
    if _is_missing(x):
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if hasattr(x, "item") and not isinstance(x, str | bytes):  # numpy scalars
        x = x.item()
    if isinstance(x, int):
        return f"{x:,}"
    if isinstance(x, float):
        if math.isinf(x):
            return "∞" if x > 0 else "−∞"
        if x.is_integer() and abs(x) < 1e15:
            return f"{int(x):,}"
        if abs(x) >= 10 ** digits:
            return f"{x:,.0f}"
        text = f"{x:.{digits}g}"
        return text.replace("e-0", "e-").replace("e+0", "e+")
    return str(x)


def fmt_interval(lo: Any, hi: Any, digits: int = 4) -> str:
    """Format an interval '[lo, hi]' with as many digits as tell its ends apart (at most 12).

    Four significant digits by default, as every other number; more only where fewer would
    print two different ends as one number.
    """
    def end(x: Any, d: int) -> str:
        return "—" if _is_missing(x) else fmt_num(x, d)

    d = resolving_digits(lo, hi, digits=digits)
    return f"[{end(lo, d)}, {end(hi, d)}]"


def fmt_ci(ci: Any, method: str | None = None, digits: int = 4) -> str | None:
    """Format a confidence interval, or None where it has no two ends to show.

    A one-sided interval (a min or max of stochastic runs) has no bound on one side, which
    the results hold as a missing end: it reads "[17, ∞)" or "(−∞, 17]", never "[—, 17]",
    where "—" means no value.
    """
    if ci is None:
        return None
    lo, hi = ci
    if not (method or "").startswith("one-sided"):
        return None if _is_missing(lo) or _is_missing(hi) else fmt_interval(lo, hi, digits)
    if _is_missing(lo) and _is_missing(hi):
        return None
    d = resolving_digits(lo, hi, digits=digits)
    left = "(−∞" if _is_missing(lo) else f"[{fmt_num(lo, d)}"
    right = "∞)" if _is_missing(hi) else f"{fmt_num(hi, d)}]"
    return f"{left}, {right}"


def _is_pair(x: Any) -> bool:
    """Return whether x is a two-number list: an interval or a band."""
    return (isinstance(x, list | tuple) and len(x) == 2
            and all(_is_missing(v) or (isinstance(v, int | float) and not isinstance(v, bool))
                    for v in x))


def _rounded(x: Any) -> Any:
    """Return x with every float rounded to four significant digits (for a JSON cell)."""
    if isinstance(x, Mapping):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_rounded(v) for v in x]
    if isinstance(x, float) and math.isfinite(x):
        return float(f"{x:.4g}")
    return x


def _with_unit(text: str, unit: str | None) -> str:
    """Append a unit to a formatted number, unless there is no number."""
    return text if not unit or text == "—" else f"{text} {unit}"


def fmt_value(x: Any, unit: str | None = None, digits: int = 4) -> str:
    """Format a published or observed value: a number, or a [lo, hi] range, with its unit."""
    if isinstance(x, list | tuple):
        if len(x) == 2:
            return _with_unit(f"{fmt_num(x[0], digits)}–{fmt_num(x[1], digits)}", unit)
        return ", ".join(fmt_num(v, digits) for v in x)
    return _with_unit(fmt_num(x, digits), unit)


def fmt_band(band: Any, unit: str | None = None, digits: int = 4) -> str:
    """Format a tolerance band, showing an open end as ≥ or ≤."""
    if not isinstance(band, list | tuple) or len(band) != 2:
        return "—"
    lo, hi = band
    if _is_missing(lo) and _is_missing(hi):
        return "—"
    if _is_missing(hi):
        return _with_unit(f"≥ {fmt_num(lo, digits)}", unit)
    if _is_missing(lo):
        return _with_unit(f"≤ {fmt_num(hi, digits)}", unit)
    if lo == hi:
        return _with_unit(f"= {fmt_num(lo, digits)}", unit)
    return _with_unit(fmt_interval(lo, hi, digits), unit)


def fmt_claim_band(kind: str | None, band: Any, unit: str | None = None,
                   digits: int = 4) -> str:
    """Format a claim's band; a two-sided sensitivity claim's is the region it must leave.

    Its band [-m, m] is what the difference must lie outside of: shown as a band it read
    "band [-1, 1]" beside an observed 3 called reproduced (found from outside).
    """
    if (kind == "sensitivity" and isinstance(band, list | tuple) and len(band) == 2
            and not any(map(_is_missing, band)) and band[1] > 0 and band[0] == -band[1]):
        return _with_unit(f"|difference| ≥ {fmt_num(band[1], digits)}", unit)
    return fmt_band(band, unit, digits)


def resolving_digits(*values: Any, digits: int = 4, limit: int = 12) -> int:
    """Return the fewest significant digits (at least `digits`) that print distinct values apart.

    A claim's observed value, published value and band ends are shown with these: at four
    digits an observed 18.7279 and a band [18.728, 18.730] around a published 18.729 all
    printed as 18.73, and a 'not reproduced' seemed to sit inside its band.
    """
    numbers = sorted({float(v) for v in _flat_numbers(values)})
    d = digits
    while d < limit and len({fmt_num(v, d) for v in numbers}) < len(numbers):
        d += 1
    return d


def _flat_numbers(values: Any) -> Iterator[Any]:
    """Yield the finite numbers in values, lists and pairs (None, NaN and inf left out)."""
    for v in values:
        if isinstance(v, list | tuple):
            yield from _flat_numbers(v)
        elif (isinstance(v, numbers.Real) and not isinstance(v, bool) and not _is_missing(v)
              and math.isfinite(v)):  # NumPy scalars too, as fmt_interval gets them
            yield v


def fmt_duration(seconds: Any) -> str:
    """Format a wall time in seconds for people."""
    if _is_missing(seconds):
        return "—"
    s = float(seconds)
    if s < 60:
        return f"{s:.1f} s"
    minutes, sec = divmod(round(s), 60)
    if minutes < 60:
        return f"{minutes} min {sec} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes} min"


def _fmt_tolerance(tol: Tolerance | None, unit: str | None) -> str:
    """Format a claim's tolerance spec (absolute, relative or range)."""
    if tol is None:
        return "—"
    if tol.absolute is not None:
        return _with_unit(f"± {fmt_num(tol.absolute)}", unit)
    if tol.relative is not None:
        # Relative tolerances are fractions of the published value.
        return f"± {fmt_num(float(tol.relative) * 100, 3)} % (relative)"
    if tol.range is not None:
        return "range " + fmt_value(tol.range, unit)
    return "—"


def _fmt_cell(x: Any) -> str:
    """Format a table cell: numbers via fmt_num, structures as compact JSON."""
    if _is_pair(x):
        return fmt_interval(*x)
    if isinstance(x, Mapping | list | tuple):
        # Rounded like every other number: a dump of 0.02974476774229607 says nothing more.
        return json.dumps(_rounded(x), ensure_ascii=False, separators=(", ", ": "),
                          default=str)
    return fmt_num(x)


def _fmt_date(created: Any) -> str:
    """Format the results' ISO-8601 creation time as 'YYYY-MM-DD HH:MM UTC±hh:mm'."""
    if not created:
        return "—"
    try:
        dt = datetime.fromisoformat(str(created))
    except ValueError:
        return str(created)
    zone = dt.strftime("%Z") if dt.tzinfo else ""
    return f"{dt:%Y-%m-%d %H:%M}" + (f" {zone}" if zone else "")


def _plain_value(x: Any) -> str:
    """Format a choice's value the way a claim file would spell it."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, list | tuple):
        return ", ".join(_plain_value(v) for v in x) or "—"
    if isinstance(x, float):
        return fmt_num(x, 6)
    return "—" if x is None else str(x)


# --------------------------------------------------------------------------- view-models


@dataclass(frozen=True)
class Badge:
    """A verdict badge: colour class plus whether the verdict was expected."""

    verdict: str
    css: str
    note: str = ""   # "", "expected" or "unexpected"
    title: str = ""  # hover text: the expected verdict and its reason
    icon: str = ""

    @property
    def label(self) -> str:
        """Return the badge text, e.g. 'not reproduced · expected'."""
        return f"{self.verdict} · {self.note}" if self.note else self.verdict


def badge_for(verdict: str, expected: str | None, as_expected: bool, reason: str | None) -> Badge:
    """Build the badge for a verdict and its expected outcome."""
    css = _VERDICT_CSS.get(verdict, "err")
    if verdict == "error":
        note = ""
    elif not as_expected:
        note = "unexpected"
    elif verdict != "reproduced":
        note = "expected"  # xfail-like: known not to hold, and it does not
    else:
        note = ""
    title = f"expected: {expected}" if expected else ""
    if reason:
        title += f" — {reason}"
    return Badge(verdict=verdict, css=css, note=note, title=title,
                 icon=_VERDICT_ICON.get(verdict, "⚪"))


@dataclass(frozen=True)
class MetaItem:
    """One label/value pair of the report header."""

    label: str
    value: str
    title: str = ""
    href: str = ""


@dataclass(frozen=True)
class HeaderVM:
    """The report header: what was audited, when, with what."""

    papers: tuple[str, ...]
    date: str
    meta: tuple[MetaItem, ...]
    packages: tuple[tuple[str, str], ...]
    audit_version: str
    format_version: str


@dataclass(frozen=True)
class VerdictCountVM:
    """How many claims got one verdict."""

    verdict: str
    css: str
    icon: str
    count: int


@dataclass(frozen=True)
class FindingVM:
    """One audit finding, with the claim it belongs to."""

    kind: str
    label: str
    message: str
    claim_id: str
    anchor: str
    rank: int
    questions_verdict: bool = False


@dataclass(frozen=True)
class FindingCountVM:
    """How many findings of one kind the audit made."""

    kind: str
    label: str
    count: int


@dataclass(frozen=True)
class ClaimRowVM:
    """One row of the claims table (and of the Markdown/JUnit summaries)."""

    id: str
    anchor: str
    title: str
    statement: str
    paper: str
    location: str
    badge: Badge
    observed: str
    published: str
    tolerance: str
    band: str
    as_expected: bool
    why: str = ""      # what decided the verdict, for every kind (statistic, p, parts)
    changed: str = ""  # with --compare-to: how this claim changed since then ("" if not)


@dataclass(frozen=True)
class EvidenceRow:
    """One line of a claim's evidence list."""

    label: str
    value: str
    note: str = ""


@dataclass(frozen=True)
class TableVM:
    """A table of formatted cells; `total` counts rows before truncation."""

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    total: int

    @property
    def truncated(self) -> bool:
        """Return True if rows were left out."""
        return self.total > len(self.rows)


@dataclass(frozen=True)
class FigureVM:
    """A rendered figure (an SVG image's `data:` URI) or the reason it could not be drawn."""

    kind: str
    title: str
    caption: str
    src: str | None  # data:image/svg+xml;base64,...: only base64 characters after the comma
    error: str | None
    claim_id: str
    anchor: str
    alt: str = ""


@dataclass(frozen=True)
class ChoiceVM:
    """An unstated choice in force, with the reason it was made."""

    name: str
    value: str
    reason: str
    alternatives: str
    domain: str = ""
    set_by: str = ""  # "" or "set otherwise by 2 claims: a, b" (their own conditions' values)


@dataclass(frozen=True)
class ClaimVM:
    """Everything the per-claim section shows."""

    row: ClaimRowVM
    kind: str
    file: str
    yaml: str
    tags: tuple[str, ...]
    metric: str
    expected_verdict: str
    expected_reason: str
    error: str
    tolerance_reason: str
    evidence: tuple[EvidenceRow, ...]
    items: TableVM
    plot: FigureVM | None
    findings: tuple[FindingVM, ...]
    runs: TableVM
    run_ids: tuple[str, ...]
    missing_runs: int
    figures: tuple[FigureVM, ...] = ()
    seconds: float = 0.0  # computing its runs in this verification, shared runs shared out


@dataclass(frozen=True)
class SummaryVM:
    """The at-a-glance summary."""

    total: int
    counts: tuple[VerdictCountVM, ...]
    as_expected: int
    unexpected: int
    finding_counts: tuple[FindingCountVM, ...]
    top_findings: tuple[FindingVM, ...]
    all_findings: tuple[FindingVM, ...]
    unexpected_rows: tuple[ClaimRowVM, ...]
    cache: str
    damaged: int = 0  # unusable cache entries met (runs, claim results, figures), recomputed
    compared: str = ""  # with --compare-to: "since X: 3 claims changed, 1 regressed"


@dataclass(frozen=True)
class ReportVM:
    """The whole report."""

    header: HeaderVM
    summary: SummaryVM
    claims: tuple[ClaimVM, ...]
    choices: tuple[ChoiceVM, ...]
    figures: tuple[FigureVM, ...] = field(default=())


# --------------------------------------------------------------------------- building


class _Anchors:
    """Hand out unique, HTML-id-safe anchors for claim ids (ids are user text)."""

    def __init__(self) -> None:
        self._used: set[str] = set()

    def __call__(self, claim_id: str) -> str:
        base = "claim-" + (re.sub(r"[^A-Za-z0-9_-]+", "-", claim_id).strip("-") or "x")
        anchor, n = base, 2
        while anchor in self._used:
            anchor, n = f"{base}-{n}", n + 1
        self._used.add(anchor)
        return anchor


def _default_text(default: Mapping[str, int]) -> str:
    """Return the default seeds: one number, or each domain's ('a: 15, b: 10')."""
    if not default:
        return "—"
    values = sorted(set(default.values()), key=str)
    if len(values) == 1:
        return fmt_num(values[0])
    return ", ".join(f"{k}: {fmt_num(v)}" for k, v in sorted(default.items()))


def _seed_text(seeds: Seeds) -> str:
    """Describe the seeds per instance that were run, not only the default."""
    if seeds.override is not None:
        return f"{fmt_num(seeds.override)} per instance (overridden on the command line)"
    used = list(seeds.used)
    if not used:  # results written before seed counts were recorded
        return f"{_default_text(seeds.default)} per stochastic claim"
    if len(used) == 1:
        return f"{fmt_num(used[0])} per instance"
    return (f"{fmt_num(min(used))}–{fmt_num(max(used))} per instance, by claim "
            f"(default {_default_text(seeds.default)})")


STATISTICS_FILE = "statistics.md"


def calibration_document(results: Results) -> Path | None:
    """Return the calibration page a report of `results` carries as STATISTICS_FILE, or None.

    The page is copied into the report folder and linked relatively, so the link holds
    wherever the folder goes (a link into the checkout, relative or a file URI, broke in a
    pull-request comment and on any other machine). Only a page of audit's own docs/ is
    taken: results.json names it, and a report must not copy an arbitrary file. An installed
    package without the documents carries none and links none; the header's title still
    names the document and the command.
    """
    calib = results.calibration
    if calib is None or calib.false_positives is None:
        return None
    docs = Path(__file__).resolve().parents[2] / "docs"
    target = (docs.parent / (calib.doc or "docs/statistics.md")).resolve()
    if not target.is_relative_to(docs) or not target.is_file():
        return None
    return target


def _set_by_text(ids: Sequence[str]) -> str:
    """Return "set otherwise by 2 claims: a, b" (at most five named), or ""."""
    if not ids:
        return ""
    shown = ", ".join(ids[:5]) + (f" and {len(ids) - 5} more" if len(ids) > 5 else "")
    return f"set otherwise by {_plural_count(len(ids), 'claim')}: {shown}"


def _plural_count(n: int, noun: str) -> str:
    """Return '1 hit', '2 hits', '1 miss', '3 misses'."""
    plural = noun + ("es" if noun.endswith("s") else "s")
    return f"{fmt_num(n)} {noun if n == 1 else plural}"


def _header(results: Results, damaged: int = 0) -> HeaderVM:
    env = results.environment
    seed_text = _seed_text(results.seeds)
    commit = str(env.git_commit or "—")
    machine = " · ".join(
        str(v) for v in (env.platform, env.machine,
                         f"{env.cpu_count} CPUs" if env.cpu_count else None) if v
    ) or "—"
    cache = results.cache
    meta = (
        MetaItem("Date", _fmt_date(results.created)),
        MetaItem("audit", str(results.audit_version or "—")),
        MetaItem("Commit", commit[:12], title=commit),
        MetaItem("Python", str(env.python or "—")),
        MetaItem("Machine", machine),
        MetaItem("Wall time", fmt_duration(results.wall_time_s)),
        MetaItem("Seeds", seed_text),
        MetaItem("Cache", "disabled (--no-cache): every run computed" if cache.disabled
                 else f"{_plural_count(cache.hits, 'hit')} · {_plural_count(cache.misses, 'miss')}"
                 + (f" · {damaged_text(damaged)}" if damaged else "")),
    )
    calib = results.calibration
    if calib is not None and calib.false_positives is not None:
        meta += (MetaItem(
            "Statistics",
            # Not "calibrated": 10 cells miss their target (found from outside); the cells
            # on target first, then the averages with their ranges.
            (f"{calib.cells_met} of {calib.cells} calibration cells on target; "
             if calib.cells and calib.cells_met is not None else "calibration: ")
            + f"false positives {fmt_num(100 * calib.false_positives, 2)} %"
            + (f" on average ({fmt_num(100 * calib.false_positives_range[0], 2)}–"
               f"{fmt_num(100 * calib.false_positives_range[1], 2)} %)"
               if calib.false_positives_range else "")
            + f", coverage {fmt_num(100 * calib.coverage, 3)} %"
            # A mean of cells from 81.7 % to 100 % read as "95 %" everywhere (found from outside).
            + (f" on average ({fmt_num(100 * calib.coverage_range[0], 3)}–"
               f"{fmt_num(100 * calib.coverage_range[1], 3)} % across cells)"
               if calib.coverage_range else ""),
            title=f"{calib.cells_met} of {calib.cells} cells meet their target "
                  f"over at least {calib.reps} replicates each ({calib.command}; the table: "
                  f"{calib.doc or 'docs/statistics.md'} of audit's source)",
            href=STATISTICS_FILE if calibration_document(results) else ""),)
    packages = tuple(sorted((str(k), str(v)) for k, v in env.packages.items()))
    return HeaderVM(
        papers=tuple(str(p) for p in results.papers),
        date=_fmt_date(results.created),
        meta=meta,
        packages=packages,
        audit_version=str(results.audit_version or "—"),
        # The format of the results.json written with this report (the codec's).
        format_version=str(RESULTS_FORMAT),
    )


def _adjusted(adjusted: PAdjusted | None) -> list[str]:
    """Return 'Holm 0.00035', 'BH 8.7e-05' for a claim's adjusted p-values."""
    if adjusted is None:
        return []
    return [f"{name} {fmt_num(p, 3)}" for p, name in ((adjusted.holm, "Holm"), (adjusted.bh, "BH"))
            if not _is_missing(p)]


def _significance_why(ev: Evidence, unit: Any) -> str:
    """Return 'difference 0.483, 95 % CI [...], d = 1.98; p = 5e-05 (mid-p), Holm ...'."""
    bits = []
    if ev.statistic is not None:
        effect = f"difference {fmt_value(ev.statistic, unit)}"
        shown = fmt_ci(ev.ci, ev.ci_method)
        if shown is not None:
            effect += f", {_level_text(ev)} {shown}"
        std = ev.observed_effect
        if std is not None and std.value is not None:
            effect += f", standardised {fmt_num(std.value, 3)}"
        bits.append(effect)
    if ev.p_value is not None:
        p = f"p = {fmt_num(ev.p_value, 3)}{' (mid-p)' if ev.p_kind == 'mid-p' else ''}"
        if ev.p_welch is not None and ev.p_permutation is not None:
            p += (f" (the larger of the studentised permutation test's "
                  f"{fmt_num(ev.p_permutation, 3)} and Welch's {fmt_num(ev.p_welch, 3)}: the "
                  "arms' runs differ in number)")
        elif ev.p_welch is not None:
            p += " (Welch's t against the deterministic condition's values)"
        adjusted = _adjusted(ev.p_adjusted)
        if adjusted:
            p += ", adjusted " + ", ".join(adjusted)
        if ev.alpha is not None:
            p += f"; α = {fmt_num(ev.alpha)}"
        bits.append(p)
    equivalence = ev.equivalence
    if equivalence is not None and equivalence.p_value is not None:
        bits.append(f"equivalence within ±{fmt_num(equivalence.margin)}: "
                    f"p = {fmt_num(equivalence.p_value, 3)}")
    return "; ".join(bits)


def _level_text(ev: Evidence) -> str:
    """Return '95 % CI' from the evidence's CI level."""
    level = ev.ci_level
    return f"{fmt_num(float(level) * 100, 3)} % CI" if level is not None else "CI"


def claim_why(claim: ClaimResult) -> str:
    """Return what decided a claim's verdict, in one line, whatever its kind."""
    ev = claim.evidence
    if claim.verdict == "error":
        return str(claim.error or claim.reason or "")
    if claim.kind == "significance":
        why = _significance_why(ev, claim.unit)
        return f"{why}; {ev.caveat}" if why and ev.caveat else (
            why or str(claim.reason or ""))
    if ev.parts:
        return "; ".join(_part_why(p) for p in ev.parts)
    if claim.reason:
        return str(claim.reason)
    # Results written without a reason: the interval against the band says it.
    ci, band = fmt_ci(ev.ci, ev.ci_method), fmt_claim_band(claim.kind, claim.band, claim.unit)
    if ci is not None and band != "—":
        return f"{_level_text(ev)} {ci} against the band {band}"
    return ""


def _part_why(part: Part) -> str:
    """Return 'mean sweeps: not reproduced (5,475, band [487.8, 596.2])' for an all-of part."""
    text = f"{part.label}: {part.verdict}"
    band = fmt_claim_band(part.kind, part.band)
    if _item_by_item(part):
        # Decided per item: the aggregate's interval, inside the band, did not decide it
        # (found from outside: "inconclusive (-0.1943, band [-1, 100])" with no word why).
        return f"{text} ({part.reason})"
    edge = "published value's rounding" if part.kind == "consistency" else "band"
    shown = [fmt_value(part.observed) if part.observed is not None else "",
             f"{edge} {band}" if band != "—" else "", part.holm_note or "",
             # An errored part says why: "error" alone reached report.md (found from outside).
             str(part.reason) if part.verdict == "error" and part.reason else ""]
    shown = [b for b in shown if b]
    return text + (f" ({', '.join(shown)})" if shown else "")


def _item_by_item(part: Part) -> bool:
    """Return whether a part was decided item by item (`require: every`) and not reproduced."""
    return (part.evidence.require == "every" and part.verdict != "reproduced"
            and part.verdict != "error" and bool(part.reason))


_CHANGE_TEXT = {"regressed": "regressed", "fixed": "fixed", "changed": "changed",
                "added": "new"}


def _change_text(change: ClaimChange | None) -> str:
    """Return 'regressed: reproduced → not reproduced' or 'changed: 0.41 → 0.45'."""
    if not change:
        return ""
    status = str(change.status or "changed")
    head = _CHANGE_TEXT.get(status, status)
    if status == "added":
        return head
    old, new = change.old_verdict, change.new_verdict
    if old != new:
        return f"{head}: {old} → {new}"
    return f"{head}: {fmt_num(change.old_observed)} → {fmt_num(change.new_observed)}"


def _changes(results: Results) -> dict[str, ClaimChange]:
    """Return the --compare-to changes by claim id (none without a comparison)."""
    if results.compared_to is None:
        return {}
    return {c.id: c for c in results.compared_to.changes}


def _compared_text(results: Results) -> str:
    """Return 'Since reports-old (2026-12-15 16:34 UTC): 3 claims changed, 1 regressed'."""
    compared = results.compared_to
    if compared is None:
        return ""
    changes = compared.changes
    regressed = sum(c.status == "regressed" for c in changes)
    removed = [c.id for c in changes if c.status == "removed"]
    changed = len(changes) - len(removed)
    when = _fmt_date(compared.created)
    text = (f"Since {compared.source}{f' ({when})' if when != '—' else ''}: "
            f"{changed} claim{'' if changed == 1 else 's'} changed, {regressed} regressed")
    if removed:
        shown = ", ".join(removed[:5]) + (f" and {len(removed) - 5} more"
                                          if len(removed) > 5 else "")
        text += f"; {len(removed)} no longer verified ({shown})"
    return text


def _row(claim: ClaimResult, anchor: str,
         changes: Mapping[str, ClaimChange] | None = None) -> ClaimRowVM:
    unit = claim.unit
    verdict = str(claim.verdict or "error")
    return ClaimRowVM(
        id=claim.id,
        anchor=anchor,
        title=str(claim.title or ""),
        statement=str(claim.statement or ""),
        paper=str(claim.source.paper or ""),
        location=str(claim.source.location or ""),
        badge=badge_for(verdict, claim.expected_verdict, claim.as_expected,
                        claim.expected_reason),
        observed=_observed_text(claim, unit, digits := _claim_digits(claim)),
        published=fmt_value(claim.published, unit, digits),
        tolerance=_fmt_tolerance(claim.tolerance, unit),
        band=fmt_claim_band(claim.kind, claim.band, unit, digits),
        as_expected=claim.as_expected,
        why=claim_why(claim),
        changed=_row_change(claim.id, changes),
    )


def _row_change(claim_id: str, changes: Mapping[str, ClaimChange] | None) -> str:
    """Return the claim's "changed since" cell: "" without a comparison, else its change."""
    if changes is None:
        return ""
    return _change_text(changes[claim_id]) if claim_id in changes else "unchanged"


def _claim_digits(claim: ClaimResult) -> int:
    """Return the significant digits that tell a claim's observed, published and band apart."""
    return resolving_digits(claim.observed, claim.published, claim.band)


def _observed_text(claim: ClaimResult, unit: Any, digits: int = 4) -> str:
    """Return the observed value, or for an all-of claim how many of its parts reproduced."""
    parts = claim.evidence.parts
    if claim.observed is None and parts:
        held = sum(p.verdict == "reproduced" for p in parts)
        return f"{held} of {len(parts)} parts reproduced"
    return fmt_value(claim.observed, unit, digits)


# Evidence shown one row per entry (parts, variants) or in a row of its own; every other field
# that is set is listed after them by name, in the order the Evidence record declares them.
_EVIDENCE_LISTS = frozenset({"parts", "matched_baseline", "sensitivity", "extra"})
_EVIDENCE_KNOWN = frozenset({
    "aggregate", "ci", "ci_level", "ci_method", "statistic", "statistic_name", "p_value", "p_mc_se",
    "p_adjusted", "effect_size", "power", "seeds_run", "seeds_needed", "n", "deterministic",
    "alpha", "p_interval", "p_level", "observed_effect",
})


def _evidence(claim: ClaimResult) -> tuple[EvidenceRow, ...]:
    ev = claim.evidence
    unit = claim.unit
    rows: list[EvidenceRow] = []
    digits = resolving_digits(claim.observed, claim.published, claim.band, ev.aggregate)
    if ev.aggregate is not None:
        note = ""
        if ev.ci is not None:
            shown = fmt_ci(ev.ci, ev.ci_method) or fmt_interval(*ev.ci)
            note = f"{_level_text(ev)} {shown}"
            if ev.ci_method:
                note += f" ({ev.ci_method})"
        rows.append(EvidenceRow("Aggregate", fmt_value(ev.aggregate, unit, digits), note))
    observed = claim.observed
    if observed is not None and observed != ev.aggregate:
        rows.append(EvidenceRow("Observed", fmt_value(observed, unit, digits)))
    # An all-of claim's parts each have theirs, and a significance test has none: a row of
    # nothing read "Band — —" (found from outside).
    if claim.published is not None or claim.band is not None:
        rows.append(EvidenceRow("Published", fmt_value(claim.published, unit, digits)))
        rows.append(EvidenceRow("Band", fmt_claim_band(claim.kind, claim.band, unit, digits),
                                _fmt_tolerance(claim.tolerance, unit)))
    if ev.statistic is not None:
        rows.append(EvidenceRow("Test statistic", fmt_num(ev.statistic),
                                str(ev.statistic_name or "")))
    if ev.p_value is not None:
        note = ""
        interval = ev.p_interval
        if ev.exact_test:  # every arrangement enumerated: no Monte-Carlo error to state
            note = (f"exact: all {fmt_num(ev.permutations)} arrangements of the runs"
                    if ev.permutations is not None else "exact")
            interval = None
        elif ev.p_mc_se is not None and ev.p_mc_se >= ev.p_value and ev.permutations:
            # "5e-5 ± 7.1e-5" near the floor 1/(N + 1) read as a p that might be negative:
            # p is as small as these permutations resolve; the interval says how small.
            note = f"at the resolution of {fmt_num(ev.permutations)} permutations"
        elif ev.p_mc_se is not None:
            note = f"± {fmt_num(ev.p_mc_se, 2)} Monte-Carlo s.e."
        if interval is not None and not any(map(_is_missing, interval)):
            level = ev.p_level
            note = (note + " · " if note else "") + (
                f"{fmt_num(float(level) * 100, 3)} % " if level is not None else "") + \
                f"Monte-Carlo interval {fmt_interval(*interval, digits=3)}"
        if ev.alpha is not None:
            note = (note + " · " if note else "") + f"α = {fmt_num(ev.alpha)}"
        rows.append(EvidenceRow("p-value", fmt_num(ev.p_value, 3), note))
    adjusted = _adjusted(ev.p_adjusted)
    if adjusted and ev.p_adjusted is not None:
        family = ev.p_adjusted.family_size
        rows.append(EvidenceRow("Adjusted p", " · ".join(adjusted),
                                "" if family is None else
                                f"over a family of {fmt_num(family)} tests"))
    if ev.observed_effect is not None and ev.observed_effect.value is not None:
        rows.append(EvidenceRow("Observed effect size", fmt_num(ev.observed_effect.value, 3),
                                str(ev.observed_effect.name or "")))
    if ev.effect_size is not None and ev.effect_size.value is not None:
        rows.append(EvidenceRow("Effect size", fmt_num(ev.effect_size.value, 3),
                                str(ev.effect_size.name or "")))
    if ev.power is not None:
        needed = ev.seeds_needed
        rows.append(EvidenceRow("Power", fmt_num(ev.power, 2),
                                "" if needed is None else f"seeds needed: {fmt_num(needed)}"))
    seeds = ev.seeds_run
    if claim.kind == "consistency":
        # Interval arithmetic over published numbers: nothing ran.
        if ev.n is not None:
            rows.append(EvidenceRow("Sample", f"{fmt_num(ev.n)} published numbers", "no runs"))
    elif seeds is not None or ev.n is not None:
        parts = []
        # An all-of claim's parts may run different seeds: "1 seed" read as all of them.
        spread = sorted({p.evidence.seeds_run for p in ev.parts
                         if p.evidence.seeds_run is not None})
        if len(spread) > 1:
            parts.append(f"{fmt_num(spread[0])}–{fmt_num(spread[-1])} seeds (by part)")
        elif ev.seeds_by_condition:
            parts.append(" and ".join(f"{fmt_num(k)} ({name})" for name, k in
                                      ev.seeds_by_condition.items()) + " seeds per map")
        elif seeds is not None:
            parts.append(f"{fmt_num(seeds)} seed{'' if seeds == 1 else 's'}")
        if claim.kind == "all" and claim.runs:
            # The parts' n add up runs that several parts read: count each run once.
            parts.append(f"{fmt_num(len(claim.runs))} runs")
        elif ev.n is not None:
            parts.append(f"n = {fmt_num(ev.n)}")
        if ev.dropped_runs:  # runs with no finite value: what n left out
            share = ev.dropped_share or 0.0
            of = f" of {ev.dropped_condition}'s runs" if ev.dropped_condition else ""
            # The share is the condition's that lost the most ("at most" read as a bound).
            most = ", the most of any condition" if len(claim.conditions or {}) > 1 else ""
            parts.append(f"{fmt_num(ev.dropped_runs)} dropped ({fmt_num(100 * share, 3)} %{of}"
                         f"{most})")
        rows.append(EvidenceRow("Sample", " · ".join(parts),
                                "deterministic" if ev.deterministic else "stochastic"))
    for part in ev.parts:
        rows.append(EvidenceRow(f"Part: {part.label}", str(part.verdict),
                                _outcome_note(part, part.evidence.ci, part.evidence.ci_method)))
    for entry in ev.matched_baseline:
        rows.append(EvidenceRow("Matched baseline", str(entry.verdict),
                                _outcome_note(entry, entry.ci)))
    for entry in ev.sensitivity:
        rows.append(EvidenceRow(f"Under {entry.label}", str(entry.verdict),
                                _outcome_note(entry, entry.ci)))
    # The other fields set (the record's JSON leaves out the unset ones), then whatever
    # results of an earlier format recorded that this version does not model.
    others = {k: v for k, v in ev.to_json().items() if k not in _EVIDENCE_LISTS}
    if ev.exact_test:  # the resampling schedule was never used: the test enumerated
        others.pop("permutations_tried", None)
    for key, value in {**others, **ev.extra}.items():
        if key not in _EVIDENCE_KNOWN and not _is_missing(value):
            rows.append(EvidenceRow(_EVIDENCE_LABELS.get(key, key.replace("_", " ")),
                                    _fmt_cell(value)))
    return tuple(rows)


# Evidence fields whose name alone says little ("p outside 1" read as a p of 1; "mean a").
_EVIDENCE_LABELS = {
    "p_outside": "p of 'the truth is inside the band' (small: outside)",
    "p_outside_holm": "the same p, Holm-adjusted across the parts",
    "alpha_outside": "α of that test",
    "mean_a": "mean of condition a",
    "mean_b": "mean of condition b",
    "sd": "within-map sd of the runs",
    "unstable_p": "p unstable at α",
    "permutations_tried": "permutations tried",
    "p_kind": "p of",
    "p_permutation": "p of the permutation test",
    "p_welch": "p of Welch's t-test",
    "welch_df": "Welch's degrees of freedom",
}


def _outcome_note(outcome: Part | VariantResult, ci: Any, method: str | None = None) -> str:
    """Return 'observed x, CI [a, b] (method), band [lo, hi]' for a part or a variant."""
    bits = []
    if outcome.observed is not None:
        bits.append(f"observed {fmt_num(outcome.observed)}")
    shown = fmt_ci(ci, method)
    kind = getattr(outcome, "kind", None)
    if kind == "consistency":
        # Interval arithmetic, not a confidence interval: consistent where the range the
        # items' rounding allows meets the published value's rounding (an "interval" that
        # stuck out of its "band" read as reproduced against the rule; found from outside).
        if shown is not None:
            bits.append(f"recomputed from the rounded items: {shown}")
        if outcome.band is not None:
            bits.append(f"published value's rounding {fmt_band(outcome.band)}; consistent "
                        "where the two meet")
    else:
        if shown is not None:
            bits.append(f"CI {shown}" + (f" ({method})" if method else ""))
        if outcome.band is not None:
            # As the claims table shows it: "≥ 0.7", not "[0.7, —]".
            bits.append(f"band {fmt_claim_band(kind, outcome.band)}")
    if isinstance(outcome, Part) and outcome.holm_note:
        bits.append(outcome.holm_note)
    if isinstance(outcome, Part) and _item_by_item(outcome):
        bits.append(f"decided item by item: {outcome.reason}")
    error = outcome.error if isinstance(outcome, VariantResult) else None
    if error or (outcome.verdict == "error" and outcome.reason):
        bits.append(str(error or outcome.reason))
    return ", ".join(bits)


def _items_table(claim: ClaimResult) -> TableVM:
    # Items are sparse records (which fields are set depends on the claim's kind): the table
    # has a column for each field any item sets, in the order the items first set them.
    items = [{**{k: v for k, v in item.to_json().items() if k != "extra"}, **item.extra}
             for item in claim.items]
    keys = list(_ITEM_COLUMNS)
    for item in items:
        keys.extend(k for k in item if k not in keys)
    keys = [k for k in keys if any(not _is_missing(i.get(k)) for i in items)]
    unit = claim.unit
    headers = tuple(f"value ({unit})" if k == "value" and unit else k for k in keys)
    rows = tuple(tuple(_fmt_cell(i.get(k)) for k in keys) for i in items[:MAX_TABLE_ROWS])
    return TableVM(columns=headers, rows=rows, total=len(items))


class _RunsIndex:
    """The runs table's columns with its rows by run id, read once per report.

    Per-claim tables then cost a dictionary look-up per run rather than a selection per
    claim (hundreds of claims times thousands of runs).
    """

    def __init__(self, runs: RunsTable | None) -> None:
        self.ok = runs is not None and "run_id" in runs.columns
        self.columns: list[str] = list(dict.fromkeys(runs.columns)) if self.ok else []
        self.hidden = _RUN_HIDDEN | frozenset(runs.json_columns if self.ok else ())
        self.values: dict[str, Sequence[Any]] = {}
        # Per column, whether each row has a value (None: every row has one).
        self.present: dict[str, list[bool] | None] = {}
        # Per column, its distinct values formatted once (seeds, labels, "—"); keyed by type
        # too where a column mixes types (1 and 1.0 and True are one key otherwise).
        self._formatted: dict[str, dict[Any, str]] = {}
        self._typed: set[str] = set()
        for c in self.columns:
            values, dtype = runs[c], runs.dtypes[c]
            if dtype in (INT64, UINT64, BOOL):
                self.present[c] = None
            elif dtype == FLOAT64:
                self.present[c] = [v == v for v in values]  # NaN is the only gap
            else:
                self.present[c] = [not _is_missing(v) for v in values]
                self._typed.add(c)
            if dtype == NULLABLE_INT:
                # A gap in pandas's nullable integers (a deterministic run's seed) printed
                # as <NA> when the table was a DataFrame: the page shows it as it did.
                values = [_PANDAS_NA if v is None else v for v in values]
            self.values[c] = values
            self._formatted[c] = {}
        self._share: list[float] | None = None  # each row's share of its computing time
        self.rows_of: dict[str, list[int]] = {}
        for i, rid in enumerate(self.values.get("run_id", [])):
            self.rows_of.setdefault(str(rid), []).append(i)

    def computed_seconds(self, run_ids: Sequence[str]) -> float:
        """Return the seconds this verification spent computing these runs, shared out.

        A cached run cost nothing now; a run several claims read counts for each in equal
        shares, so the claims' times add up to the runs' time (a CI's per-test durations).
        """
        shares = self._shares()
        if not shares:
            return 0.0
        rows = self.rows_of
        return float(sum(shares[i] for rid in dict.fromkeys(map(str, run_ids))
                         for i in rows.get(rid, ())))

    def _shares(self) -> list[float]:
        """Return each row's share of its computing time (0 for a cache hit), worked out once."""
        if self._share is None:
            if not self.ok or "seconds" not in self.values:
                self._share = []
            else:
                seconds, hits = self.values["seconds"], self.values.get("cache_hit")
                readers = self.values.get("claim_ids")
                self._share = [
                    0.0 if (hits is not None and bool(hits[i])) or _is_missing(value)
                    else float(value) / max(
                        1, str(readers[i]).count(";") + 1 if readers is not None else 1)
                    for i, value in enumerate(seconds)]
        return self._share

    def any_present(self, column: str, rows: Sequence[int]) -> bool:
        """Return whether any of these rows has a value in `column`."""
        present = self.present[column]
        return bool(rows) if present is None else any(map(present.__getitem__, rows))

    def cells(self, column: str, rows: Sequence[int]) -> list[str]:
        """Return `_fmt_cell` of the column's value in each of these rows."""
        memo, values = self._formatted[column], self.values[column]
        typed = column in self._typed
        out = []
        for value in map(values.__getitem__, rows):
            key = (type(value), value) if typed else value
            try:
                text = memo.get(key)
            except TypeError:  # unhashable (a list): formatted every time
                text = _fmt_cell(value)
            else:
                if text is None:
                    text = memo[key] = _fmt_cell(value)
            out.append(text)
        return out


class _PandasNA:
    """A gap in a nullable-integer column, shown as pandas's `pd.NA` was: `<NA>`."""

    def __str__(self) -> str:
        return "<NA>"


_PANDAS_NA = _PandasNA()


def _runs_table(claim: ClaimResult, runs: RunsTable | _RunsIndex | None
                ) -> tuple[TableVM, int]:
    """Return the rows of the runs table the claim used, and how many of its ids are absent."""
    index = runs if isinstance(runs, _RunsIndex) else _RunsIndex(runs)
    ids = [str(r) for r in claim.runs]
    if not ids or not index.ok:
        return TableVM((), (), 0), len(ids)
    # Keep the claim's own order of runs, which the engine chose (then the table's order).
    order = {rid: n for n, rid in enumerate(ids)}
    picked = sorted(i for rid in order for i in index.rows_of.get(rid, ()))
    picked.sort(key=lambda i: order[str(index.values["run_id"][i])])
    cols = [c for c in index.columns if c not in index.hidden
            and index.any_present(c, picked)]
    shown = picked[:MAX_TABLE_ROWS]
    rows = tuple(zip(*(index.cells(c, shown) for c in cols), strict=True)) if cols else ()
    return TableVM(columns=tuple(cols), rows=rows, total=len(picked)), len(order) - len(picked)


def _findings(claim: ClaimResult, anchor: str) -> tuple[FindingVM, ...]:
    return tuple(
        FindingVM(
            kind=f.kind,
            label=FINDING_LABELS.get(f.kind, f.kind.replace("_", " ")),
            message=f.message,
            claim_id=claim.id,
            anchor=anchor,
            rank=_finding_rank(f.kind, f.severity),
            questions_verdict=questions_verdict(f.kind, f.severity),
        )
        for f in claim.findings)


def questions_verdict(kind: str, severity: Any) -> bool:
    """Return whether a finding questions its claim's verdict rather than qualifying it."""
    if severity in ("high", "low"):
        return severity == "high"
    return kind in _FLIPS_VERDICT


def _finding_rank(kind: str, severity: Any) -> int:
    """Return a finding's place in the summary: those that question a verdict first, by kind."""
    rank = _FINDING_RANK.get(kind, len(_FINDING_RANK))
    return rank + (0 if questions_verdict(kind, severity) else len(_FINDING_RANK) + 1)


def svg_data_uri(svg: str) -> str:
    """Return SVG text as a `data:` URI for an `<img>`: shown, but never run as a document."""
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def _figure_vm(figure: RenderedFigure, claim_id: str, anchor: str) -> FigureVM:
    """Return the view-model of a rendered figure: its SVG as an image URI, or its error."""
    src = svg_data_uri(figure.svg) if figure.svg is not None and figure.error is None else None
    error = None if src is not None else (figure.error or "no figure was drawn")
    if figure.index is None:  # the band plot: its title is the image's alternative text
        return FigureVM(figure.kind, "", "", src, error, claim_id, anchor,
                        alt=figure.title if src is not None else "")
    return FigureVM(figure.kind, figure.title, figure.caption, src, error, claim_id, anchor,
                    alt=figure.title)


def _claim_figures(drawn: Sequence[RenderedFigure], claim_id: str, anchor: str
                   ) -> tuple[FigureVM | None, tuple[FigureVM, ...]]:
    """Return a claim's band plot (or None) and its requested figures, in their order."""
    plot = next((_figure_vm(f, claim_id, anchor) for f in drawn if f.index is None), None)
    requested = sorted((f for f in drawn if f.index is not None), key=lambda f: f.index or 0)
    return plot, tuple(_figure_vm(f, claim_id, anchor) for f in requested)


def _count(value: Any) -> int:
    """Return a count from the results (0 when absent or not a count)."""
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else 0


def _summary(results: Results, claims: Sequence[ClaimVM], damaged: int = 0,
             compared: str = "") -> SummaryVM:
    given = results.summary
    recorded = bool(given.counts)  # results without a summary: counted from the claims
    computed: dict[str, int] = {}
    for c in claims:
        computed[c.row.badge.verdict] = computed.get(c.row.badge.verdict, 0) + 1
    counts = dict(given.counts) if recorded else computed
    verdicts = list(VERDICTS) + [v for v in counts if v not in VERDICTS]
    findings = [f for c in claims for f in c.findings]
    kinds: dict[str, int] = dict(given.findings)
    if not kinds:
        for f in findings:
            kinds[f.kind] = kinds.get(f.kind, 0) + 1
    finding_counts = tuple(sorted(
        (FindingCountVM(k, FINDING_LABELS.get(k, k.replace("_", " ")), int(n))
         for k, n in kinds.items() if n),
        key=lambda fc: (_FINDING_RANK.get(fc.kind, len(_FINDING_RANK)), fc.kind),
    ))
    # Stable sort: within a kind, findings keep the claims' order.
    ranked = tuple(sorted(findings, key=lambda f: f.rank))
    cache = results.cache
    return SummaryVM(
        total=len(claims),
        counts=tuple(VerdictCountVM(v, _VERDICT_CSS.get(v, "err"), _VERDICT_ICON.get(v, "⚪"),
                                    int(counts.get(v, 0))) for v in verdicts),
        as_expected=given.as_expected if recorded else sum(c.row.as_expected for c in claims),
        unexpected=given.unexpected if recorded else sum(not c.row.as_expected for c in claims),
        finding_counts=finding_counts,
        # Only a finding that questions a verdict "matters most"; none is shown as none.
        top_findings=tuple(f for f in ranked if f.questions_verdict)[:TOP_FINDINGS],
        all_findings=ranked,
        unexpected_rows=tuple(c.row for c in claims if not c.row.as_expected),
        cache=f"{fmt_num(cache.hits)} runs from cache · {fmt_num(cache.misses)} computed"
              + (f" · {damaged_text(damaged)}" if damaged else ""),
        damaged=damaged,
        compared=compared,
    )


def build_report(results: Results, runs: RunsTable | None, *,
                 figures: Mapping[str, Sequence[RenderedFigure]] | None = None) -> ReportVM:
    """Build the report's view-models from the typed results, the runs table and figures.

    `figures` is the figure stage's claim id -> rendered figures (`audit.figures.draw`);
    a claim it does not name has none. Nothing is drawn here.
    """
    anchors = _Anchors()
    claims: list[ClaimVM] = []
    index = _RunsIndex(None if runs is None else as_table(runs))
    changes = _changes(results) if results.compared_to is not None else None
    for claim in results.claims:
        anchor = anchors(claim.id)
        row = _row(claim, anchor, changes)
        runs_table, missing = _runs_table(claim, index)
        plot, claim_figures = _claim_figures((figures or {}).get(claim.id) or (), claim.id,
                                             anchor)
        claims.append(ClaimVM(
            row=row,
            kind=str(claim.kind or ""),
            file=str(claim.file or ""),
            yaml=str(claim.yaml or ""),
            tags=tuple(str(t) for t in claim.tags),
            metric=str(claim.metric or ""),
            expected_verdict=str(claim.expected_verdict or ""),
            expected_reason=str(claim.expected_reason or ""),
            error=str(claim.error or ""),
            tolerance_reason=str(claim.tolerance.reason or "") if claim.tolerance else "",
            evidence=_evidence(claim),
            items=_items_table(claim),
            plot=plot,
            findings=_findings(claim, anchor),
            runs=runs_table,
            run_ids=tuple(str(r) for r in claim.runs),
            missing_runs=missing,
            figures=claim_figures,
            seconds=index.computed_seconds(claim.runs),
        ))
    # Damaged entries met while verifying and drawing the figures (all counted there).
    damaged = _count(results.cache.damaged)
    choices = tuple(
        ChoiceVM(name=ch.name, value=_plain_value(ch.value), reason=str(ch.reason or ""),
                 alternatives=_plain_value(list(ch.alternatives)), domain=str(ch.domain or ""),
                 set_by=_set_by_text(ch.set_by))
        for ch in results.choices
    )
    return ReportVM(
        header=_header(results, damaged),
        summary=_summary(results, claims, damaged, _compared_text(results)),
        claims=tuple(claims),
        choices=choices,
        figures=tuple(f for c in claims for f in c.figures),
    )
