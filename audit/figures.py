"""The figure stage: a claim's resolved plan and its runs -> figure functions -> finished SVG.

It runs after the claims are evaluated and before the report (`engine.verify(...,
figures=True)`), and hands the report `RenderedFigure`s, so the report renders data only
and never imports matplotlib or a domain. For every claim it draws the band plot
(`charts.band_figure`) and each figure its `figures:` list asks for. A figure function
receives one `FigureInput`: the claim's conditions as resolved by the plan (parameters
merged with the solver's defaults, instance objects loaded by their domain), each
condition's runs found by their run keys (never by comparing parameters), the figure's
options and what the evaluation found. It returns a matplotlib Figure (or SVG text, or
None for nothing to draw); a figure that cannot be drawn raises `ValueError` (a
`FigureError` is one), which the report shows in its place.

Rendered figures are cached (`FigureCache`) under `figure_key`: the figure's kind,
options, the identity of its input (the claim's outcome, its conditions, each run's key
and stored outcome checksum) and the fingerprint of the code that draws it, so an
unchanged figure is served without importing matplotlib.
"""

from __future__ import annotations

import fnmatch
import functools
import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from audit.drawing import FigureError, finite
from audit.messages import described
from audit.results import ClaimResult, RunRecord, as_json

__all__ = [
    "FIGURE_CACHE_FORMAT",
    "STAGE_OPTIONS",
    "FigureCache",
    "FigureCondition",
    "FigureError",
    "FigureInput",
    "FigureInstance",
    "FigureResult",
    "FigureRun",
    "RenderedFigure",
    "builtin_figures",
    "draw",
    "figure_key",
    "lookup",
    "render",
]

FIGURE_CACHE_FORMAT = 2
# Options the stage reads itself and never hands to a figure function: the page prints
# the title and caption, and `scope`/`claims` choose the conditions the input holds.
STAGE_OPTIONS = frozenset({"caption", "claims", "scope", "title"})

_EMPTY: Mapping[str, Any] = MappingProxyType({})


# --------------------------------------------------------------------------- figure input


@dataclass(frozen=True)
class FigureRun:
    """One run of a condition on one instance: its seed index and what it produced."""

    key: str  # the run key (its cache address; `run_id` is its first 16 characters)
    seed: int | None  # the seed index 0..n-1 (None: a deterministic solver's one run)
    error: str | None  # why the run failed; None for a successful run
    seconds: float  # the run's wall time
    metrics: Mapping[str, Any] = field(default_factory=lambda: _EMPTY)  # scalars by name
    # Non-scalar outputs (a route, a curve) as JSON text, parsed only when drawn.
    outputs: Mapping[str, str] = field(default_factory=lambda: _EMPTY)

    @property
    def run_id(self) -> str:
        """Return the short run id the runs table shows."""
        return self.key[:16]

    def value(self, name: str) -> float | None:
        """Return a scalar metric as a finite float (`seconds`: the wall time), else None."""
        if name in self.metrics:
            return finite(self.metrics[name])
        return self.seconds if name == "seconds" else None

    def output(self, name: str) -> Any:
        """Return a non-scalar output parsed from its JSON text, or None if absent."""
        text = self.outputs.get(name)
        return None if text is None else json.loads(text)


@dataclass(frozen=True)
class FigureInstance:
    """One instance of a condition: its spec, label, content digest, object and runs."""

    spec: Any  # as the claim file gives it (the grid world's `1`, `{ascii: ...}`)
    label: str  # the domain's `map_label` of the spec
    digest: str  # the domain's `map_digest` of the object
    instance: Any  # the object the domain's `load_map` built (what the solver ran on)
    runs: tuple[FigureRun, ...]  # one per seed, in seed order


@dataclass(frozen=True)
class FigureCondition:
    """A condition of a claim as the plan resolved it, with its runs per instance."""

    claim_id: str  # the claim declaring it (another claim's, with the `claims` option)
    name: str  # its name in the claim ("pi"; "pi (gamma=0.9)" for a sensitivity setting)
    label: str  # the claim's `label`, else the name
    solver: str
    deterministic: bool
    params: Mapping[str, Any]  # every parameter: the solver's defaults, then the claim's
    instances: tuple[FigureInstance, ...]
    declared: bool = True  # a condition of the claim file (False: a block's own setting)

    def runs(self) -> tuple[FigureRun, ...]:
        """Return every run of the condition, instance by instance, in seed order."""
        return tuple(r for inst in self.instances for r in inst.runs)


@dataclass(frozen=True)
class FigureResult:
    """What the claim's evaluation found, as far as figures draw it."""

    kind: str  # the claim's kind: value, comparison, significance, ...
    verdict: str | None
    metric: str | None
    unit: str | None
    observed: float | None
    published: Any  # a number, [lo, hi] or None
    band: tuple[float | None, float | None] | None  # None for an open end
    ci: tuple[float | None, float | None] | None  # an open end (one-sided): None
    items: tuple[Mapping[str, Any], ...]  # per-item values: label, condition, value, ...
    evidence: Mapping[str, Any]


@dataclass(frozen=True)
class FigureInput:
    """Everything a figure function draws from: `fn(figure: FigureInput) -> Figure`."""

    claim_id: str
    kind: str  # the figure kind asked for
    options: Mapping[str, Any]  # the claim's options for it, without STAGE_OPTIONS
    conditions: tuple[FigureCondition, ...]  # the claim's, in its file's order
    result: FigureResult

    def condition(self, name: str) -> FigureCondition:
        """Return the claim's condition `name` (KeyError naming the known ones if absent)."""
        for cond in self.conditions:
            if cond.name == name and cond.claim_id == self.claim_id:
                return cond
        known = [c.name for c in self.conditions if c.claim_id == self.claim_id]
        raise KeyError(f"'condition' must be one of {known} (got {name!r})")


@dataclass(frozen=True)
class RenderedFigure:
    """A finished figure for the report: SVG text, or why it could not be drawn."""

    kind: str
    title: str  # the page's title of the figure (the band plot: its alternative text)
    svg: str | None  # an `<svg>` element; untrusted (it may come from the cache folder)
    error: str | None = None
    caption: str = ""
    index: int | None = None  # position in the claim's `figures:`; None: the band plot


# --------------------------------------------------------------------------- from the plan


def _result(claim: ClaimResult) -> FigureResult:
    """Return what figures read of a claim result (the stage's one read of the result).

    Items and evidence reach a figure function as read-only mappings of their JSON form
    (the fields set: a figure option names an item field or an evidence field by key).
    """
    band = claim.band if claim.band != (None, None) else None
    ci = _drawn_ci(claim.evidence.ci, claim.evidence.ci_method)
    # Variants (matched baselines, --sensitivity alternatives) are the checks' business,
    # not figure input: kept out, a sweep leaves every figure's input and key unchanged.
    evidence = {k: v for k, v in claim.evidence.to_json().items() if k not in _NOT_DRAWN}
    return FigureResult(
        kind=claim.kind, verdict=claim.verdict, metric=claim.metric, unit=claim.unit,
        observed=claim.observed, published=as_json(claim.published), band=band,
        ci=ci,
        items=tuple(MappingProxyType({**{k: v for k, v in i.to_json().items() if k != "extra"},
                                      **i.extra}) for i in claim.items),
        evidence=MappingProxyType({**evidence, **claim.evidence.extra}))


# Evidence fields a figure never receives: `extra` is merged in flat, the variants are not
# figure input (their results change with --sensitivity while the claim's own do not).
_NOT_DRAWN = frozenset({"extra", "matched_baseline", "sensitivity"})


def _band_result(result: FigureResult) -> FigureResult:
    """Return what the band plot reads of a claim's result: no verdict, no evidence.

    Its cache key names exactly this, so a change elsewhere in the result (the family's
    adjusted p, a finding) leaves the band plot served from the cache.
    """
    parts = result.evidence.get("parts") if result.kind == "all" else None
    # An all-of claim's parts read different metrics against different bands: each gets a
    # panel of its own, so its data (and nothing else of the evidence) is the plot's input.
    evidence = MappingProxyType({"parts": [_part_drawn(p) for p in parts]}) if parts else _EMPTY
    return FigureResult(kind=result.kind, verdict=None, metric=result.metric,
                        unit=result.unit, observed=result.observed,
                        published=result.published, band=result.band, ci=result.ci,
                        items=result.items, evidence=evidence)


def _drawn_ci(ci: Any, method: str | None) -> tuple[float | None, float | None] | None:
    """Return the interval a plot draws: both ends, or a one-sided one's with its open end None.

    The open end (no bound from the runs) is drawn to the axis' edge; a two-sided interval
    with an end missing is not drawn.
    """
    if ci is None or (ci[0] is None and ci[1] is None):
        return None
    if None in ci and not (method or "").startswith("one-sided"):
        return None
    return tuple(None if e is None else float(e) for e in ci)


def _part_drawn(part: Mapping[str, Any]) -> dict[str, Any]:
    """Return what an all-of claim's band panel draws of one part (its JSON form)."""
    ev = part.get("evidence") or {}
    ci = _drawn_ci(ev.get("ci"), ev.get("ci_method"))
    return {"label": part.get("label"), "kind": part.get("kind"),
            "metric": part.get("metric"), "observed": part.get("observed"),
            "published": part.get("published"), "band": part.get("band"),
            "ci": None if ci is None else list(ci),
            "error": part.get("verdict") == "error",
            "items": [{"label": i.get("label"), "condition": i.get("condition"),
                       "value": i.get("value")} for i in part.get("items") or ()]}


def _run(key: str, seed: int | None, outcome: RunRecord | None) -> FigureRun:
    """Return a run of the plan from its record in `execute`'s results."""
    if outcome is None:
        return FigureRun(key, seed, "not run", 0.0)
    metrics = outcome.metrics or {}
    # Non-scalars are JSON text (`results.EncodedJSON`); a scalar is never a string.
    return FigureRun(key, seed, outcome.error, float(outcome.seconds or 0.0),
                     MappingProxyType({k: v for k, v in metrics.items()
                                       if not isinstance(v, str)}),
                     MappingProxyType({k: str(v) for k, v in metrics.items()
                                       if isinstance(v, str)}))


class _Inputs:
    """Build the figure inputs of the claims of one plan, each condition once."""

    def __init__(self, plan: Any, runs: Mapping[str, RunRecord]) -> None:
        self.plan = plan
        self.runs = runs
        self._conditions: dict[str, tuple[FigureCondition, ...]] = {}
        self._identities: dict[str, list[Any] | None] = {}

    def _resolved(self, cp: Any) -> list[tuple[Any, bool]]:
        """Return (resolved condition, declared) of a claim: its file's, then its blocks'."""
        out = [(rc, True) for rc in cp.conditions.values()]
        seen = set(cp.conditions)
        for per_block in cp.samples:
            for rc in per_block.values():
                if rc.name not in seen:  # a sensitivity block's two settings
                    seen.add(rc.name)
                    out.append((rc, False))
        return out

    def conditions(self, cp: Any) -> tuple[FigureCondition, ...]:
        """Return a claim's conditions with their instance objects and runs."""
        cid = cp.claim.id
        if cid not in self._conditions:
            spec_conditions = cp.claim.spec.conditions
            out = []
            for rc, declared in self._resolved(cp):
                source = spec_conditions.get(rc.source or rc.name)
                label = (source.label if declared and source is not None else None) or rc.name
                instances = tuple(
                    FigureInstance(spec, inst_label, digest, self.plan.maps.get(digest),
                                   tuple(_run(k, s, self.runs.get(k))
                                         for k, s in zip(keys, rc.seeds, strict=True)))
                    for spec, inst_label, digest, keys in zip(rc.maps, rc.labels, rc.digests,
                                                              rc.keys, strict=True))
                out.append(FigureCondition(cid, rc.name, str(label), rc.solver,
                                           bool(rc.info.deterministic),
                                           MappingProxyType(dict(rc.params)), instances,
                                           declared))
            self._conditions[cid] = tuple(out)
        return self._conditions[cid]

    def identity(self, cp: Any) -> list[Any] | None:
        """Return what a claim's conditions are, as the cache key names them (None: unknown).

        Each run is named by its key and the checksum of its stored outcome (or its error),
        so the key changes exactly when a drawn number can; a run whose outcome was not
        stored (`--no-cache`) leaves the figure without a key: drawn, never served.
        """
        cid = cp.claim.id
        if cid not in self._identities:
            self._identities[cid] = self._identity(cp)
        return self._identities[cid]

    def _identity(self, cp: Any) -> list[Any] | None:
        """Return `identity(cp)`, worked out."""
        out = []
        for rc, declared in self._resolved(cp):
            runs = []
            for k in rc.all_keys():
                outcome = self.runs.get(k)
                checksum = outcome.checksum if outcome is not None else None
                error = outcome.error if outcome is not None else None
                if checksum is None and error is None:
                    return None
                runs.append([k, checksum, error])
            out.append({"name": rc.name, "declared": declared, "solver": rc.solver,
                        "params": rc.params, "labels": rc.labels, "digests": rc.digests,
                        "seeds": rc.seeds, "runs": runs})
        return out

    def claims_for(self, cp: Any, options: Mapping[str, Any]) -> list[Any]:
        """Return the claim plans whose conditions a figure draws (`scope`, `claims`)."""
        scope = options.get("scope", "claim")
        if scope not in ("claim", "all"):
            raise FigureError(f"'scope' must be 'claim' or 'all' (got {scope!r})")
        patterns = options.get("claims")
        if patterns is None:
            return list(self.plan.claims) if scope == "all" else [cp]
        # `claims: "re-t7-*"` draws the conditions of every claim whose id matches.
        patterns = [patterns] if isinstance(patterns, str) else list(patterns)
        chosen = [c for c in self.plan.claims
                  if any(fnmatch.fnmatchcase(c.claim.id, str(p)) for p in patterns)]
        if not chosen:
            raise FigureError(f"'claims' must match the id of a claim being verified "
                              f"(got {options.get('claims')!r})")
        return chosen


def _options(options: Mapping[str, Any]) -> dict[str, Any]:
    """Return the options a figure function receives (the stage keeps its own)."""
    return {k: v for k, v in options.items() if k not in STAGE_OPTIONS}


# --------------------------------------------------------------------------- drawing


def builtin_figures() -> dict[str, Callable[..., Any]]:
    """Return the core's generic figure kinds (`audit.charts`) by name."""
    from audit.charts import CHARTS

    return dict(CHARTS)


def lookup(kind: str) -> Callable[..., Any]:
    """Return the figure function for kind: a generic one, else a registered plugin's.

    The registry is read directly: the plan the figures are drawn for has loaded the
    plugins (planning looks up every solver).
    """
    builtin = builtin_figures()
    if kind in builtin:
        return builtin[kind]
    from audit.registry import get_figure

    try:
        return get_figure(kind)
    except KeyError as exc:
        # The registry's KeyError carries a full sentence (known names, suggestion); keep it.
        message = exc.args[0] if exc.args else f"unknown figure kind {kind!r}"
        raise FigureError(str(message)) from None


def _checked_svg(text: str) -> str:
    """Return SVG text a figure function returned, or raise FigureError if it is not SVG."""
    svg = text.strip()
    if not (svg.startswith("<svg") and svg.endswith("</svg>")):
        raise FigureError(f"a figure function must return a matplotlib Figure, an <svg> "
                          f"element or None (got {svg[:40]!r})")
    return svg


def render(figure: FigureInput, *, label: str = "", fn: Callable[..., Any] | None = None
           ) -> str | None:
    """Draw one figure and return it as an `<svg>` element; None if it has nothing to draw.

    `fn` defaults to the function of `figure.kind`. The house style (`drawing.STYLE`) is
    in force while it draws; its ValueErrors (FigureErrors) propagate with their message.
    """
    from audit.drawing import STYLE, close, matplotlib, quiet, to_svg

    fn = fn if fn is not None else lookup(figure.kind)
    with matplotlib().rc_context(STYLE), quiet():
        fig = fn(figure)
    if fig is None or isinstance(fig, str):
        return None if fig is None else _checked_svg(fig)
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        # An int read "AttributeError: 'int' object has no attribute 'savefig'" (found from
        # outside): say what the function must return.
        raise FigureError(f"a figure function must return a matplotlib Figure, an <svg> "
                          f"element or None (got {type(fig).__name__})")
    try:
        return to_svg(fig, label=label or figure.kind)
    finally:
        close(fig)


@functools.cache
def _matplotlib_version() -> str | None:
    """Return matplotlib's installed version without importing it."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("matplotlib")
    except PackageNotFoundError:
        return None


def _module_of(fn: Any) -> str:
    """Return the name of the module defining a figure function (through partials)."""
    while isinstance(fn, functools.partial):
        fn = fn.func
    return str(getattr(fn, "__module__", None) or __name__)


def figure_key(kind: str, options: Mapping[str, Any], data: Any, fn: Any = None) -> str:
    """Return the content address of a rendered figure.

    It names the figure kind, its options, the identity of the data it draws (`data`), the
    code that draws it (`cache.code_fingerprint` of this module and of the figure
    function's module: their source and that of the modules of their package they import,
    such as a domain's controller), matplotlib's and audit's versions: the SVG is a pure
    function of these.
    """
    from audit import __version__
    from audit.cache import code_fingerprint, digest

    module = _module_of(fn) if fn is not None else __name__
    return digest({"kind": "figure", "format": FIGURE_CACHE_FORMAT, "figure": kind,
                   "options": dict(options), "data": data, "audit_version": __version__,
                   "matplotlib": _matplotlib_version(),
                   "code": code_fingerprint(*sorted({__name__, module}))})


def _check_entry(payload: dict[str, Any]) -> None:
    """Raise ValueError unless a cached payload is a figure: `{"svg": ...}` or `{"error": ...}`.

    The SVG is still untrusted (the page embeds it as an image, never as markup); this only
    refuses what could not be a figure at all.
    """
    if set(payload) == {"error"} and isinstance(payload["error"], str):
        return
    if set(payload) != {"svg"}:
        raise ValueError(f"a figure entry must hold 'svg' or 'error' (got {sorted(payload)})")
    svg = payload["svg"]
    if svg is not None and not (isinstance(svg, str) and svg.startswith("<svg")
                                and svg.rstrip().endswith("</svg>")):
        raise ValueError(f"'svg' must be an SVG element or null (got {svg!r:.40})")


def _failure_text(exc: BaseException) -> str:
    """Return why a figure failed, as the report shows it."""
    return str(exc) if isinstance(exc, FigureError) else described(exc)


class FigureCache:
    """Rendered SVG kept in a cache folder, so an unchanged figure never imports matplotlib.

    `store` is an `audit.cache.Cache` (or anything with its `get`/`put`, or None: draw
    every figure). A figure that cannot be drawn from its data is cached too, as its error.
    """

    def __init__(self, store: Any = None) -> None:
        self.store = store
        self.hits = 0
        self.misses = 0

    def _usable(self, key: str | None) -> bool:
        return key is not None and self.store is not None and getattr(
            self.store, "enabled", True)

    def peek(self, key: str | None) -> tuple[str | None, str | None] | None:
        """Return (svg, error) of the figure under `key` if it is cached, else None."""
        if self._usable(key):
            hit = self.store.get(key, _check_entry)
            if hit is not None:
                self.hits += 1
                return (None, hit["error"]) if "error" in hit else (hit["svg"], None)
        self.misses += 1
        return None

    def keep(self, key: str | None, drawn: _Drawn) -> tuple[str | None, str | None]:
        """Store a figure drawn on a miss (its error too, where it would fail again)."""
        if self._usable(key) and drawn.lasting:
            self.store.put(key, {"error": drawn.error} if drawn.error is not None
                           else {"svg": drawn.svg})
        return drawn.svg, drawn.error

    def get(self, key: str | None, draw: Callable[[], str | None]
            ) -> tuple[str | None, str | None]:
        """Return (svg, error) of the figure under `key`, drawing and storing it on a miss."""
        hit = self.peek(key)
        return hit if hit is not None else self.keep(key, _attempt(draw))


@dataclass(frozen=True)
class _Drawn:
    """A figure drawn on a miss: its SVG, or its error and whether it would fail again."""

    svg: str | None
    error: str | None = None
    lasting: bool = True  # False: a MemoryError or OSError, which may not happen again


def _attempt(draw: Callable[[], str | None]) -> _Drawn:
    """Return what `draw()` gives: the figure, or its failure as the report shows it."""
    try:
        return _Drawn(draw())
    except (MemoryError, OSError) as exc:  # may not happen again: shown, not cached
        return _Drawn(None, _failure_text(exc), lasting=False)
    except Exception as exc:  # the figure's failure is shown in its place
        return _Drawn(None, _failure_text(exc))


@dataclass(frozen=True)
class _Job:
    """A figure to draw on a miss: its input, drawn by `fn`; `needed`: None is a failure."""

    figure: FigureInput
    label: str
    fn: Callable[..., Any]
    needed: bool = False

    def __call__(self) -> str | None:
        svg = render(self.figure, label=self.label, fn=self.fn)
        if svg is None and self.needed:
            raise FigureError(f"figure {self.figure.kind!r} returned no figure")
        return svg


def _band(cp: Any, result: FigureResult) -> tuple[str, str, Callable[[], _Job]]:
    """Return the claim's band plot (drawn for every claim): its title, key and job."""
    from audit.charts import band_figure

    cid = cp.claim.id
    title = f"per-item values of {cid} against the band"
    result = _band_result(result)
    figure = FigureInput(cid, "band", _EMPTY, (), result)
    # The band plot reads the claim's outcome only, never its runs: its input is its key.
    key = figure_key("band", {}, {"claim": cid, "result": _jsonable(result)}, band_figure)
    return title, key, lambda: _Job(figure, title, band_figure)


def _jsonable(result: FigureResult) -> dict[str, Any]:
    """Return a FigureResult as plain data for its cache key."""
    return {"kind": result.kind, "verdict": result.verdict, "metric": result.metric,
            "unit": result.unit, "observed": result.observed, "published": result.published,
            "band": result.band, "ci": result.ci, "items": [dict(i) for i in result.items],
            "evidence": dict(result.evidence)}


def _requested(inputs: _Inputs, cp: Any, result: FigureResult, index: int, kind: str,
               options: Mapping[str, Any]) -> RenderedFigure | _Slot:
    """Return one figure the claim's `figures:` asks for: its slot (key and job), or its error.

    The job is made only on a cache miss: its input holds every run it draws.
    """
    cid = cp.claim.id
    title = str(options.get("title") or f"{kind} — {cid}")
    caption = str(options.get("caption") or "")
    try:
        fn = lookup(kind)
        sources = inputs.claims_for(cp, options)
    except FigureError as exc:
        return RenderedFigure(kind, title, None, str(exc), caption, index)
    identities = [inputs.identity(c) for c in sources]
    key = None
    if all(i is not None for i in identities):
        key = figure_key(kind, options, {"claim": cid, "result": _jsonable(result),
                                         "conditions": identities}, fn)

    def job() -> _Job:
        conditions = tuple(c for src in sources for c in inputs.conditions(src))
        figure = FigureInput(cid, kind, MappingProxyType(_options(options)), conditions,
                             result)
        return _Job(figure, str(options.get("title") or kind), fn, needed=True)

    return _Slot(key, job, kind, title, caption, index)


# Below this many figures to draw, worker processes cost more than they save (each imports
# matplotlib once, about 0.5 s).
PARALLEL_FIGURES = 8


def _draw_all(jobs: Sequence[_Job], workers: int) -> list[_Drawn]:
    """Draw the figures the cache did not hold: on `workers` local processes, or here.

    A figure's SVG is a pure function of its input, so where it is drawn changes nothing
    but the wall time: a cold audit drew its 57 figures one after another in the parent
    after the runs, with every worker idle (about 20 % of its wall time).
    """
    if workers < 2 or len(jobs) < PARALLEL_FIGURES:
        return [_attempt(job) for job in jobs]
    from joblib import Parallel, delayed

    return list(Parallel(n_jobs=min(workers, len(jobs)), backend="loky")(
        delayed(_attempt)(job) for job in jobs))


@dataclass(frozen=True)
class _Slot:
    """One figure of a claim still to be looked up in the cache, or drawn."""

    key: str | None
    job: Callable[[], _Job]  # made on a miss only
    kind: str
    title: str
    caption: str = ""
    index: int | None = None  # position in the claim's `figures:`; None: the band plot

    def finish(self, svg: str | None, error: str | None) -> RenderedFigure | None:
        """Return the rendered figure (None: a band plot with nothing to draw)."""
        if self.index is None and svg is None and error is None:
            return None
        return RenderedFigure(self.kind, self.title, svg, error, self.caption, self.index)


def draw(plan: Any, runs: Mapping[str, RunRecord],
         claim_results: Sequence[ClaimResult], *, cache: Any = None, workers: int = 1
         ) -> dict[str, tuple[RenderedFigure, ...]]:
    """Draw every claim's band plot and requested figures; return claim id -> figures.

    `plan` is the engine's `Plan` (its claim plans in the order of `claim_results`, and its
    instance objects by digest), `runs` what `execution.execute` returned (run key ->
    outcome) and `cache` an `audit.cache.Cache` for the rendered SVG (None: draw all).
    The figures the cache does not hold are drawn on `workers` local processes. A figure
    that fails is a `RenderedFigure` with its error; the others go on.
    """
    store = cache if isinstance(cache, FigureCache) else FigureCache(cache)
    inputs = _Inputs(plan, runs)
    wanted: list[tuple[str, list[_Slot | RenderedFigure]]] = []
    for cp, claim in zip(plan.claims, claim_results, strict=True):
        result = _result(claim)
        title, key, job = _band(cp, result)
        figures_: list[_Slot | RenderedFigure] = [_Slot(key, job, "band", title)]
        figures_ += [_requested(inputs, cp, result, i, kind, options)
                     for i, (kind, options) in enumerate(_figure_requests(cp))]
        wanted.append((cp.claim.id, figures_))
    slots = [f for _, figs in wanted for f in figs if isinstance(f, _Slot)]
    hits = [store.peek(slot.key) for slot in slots]
    misses = [slot for slot, hit in zip(slots, hits, strict=True) if hit is None]
    drawn = dict(zip(map(id, misses), _draw_all([m.job() for m in misses], workers),
                     strict=True))
    done = {id(slot): hit if hit is not None else store.keep(slot.key, drawn[id(slot)])
            for slot, hit in zip(slots, hits, strict=True)}
    out: dict[str, tuple[RenderedFigure, ...]] = {}
    for cid, figures_ in wanted:
        finished = [f if isinstance(f, RenderedFigure) else f.finish(*done[id(f)])
                    for f in figures_]
        out[cid] = tuple(f for f in finished if f is not None)
    return out


def _figure_requests(cp: Any) -> Iterable[tuple[str, Mapping[str, Any]]]:
    """Return (kind, options) of each figure a claim's file asks for."""
    return [(str(f.kind), dict(f.options or {})) for f in cp.claim.spec.figures]
