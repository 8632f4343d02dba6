"""The typed store of solvers, domains, figures and checks that the core reads.

It holds declarations only and discovers nothing: `audit.plugins` (the plugin API) loads
plugins and registers what their hooks return here. A `package.module:function` reference
in a claim's `solver:` is resolved here, to a declared `SolverInfo` object only (dotted
module names only; nothing is called). The legacy entry-point group `audit.solvers` is read
by `audit.plugins` too.
"""

from __future__ import annotations

import importlib
import re
import threading
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from audit.errors import PluginError, UnknownNameError
from audit.messages import described, did_you_mean, show, suggestion
from audit.params import Metric, Param, params_from_defaults

__all__ = [
    "DECLARATION_ATTR",
    "LEGACY_ENTRY_POINT_GROUP",
    "CheckInfo",
    "Choice",
    "DomainInfo",
    "Fitted",
    "Metric",
    "Param",
    "SolverInfo",
    "checks",
    "domains",
    "figures",
    "get_domain",
    "get_figure",
    "get_solver",
    "is_plugin_reference",
    "load_plugin_module",
    "register_check",
    "register_domain",
    "register_figure",
    "register_solver",
    "solver",
    "solver_factory",
    "solvers",
    "unregister",
]

#: The earlier entry-point group, of bare solver providers (a SolverInfo or a factory).
LEGACY_ENTRY_POINT_GROUP = "audit.solvers"

# A plugin reference names importable code, never a file: `a.b.c:attr`.
_PLUGIN_RE = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*$")
_MODULE_RE = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
# `evil.py:run` is a dotted name too, but one that means a file: refuse it rather than
# import a module `evil` found next to the claim file.
_FILE_SUFFIXES = frozenset({"py", "pyc", "pyw", "pyd", "pyi", "so"})


def _names_a_file(module: str) -> bool:
    """Return whether a dotted module name is really a file name (`evil.py`)."""
    parts = module.split(".")
    return len(parts) > 1 and parts[-1].lower() in _FILE_SUFFIXES


def _no_capabilities(params: Mapping[str, Any]) -> dict[str, Any]:
    """Return no declared capabilities."""
    return {}


@dataclass(frozen=True)
class SolverInfo:
    """Describe one solver: its callable and the metadata the engine relies on.

    Declare parameters as `params` (a tuple of `Param`) and metrics as `metric_info` (a
    tuple of `Metric`); `defaults` and `metrics` are then derived from them. A solver that
    gives only `defaults` and `metrics` gets declarations derived from those (type from the
    default, no bounds, metrics continuous).
    """

    name: str
    fn: Callable[..., dict]
    domain: str
    deterministic: bool
    capabilities: Callable[[dict], dict] = _no_capabilities
    metrics: tuple[str, ...] = ()
    defaults: Mapping[str, Any] = field(default_factory=dict)
    batch: Callable[..., list[dict]] | None = None
    version: str = "1"
    description: str = ""
    params: tuple[Param, ...] = ()
    metric_info: tuple[Metric, ...] = ()
    #: Estimated seconds of one run with these parameters on one core: the engine starts
    #: the longest runs first and cuts them into small chunks. Scheduling only; it never
    #: changes a result. None: `DEFAULT_RUN_COST`.
    cost: Callable[[Mapping[str, Any]], float] | None = None
    #: Parameter -> rescore(metrics, params): for a parameter that only changes how a
    #: finished run is scored (its `Param.affects` names the metrics), the metrics it
    #: changes, worked out from the run's own metrics and outputs (non-scalars as JSON
    #: text) as if the run had those `params` and the same seed. `--sensitivity` then
    #: scores the claim's own runs under an alternative instead of running them again.
    rescore: Mapping[str, Callable[[Mapping[str, Any], Mapping[str, Any]],
                                   Mapping[str, Any]]] = field(default_factory=dict)
    #: check_params(params) -> [(name, expected, got)]: the rules across parameters its
    #: `Param`s cannot say (Q-learning's epsilon_min <= epsilon_start), judged on the
    #: defaults with a claim's parameters over them, each of which its declaration accepts.
    #: Claim validation reports each at the line of parameter `name`; None: no such rule.
    check_params: Callable[[Mapping[str, Any]], Iterable[tuple[str, str, str]]] | None = None

    def __post_init__(self) -> None:
        # One declaration, two views: derive whichever side the solver did not give.
        if self.params:
            object.__setattr__(self, "params", tuple(self.params))
            object.__setattr__(self, "defaults", {p.name: p.default for p in self.params})
        else:
            object.__setattr__(self, "params", params_from_defaults(self.defaults))
        object.__setattr__(self, "rescore", dict(self.rescore))
        for name in self.rescore:
            declared = self.param(name)
            if declared is None or declared.affects is None:
                raise ValueError(f"'rescore' must name parameters that declare the metrics "
                                 f"they affect (got {name!r})")
        if self.metric_info:
            object.__setattr__(self, "metric_info", tuple(self.metric_info))
            object.__setattr__(self, "metrics",
                               tuple(m.name for m in self.metric_info if m.scalar))
        else:
            object.__setattr__(self, "metrics", tuple(self.metrics))
            object.__setattr__(self, "metric_info", tuple(Metric(m) for m in self.metrics))

    def param(self, name: str) -> Param | None:
        """Return the declaration of parameter `name`, or None."""
        return next((p for p in self.params if p.name == name), None)

    def rules_broken(self, params: Mapping[str, Any]) -> list[tuple[str, str, str]]:
        """Return the (name, expected, got) of each rule across parameters `params` break.

        The rules are `check_params`'s, judged on the defaults with `params` over them (none
        without it). What the plugin's check raises propagates: each caller says in its
        own words that it is the plugin's defect.
        """
        if self.check_params is None:
            return []
        return [(str(k), str(e), str(g))
                for k, e, g in self.check_params({**dict(self.defaults), **params})]

    def metric(self, name: str) -> Metric | None:
        """Return the declaration of metric `name`, or None."""
        return next((m for m in self.metric_info if m.name == name), None)


@dataclass(frozen=True)
class Choice:
    """Describe one unstated choice a domain had to fix, and its reasonable alternatives.

    `name` is the solver parameter it sets. `solvers` names the solvers whose choice it
    is (empty: every solver of the domain with a parameter `name`): a value one solver's
    paper leaves open may be published for another solver that happens to have a
    parameter of the same name, and `--sensitivity` must not vary that one.
    """

    name: str
    value: Any
    reason: str
    alternatives: tuple[Any, ...] = ()
    solvers: tuple[str, ...] = ()

    def applies_to(self, solver: str) -> bool:
        """Return whether this is a choice of solver `solver` (given it has the parameter)."""
        return not self.solvers or solver in self.solvers

    def check(self, info: SolverInfo) -> str | None:
        """Return what is wrong with this choice as solver `info` declares it (None: nothing).

        The value must be the parameter's default, the one the runs use and the report
        states as in force; each alternative a value the parameter accepts, other than the
        value. A choice that is not `info`'s, or names no parameter of it, is not judged.
        """
        param = info.param(self.name)
        if param is None or not self.applies_to(info.name):
            return None
        if param.check(self.value) is not None or not _same(self.value, param.default):
            return (f"must have the value of {info.name}'s default {show(param.default)} "
                    f"(got {show(self.value)})")
        for alt in self.alternatives:
            problem = param.check(alt)
            if problem is not None:
                return (f"alternatives must each be {problem}, as {info.name} declares it "
                        f"(got {show(alt)})")
            if _same(alt, self.value):
                return f"alternatives must differ from its value (got {show(alt)})"
        return None


def _same(a: Any, b: Any) -> bool:
    """Return whether two parameter values are equal (a tuple the same as its list)."""
    return bool((list(a) if isinstance(a, tuple) else a)
                == (list(b) if isinstance(b, tuple) else b))


def _no_instance_problems(spec: Any) -> list[tuple[str, str]]:
    """Return no problems: without a check, loading the instance is the validation."""
    return []


@dataclass(frozen=True)
class Fitted:
    """Declare published numbers a domain's instances were built to match.

    A domain that reconstructs its instances from a paper (maps rebuilt from a figure)
    fits them to some of its numbers: `solver`, with `params` set as given (the others
    free), returns on `instances` (instance specs, as a claim writes them) the published
    `metric` by construction. A claim that reads only such numbers is flagged
    (`fitted_target`): its verdict follows from how the instances were built. `source` says
    where the fit is documented. `audit.plugins.fitted` checks it against its domain.
    """

    solver: str
    metric: str
    instances: tuple[Any, ...]
    params: Mapping[str, Any] = field(default_factory=dict)
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "instances", tuple(self.instances))
        object.__setattr__(self, "params", dict(self.params))


@dataclass(frozen=True)
class DomainInfo:
    """Describe a domain: how to load, hash and label the instances claims refer to.

    A claim's condition lists instances (`instances:`, or `maps:`): `load_map` turns one
    spec into the object a solver receives, `map_digest` hashes its content (cache keys
    use content, never the spec) and `map_label` names it in tables.
    `check_instance(spec)` returns an (expected, got) pair for each defect of an instance
    spec, found cheaply from the spec alone (a size bound, say); validation calls it before
    `load_map`, and never loads a spec that has one, so a huge instance is refused without
    being built. `default_seeds` is the seeds per instance of a stochastic condition that
    sets none (the domain's protocol; None: the core's neutral
    `audit.plugins.FALLBACK_SEEDS`); `packages` are the distributions its runs' numbers
    rest on: their versions are part of every run's cache key and recorded in the report.
    """

    name: str
    load_map: Callable[[Any], Any]
    map_digest: Callable[[Any], str]
    map_label: Callable[[Any], str]
    choices: Callable[[], list[Choice]] = list
    check_instance: Callable[[Any], list[tuple[str, str]]] = _no_instance_problems
    #: An instance spec every solver of the domain accepts (`audit new` writes it).
    example_instance: Any = None
    default_seeds: int | None = None
    packages: tuple[str, ...] = ()
    description: str = ""
    #: The published numbers the instances were fitted to (`Fitted`), if they were rebuilt.
    fitted: tuple[Fitted, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "fitted", tuple(self.fitted))
        if self.default_seeds is not None and (
                isinstance(self.default_seeds, bool) or not isinstance(self.default_seeds, int)
                or not 1 <= self.default_seeds <= 1000):
            raise ValueError(f"'default_seeds' must be an integer in [1, 1000] "
                             f"(got {self.default_seeds!r})")
        object.__setattr__(self, "packages", tuple(self.packages))


@dataclass(frozen=True)
class CheckInfo:
    """Describe a check: `fn(result, ctx) -> [Finding, ...]` reporting `kind`.

    `result` is a frozen `audit.results.ClaimResult`; the check returns
    `audit.results.Finding`s (or mappings of their fields) and never changes the result.
    `family=True` marks a check that reads the other claims' results (`ctx.results`); any
    other check must depend on its claim's result, plan and runs alone (its findings are
    cached with the claim's result).
    """

    kind: str
    fn: Callable[..., Any]
    family: bool = False


_lock = threading.RLock()
_solvers: dict[str, SolverInfo] = {}
_domains: dict[str, DomainInfo] = {}
_figures: dict[str, Callable[..., Any]] = {}
_checks: dict[str, CheckInfo] = {}


def register_solver(info: SolverInfo, *, replace: bool = False) -> SolverInfo:
    """Register a solver under `info.name`; refuse a different solver of the same name."""
    if not isinstance(info, SolverInfo):
        raise TypeError(f"'info' must be a SolverInfo (got {info!r})")
    if not info.name or ":" in info.name:
        raise ValueError(f"'name' must be a non-empty name without ':' (got {info.name!r})")
    with _lock:
        old = _solvers.get(info.name)
        if old is not None and old != info and not replace:
            raise ValueError(f"'name' must be unique among solvers (got {info.name!r} twice)")
        _solvers[info.name] = info
    return info


def register_domain(info: DomainInfo, *, replace: bool = True) -> DomainInfo:
    """Register a domain under `info.name`."""
    if not isinstance(info, DomainInfo):
        raise TypeError(f"'info' must be a DomainInfo (got {info!r})")
    with _lock:
        if info.name in _domains and not replace and _domains[info.name] != info:
            raise ValueError(f"'name' must be unique among domains (got {info.name!r} twice)")
        _domains[info.name] = info
    return info


def register_figure(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    """Register a figure function `fn(figure: FigureInput) -> Figure` under `name`."""
    if not callable(fn):
        raise TypeError(f"'fn' must be callable (got {fn!r})")
    with _lock:
        _figures[name] = fn
    return fn


def register_check(info: CheckInfo) -> CheckInfo:
    """Register a plugin's check under the finding kind it reports."""
    if not isinstance(info, CheckInfo):
        raise TypeError(f"'info' must be a CheckInfo (got {info!r})")
    if not callable(info.fn):
        raise TypeError(f"'fn' must be callable (got {info.fn!r})")
    with _lock:
        _checks[info.kind] = info
    return info


def unregister(name: str) -> None:
    """Remove a solver (tests use it to keep the registry clean)."""
    with _lock:
        _solvers.pop(name, None)


#: The attribute a declared solver function or solver factory carries (set by the decorators).
DECLARATION_ATTR = "__audit_solver__"


def solver(
    name: str | None = None, *, domain: str, deterministic: bool, **info: Any
) -> Callable[[Callable[..., dict]], Callable[..., dict]]:
    """Declare the decorated function a solver, so `module:function` may name it.

    The function itself is returned unchanged, carrying its `SolverInfo`; keyword arguments
    are the other `SolverInfo` fields (metrics, defaults or params, batch, version, ...).
    """

    def declare(fn: Callable[..., dict]) -> Callable[..., dict]:
        declared = SolverInfo(name or fn.__name__, fn, domain, deterministic, **info)
        setattr(fn, DECLARATION_ATTR, declared)
        return fn

    return declare


def solver_factory(fn: Callable[[], Any]) -> Callable[[], Any]:
    """Declare a zero-argument function returning SolverInfo objects (or None) a provider."""
    setattr(fn, DECLARATION_ATTR, solver_factory)
    return fn


def _stop_requested(exc: BaseException) -> bool:
    """Return whether an exception is a request to stop the process (Ctrl-C, SIGTERM)."""
    from audit.errors import Interrupted

    return isinstance(exc, KeyboardInterrupt | Interrupted)


def _call_factory(fn: Callable[[], Any], origin: str) -> Any:
    """Call a declared solver factory; report anything it raises, even SystemExit."""
    try:
        return fn()
    except BaseException as exc:
        if _stop_requested(exc):
            raise
        raise PluginError(
            f"'{origin}' must return SolverInfo objects (got {described(exc)})"
        ) from None


def _register_loaded(obj: Any, origin: str, *, provider: bool = False) -> list[SolverInfo]:
    """Register what a plugin attribute declares: a SolverInfo, a declared solver or factory.

    Nothing undeclared is ever called: `sys:exit` or `http.server:test` are callables, but
    calling one to find out what it returns would run it. `provider=True` is for entry
    points, whose package metadata already declares them providers of the `audit.solvers`
    group: a callable one is called like a declared factory.
    """
    if isinstance(obj, SolverInfo):
        return [register_solver(obj, replace=True)]
    declared = getattr(obj, DECLARATION_ATTR, None) if callable(obj) else None
    if isinstance(declared, SolverInfo):
        return [register_solver(declared, replace=True)]
    if declared is not solver_factory and not (provider and callable(obj)):
        raise PluginError(
            f"'{origin}' must be a declared solver: a SolverInfo, or a function decorated with "
            f"@solver or @solver_factory from audit.plugins (got {_kind_of(obj)})"
        )
    produced = _call_factory(obj, origin)
    if produced is None:  # the factory registered its solvers itself
        return []
    if isinstance(produced, SolverInfo):
        return [register_solver(produced, replace=True)]
    if isinstance(produced, Iterable) and not isinstance(produced, str | bytes | Mapping):
        items = list(produced)
        for item in items:
            if not isinstance(item, SolverInfo):
                raise PluginError(
                    f"'{origin}' must return SolverInfo objects (got {_kind_of(item)})")
        return [register_solver(item, replace=True) for item in items]
    raise PluginError(f"'{origin}' must return a SolverInfo (got {_kind_of(produced)})")


def _kind_of(obj: Any) -> str:
    """Return a short, safe description of an object: its type and, if any, its name."""
    name = getattr(obj, "__qualname__", None) or getattr(obj, "__name__", None)
    kind = type(obj).__name__
    return f"{kind} {name!r}" if isinstance(name, str) else kind


def _import(module: str, field: str, ref: str) -> Any:
    """Import a plugin module; report anything its import raises, even SystemExit."""
    try:
        return importlib.import_module(module)
    except BaseException as exc:
        if _stop_requested(exc):
            raise
        what = ("an importable module" if isinstance(exc, ImportError)
                else "a module that imports cleanly")
        raise PluginError(f"'{field}' must name {what} (got {ref!r}: {described(exc)})"
                          ) from None


def is_plugin_reference(name: str) -> bool:
    """Return whether `name` is a `package.module:function` plugin reference."""
    return ":" in name


def load_plugin_module(module: str) -> None:
    """Import a module that registers solvers; accept dotted module names only."""
    if not _MODULE_RE.match(module) or _names_a_file(module):
        raise PluginError(
            f"'plugin' must be a dotted module name such as 'mypkg.solvers' (got {module!r})"
        )
    _import(module, "plugin", module)


def _load_plugin(ref: str) -> SolverInfo:
    """Import `package.module:function` and return the solver it provides."""
    # File paths (`./x.py`, `/tmp/x:y`) are refused: a claim names code, never a path.
    if not _PLUGIN_RE.match(ref):
        raise PluginError(
            f"'solver' must be a registered name or 'package.module:function' (got {ref!r})"
        )
    module_name, attr = ref.split(":")
    if _names_a_file(module_name):
        raise PluginError(
            f"'solver' must name a dotted module, not a file name (got {ref!r})"
        )
    module = _import(module_name, "solver", ref)
    try:
        obj = getattr(module, attr)
    except AttributeError as exc:
        raise PluginError(
            f"'solver' must name an attribute of {module_name} (got {ref!r})"
        ) from exc
    # A claim names a declared solver object (a SolverInfo, an @solver function or an
    # @solver_factory); nothing undeclared is ever called.
    infos = _register_loaded(obj, ref)
    if len(infos) != 1:
        raise PluginError(f"'solver' must provide exactly one SolverInfo (got {len(infos)})")
    info = infos[0]
    # Register under the reference too, so the claim's spelling resolves from now on.
    with _lock:
        _solvers[ref] = info
    return info


def get_solver(name: str) -> SolverInfo:
    """Return the solver registered as `name`, resolving a `pkg.mod:attr` reference."""
    with _lock:
        if name in _solvers:
            return _solvers[name]
    if is_plugin_reference(name):
        return _load_plugin(name)
    with _lock:
        known = sorted(_solvers)
    hint = did_you_mean(name, known)
    if not hint and _MODULE_RE.match(name) and "." in name:
        # `pkg.mod.fn` is a plugin reference written with a dot where the colon goes.
        module, _, attr = name.rpartition(".")
        hint = suggestion(f"{module}:{attr}")
    raise UnknownNameError(f"'solver' must be one of {known} (got {name!r}){hint}")


def solvers() -> dict[str, SolverInfo]:
    """Return every registered solver by name."""
    with _lock:
        return dict(_solvers)


def get_domain(name: str) -> DomainInfo:
    """Return the domain registered as `name`."""
    with _lock:
        if name in _domains:
            return _domains[name]
        known = sorted(_domains)
    raise UnknownNameError(f"'domain' must be one of {known} (got {name!r})"
                           f"{did_you_mean(name, known)}")


def domains() -> dict[str, DomainInfo]:
    """Return every registered domain by name, in registration order."""
    with _lock:
        return dict(_domains)


def get_figure(name: str) -> Callable[..., Any]:
    """Return the figure function registered as `name`."""
    with _lock:
        if name in _figures:
            return _figures[name]
        known = sorted(_figures)
    raise UnknownNameError(f"'figure' must be one of {known} (got {name!r})"
                           f"{did_you_mean(name, known)}")


def figures() -> dict[str, Callable[..., Any]]:
    """Return every registered figure function by name."""
    with _lock:
        return dict(_figures)


def checks() -> dict[str, CheckInfo]:
    """Return every check a plugin registered, by finding kind."""
    with _lock:
        return dict(_checks)
