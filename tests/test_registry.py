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


def test_entry_points_are_loaded_once(monkeypatch: pytest.MonkeyPatch) -> None:
    loaded = []

    def provider():
        loaded.append(1)
        return [SolverInfo("ep_solver", _fn, "toy", True, metrics=("score",))]

    ep = SimpleNamespace(name="ep", value="x:provider", load=lambda: provider)
    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [ep] if group == registry.ENTRY_POINT_GROUP else [])
    monkeypatch.setattr(registry, "_loaded", set(registry._loaded) - {
        "entry-points:" + registry.ENTRY_POINT_GROUP})
    try:
        assert registry.get_solver("ep_solver").name == "ep_solver"
        registry.solvers()
        assert loaded == [1]
    finally:
        registry.unregister("ep_solver")


def test_builtin_import_tolerates_a_missing_module(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(registry, "BUILTIN_MODULES", ("audit.no_such_domain.solvers",))
    monkeypatch.setattr(registry, "_loaded", set())
    assert "toy_const" in registry.solvers()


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
