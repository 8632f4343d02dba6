"""Tests of the solver registry: registration, lookups, plugins and entry points."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from audit import registry
from audit.errors import PluginError, UnknownNameError
from audit.registry import SolverInfo


def _fn(map_obj, *, seed=None, **params):
    return {"score": 1.0}


def test_public_names() -> None:
    for name in registry.__all__:
        assert hasattr(registry, name)


def test_toy_solvers_are_registered() -> None:
    info = registry.get_solver("toy_normal")
    assert not info.deterministic and "score" in info.metrics and info.batch is not None
    assert registry.get_domain("toy").map_label(2) == "map 2"
    assert "toy_const" in registry.solvers()


def test_register_refuses_a_different_solver_under_a_taken_name() -> None:
    info = SolverInfo("tmp_solver", _fn, "toy", True, metrics=["score"])  # type: ignore[arg-type]
    try:
        registry.register_solver(info)
        assert registry.get_solver("tmp_solver").metrics == ("score",)
        registry.register_solver(info)  # the same solver again is fine
        other = SolverInfo("tmp_solver", _fn, "toy", False)
        with pytest.raises(ValueError, match="'name' must be unique"):
            registry.register_solver(other)
        registry.register_solver(other, replace=True)
    finally:
        registry.unregister("tmp_solver")


def test_unknown_names_suggest_a_close_one() -> None:
    with pytest.raises(UnknownNameError, match="did you mean 'toy_normal'"):
        registry.get_solver("toy_nromal")
    with pytest.raises(UnknownNameError, match="'domain' must be one of"):
        registry.get_domain("no-such-domain")


def test_plugin_reference_loads_a_solver_factory() -> None:
    info = registry.get_solver("toy_solvers:plugin_solver")
    assert info.name == "toy_plugin"
    assert registry.get_solver("toy_solvers:plugin_solver") is info


@pytest.mark.parametrize("ref", ["./evil.py:f", "/tmp/evil:f", "pkg/mod:f", "mod:f:g",
                                 "mod.:f", "mod:1f", "mod:"])
def test_plugin_references_must_be_dotted_names(ref: str) -> None:
    with pytest.raises(PluginError, match="'solver' must be"):
        registry.get_solver(ref)


def test_plugin_module_errors() -> None:
    with pytest.raises(PluginError, match="importable module"):
        registry.get_solver("no_such_module_xyz:f")
    with pytest.raises(PluginError, match="an attribute"):
        registry.get_solver("toy_solvers:missing_attr")
    with pytest.raises(PluginError, match="dotted module name"):
        registry.load_plugin_module("../x")
    with pytest.raises(PluginError, match="SolverInfo"):
        registry.get_solver("toy_solvers:load_map")  # callable returning the wrong thing


def test_figures() -> None:
    def fig(runs, claim, **options):
        return None

    registry.register_figure("toy_figure", fig)
    assert registry.get_figure("toy_figure") is fig
    with pytest.raises(UnknownNameError):
        registry.get_figure("no_such_figure_xyz")
    with pytest.raises(TypeError, match="'fn' must be callable"):
        registry.register_figure("bad", 3)  # type: ignore[arg-type]


def test_a_dotted_plugin_reference_suggests_the_colon() -> None:
    with pytest.raises(UnknownNameError, match=r"did you mean 'mypkg\.solvers:run'\?"):
        registry.get_solver("mypkg.solvers.run")


# --------------------------------------------------------------------------- declared plugins

PROBE = """\
from pathlib import Path

from audit.registry import SolverInfo

CALLS = Path(__file__).with_name("calls.txt")


def undeclared():
    CALLS.write_text(CALLS.read_text() + "undeclared\\n" if CALLS.exists() else "undeclared\\n")
    return SolverInfo("probe_undeclared", lambda m, *, seed=None: {"score": 1.0}, "toy", True,
                      metrics=("score",))
"""


@pytest.fixture
def probe(tmp_path, monkeypatch: pytest.MonkeyPatch):
    """Write an importable plugin module `probe_mod_N` and return (its name, its calls file)."""
    counter = iter(range(1000))

    def write(text: str) -> str:
        name = f"probe_mod_{tmp_path.name.replace('-', '_')}_{next(counter)}"
        (tmp_path / f"{name}.py").write_text(text)
        return name

    monkeypatch.syspath_prepend(str(tmp_path))
    return write, tmp_path / "calls.txt"


def test_an_undeclared_callable_is_refused_without_being_called(probe) -> None:
    write, calls = probe
    module = write(PROBE)
    with pytest.raises(PluginError, match=r"must be a declared solver.*function 'undeclared'"):
        registry.get_solver(f"{module}:undeclared")
    assert not calls.exists()


@pytest.mark.parametrize("ref", ["sys:exit", "os:abort", "signal:pause", "http.server:test",
                                 "os:_exit", "builtins:input", "time:sleep"])
def test_library_callables_are_refused_without_being_called(ref: str) -> None:
    # Each would end, abort, hang or serve if called; refusing them proves none was called.
    with pytest.raises(PluginError, match="must be a declared solver"):
        registry.get_solver(ref)


def test_declared_solvers_and_factories_resolve(probe) -> None:
    write, _ = probe
    module = write("""\
from audit import registry

@registry.solver("probe_declared", domain="toy", deterministic=True, metrics=("score",))
def declared(map_obj, *, seed=None):
    return {"score": 2.0}

@registry.solver_factory
def factory():
    return [registry.SolverInfo("probe_factory", declared, "toy", True, metrics=("score",))]
""")
    try:
        info = registry.get_solver(f"{module}:declared")
        assert info.name == "probe_declared" and info.fn(None) == {"score": 2.0}
        assert registry.get_solver(f"{module}:factory").name == "probe_factory"
    finally:
        for name in ("probe_declared", "probe_factory", f"{module}:declared",
                     f"{module}:factory"):
            registry.unregister(name)


@pytest.mark.parametrize(("body", "raised"), [
    ("import sys\nsys.exit(0)\n", "SystemExit"),
    ("import sys\nsys.exit('bye')\n", "SystemExit"),
    ("class Odd(BaseException):\n    pass\nraise Odd('odd')\n", "Odd"),
    ("raise RuntimeError('broken plugin')\n", "RuntimeError"),
    ("import no_such_dependency_xyz\n", "ModuleNotFoundError"),
])
def test_whatever_a_plugin_import_raises_is_that_plugins_error(probe, body: str,
                                                               raised: str) -> None:
    write, _ = probe
    module = write(body)
    with pytest.raises(PluginError, match=rf"'solver' must name .*{raised}"):
        registry.get_solver(f"{module}:f")
    module = write(body)
    with pytest.raises(PluginError, match=rf"'plugin' must name .*{raised}"):
        registry.load_plugin_module(module)


def test_a_plugin_import_still_lets_ctrl_c_through(probe) -> None:
    write, _ = probe
    module = write("raise KeyboardInterrupt\n")
    with pytest.raises(KeyboardInterrupt):
        registry.get_solver(f"{module}:f")


def test_a_declared_factory_that_exits_is_its_plugins_error(probe) -> None:
    write, _ = probe
    module = write("import sys\nfrom audit import registry\n\n"
                   "@registry.solver_factory\ndef f():\n    sys.exit(4)\n")
    with pytest.raises(PluginError, match="SystemExit"):
        registry.get_solver(f"{module}:f")


def test_an_entry_point_provider_is_no_claim_reference(monkeypatch: pytest.MonkeyPatch) -> None:
    # The same undeclared function: called as the entry point its package declared, refused
    # as a `module:function` a claim names.
    called = []

    def provider():
        called.append(1)
        return [SolverInfo("ep_provided", _fn, "toy", True, metrics=("score",))]

    ep = SimpleNamespace(name="ep", value="x:provider", load=lambda: provider)
    import importlib.metadata

    from audit import plugins

    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [ep] if group == registry.LEGACY_ENTRY_POINT_GROUP
                        else [])
    try:
        plugins._load_legacy_entry_points()
        assert "ep_provided" in registry.solvers() and called == [1]
        with pytest.raises(PluginError, match="must be a declared solver"):
            registry._register_loaded(provider, "x:provider")
        assert called == [1]
    finally:
        registry.unregister("ep_provided")


def test_a_choice_is_checked_against_its_solvers_declaration_only() -> None:
    info = SolverInfo("choice_seq", lambda m, *, seed: {}, "toy", True, params=(
        registry.Param("sizes", int, [1, 2], "sizes", low=1, sequence=True),
        registry.Param("rate", float, 0.5, "rate", low=0.0, high=1.0)))
    # A tuple is the list a sequence parameter declares; each alternative a valid list.
    assert registry.Choice("sizes", (1, 2), "r", ([3], (1, 4))).check(info) is None
    assert "(got [0])" in registry.Choice("sizes", [1, 2], "r", ([0],)).check(info)
    # Another solver's choice, and a choice that is no parameter of it, are not its to judge.
    assert registry.Choice("rate", 0.9, "r", (2.0,), solvers=("other",)).check(info) is None
    assert registry.Choice("decay", 0.9, "r", (2.0,)).check(info) is None
    # A value equal to the default but of another type is not the default the runs use.
    assert "default 0.5 (got '0.5')" in registry.Choice("rate", "0.5", "r").check(info)
