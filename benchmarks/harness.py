"""The benchmark registry and timing loop: medians over repeats, product vs reference.

Each case is registered with ``@case(...)``: a ``setup(quick)`` returning a context, a
``product(ctx)``, optionally a ``reference(ctx)`` doing the same work (and a ``check`` that
asserts both give the same results), and ``work(output)``, the units of work one call
does (environment steps, sweeps, ...). Ratios are measured in the same process, one after
the other, so both sides see the same machine load. Other modules add cases by listing
themselves in ``CASE_MODULES`` (missing modules are skipped).

A case may also report ``figures(output)``, named numbers other than time (peak memory,
cache hits; the maximum over the timed calls is kept), skip the warm-up call
(``warmup=False``, for cases that start a fresh process each call anyway) and be marked
``slow`` (``--quick`` skips it).
"""

from __future__ import annotations

import importlib
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = ["CASES", "CASE_MODULES", "Case", "Measurement", "case", "measure", "run_cases", "skip",
           "table"]

FORMAT_VERSION = 1
# Modules that register further cases (DQN, full verify cold/warm, ...) when importable.
CASE_MODULES: list[str] = ["benchmarks.cases", "benchmarks.cases_dqn", "benchmarks.cases_verify"]


@dataclass(frozen=True)
class Case:
    """One benchmark: the product's call, an optional same-work reference, a target."""

    name: str
    description: str
    setup: Callable[[bool], Any]
    product: Callable[[Any], Any]
    reference: Callable[[Any], Any] | None = None
    check: Callable[[Any, Any], None] | None = None  # raises if the outputs differ
    work: Callable[[Any], float] | None = None  # units of work one product call does
    unit: str = ""
    target: str = ""  # human-readable, e.g. "ratio >= 30" or "<= 20 ms"
    met: Callable[[Measurement], bool | None] | None = None  # None: no verdict
    repeats: int = 7
    reference_repeats: int = 3
    figures: Callable[[Any], dict[str, float]] | None = None  # other named figures per call
    warmup: bool = True  # call the product once, untimed, before timing it
    slow: bool = False  # skipped by --quick


@dataclass
class Measurement:
    """Medians (seconds) of one case, the ratio and throughput derived from them."""

    name: str
    product_s: float
    reference_s: float | None = None
    ratio: float | None = None  # reference time / product time, same work
    work: float | None = None
    unit: str = ""
    throughput: float | None = None  # work / product second
    reference_throughput: float | None = None
    target: str = ""
    met: bool | None = None
    samples: dict[str, list[float]] = field(default_factory=dict)
    skipped: str | None = None
    figures: dict[str, float] = field(default_factory=dict)  # max over the timed calls


CASES: dict[str, Case] = {}


def case(**fields: Any) -> Callable[[Callable[[bool], Any]], Callable[[bool], Any]]:
    """Register the decorated ``setup(quick)`` function as a benchmark case."""

    def register(setup: Callable[[bool], Any]) -> Callable[[bool], Any]:
        name = fields.pop("name", setup.__name__)
        CASES[name] = Case(name=name, setup=setup, **fields)
        return setup

    return register


def _times(fn: Callable[[], Any], repeats: int) -> tuple[list[float], list[Any]]:
    """Return the wall times of ``repeats`` calls and their outputs."""
    times, outs = [], []
    for _ in range(repeats):
        started = time.perf_counter()
        outs.append(fn())
        times.append(time.perf_counter() - started)
    return times, outs


def measure(c: Case, quick: bool = False) -> Measurement:
    """Run one case: warm up, time the product and the reference, check, derive ratios."""
    if quick and c.slow:
        return Measurement(c.name, float("nan"), target=c.target, skipped="slow (--quick)")
    try:
        ctx = c.setup(quick)
    except _Skip as exc:
        return Measurement(c.name, float("nan"), target=c.target, skipped=str(exc))
    if c.warmup:
        c.product(ctx)  # warm-up: numba compilation or cache load, imports, memo fills
    repeats = max(1, c.repeats // 3) if quick else c.repeats
    product_times, outs = _times(lambda: c.product(ctx), repeats)
    out = outs[-1]
    m = Measurement(c.name, statistics.median(product_times), unit=c.unit, target=c.target)
    m.samples["product"] = product_times
    if c.figures is not None:
        per_call = [c.figures(o) for o in outs]
        m.figures = {k: max(f[k] for f in per_call) for k in per_call[0]}
    if c.reference is not None:
        ref_times, ref_outs = _times(lambda: c.reference(ctx),
                                     1 if quick else c.reference_repeats)
        if c.check is not None:
            c.check(out, ref_outs[-1])
        m.reference_s = statistics.median(ref_times)
        m.samples["reference"] = ref_times
        m.ratio = m.reference_s / m.product_s
    if c.work is not None:
        m.work = float(c.work(out))
        m.throughput = m.work / m.product_s
        if m.reference_s:
            m.reference_throughput = m.work / m.reference_s
    if c.met is not None:
        verdict = c.met(m)  # None: no verdict (e.g. a quick run on a subset)
        m.met = None if verdict is None else bool(verdict)
    return m


class _Skip(Exception):
    """Raised by a setup function when the case cannot run here (a missing module)."""


def skip(reason: str) -> None:
    """Skip the current case with ``reason``."""
    raise _Skip(reason)


def run_cases(names: list[str] | None = None, quick: bool = False) -> list[Measurement]:
    """Measure the named cases (all registered ones by default), in registration order."""
    for module in CASE_MODULES:
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
    chosen = names if names else list(CASES)
    unknown = [n for n in chosen if n not in CASES]
    if unknown:
        raise SystemExit(f"'--only' must name registered cases {sorted(CASES)} (got {unknown})")
    return [measure(CASES[n], quick) for n in chosen]


def _fmt_time(seconds: float | None) -> str:
    """Format seconds with a readable unit."""
    if seconds is None or seconds != seconds:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} µs"
    if seconds < 1:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds:.2f} s"


def _fmt_rate(rate: float | None, unit: str) -> str:
    """Format a throughput with an SI prefix."""
    if rate is None:
        return "-"
    for scale, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if rate >= scale:
            return f"{rate / scale:.2f} {prefix}{unit}/s"
    return f"{rate:.1f} {unit}/s"


def table(results: list[Measurement]) -> str:
    """Return the results as a fixed-width text table."""
    head = ("case", "product", "reference", "ratio", "product rate", "reference rate",
            "target", "met", "figures")
    rows = [head]
    for m in results:
        if m.skipped:
            rows.append((m.name, "skipped", m.skipped, "", "", "", m.target, "", ""))
            continue
        rows.append((
            m.name, _fmt_time(m.product_s), _fmt_time(m.reference_s),
            f"{m.ratio:.1f}x" if m.ratio else "-",
            _fmt_rate(m.throughput, m.unit), _fmt_rate(m.reference_throughput, m.unit),
            m.target, {True: "yes", False: "NO", None: ""}[m.met],
            ", ".join(f"{k} {v:g}" for k, v in m.figures.items()),
        ))
    widths = [max(len(str(r[i])) for r in rows) for i in range(len(head))]
    lines = ["  ".join(str(v).ljust(w) for v, w in zip(r, widths, strict=True)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


