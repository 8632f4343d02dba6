"""The plugin API: the one way domains, solvers, figures, checks and commands reach the core.

A plugin is a module (or any object) with hook implementations marked `@hookimpl`; each
hook returns declarations, never does work at import:

    from audit.plugins import DomainInfo, Metric, Param, SolverInfo, hookimpl

    @hookimpl
    def audit_add_domains():
        return [DomainInfo("toy", load_map, map_digest, map_label, default_seeds=10)]

    @hookimpl
    def audit_add_solvers():
        return [SolverInfo("toy_score", solve, "toy", deterministic=False,
                           params=(Param("size", int, 100, low=1, high=1_000_000),),
                           metric_info=(Metric("score"),))]

Discovery (`load`, once per process, on the first lookup): the entry-point group
`audit.plugins` (`[project.entry-points."audit.plugins"] name = "pkg.plugin"`), the
modules named by `--plugin MODULE` and `$AUDIT_PLUGINS` (comma-separated), and a claim's
`solver: package.module:attr` (which must name a `SolverInfo` object). A plugin's entry
module must be light (declarations only; NumPy and friends imported inside the solver
functions or the hooks), because `audit --help` loads it to collect CLI commands.

The hooks are `pluggy` hook specifications (the plugin manager pytest is built on); see
`AuditHookSpec` and docs/plugins.md for the contract. A plugin author needs the
declaration types, `hookimpl`, the constants and `check_params` (a solver holding its own
bounds); for a figure, `audit.figures`' `FigureInput` and `audit.drawing`'s helpers, and for
a check, `audit.results.Finding`, are not imported here, so that no solver's code
fingerprint names the figure or results code (and audit.results imports this module). The
functions (`load`, `get_solver`, ...) are the core's side: lookups that load the plugins
first.
"""

from __future__ import annotations

import importlib
import os
import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import pluggy

from audit import registry
from audit.errors import PluginError
from audit.messages import described, did_you_mean, show
from audit.params import Metric, Param, check_params
from audit.registry import (
    CheckInfo,
    Choice,
    DomainInfo,
    Fitted,
    SolverInfo,
    solver,
    solver_factory,
)

if TYPE_CHECKING:
    import typer

__all__ = [
    "ENTRY_POINT_GROUP",
    "ENV_VAR",
    "FALLBACK_SEEDS",
    "PROJECT",
    "AuditHookSpec",
    "CheckInfo",
    "Choice",
    "DomainInfo",
    "Fitted",
    "Metric",
    "Param",
    "SolverInfo",
    "add_cli_commands",
    "check_params",
    "checks",
    "choices",
    "default_seeds",
    "discover",
    "domains",
    "figures",
    "fitted",
    "get_domain",
    "get_figure",
    "get_solver",
    "hookimpl",
    "hookspec",
    "load",
    "load_plugin_module",
    "manager",
    "packages",
    "plugin_modules",
    "register_plugin",
    "solver",
    "solver_factory",
    "solvers",
]

#: The pluggy project name: hook implementations are marked `@hookimpl` of this project.
PROJECT = "audit"
#: The entry-point group installed packages declare their plugin module in.
ENTRY_POINT_GROUP = "audit.plugins"
#: Environment variable naming plugin modules to load, comma-separated.
ENV_VAR = "AUDIT_PLUGINS"
#: Seeds per instance of a stochastic condition when neither the claim nor its domain says.
#: Neutral on purpose: a domain declares its paper's protocol as `DomainInfo.default_seeds`.
FALLBACK_SEEDS = 10

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


class AuditHookSpec:
    """The hooks a plugin may implement (each optional; each returns declarations)."""

    @hookspec
    def audit_add_domains(self) -> Iterable[DomainInfo]:
        """Return the domains this plugin provides."""

    @hookspec
    def audit_add_solvers(self) -> Iterable[SolverInfo]:
        """Return the solvers this plugin provides (each names its domain)."""

    @hookspec
    def audit_add_figures(self) -> Mapping[str, Callable[..., Any]]:
        """Return figure kind -> `fn(figure: FigureInput) -> matplotlib Figure | None`."""

    @hookspec
    def audit_add_checks(self) -> Iterable[CheckInfo]:
        """Return the checks (findings) this plugin provides."""

    @hookspec
    def audit_add_commands(self, app: typer.Typer) -> None:
        """Add subcommands to the `audit` command line (`app.command()(fn)`)."""


_lock = threading.RLock()
_manager: pluggy.PluginManager | None = None
_collected: set[int] = set()  # id() of plugins whose declarations are in the registry
_cli_done: set[int] = set()
_failure: PluginError | None = None
_legacy_done = False


def manager() -> pluggy.PluginManager:
    """Return the process's plugin manager, creating it (without loading plugins)."""
    global _manager
    with _lock:
        if _manager is None:
            pm = pluggy.PluginManager(PROJECT)
            pm.add_hookspecs(AuditHookSpec)
            _manager = pm
        return _manager


def _env_modules() -> list[str]:
    """Return the plugin modules named in $AUDIT_PLUGINS."""
    return [n.strip() for n in os.environ.get(ENV_VAR, "").split(",") if n.strip()]


def load() -> pluggy.PluginManager:
    """Load every plugin once (entry points, $AUDIT_PLUGINS) and collect its declarations."""
    pm = discover()
    with _lock:
        _collect(pm)
    return pm


def discover() -> pluggy.PluginManager:
    """Import every plugin's entry module once, without asking for its declarations.

    This is all `audit --help` does (to collect CLI commands): entry modules are light, and
    the hooks that import a domain's heavy modules run on the first lookup (`load`).
    """
    global _failure
    pm = manager()
    with _lock:
        if _failure is not None:
            raise _failure
        if not getattr(pm, "_audit_loaded", False):
            pm._audit_loaded = True  # type: ignore[attr-defined]
            try:
                pm.load_setuptools_entrypoints(ENTRY_POINT_GROUP)
            except Exception as exc:
                _failure = PluginError(
                    f"'entry point {_unloaded_entry_point(pm)}' must load cleanly "
                    f"(got {described(exc)})")
                raise _failure from exc
            for module in _env_modules():
                _register_module(module)
    return pm


def _unloaded_entry_point(pm: pluggy.PluginManager) -> str:
    """Return the first entry point of the group not registered: the one that failed.

    pluggy loads them in this order and stops at the first that raises, so the others
    before it are registered by then.
    """
    from importlib.metadata import distributions

    for dist in distributions():
        for ep in dist.entry_points:
            if ep.group == ENTRY_POINT_GROUP and not (pm.has_plugin(ep.name)
                                                      or pm.is_blocked(ep.name)):
                return (f"{ep.name} = {ep.value} of {dist.metadata['Name']} "
                        f"{dist.version}")
    return f"of {ENTRY_POINT_GROUP}"


def _load_legacy_entry_points() -> None:
    """Register the providers of the earlier `audit.solvers` group (SolverInfo or factory)."""
    from importlib.metadata import entry_points

    for ep in entry_points(group=registry.LEGACY_ENTRY_POINT_GROUP):
        # Its package metadata declares it a provider, so a callable one is called.
        try:
            registry._register_loaded(ep.load(), f"{ep.name} = {ep.value}", provider=True)
        except BaseException as exc:
            if registry._stop_requested(exc):
                raise
            raise PluginError(
                f"'entry point {ep.name}' must load cleanly (got {described(exc)})"
            ) from exc


def _register_module(module: str) -> None:
    """Import a plugin module by its dotted name and register it with the manager."""
    registry.load_plugin_module(module)  # checks the name, imports, one-line errors
    mod = importlib.import_module(module)
    pm = manager()
    with _lock:
        if not pm.is_registered(mod) and pm.get_plugin(module) is None:
            pm.register(mod, name=module)


def _results(pm: pluggy.PluginManager, hook: str, plugin: Any) -> list[Any]:
    """Return what one plugin's implementation of `hook` returns ([] if it has none)."""
    out = []
    for impl in getattr(pm.hook, hook).get_hookimpls():
        if impl.plugin is plugin:
            out.append(impl.function())
    return out


def _collect(pm: pluggy.PluginManager) -> None:
    """Register the declarations of every plugin not collected yet, domains first."""
    global _legacy_done
    if not _legacy_done:
        _legacy_done = True
        _load_legacy_entry_points()
    for plugin in pm.get_plugins():
        if id(plugin) in _collected:
            continue
        _collected.add(id(plugin))
        name = pm.get_name(plugin) or repr(plugin)
        try:
            for result in _results(pm, "audit_add_domains", plugin):
                for info in _declared(result, DomainInfo, name, "audit_add_domains"):
                    registry.register_domain(info)
            for result in _results(pm, "audit_add_solvers", plugin):
                for info in _declared(result, SolverInfo, name, "audit_add_solvers"):
                    registry.register_solver(info, replace=True)
            for result in _results(pm, "audit_add_figures", plugin):
                if not isinstance(result, Mapping):
                    raise PluginError(f"'{name}.audit_add_figures' must return a mapping of "
                                      f"kind -> function (got {type(result).__name__})")
                for kind, fn in result.items():
                    registry.register_figure(str(kind), fn)
            for result in _results(pm, "audit_add_checks", plugin):
                for info in _declared(result, CheckInfo, name, "audit_add_checks"):
                    registry.register_check(info)
        except PluginError:
            raise
        except Exception as exc:
            raise PluginError(f"'plugin {name}' must declare its hooks cleanly "
                              f"(got {described(exc)})") from exc


def _declared(result: Any, kind: type, plugin: str, hook: str) -> list[Any]:
    """Return a hook's result as a list of `kind`, or raise a one-line PluginError."""
    items = [result] if isinstance(result, kind) else list(result or ())
    for item in items:
        if not isinstance(item, kind):
            raise PluginError(f"'{plugin}.{hook}' must return {kind.__name__} objects "
                              f"(got {item!r})")
    return items


def register_plugin(plugin: Any, name: str | None = None) -> None:
    """Register a plugin object or module now (tests, embedding) and collect its hooks."""
    pm = manager()
    with _lock:
        if not pm.is_registered(plugin):
            pm.register(plugin, name=name)
        _collect(pm)


def load_plugin_module(module: str) -> None:
    """Import a plugin module named by `--plugin` or $AUDIT_PLUGINS and register its hooks.

    A module without hooks is still imported: it may register solvers itself (the
    earlier style, `registry.register_solver(...)` at import).
    """
    _register_module(module)
    with _lock:
        _collect(manager())


def add_cli_commands(app: typer.Typer) -> None:
    """Let every discovered plugin add its subcommands to `app` (once per plugin)."""
    pm = discover()
    for plugin in pm.get_plugins():
        if id(plugin) in _cli_done:
            continue
        _cli_done.add(id(plugin))
        for impl in pm.hook.audit_add_commands.get_hookimpls():
            if impl.plugin is plugin:
                impl.function(app=app)


# --------------------------------------------------------------------------- core lookups

def get_solver(name: str) -> SolverInfo:
    """Return the solver `name` (or `pkg.mod:attr`), loading the plugins first."""
    if not registry.is_plugin_reference(name):
        load()
    return registry.get_solver(name)


def solvers() -> dict[str, SolverInfo]:
    """Return every registered solver by name, in registration order."""
    load()
    return registry.solvers()


def get_domain(name: str) -> DomainInfo:
    """Return the domain `name`, loading the plugins first."""
    load()
    return registry.get_domain(name)


def domains() -> dict[str, DomainInfo]:
    """Return every registered domain by name, in registration order."""
    load()
    return registry.domains()


def get_figure(name: str) -> Callable[..., Any]:
    """Return the figure function `name`, loading the plugins first."""
    load()
    return registry.get_figure(name)


def figures() -> dict[str, Callable[..., Any]]:
    """Return every plugin's figure function by kind (the core's own are `audit.charts`)."""
    load()
    return registry.figures()


def checks() -> dict[str, CheckInfo]:
    """Return every check the plugins provide, by finding kind."""
    load()
    return registry.checks()


def choices(domain: str) -> list[Choice]:
    """Return the unstated choices of domain `domain`, each checked against its solvers.

    A choice's value is the one the report states as in force, and its alternatives the
    values `--sensitivity` runs: both are the plugin's word for what its solvers declare,
    so a value other than the parameter's default, or an alternative the parameter does not
    accept, is the plugin's mistake, reported in one line before anything runs.
    """
    hook = get_domain(domain).choices
    try:
        given = hook()
    except Exception as exc:  # plugin code: one line naming the hook (it was exit 3)
        raise PluginError(f"domain {domain!r}: choices() must return its choices (got "
                          f"{described(exc)}, raised by it: a defect of the plugin)") from exc
    declared = list(given) if isinstance(given, list | tuple) else None
    odd = [c for c in declared or () if not isinstance(c, Choice)]
    if declared is None or odd:
        raise PluginError(f"domain {domain!r}: choices() must return a list of Choice (got "
                          f"{show(odd[0] if odd else given)})")
    infos = _solvers_of(domain)
    for choice in declared:
        problem = _choice_problem(choice, domain, infos)
        if problem is not None:
            raise PluginError(f"domain {domain!r}: choice {choice.name!r} {problem}")
    return declared


def _solvers_of(domain: str) -> dict[str, SolverInfo]:
    """Return the registered solvers of domain `domain` by name."""
    return {i.name: i for i in solvers().values() if i.domain == domain}


def _choice_problem(choice: Choice, domain: str, infos: Mapping[str, SolverInfo]) -> str | None:
    """Return what is wrong with a choice of `domain`, whose solvers are `infos` (None: nothing).

    A choice that names no parameter of any solver is allowed (a protocol choice, listed as
    in force); one that names its solvers must name solvers that have its parameter, or
    `--sensitivity` would vary nothing of them.
    """
    for name in choice.solvers:
        info = infos.get(name)
        if info is None or info.param(choice.name) is None:
            return (f"solvers must name solvers of domain {domain!r} with a parameter "
                    f"{choice.name!r} (got {name!r})")
    alternatives = list(choice.alternatives)
    for i, alt in enumerate(alternatives):
        # Each alternative is a variant run and a finding: a repeated one is reported twice.
        if any(registry._same(alt, earlier) for earlier in alternatives[:i]):
            return f"alternatives must differ from each other (got {show(alt)} twice)"
    for info in infos.values():
        problem = choice.check(info)
        if problem is not None:
            return problem
    return None


def fitted(domain: str) -> tuple[Fitted, ...]:
    """Return the `Fitted` declarations of domain `domain`, each checked against the domain.

    The `fitted_target` check matches a condition to a declaration by solver, metric,
    parameters and instance content: a declaration no run can match (a solver, metric or
    parameter its solver does not declare) would flag nothing, silently, and instances the
    domain cannot load would fail the check on every claim of the solver, after the runs.
    Either is the plugin's mistake, reported in one line before anything runs.
    """
    info = get_domain(domain)
    infos = _solvers_of(domain)
    for fit in info.fitted:
        problem = _fitted_problem(fit, info, infos)
        if problem is not None:
            raise PluginError(f"domain {domain!r}: fitted ({fit.solver!r}, {fit.metric!r}) "
                              f"{problem}")
    return info.fitted


def _fitted_problem(fit: Fitted, domain: DomainInfo,
                    infos: Mapping[str, SolverInfo]) -> str | None:
    """Return what is wrong with a `Fitted` declaration of `domain` (None: nothing)."""
    info = infos.get(fit.solver)
    if info is None:
        return (f"solver must be one of the domain's solvers {sorted(infos)} "
                f"(got {fit.solver!r}){did_you_mean(fit.solver, infos)}")
    names = [m.name for m in info.metric_info]
    if names and fit.metric not in names:  # a solver that declares none may return any
        return (f"metric must be one of {info.name}'s metrics {names} "
                f"(got {fit.metric!r}){did_you_mean(fit.metric, names)}")
    for key, value in fit.params.items():
        param = info.param(key)
        if param is None:
            known = sorted(p.name for p in info.params)
            return (f"params must name parameters of {info.name}, one of {known} "
                    f"(got {key!r}){did_you_mean(key, known)}")
        problem = param.check(value)
        if problem is not None:
            return (f"params must give {key!r} {problem}, as {info.name} declares it "
                    f"(got {show(value)})")
    for spec in fit.instances:
        # As a claim's instance is validated: the cheap bounds first, never building an
        # instance out of them, then loading it.
        try:
            defects = domain.check_instance(spec)
            if not defects:
                domain.load_map(spec)
        except Exception as exc:  # plugin code: any failure is the declaration's problem
            return (f"instances must each be an instance the domain loads "
                    f"(got {show(spec)}: {described(exc)})")
        if defects:
            expected, got = defects[0]
            return f"instances must each be {expected} (got {got})"
    return None


def default_seeds(domain: str | None) -> int:
    """Return the seeds per instance a stochastic condition of `domain` runs by default."""
    if domain is not None:
        try:
            declared = get_domain(domain).default_seeds
        except Exception:  # an unknown domain is reported where it is looked up
            declared = None
        if declared is not None:
            return declared
    return FALLBACK_SEEDS


def packages() -> list[str]:
    """Return the distributions the loaded domains declare (their versions are reported)."""
    out: dict[str, None] = {}
    for info in domains().values():
        out.update(dict.fromkeys(info.packages))
    return list(out)


def plugin_modules(infos: Sequence[SolverInfo]) -> list[str]:
    """Return the top-level modules a worker must import to run these solvers."""
    out: dict[str, None] = {}
    for info in infos:
        for fn in (info.fn, info.batch):
            module = getattr(fn, "__module__", None)
            if isinstance(module, str) and module and module != "__main__":
                out[module] = None
    return list(out)
