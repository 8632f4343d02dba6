"""Tests of the plugin API: discovery, hooks, a core that names no domain, no import cycle."""

from __future__ import annotations

import ast
import dataclasses
import importlib.metadata
import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import networkx as nx
import pytest

from audit import plugins, registry
from audit.errors import PluginError

ROOT = Path(__file__).resolve().parents[1]
TOY_DIR = ROOT / "tests" / "data" / "toy_claims"
PACKAGE = ROOT / "audit"
EXAMPLE = ROOT / "examples" / "audit-toy-benchmark"


def test_public_names() -> None:
    for name in plugins.__all__:
        assert hasattr(plugins, name), name


def test_a_solver_finds_check_params_in_the_plugin_api_and_no_results_code() -> None:
    # Found from outside: docs/plugins.md said every name is in audit.plugins.__all__, but a
    # solver with its own bounds had to import audit.params. A check's Finding stays out (as
    # the docs now say): every shipped solver's cache key hashes audit.plugins and its imports.
    from audit import params
    from audit.cache import code_modules

    assert "check_params" in plugins.__all__ and plugins.check_params is params.check_params
    assert "audit.results" not in code_modules("audit.plugins")


def _signature(cls: type) -> str:
    """Return a declaration's call as docs/plugins.md writes it, every default shown."""

    def shown(value: Any) -> str:
        return json.dumps(value) if isinstance(value, str) else repr(value)

    args = [f.name if f.default is dataclasses.MISSING else f"{f.name}={shown(f.default)}"
            for f in dataclasses.fields(cls)]
    return f"{cls.__name__}({', '.join(args)})"


def test_the_plugin_docs_give_every_declaration_field_in_order() -> None:
    # The docs are what an outside author writes a plugin from: every keyword, in the
    # positional order the dataclasses define.
    text = " ".join((ROOT / "docs" / "plugins.md").read_text(encoding="utf-8").split())
    for cls in (plugins.Param, plugins.Metric):
        assert f"`{_signature(cls)}`" in text, _signature(cls)
    fields = ", ".join(f.name for f in dataclasses.fields(plugins.SolverInfo))
    assert f"positional order, are `{fields}`" in text, fields


# --------------------------------------------------------------------------- structure

def _core_files() -> list[Path]:
    return [p for p in PACKAGE.rglob("*.py") if "domains" not in p.relative_to(PACKAGE).parts]


def test_the_core_names_no_domain() -> None:
    # grep -rnE "gridworld|audit.domains" audit --exclude-dir=domains finds nothing.
    pattern = re.compile(r"gridworld|audit.domains")
    hits = [f"{p.relative_to(ROOT)}:{n}: {line.strip()}"
            for p in PACKAGE.rglob("*") if p.is_file() and "domains" not in
            p.relative_to(PACKAGE).parts and p.suffix in (".py", ".j2", ".md", ".txt")
            for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if pattern.search(line)]
    assert hits == []


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _import_graph() -> nx.DiGraph:
    """Return the import graph of `audit`: every import statement, function-local ones too.

    A function-local (lazy) import cannot break initialisation, but it is still a
    dependency: the cycles this test was written against (engine <-> checks, the map
    module <-> A*) were all lazy, so they count. Only `if TYPE_CHECKING:` blocks (never
    executed) are left out.
    """
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        skipped = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and "TYPE_CHECKING" in ast.unparse(node.test) for n in ast.walk(node)}
        for node in [tree]:
            for sub in ast.walk(node):
                if id(sub) in skipped:
                    continue
                targets: list[str] = []
                if isinstance(sub, ast.Import):
                    targets = [a.name for a in sub.names]
                elif isinstance(sub, ast.ImportFrom):
                    base = sub.module or ""
                    if sub.level:
                        base = ".".join(package.split(".")[: len(package.split(".")) - sub.level
                                                            + 1] + ([base] if base else []))
                    targets = [base] + [f"{base}.{a.name}" for a in sub.names]
                for t in targets:
                    # Importing a.b.c initialises a, a.b and a.b.c; a module's own ancestor
                    # packages are always initialised (begun) before it, so those are not
                    # dependencies of it.
                    parts = t.split(".")
                    for i in range(1, len(parts) + 1):
                        mod = ".".join(parts[:i])
                        if mod in modules and mod != name and not name.startswith(mod + "."):
                            graph.add_edge(name, mod)
    return graph


def test_no_import_cycle_in_the_package() -> None:
    graph = _import_graph()
    cycles = list(nx.simple_cycles(graph))
    assert cycles == [], cycles[:5]
    assert graph.has_edge("audit.engine", "audit.plan")
    assert graph.has_edge("audit.checks", "audit.plan")
    assert not graph.has_edge("audit.checks", "audit.engine")


def test_the_import_graph_sees_a_cycle(tmp_path: Path) -> None:
    # The oracle works: a known two-module cycle is found by networkx.
    g = nx.DiGraph([("a", "b"), ("b", "a")])
    assert not nx.is_directed_acyclic_graph(g)


# --------------------------------------------------------------------------- discovery

def test_the_grid_world_is_an_entry_point_of_the_package() -> None:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    eps = pyproject["project"]["entry-points"][plugins.ENTRY_POINT_GROUP]
    assert eps["gridworld"] == "audit.domains.gridworld.plugin"
    installed = {ep.name: ep.value for ep in
                 importlib.metadata.entry_points(group=plugins.ENTRY_POINT_GROUP)}
    assert installed.get("gridworld") == "audit.domains.gridworld.plugin"
    pm = plugins.load()
    assert pm.get_plugin("gridworld") is not None  # registered under its entry-point name
    assert plugins.get_domain("gridworld").default_seeds == 15
    assert plugins.get_solver("astar").domain == "gridworld"
    assert "routes" in plugins.figures()


def test_discovery_imports_no_numeric_stack() -> None:
    code = ("import sys; from audit import plugins; pm = plugins.discover(); "
            "print(sorted(n for n, _ in pm.list_name_plugin()), "
            "[m for m in ('numpy', 'pandas', 'scipy') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert "'gridworld'" in out.stdout and out.stdout.strip().endswith("[]")


class _Plugin:
    """A plugin object with every hook (tests register it directly)."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.calls = 0

    @plugins.hookimpl
    def audit_add_solvers(self):
        self.calls += 1
        return [plugins.SolverInfo(f"{self.prefix}_solver", lambda m, *, seed: {"x": 1.0},
                                   "toy", True, metrics=("x",))]

    @plugins.hookimpl
    def audit_add_checks(self):
        return [plugins.CheckInfo(f"{self.prefix}_check", lambda res, ctx: [])]


def test_a_registered_plugin_is_collected_once() -> None:
    plugin = _Plugin("once")
    try:
        plugins.register_plugin(plugin, name="test-once")
        plugins.load()
        plugins.register_plugin(plugin, name="test-once")
        assert plugins.get_solver("once_solver").metrics == ("x",)
        assert "once_check" in plugins.checks()
        assert plugin.calls == 1
    finally:
        plugins.manager().unregister(plugin)
        registry.unregister("once_solver")
        registry._checks.pop("once_check", None)


class _BadPlugin:
    def __init__(self, bad) -> None:
        self.bad = bad

    @plugins.hookimpl
    def audit_add_domains(self):
        return self.bad


@pytest.mark.parametrize("bad", [[3], ["astar"], 5])
def test_a_hook_returning_the_wrong_thing_is_one_line(bad) -> None:
    plugin = _BadPlugin(bad)
    try:
        with pytest.raises(PluginError, match=r"audit_add_domains' must|must declare"):
            plugins.register_plugin(plugin, name=f"test-bad-{id(bad)}")
    finally:
        plugins.manager().unregister(plugin)


def test_plugin_checks_run_with_the_builtins() -> None:
    from audit import checks

    plugin = _Plugin("extra")
    try:
        plugins.register_plugin(plugin, name="test-extra")
        fns, family = checks.all_checks()
        assert "extra_check" in fns and "extra_check" not in family
        assert list(fns)[: len(checks.CHECKS)] == list(checks.CHECKS)
    finally:
        plugins.manager().unregister(plugin)
        registry.unregister("extra_solver")
        registry._checks.pop("extra_check", None)


def test_plugin_module_from_the_environment(tmp_path: Path, audit_env) -> None:
    (tmp_path / "envplug.py").write_text(
        "from audit.plugins import hookimpl, SolverInfo\n"
        "@hookimpl\n"
        "def audit_add_solvers():\n"
        "    return [SolverInfo('env_solver', lambda m, *, seed: {'x': 1.0}, 'toy', True,"
        " metrics=('x',))]\n")
    env = {**audit_env, "PYTHONPATH": os.pathsep.join([str(tmp_path), audit_env["PYTHONPATH"]]),
           "AUDIT_PLUGINS": "toy_solvers,envplug"}
    code = "from audit import plugins; print(plugins.get_solver('env_solver').name)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env=env, check=True)
    assert out.stdout.strip() == "env_solver"


def test_the_starter_claim_reads_the_domains_declarations(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from audit import cli

    domain = plugins.DomainInfo("first", lambda s: s, str, str, default_seeds=7,
                                example_instance={"task": "a"})
    solver = plugins.SolverInfo("first_sto", lambda m, *, seed: {"y": 1.0}, "first", False,
                                metrics=("y",))
    monkeypatch.setattr(plugins, "domains", lambda: {"first": domain})
    monkeypatch.setattr(plugins, "solvers", lambda: {"first_sto": solver})
    text = cli.starter_claim("x", "significance")
    assert "seeds: 7 " in text and 'instances: [{"task": "a"}]' in text
    assert "solver: first_sto" in text and "metric: y" in text


# --------------------------------------------------------------------------- unstated choices

_EPS = registry.SolverInfo(
    "choice_eps", lambda m, *, seed, epsilon=0.1, pulls=200: {"x": epsilon}, "choicetest",
    deterministic=False, metrics=("x",),
    params=(registry.Param("epsilon", float, 0.1, "exploration", low=0.0, high=1.0),
            registry.Param("pulls", int, 200, "pulls", low=1, high=1000)))
# Another solver with an `epsilon` of its own default, which a choice may leave alone.
_OTHER = registry.SolverInfo(
    "choice_other", lambda m, *, seed, epsilon=0.5: {"x": epsilon}, "choicetest",
    deterministic=False, metrics=("x",),
    params=(registry.Param("epsilon", float, 0.5, "exploration", low=0.0, high=1.0),))


def _load_instance(spec: Any) -> dict[str, Any]:
    """Load a 'choicetest' instance: any spec but 'lost' (the domain has no such instance)."""
    if spec == "lost":
        raise ValueError(f"no instance {spec!r}")
    return {"id": spec}


def _check_instance(spec: Any) -> list[tuple[str, str]]:
    """Return the defects of a 'choicetest' spec: a number of 1000 or more is too large."""
    return ([("an instance below 1000", repr(spec))]
            if isinstance(spec, int) and spec >= 1000 else [])


@pytest.fixture
def choice_domain():
    """Return `declare(*choices, fitted=())`: (re)register the domain 'choicetest' so."""
    plugins.load()
    for info in (_EPS, _OTHER):
        registry.register_solver(info, replace=True)

    def declare(*choices: registry.Choice, fitted: tuple[registry.Fitted, ...] = ()) -> None:
        registry.register_domain(registry.DomainInfo(
            "choicetest", _load_instance, lambda m: f"c-{m['id']}", str,
            lambda: list(choices), check_instance=_check_instance, default_seeds=2,
            fitted=fitted))

    yield declare
    for info in (_EPS, _OTHER):
        registry.unregister(info.name)
    registry._domains.pop("choicetest", None)


_BAD_CHOICES = {
    "value not the default": (
        registry.Choice("epsilon", 0.2, "r", (0.05, 0.3), solvers=("choice_eps",)),
        "domain 'choicetest': choice 'epsilon' must have the value of choice_eps's default "
        "0.1 (got 0.2)"),
    "alternative out of range": (
        registry.Choice("epsilon", 0.1, "r", (0.05, 1.5), solvers=("choice_eps",)),
        "domain 'choicetest': choice 'epsilon' alternatives must each be a number in [0, 1], "
        "as choice_eps declares it (got 1.5)"),
    "alternative of the wrong type": (
        registry.Choice("pulls", 200, "r", (100, 2.5)),
        "domain 'choicetest': choice 'pulls' alternatives must each be an integer in "
        "[1, 1000], as choice_eps declares it (got 2.5)"),
    "alternative a string": (
        registry.Choice("epsilon", 0.1, "r", ("0.3",), solvers=("choice_eps",)),
        "domain 'choicetest': choice 'epsilon' alternatives must each be a number in [0, 1], "
        "as choice_eps declares it (got '0.3')"),
    "alternative equal to the value": (
        registry.Choice("epsilon", 0.1, "r", (0.1, 0.3), solvers=("choice_eps",)),
        "domain 'choicetest': choice 'epsilon' alternatives must differ from its value "
        "(got 0.1)"),
    "value of every solver that has it": (
        # No `solvers`: the choice is choice_other's too, whose default is 0.5.
        registry.Choice("epsilon", 0.1, "r", (0.3,)),
        "domain 'choicetest': choice 'epsilon' must have the value of choice_other's default "
        "0.5 (got 0.1)"),
    "solvers naming no solver of the domain": (
        registry.Choice("pulls", 200, "r", (100,), solvers=("bfs",)),
        "domain 'choicetest': choice 'pulls' solvers must name solvers of domain 'choicetest' "
        "with a parameter 'pulls' (got 'bfs')"),
    "solvers naming a solver without the parameter": (
        # choice_other has no `pulls`: --sensitivity would vary nothing of it.
        registry.Choice("pulls", 200, "r", (100,), solvers=("choice_eps", "choice_other")),
        "domain 'choicetest': choice 'pulls' solvers must name solvers of domain 'choicetest' "
        "with a parameter 'pulls' (got 'choice_other')"),
    "alternatives repeated": (
        registry.Choice("pulls", 200, "r", (400, 100, 400)),
        "domain 'choicetest': choice 'pulls' alternatives must differ from each other "
        "(got 400 twice)"),
    "alternatives repeated, a tuple as its list": (
        # No solver has the parameter: a protocol choice's alternatives are checked too.
        registry.Choice("curve.window", [1, 2], "r", ((1, 3), [1, 3])),
        "domain 'choicetest': choice 'curve.window' alternatives must differ from each other "
        "(got [1, 3] twice)"),
}


@pytest.mark.parametrize("case", list(_BAD_CHOICES))
def test_a_choice_its_solver_does_not_declare_so_is_refused_in_one_line(
        case: str, choice_domain) -> None:
    choice, message = _BAD_CHOICES[case]
    choice_domain(choice)
    with pytest.raises(PluginError) as exc:
        plugins.choices("choicetest")
    assert str(exc.value) == message


def _raising() -> list[registry.Choice]:
    raise RuntimeError("choices bug")


@pytest.mark.parametrize("hook, message", [
    (_raising, "domain 'choicetest': choices() must return its choices (got RuntimeError: "
               "choices bug, raised by it: a defect of the plugin)"),
    (lambda: None, "domain 'choicetest': choices() must return a list of Choice (got None)"),
    (lambda: ["epsilon"], "domain 'choicetest': choices() must return a list of Choice "
                          "(got 'epsilon')"),
])
def test_a_choices_hook_that_breaks_its_contract_is_one_line(hook, message, choice_domain
                                                             ) -> None:
    # Found from outside: a choices() that raised was exit 3, "internal error:
    # RuntimeError: choices bug", naming neither the domain nor the hook.
    choice_domain()
    registry.register_domain(dataclasses.replace(registry.get_domain("choicetest"), choices=hook))
    with pytest.raises(PluginError) as exc:
        plugins.choices("choicetest")
    assert str(exc.value) == message


def test_a_choice_is_judged_only_against_the_solvers_it_sets(choice_domain) -> None:
    declared = [
        registry.Choice("epsilon", 0.1, "r", (0.05, 0.3), solvers=("choice_eps",)),
        registry.Choice("epsilon", 0.5, "r", (0.9,), solvers=("choice_other",)),
        registry.Choice("pulls", 200, "r", (100, 1000)),
        registry.Choice("schedule.decay", 0.99, "r"),  # no solver's parameter: listed only
    ]
    choice_domain(*declared)
    assert plugins.choices("choicetest") == declared


_FIT = {"solver": "choice_eps", "metric": "x", "instances": (1, 2), "params": {"pulls": 300}}
_BAD_FITTED = {
    "solver not of the domain": (
        {"solver": "bfs"},
        "domain 'choicetest': fitted ('bfs', 'x') solver must be one of the domain's solvers "
        "['choice_eps', 'choice_other'] (got 'bfs')"),
    "metric the solver does not declare": (
        {"metric": "y"},
        "domain 'choicetest': fitted ('choice_eps', 'y') metric must be one of choice_eps's "
        "metrics ['x'] (got 'y')"),
    "params naming no parameter of the solver": (
        {"params": {"pulls": 300, "budget": 4}},
        "domain 'choicetest': fitted ('choice_eps', 'x') params must name parameters of "
        "choice_eps, one of ['epsilon', 'pulls'] (got 'budget')"),
    "params value the parameter refuses": (
        {"params": {"epsilon": 1.5}},
        "domain 'choicetest': fitted ('choice_eps', 'x') params must give 'epsilon' a number "
        "in [0, 1], as choice_eps declares it (got 1.5)"),
    "instances the domain cannot load": (
        {"instances": (1, "lost")},
        "domain 'choicetest': fitted ('choice_eps', 'x') instances must each be an instance "
        "the domain loads (got 'lost': ValueError: no instance 'lost')"),
    "instances out of the domain's bounds": (
        {"instances": (1, 5000)},
        "domain 'choicetest': fitted ('choice_eps', 'x') instances must each be an instance "
        "below 1000 (got 5000)"),
}


@pytest.mark.parametrize("case", list(_BAD_FITTED))
def test_a_fitted_declaration_its_domain_cannot_honour_is_refused_in_one_line(
        case: str, choice_domain) -> None:
    change, message = _BAD_FITTED[case]
    choice_domain(fitted=(registry.Fitted(**{**_FIT, **change}),))
    with pytest.raises(PluginError) as exc:
        plugins.fitted("choicetest")
    assert str(exc.value) == message


def test_a_fitted_declaration_is_checked_only_as_far_as_its_solver_declares() -> None:
    # A solver that declares no metrics (nor parameters beyond its defaults) leaves the
    # metric unjudged; its parameters are still those its defaults derive.
    bare = registry.SolverInfo("fit_bare", lambda m, *, seed, k=2: {"x": k}, "fittest",
                               deterministic=True, defaults={"k": 2})
    fits = (registry.Fitted("fit_bare", "anything", (1,), {"k": 3}),)
    plugins.load()
    registry.register_solver(bare, replace=True)
    registry.register_domain(registry.DomainInfo(
        "fittest", _load_instance, lambda m: f"f-{m['id']}", str, fitted=fits))
    try:
        assert plugins.fitted("fittest") == fits
        registry.register_domain(registry.DomainInfo(
            "fittest", _load_instance, lambda m: f"f-{m['id']}", str,
            fitted=(registry.Fitted("fit_bare", "anything", (1,), {"k": "3"}),)))
        with pytest.raises(PluginError, match=r"params must give 'k' an integer"):
            plugins.fitted("fittest")
    finally:
        registry.unregister("fit_bare")
        registry._domains.pop("fittest", None)


def test_the_builtin_domains_declarations_agree_with_their_solvers() -> None:
    for name in plugins.domains():
        domain = plugins.get_domain(name)
        assert plugins.choices(name) == list(domain.choices()), name
        assert plugins.fitted(name) == domain.fitted, name


_CHOICE_CLAIM = """\
id: choice-claim
title: t
source: {paper: p, location: l}
statement: s
kind: value
conditions: {m: {solver: choice_eps, maps: [1]}}
condition: m
metric: x
expect: {value: 0.1, tolerance: {absolute: 0.5}, reason: r}
"""


@pytest.mark.parametrize("declaration", ["choice", "fitted"])
@pytest.mark.parametrize("command", ["validate", "verify"])
def test_validate_and_verify_exit_2_on_a_declaration_its_domain_disagrees_with(
        command: str, declaration: str, choice_domain, write_claim, tmp_path: Path,
        capsys) -> None:
    from audit import cli

    if declaration == "choice":
        choice, message = _BAD_CHOICES["value not the default"]
        choice_domain(choice)
    else:  # it was a check_error on every claim of the solver, after the runs
        change, message = _BAD_FITTED["instances the domain cannot load"]
        choice_domain(fitted=(registry.Fitted(**{**_FIT, **change}),))
    path = write_claim(_CHOICE_CLAIM)
    out = tmp_path / "report"
    args = [command, str(path)] + (["--out", str(out), "-j", "1"] if command == "verify"
                                   else [])
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert err == f"audit: error: {message}\n"  # one line, no traceback
    assert not out.exists()  # nothing ran, nothing was written


# --------------------------------------------------------------------------- the example

def _install_as_distribution(site: Path) -> dict[str, str]:
    """Write the example's dist-info from its pyproject (what `pip install` records)."""
    meta = tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]
    info = site / f"{meta['name'].replace('-', '_')}-{meta['version']}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {meta['name']}\n"
                                   f"Version: {meta['version']}\n")
    lines = []
    for group, eps in meta["entry-points"].items():
        lines.append(f"[{group}]")
        lines += [f"{k} = {v}" for k, v in eps.items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    return {"PYTHONPATH": os.pathsep.join([str(site), str(EXAMPLE / "src"), str(ROOT)])}


def test_a_plugin_that_fails_to_import_is_named_with_its_distribution(tmp_path) -> None:
    # Found from outside: the message named only the entry-point group.
    info = tmp_path / "site" / "broken_plugin-1.2.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\n"
                                   "Version: 1.2\n")
    (info / "entry_points.txt").write_text("[audit.plugins]\nbroken = no_such_module_xyz\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), str(ROOT)])}
    env.pop("AUDIT_PLUGINS", None)
    out = subprocess.run([sys.executable, "-m", "audit", "solvers"], capture_output=True,
                         text=True, env=env, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert "'entry point broken = no_such_module_xyz of broken-plugin 1.2' must load cleanly" \
        in out.stderr and "ModuleNotFoundError" in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize("how", ["entry point", "AUDIT_PLUGINS"])
def test_a_plugin_that_raises_at_import_is_one_line(tmp_path, how: str) -> None:
    # Found from outside: a warning, then the very same text again as the error.
    site = tmp_path / "site"
    (site / "boomplug").mkdir(parents=True)
    (site / "boomplug" / "__init__.py").write_text("raise RuntimeError('boom')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    env.pop("AUDIT_PLUGINS", None)
    if how == "entry point":
        info = site / "boomplug-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text("Metadata-Version: 2.1\nName: boomplug\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text("[audit.plugins]\nboom = boomplug\n")
    else:
        env["AUDIT_PLUGINS"] = "boomplug"
    run = [sys.executable, "-m", "audit"]
    out = subprocess.run([*run, "solvers"], capture_output=True, text=True, env=env,
                         cwd=tmp_path)
    (line,) = out.stderr.splitlines()
    assert out.returncode == 2 and line.startswith("audit: error: ")
    assert "RuntimeError: boom" in line
    helped = subprocess.run([*run, "--help"], capture_output=True, text=True, env=env,
                            cwd=tmp_path)
    assert helped.returncode == 0 and "Usage" in helped.stdout  # still works, and says why not
    assert helped.stderr.splitlines() == [line.replace("audit: error: ", "audit: warning: ")]


def test_the_worked_example_validates_and_verifies_through_its_entry_point(tmp_path) -> None:
    env = {**os.environ, **_install_as_distribution(tmp_path / "site"),
           "AUDIT_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("AUDIT_PLUGINS", None)
    run = [sys.executable, "-m", "audit"]
    found = subprocess.run(
        [sys.executable, "-c", "from audit import plugins; pm = plugins.load(); "
         "print(pm.get_plugin('toybench').__name__)"],
        capture_output=True, text=True, env=env, cwd=tmp_path, check=True)
    assert found.stdout.strip() == "audit_toy_benchmark.plugin"  # loaded as an entry point
    claims = EXAMPLE / "claims"
    ok = subprocess.run([*run, "validate", str(claims)], capture_output=True, text=True,
                        env=env, cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr  # size: 50000 and batch_size: 200000 are its bounds
    out = tmp_path / "report"
    done = subprocess.run([*run, "verify", str(claims), "--out", str(out), "-j", "1"],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads((out / "results.json").read_text())
    verdicts = {c["id"]: c["verdict"] for c in results["claims"]}
    assert verdicts == {"toy-nc-near-bayes": "reproduced", "toy-bayes-rate": "reproduced",
                        "toy-nc-beats-bayes": "not reproduced"}
    assert results["seeds"]["default"] == {"toybench": 10}
    # Its figure, drawn by the stage from the plan (the contrast condition too), not a note.
    page = (out / "index.html").read_text()
    assert "Accuracy per seed against the Bayes rate" in page
    assert "could not be drawn" not in page
    assert "gridworld" not in json.dumps(results["choices"])
    helptext = subprocess.run([*run, "--help"], capture_output=True, text=True, env=env,
                              cwd=tmp_path, check=True).stdout
    assert "toybench-datasets" in helptext and "maps" in helptext


# --------------------------------------------------------------------------- Dask

def test_a_plugin_the_workers_cannot_import_is_named_in_one_line(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    from audit.errors import UsageError
    from audit.execution import check_workers

    pkg = tmp_path / "clientonly_plugin"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "solver.py").write_text("def solve(m, *, seed=None):\n    return {'x': 1.0}\n")
    import importlib.util

    # Importable in this process only: loaded from its files into sys.modules, never put on
    # sys.path (which worker processes would inherit).
    for name, file in (("clientonly_plugin", pkg / "__init__.py"),
                       ("clientonly_plugin.solver", pkg / "solver.py")):
        spec = importlib.util.spec_from_file_location(
            name, file, submodule_search_locations=[str(pkg)] if file.name == "__init__.py"
            else None)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    try:
        with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                      dashboard_address=None, silence_logs=40) as cluster, \
                distributed.Client(cluster) as client:
            check_workers(client, ["audit.cache"])  # audit is installed on the workers
            with pytest.raises(UsageError) as err:
                check_workers(client, ["clientonly_plugin.solver"])
            message = str(err.value)
            assert "\n" not in message and "clientonly_plugin.solver" in message
            assert "ModuleNotFoundError" in message and "--ship-plugins" in message
            check_workers(client, ["clientonly_plugin.solver"], ship=True)  # uploaded: fine
    finally:
        for name in [m for m in sys.modules if m.startswith("clientonly_plugin")]:
            del sys.modules[name]


def _start(cmd: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    # The child keeps its own copy of the log's descriptor: ours is closed at once.
    with log.open("w") as out:
        return subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)


@pytest.fixture
def dask_cluster(tmp_path: Path):
    """Start a real `dask scheduler` and one `dask worker` process; yield the address.

    The worker's environment has `audit` (installed) but not the test's toy plugin folder,
    as a cluster would whose machines only got `pip install audit`.
    """
    pytest.importorskip("distributed")
    import shutil
    import time

    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if dask is None:
        pytest.skip("the `dask` command (distributed) is not installed")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    file = tmp_path / "scheduler.json"
    procs = [_start([dask, "scheduler", "--scheduler-file", str(file), "--port", "0",
                     "--no-dashboard"], env, tmp_path / "scheduler.log")]
    try:
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        procs.append(_start([dask, "worker", "--scheduler-file", str(file), "--nworkers", "1",
                             "--nthreads", "1", "--no-dashboard"], env, tmp_path / "worker.log"))
        address = json.loads(file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(1, timeout=60)
        yield address
    finally:
        import signal

        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(timeout=30)


def _verify(args: list[str], out: Path, cwd: Path, env: dict[str, str]
            ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "audit", "verify", *args, "--out", str(out),
                           "--no-cache"], capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=600)


def _numbers(out: Path) -> dict[str, tuple[str, Any]]:
    results = json.loads((out / "results.json").read_text())
    return {c["id"]: (c["verdict"], c["observed"]) for c in results["claims"]}


def test_a_real_cluster_gives_the_local_numbers_and_names_a_missing_plugin(
        dask_cluster: str, tmp_path: Path) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(TOY_DIR)])
    # The grid world (installed on the workers): one planner claim, one learner claim.
    grid = [str(ROOT / "claims/replication/re-t1-astar4-longer.yaml"),
            str(ROOT / "claims/replication/re-t4-ql-costs.yaml"), "--seeds", "2"]
    local = _verify(grid, tmp_path / "local", tmp_path, env)
    remote = _verify([*grid, "--scheduler", dask_cluster], tmp_path / "remote", tmp_path, env)
    assert local.returncode == remote.returncode == 0, remote.stderr
    assert _numbers(tmp_path / "remote") == _numbers(tmp_path / "local")
    # A plugin importable only here: refused before any run, in one line, with the fix.
    toy = [str(TOY_DIR / "value.yaml"), "--plugin", "toy_solvers"]
    refused = _verify([*toy, "--scheduler", dask_cluster], tmp_path / "refused", tmp_path, env)
    assert refused.returncode == 2, refused.stderr
    errors = [line for line in refused.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and "toy_solvers" in errors[0] and "--ship-plugins" in errors[0]
    assert "Traceback" not in refused.stderr and not (tmp_path / "refused").exists()
    shipped = _verify([*toy, "--scheduler", dask_cluster, "--ship-plugins"],
                      tmp_path / "shipped", tmp_path, env)
    here = _verify(toy, tmp_path / "here", tmp_path, env)
    assert shipped.returncode == here.returncode, shipped.stderr
    assert _numbers(tmp_path / "shipped") == _numbers(tmp_path / "here")


def test_the_builtin_domains_use_only_the_public_api_of_the_core() -> None:
    # Found from outside: the scaling figure imported audit.cache.canonical_json, which no
    # document offers a plugin; a built-in domain is a plugin like a third party's.
    public = {"audit.plugins", "audit.figures", "audit.drawing", "audit.stats"}
    used: dict[str, set[str]] = {}
    for path in (Path(__file__).parents[1] / "audit" / "domains").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([node.module] if isinstance(node, ast.ImportFrom) and node.module
                     else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            for name in names:
                if name.startswith("audit.") and not name.startswith("audit.domains"):
                    used.setdefault(name, set()).add(path.name)
    assert {m: files for m, files in used.items() if m not in public} == {}
