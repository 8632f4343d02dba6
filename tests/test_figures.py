"""Tests of the figure stage and of each figure module, each figure from a typed input.

Sections: the stage (`audit.figures`: inputs from the plan, the cache, failures, the
report's side), the core's generic kinds (`audit.charts`), and the grid world's figures
(`routes`, `tracking`, `scaling`, `common`). The cliff-walking figures are tested in
tests/test_cliffwalking.py.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from audit import engine, plan, registry, spec
from audit.cache import Cache, digest, module_of
from audit.domains.gridworld.figures import common, routes, scaling, tracking
from audit.domains.gridworld.maps import map_label, resolve_map
from audit.drawing import FigureError
from audit.figures import (
    FigureCondition,
    FigureInput,
    FigureInstance,
    FigureResult,
    FigureRun,
    RenderedFigure,
    render,
)
from audit.plugins import figures as plugin_figures
from audit.plugins import get_figure, get_solver

MAP1, MAP2 = 1, 2
DYNAMIC = {"builtin": {"map": 3, "dynamic": True}}
INLINE = {"ascii": "S..#..\n.#.#..\n.#...G\n"}
NO_RESULT = FigureResult("value", None, None, None, None, None, None, None, (), {})


# --------------------------------------------------------------------------- typed inputs


def _run(key: str, seed: int | None, metrics: dict, seconds: float = 0.01) -> FigureRun:
    """Return a FigureRun of a solver's metrics dict, non-scalars as JSON text (as stored)."""
    scalar = {k: v for k, v in metrics.items()
              if v is None or isinstance(v, bool | int | float)}
    return FigureRun(key, seed, None, seconds, scalar,
                     {k: json.dumps(v) for k, v in metrics.items() if k not in scalar})


def _cond(name: str, solver: str, maps: list, label: str | None = None, *, seeds: int = 2,
          claim_id: str = "c", declared: bool = True, **params) -> FigureCondition:
    """Run a solver through the registry and return the condition as the stage builds it."""
    info = get_solver(solver)
    merged = {**dict(info.defaults), **params}
    instances = []
    for spec_ in maps:
        grid = resolve_map(spec_)
        runs = []
        for s in [None] if info.deterministic else range(seeds):
            metrics = info.fn(grid, seed=None if s is None else 1000 + s, **merged)
            runs.append(_run(digest([solver, grid.digest(), merged, s]), s, metrics))
        instances.append(FigureInstance(spec_, map_label(spec_), grid.digest(), grid,
                                        tuple(runs)))
    return FigureCondition(claim_id, name, label or name, solver, info.deterministic, merged,
                           tuple(instances), declared)


def _input(kind: str, *conditions: FigureCondition, result: FigureResult = NO_RESULT,
           claim_id: str = "c", **options) -> FigureInput:
    return FigureInput(claim_id, kind, options, tuple(conditions), result)


def _svg_text(svg: str) -> str:
    """Return the text drawn in an SVG (fonttype none keeps labels as <text> elements)."""
    return " ".join(re.findall(r">([^<>]+)</text>", svg))


def _verify(claims: list, tmp_path: Path | None = None, **kwargs) -> tuple[dict, dict]:
    """Verify claims with the figure stage; return (results, claim id -> figures)."""
    drawn: dict = {}
    cache = Cache(tmp_path) if tmp_path is not None else Cache(enabled=False)
    results, _ = engine.verify(claims, cache=cache, jobs=1, on_figures=drawn.update, **kwargs)
    return results, drawn


@pytest.fixture(scope="module")
def routes_input() -> FigureInput:
    maps = [MAP1, MAP2]
    return _input("routes", _cond("pi", "policy_iteration", maps, "policy iteration"),
                  _cond("astar8", "astar", maps, "A*(8)", actions=8))


@pytest.fixture(scope="module")
def tracking_input() -> FigureInput:
    return _input("tracking",
                  _cond("pi", "tracking", [MAP1], "PI tracked", planner="policy_iteration"),
                  _cond("astar", "tracking", [MAP1], "A*(8) tracked", planner="astar",
                        actions=8))


SCALING_MAPS = [{"scaled": {"map": 1, "size": n}} for n in (10, 20, 40)] + [
    {"random": {"size": n, "density": 0.2, "seed": 1}} for n in (10, 20, 40)]


@pytest.fixture(scope="module")
def scaling_input() -> FigureInput:
    result = FigureResult("value", None, "expanded", None, None, None, None, None, (), {})
    return _input("scaling", _cond("a4", "astar", SCALING_MAPS, actions=4),
                  _cond("a8", "astar", SCALING_MAPS, actions=8), result=result)


# =========================================================================== the stage

CLAIM = """\
HEADER
id: ID
kind: value
conditions:
  m: {solver: toy_const, maps: [1, 2], label: "The method"}
  unused: {solver: toy_planner, maps: [2], params: {actions: 8}, label: "For contrast"}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: exact}
figures: FIGURES
"""


def _claim_text(header: str, claim_id: str = "toy-fig", figures: str = "[{kind: probe}]"
                ) -> str:
    return (CLAIM.replace("HEADER\n", header).replace("ID", claim_id)
            .replace("FIGURES", figures))


@pytest.fixture
def probe(monkeypatch: pytest.MonkeyPatch) -> list[FigureInput]:
    """Register a figure kind `probe` that records its input and draws a tiny SVG."""
    seen: list[FigureInput] = []

    def fn(figure: FigureInput) -> str:
        seen.append(figure)
        return '<svg xmlns="http://www.w3.org/2000/svg"><text>probe</text></svg>'

    monkeypatch.setitem(registry._figures, "probe", fn)
    return seen


def test_a_figure_gets_every_condition_with_its_runs_by_key(write_claim, header, probe):
    claims = spec.load_claims([write_claim(_claim_text(header))])
    planned = plan.plan(claims)
    _, drawn = _verify(claims)
    (figure,) = probe
    assert [c.name for c in figure.conditions] == ["m", "unused"]  # the file's order
    cp = planned.claims[0]
    for cond in figure.conditions:  # no block reads `unused`: its runs are there anyway
        rc = cp.conditions[cond.name]
        assert [[r.key for r in inst.runs] for inst in cond.instances] == rc.keys
        assert [inst.digest for inst in cond.instances] == rc.digests
        assert dict(cond.params) == rc.params
        assert all(inst.instance == planned.maps[inst.digest] for inst in cond.instances)
    m = figure.condition("m")
    assert m.label == "The method" and m.solver == "toy_const" and m.deterministic
    (run,) = m.instances[0].runs
    assert run.value("score") == pytest.approx(12.5) and run.output("path") == [[0, 0], [1, 1]]
    assert figure.result.observed == pytest.approx(13.125) and figure.result.metric == "score"
    assert figure.options == {}  # the stage keeps title, caption, scope and claims
    with pytest.raises(KeyError, match=r"'condition' must be one of \['m', 'unused'\]"):
        figure.condition("nope")
    kinds = [(f.kind, f.index) for f in drawn["toy-fig"]]
    assert kinds == [("band", None), ("probe", 0)]


def test_a_figure_draws_its_claims_labels_not_another_claims(write_claim, header):
    # The same map content under two specs: map 1, and map 1 scaled to its own size 10.
    # The runs table names a shared run by the spec that registered it first; the
    # figure names it by the claim's own spec (before: the other claim's "map 1@10").
    other = textwrap.dedent("""\
        id: aaa-scaled
        kind: value
        conditions: {pi: {solver: policy_iteration, maps: [{scaled: {map: 1, size: 10}}]}}
        condition: pi
        metric: turns
        expect: {range: [0, 100], reason: any}
        """)
    mine = textwrap.dedent("""\
        id: bbb-routes
        kind: value
        conditions: {pi: {solver: policy_iteration, maps: [1]}}
        condition: pi
        metric: turns
        expect: {range: [0, 100], reason: any}
        figures: [{kind: routes}]
        """)
    claims = spec.load_claims([write_claim(header + other), write_claim(header + mine)])
    _, drawn = _verify(claims)
    (fig,) = [f for f in drawn["bbb-routes"] if f.kind == "routes"]
    titles = _svg_text(fig.svg)
    assert fig.error is None and "map 1 " in titles + " " and "map 1@10" not in titles


def test_series_follow_the_claims_condition_order_whatever_ran_first(write_claim, header):
    # Another claim registers the same runs first, in the other order; the figure's key
    # lists the claim's own conditions in its own order (before: the runs table's).
    body = """\
        id: ID
        kind: comparison
        conditions:
          FIRST
          SECOND
        method: pi
        baseline: astar8
        metric: turns
        expect: {range: [-1000, 1000], reason: any}
        FIGS
        """
    pi = 'pi: {solver: policy_iteration, maps: [1], label: "PI"}'
    a8 = 'astar8: {solver: astar, maps: [1], params: {actions: 8}, label: "A8"}'
    first = textwrap.dedent(body).replace("ID", "aaa").replace("FIRST", a8) \
        .replace("SECOND", pi).replace("FIGS", "")
    second = textwrap.dedent(body).replace("ID", "bbb").replace("FIRST", pi) \
        .replace("SECOND", a8).replace("FIGS", "figures: [{kind: routes}]")
    claims = spec.load_claims([write_claim(header + first), write_claim(header + second)])
    _, drawn = _verify(claims)
    (fig,) = [f for f in drawn["bbb"] if f.kind == "routes"]
    text = _svg_text(fig.svg)
    assert text.index("PI") < text.index("A8")


def test_a_failing_figure_is_an_error_in_its_place_and_the_others_go_on(
        write_claim, header, monkeypatch):
    def broken(figure: FigureInput):
        raise RuntimeError("cannot draw <this>")

    def refuses(figure: FigureInput):
        raise FigureError("nothing to draw here")

    monkeypatch.setitem(registry._figures, "broken", broken)
    monkeypatch.setitem(registry._figures, "refuses", refuses)
    monkeypatch.setitem(registry._figures, "nothing", lambda figure: None)
    monkeypatch.setitem(registry._figures, "html", lambda figure: "<html>no</html>")
    figs = "[{kind: broken}, {kind: refuses}, {kind: nothing}, {kind: html}, {kind: bars}]"
    claims = spec.load_claims([write_claim(_claim_text(header, figures=figs))])
    _, drawn = _verify(claims)
    band, *requested = drawn["toy-fig"]
    assert band.kind == "band" and band.svg.startswith("<svg") and band.error is None
    assert [(f.kind, f.svg, f.error) for f in requested[:4]] == [
        ("broken", None, "RuntimeError: cannot draw <this>"),
        ("refuses", None, "nothing to draw here"),
        ("nothing", None, "figure 'nothing' returned no figure"),
        ("html", None, "a figure function must return a matplotlib Figure, an <svg> "
                       "element or None (got '<html>no</html>')"),
    ]
    assert requested[4].svg.startswith("<svg") and requested[4].error is None


def test_stage_options_choose_the_claims_whose_conditions_a_figure_draws(
        write_claim, header, probe):
    one = _claim_text(header, "fig-a", "[{kind: probe, options: {claims: 'fig-*', x: 1}}]")
    two = _claim_text(header, "fig-b", "[{kind: probe, options: {scope: all}}, "
                                       "{kind: probe, options: {scope: everything}}, "
                                       "{kind: probe, options: {claims: nobody}}]")
    claims = spec.load_claims([write_claim(one), write_claim(two)])
    _, drawn = _verify(claims)
    a, b = probe
    assert [(c.claim_id, c.name) for c in a.conditions] == [
        ("fig-a", "m"), ("fig-a", "unused"), ("fig-b", "m"), ("fig-b", "unused")]
    assert a.options == {"x": 1} and b.claim_id == "fig-b" and len(b.conditions) == 4
    assert a.condition("m").claim_id == "fig-a"
    errors = [f.error for f in drawn["fig-b"][2:]]
    assert errors == ["'scope' must be 'claim' or 'all' (got 'everything')",
                      "'claims' must match the id of a claim being verified (got 'nobody')"]


def test_an_unchanged_figure_comes_from_the_cache_without_matplotlib(
        write_claim, header, tmp_path, monkeypatch):
    import audit.drawing

    path = write_claim(_claim_text(header, figures="[{kind: bars}]"), "fig.yaml")
    claims = spec.load_claims([path])
    _, cold = _verify(claims, tmp_path)
    assert len(list((tmp_path / "figures").rglob("*.json"))) == 2  # band + bars

    def boom(*args, **kwargs):
        raise AssertionError("a figure was drawn despite a cached one")

    with monkeypatch.context() as m:
        m.setattr(audit.drawing, "matplotlib", boom)  # every drawing starts here
        _, warm = _verify(claims, tmp_path)
    assert warm == cold
    # Other runs, other figures: drawn again, never served stale.
    write_claim(_claim_text(header, figures="[{kind: bars}]").replace(
        'label: "The method"', 'label: "The method", params: {value: 11.0}'), "fig.yaml")
    _, changed = _verify(spec.load_claims([path]), tmp_path)
    assert changed["toy-fig"][0].svg != cold["toy-fig"][0].svg
    assert changed["toy-fig"][1].svg != cold["toy-fig"][1].svg


SWEPT = """\
id: swept
kind: value
seeds: 6
conditions:
  m: {solver: toy_normal, maps: [1, 2], params: {mean: 1.0}}
  other: {solver: toy_normal, maps: [3], params: {mean: 5.0}}
condition: m
metric: score
expect: {value: 1.5, tolerance: {absolute: 2.0}, reason: r}
figures: [{kind: bars}, {kind: probe}]
"""


def test_a_sweep_or_a_new_claim_leaves_unchanged_figures_in_the_cache(
        write_claim, header, tmp_path, monkeypatch, probe):
    # --sensitivity adds variant results to the claim's evidence and new runs to the
    # table, another claim adds its runs; none of it is drawn, so the claim's figures
    # must be served as they are (before: all redrawn under --sensitivity, their key
    # named the whole evidence, variants included).
    import audit.figures

    path = write_claim(header + SWEPT, "swept.yaml")
    claims = spec.load_claims([path])
    _, cold = _verify(claims, tmp_path)
    (seen,) = probe
    assert "sensitivity" not in seen.result.evidence  # variants are not figure input
    drawn = []
    real = audit.figures.render

    def counted(figure, **kwargs):
        drawn.append((figure.claim_id, figure.kind))
        return real(figure, **kwargs)

    monkeypatch.setattr(audit.figures, "render", counted)
    results, swept = _verify(claims, tmp_path, sensitivity=True)
    assert results.claims[0].evidence.sensitivity  # the sweep did vary the claim
    other = write_claim(header + SWEPT.replace("id: swept", "id: another").replace(
        "{mean: 1.0}", "{mean: 1.2}"), "another.yaml")
    _, with_other = _verify(spec.load_claims([path, other]), tmp_path)  # its runs join
    assert [d for d in drawn if d[0] == "swept"] == []
    assert swept["swept"] == cold["swept"] and with_other["swept"] == cold["swept"]


def test_a_figure_that_cannot_be_drawn_is_cached_as_its_error(
        write_claim, header, tmp_path, monkeypatch):
    calls = []

    def refuses(figure: FigureInput):
        calls.append(1)
        raise FigureError("no")

    monkeypatch.setitem(registry._figures, "refuses", refuses)
    claims = spec.load_claims([write_claim(_claim_text(header, figures="[{kind: refuses}]"))])
    for _ in range(2):
        _, drawn = _verify(claims, tmp_path)
        assert drawn["toy-fig"][1].error == "no"
    assert calls == [1]


def test_without_a_stored_outcome_a_figure_is_drawn_and_not_kept(
        write_claim, header, tmp_path):
    claims = spec.load_claims([write_claim(_claim_text(header, figures="[{kind: bars}]"))])
    off = Cache(tmp_path / "c", enabled=False)
    drawn: dict = {}
    engine.verify(claims, cache=off, jobs=1, on_figures=drawn.update)
    assert drawn["toy-fig"][1].svg.startswith("<svg")
    assert not (tmp_path / "c").exists()


def test_render_accepts_svg_text_and_a_figure(routes_input):
    svg = render(routes_input, label="r")
    assert svg.startswith('<svg role="img" aria-label="r"') and svg.endswith("</svg>")
    assert "<?xml" not in svg and "<metadata" not in svg and svg == render(routes_input,
                                                                          label="r")
    text = '<svg xmlns="http://www.w3.org/2000/svg"/>'[:-2] + "></svg>"
    assert render(routes_input, fn=lambda f: "  " + text + "\n") == text
    # Found from outside: an int read "'int' object has no attribute 'savefig'".
    with pytest.raises(FigureError, match=r"must return a matplotlib Figure, an <svg> "
                                          r"element or None \(got int\)"):
        render(routes_input, fn=lambda f: 3)


def test_an_unknown_kind_is_an_error_naming_the_known_ones(write_claim, header, probe,
                                                           monkeypatch):
    claims = spec.load_claims([write_claim(_claim_text(header))])
    monkeypatch.delitem(registry._figures, "probe")  # unregistered after validation
    _, drawn = _verify(claims)
    fig = drawn["toy-fig"][1]
    assert fig.svg is None and "'figure' must be one of" in fig.error and "routes" in fig.error


def test_the_report_renders_given_figures_without_matplotlib_or_a_domain(tmp_path):
    script = textwrap.dedent("""
        import json, sys
        from pathlib import Path
        import pandas as pd
        from audit.figures import RenderedFigure
        from audit.report import write_report
        from audit.results import load_results
        results = load_results(sys.argv[1])
        claim = results.claims[0].id
        svg = '<svg xmlns="http://www.w3.org/2000/svg"><text>given</text></svg>'
        figures = {claim: (RenderedFigure("band", "per-item values", svg),
                           RenderedFigure("routes", "Routes", None, "no runs <here>", "", 0),
                           RenderedFigure("bars", "Bars", svg, None, "a caption", 1))}
        write_report(results, pd.read_csv(sys.argv[2]), Path(sys.argv[3]), figures=figures)
        heavy = sorted(m for m in sys.modules if m.split(".")[0] == "matplotlib"
                       or m.startswith(("audit.domains", "audit.charts")))
        print(json.dumps(heavy))
        """)
    data = Path(__file__).parent / "data"
    out = subprocess.run([sys.executable, "-c", script, str(data / "report_fixture_results.json"),
                          str(data / "report_fixture_runs.csv"), str(tmp_path)],
                         capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == []
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    assert page.count('<img class="plot" src="data:image/svg+xml;base64,') == 2
    assert "no runs &lt;here&gt;" in page and "a caption" in page and "<text>given" not in page


# --------------------------------------------------------------------------- cache keys


def _edited(monkeypatch: pytest.MonkeyPatch, module: str) -> None:
    """Make the fingerprint see `module`'s source as edited (as a new process would)."""
    from audit import cache

    real = cache._module_code.__wrapped__

    def code(name: str):
        source, imports = real(name)
        return ("0" * 64 if name == module else source), imports

    cache.code_fingerprint.cache_clear()
    monkeypatch.setattr(cache, "_module_code", code)
    monkeypatch.setattr(cache, "code_fingerprint", cache.code_fingerprint.__wrapped__)


@pytest.mark.parametrize(("module", "changes"), [
    ("audit.domains.gridworld.tracking", True),  # the controller the figure simulates
    ("audit.domains.gridworld.figures.tracking", True),
    ("audit.domains.gridworld.figures.common", True),
    ("audit.figures", True),
    ("audit.drawing", True),
    ("audit.domains.gridworld.figures.routes", False),  # another figure's module
    ("audit.domains.gridworld.dqn", False),  # nothing the tracking figure draws with
])
def test_a_figure_key_names_the_code_that_draws_it(monkeypatch: pytest.MonkeyPatch,
                                                   module: str, changes: bool) -> None:
    from audit.cache import code_fingerprint
    from audit.figures import figure_key

    fn = get_figure("tracking")
    data = {"claim": "c", "conditions": [[]]}
    code_fingerprint.cache_clear()
    before = figure_key("tracking", {}, data, fn)
    _edited(monkeypatch, module)
    assert (figure_key("tracking", {}, data, fn) != before) is changes
    monkeypatch.undo()
    code_fingerprint.cache_clear()


def test_no_solver_code_fingerprint_names_the_figure_code() -> None:
    # An edit to the figure stage or a figure must not invalidate any cached run.
    from audit.cache import code_modules
    from audit.plugins import solvers

    infos = solvers()
    assert {"astar", "tracking", "q_learning", "cliff_sarsa"} <= set(infos)
    for info in infos.values():
        modules = set(code_modules(module_of(info.fn)))
        assert not {m for m in modules if m in ("audit.figures", "audit.drawing", "audit.charts")
                    or ".figures" in m}, info.name


# =========================================================================== generic kinds


def _result(**fields) -> FigureResult:
    base = {"kind": "value", "verdict": None, "metric": "turns", "unit": None,
            "observed": None, "published": None, "band": None, "ci": None, "items": (),
            "evidence": {}}
    return FigureResult(**{**base, **fields})


ITEMS = tuple({"label": f"map {i}", "condition": c, "value": v, "part": p}
              for i, (c, v, p) in enumerate([("a", 3.0, "x"), ("b", 4.0, "x"),
                                             ("a", 5.0, "y"), ("b", 6.0, "z")], 1))


def test_band_plots_items_against_the_band_and_nothing_without_data():
    from audit.charts import band_figure

    fig = band_figure(_input("band", result=_result(items=ITEMS, band=(2.0, None),
                                                    observed=4.5, ci=(4.0, 5.0))))
    (ax,) = fig.axes
    points = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert [list(ln.get_ydata()) for ln in points] == [[3.0, 5.0], [4.0, 6.0]]
    assert band_figure(_input("band")) is None


@pytest.mark.parametrize("ci", [(0.72, 0.9999999999999999), (1.2, 1.5)])
def test_band_plot_draws_an_interval_that_does_not_hold_its_estimate(ci):
    # Found from outside: 30 of 30 successes had a Wilson upper end just below 1, and the
    # plot failed ("'yerr' must not contain negative values"); a bootstrap interval can
    # miss its estimate outright.
    from audit.charts import band_figure

    fig = band_figure(_input("band", result=_result(items=ITEMS, band=(0.5, 1.0),
                                                    observed=1.0, ci=ci)))
    assert fig is not None and fig.axes


def test_an_all_of_claims_band_plot_gives_each_part_its_own_panel_and_band():
    # Found from outside: one axis held a distance (18.73), a difference of turns (-1) and
    # published items, with no band drawn.
    from audit.charts import band_figure
    from audit.figures import _band_result

    parts = [
        {"label": "distance", "kind": "value", "metric": "distance", "observed": 18.73,
         "band": [18.0, 19.0], "evidence": {"ci": [18.73, 18.73]},
         "items": [{"label": "map 1", "condition": "pi", "value": 18.73}]},
        {"label": "turns", "kind": "comparison", "metric": "turns", "observed": -1.0,
         "band": [None, 0.0], "evidence": {"ci": [-1.5, -0.5]},
         "items": [{"label": "map 1 vs a", "condition": "a", "value": -1.0}]},
    ]
    result = _band_result(_result(kind="all", items=ITEMS, evidence={"parts": parts}))
    assert [p["metric"] for p in result.evidence["parts"]] == ["distance", "turns"]
    fig = band_figure(_input("band", result=result))
    assert len(fig.axes) == 2
    for ax, want in zip(fig.axes, ((18.0, 19.0), (None, 0.0)), strict=True):
        (span,) = list(ax.patches)  # the band, shaded in every panel
        low, high = span.get_y(), span.get_y() + span.get_height()
        assert want[1] == high and (want[0] is None or want[0] == low)
    assert [ax.get_ylabel() for ax in fig.axes] == ["distance", "turns"]


def test_a_parts_plot_keeps_its_titles_and_labels_inside_the_picture():
    # Found from outside: 16 of the library's 47 plots cut their first panel's title off at
    # the top (its baseline at y = -0.7) and about 20 their y labels at the left.
    from audit.charts import band_figure
    from audit.drawing import to_svg
    from audit.figures import _band_result

    parts = [{"label": "the learned greedy route reaches the goal on every map", "kind": "value",
              "metric": "late_return", "observed": 1.0, "band": [0.9, 1.0],
              "evidence": {"ci": [0.95, 1.0]},
              "items": [{"label": "map 1", "condition": "a", "value": 1.0}]},
             {"label": "visits", "kind": "value", "metric": "visits", "observed": 101103.0,
              "band": [0, 1e9], "evidence": {"ci": [100000.0, 102000.0]},
              "items": [{"label": "map 1", "condition": "a", "value": 101103.0}]}]
    result = _band_result(_result(kind="all", evidence={"parts": parts}))
    svg = to_svg(band_figure(_input("band", result=result)))
    texts = re.findall(r'<text style="font-size: ([\d.]+)px[^"]*" x="([-\d.]+)" y="([-\d.]+)"'
                       r'[^>]*>([^<]*)<', svg)
    (title,) = [(float(f), float(y)) for f, _, y, t in texts if t.startswith("the learned")]
    assert title[1] - title[0] >= 0  # its top inside the picture
    (ylabel,) = [(float(f), float(x)) for f, x, _, t in texts if t == "late_return"]
    assert ylabel[1] - ylabel[0] >= 0  # drawn turned, its glyphs left of x


def test_a_two_sided_sensitivity_plot_shades_the_region_beyond_its_band():
    # Found from outside: [-1, 1] was shaded as the band an observed 3 had to be inside.
    from audit.charts import band_figure

    items = ({"label": "map 1", "condition": "x", "value": 3.0},)
    fig = band_figure(_input("band", result=_result(kind="sensitivity", items=items,
                                                    band=(-1.0, 1.0), observed=3.0)))
    (ax,) = fig.axes
    spans = sorted((p.get_y(), p.get_y() + p.get_height()) for p in ax.patches)
    assert len(spans) == 2 and spans[0][1] == -1.0 and spans[1][0] == 1.0


def test_a_one_sided_interval_is_drawn_to_the_axis_edge():
    # Found from outside: a min's interval (−∞, 17] was left out of its plot, the observed
    # 17 drawn alone inside its band [14, 48] beside a verdict of inconclusive.
    from audit.charts import band_figure

    items = ({"label": "map 1", "condition": "a", "value": 17.0},)
    fig = band_figure(_input("band", result=_result(items=items, band=(14.0, 48.0),
                                                    observed=17.0, ci=(None, 17.0))))
    (ax,) = fig.axes
    (bar,) = [c for c in ax.collections if len(c.get_segments())]
    ys = [y for seg in bar.get_segments() for _, y in seg]
    assert min(ys) == ax.get_ylim()[0] and max(ys) == 17.0


def test_band_ticks_read_the_values_not_an_offset():
    # Found from outside: a length of exactly 24 in a band [23.995, 24.005] was drawn with
    # ticks -0.005..0.005 and an offset "+2.4e1" cut off at the top: it read as about 0.
    from audit.charts import band_figure

    items = ({"label": "map 1", "condition": "a", "value": 24.0},)
    fig = band_figure(_input("band", result=_result(items=items, band=(23.995, 24.005),
                                                    observed=24.0)))
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()  # tick labels are formatted at drawing
    (ax,) = fig.axes
    assert ax.yaxis.get_major_formatter().get_offset() == ""
    assert "24.000" in [t.get_text() for t in ax.get_yticklabels()]
    assert all(23.9 < t < 24.1 for t in ax.get_yticks())


SIGNIFICANCE = _result(
    kind="significance", observed=0.05, ci=(0.0004, 0.0996),
    items=({"label": "map 1", "condition": "a", "value": 0.85},
           {"label": "map 1", "condition": "b", "value": 0.8},
           {"label": "map 2", "condition": "a", "value": 0.65},
           {"label": "map 2", "condition": "b", "value": 0.6}))


def test_the_difference_of_a_significance_claim_has_its_own_axis():
    from audit.charts import band_figure

    fig = band_figure(_input("band", result=SIGNIFICANCE))
    values, difference = fig.axes[:2]
    assert len(fig.axes) == 2
    lo, hi = difference.get_ylim()
    assert lo <= 0.0 and 0.0996 <= hi < 0.6  # the difference's scale, not the accuracies'
    assert values.get_ylim()[1] >= 0.85
    import dataclasses

    one = band_figure(_input("band", result=dataclasses.replace(SIGNIFICANCE, kind="value")))
    assert len(one.axes) == 1


def test_a_band_plot_without_labels_warns_nothing():
    import warnings

    from audit.charts import band_figure

    result = _result(items=({"label": "m", "value": 1.0},))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert render(_input("band", result=result), fn=band_figure).startswith("<svg")


def test_bars_draw_the_groups_asked_for_and_refuse_none():
    from audit.charts import bars_figure

    fig = bars_figure(_input("bars", result=_result(items=ITEMS), group="part",
                             groups=["x", "z"]))
    (ax,) = fig.axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["x", "z"]
    with pytest.raises(FigureError, match="no items with numeric values"):
        bars_figure(_input("bars", result=_result(items=ITEMS), group="part", groups=["q"]))


def _learner(name: str, episodes: int, init: str, successes: list[float], *,
             keys: list[str] | None = None, claim_id: str = "c") -> FigureCondition:
    runs = tuple(FigureRun(keys[i] if keys else f"{name}-{i}", i, None, 0.1,
                           {"success": s, "episodes": episodes})
                 for i, s in enumerate(successes))
    return FigureCondition(claim_id, name, name, "toy_learner", False,
                           {"episodes": episodes, "init": init},
                           (FigureInstance(1, "map 1", "d1", None, runs),))


def test_curve_draws_mean_and_sem_per_group_counting_a_shared_run_once():
    from audit.charts import curve_figure

    conds = [_learner("h100", 100, "heuristic", [1.0, 0.0, 1.0]),
             _learner("z100", 100, "zero", [0.0, 0.0, 1.0]),
             _learner("h200", 200, "heuristic", [1.0, 1.0, 1.0]),
             # Another claim's condition with the same runs: counted once.
             _learner("h200 again", 200, "heuristic", [1.0, 1.0, 1.0],
                      keys=["h200-0", "h200-1", "h200-2"], claim_id="other")]
    fig = curve_figure(_input("curve", *conds, x="episodes", y="success", group="init"))
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["init=heuristic", "init=zero"]
    # Found from outside (Figure 4): the legend covered a line's last point and its error
    # bar, and its short handles drew a dashed line as solid. It sits beside the axes now.
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    legend = ax.get_legend()
    assert legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1
    assert legend.handlelength >= 3
    heuristic = next(ln for ln in ax.lines if len(ln.get_xdata()) == 2)
    assert list(heuristic.get_xdata()) == [100, 200]
    assert list(heuristic.get_ydata()) == pytest.approx([2 / 3, 1.0])
    with pytest.raises(FigureError, match="option 'y' is required"):
        curve_figure(_input("curve", *conds, x="episodes"))
    with pytest.raises(FigureError, match="'slip' is neither a metric of the runs nor"):
        curve_figure(_input("curve", *conds, x="slip", y="success"))
    with pytest.raises(FigureError, match="no runs to draw"):
        curve_figure(_input("curve", *conds, x="episodes", y="success", solver="dqn"))


def test_break_even_reads_its_costs_from_the_evidence():
    from audit.charts import break_even_figure

    result = _result(evidence={"train": 800.0, "replan": 10.0})
    fig = break_even_figure(_input("break_even", result=result, one_off="train",
                                   per_use="replan"))
    (ax,) = fig.axes
    assert "break-even ≈ 80" in [t.get_text() for t in ax.texts]
    with pytest.raises(FigureError, match="'per_use' must be a number or an evidence key"):
        break_even_figure(_input("break_even", result=result, one_off=1, per_use="nope"))


@pytest.mark.parametrize("kind", ["bars", "curve", "break_even"])
def test_generic_kinds_render_deterministic_svg(kind):
    result = _result(items=ITEMS, evidence={"a": 80.0, "b": 1.0})
    conds = [_learner("h", 100, "heuristic", [1.0, 0.0])]
    options = {"bars": {}, "curve": {"x": "episodes", "y": "success"},
               "break_even": {"one_off": "a", "per_use": "b"}}[kind]
    figure = _input(kind, *conds, result=result, **options)
    first = render(figure)
    assert first.startswith("<svg ") and first == render(figure)


# =========================================================================== grid world


def test_the_grid_worlds_figures_are_registered_through_the_plugin_api():
    for name, fn in (("routes", routes.routes_figure),
                     ("tracking", tracking.tracking_figure),
                     ("scaling", scaling.scaling_figure)):
        assert get_figure(name) is fn
        assert name in plugin_figures()


@pytest.mark.parametrize("module", [common, routes, tracking, scaling])
def test_public_names_are_curated(module):
    assert len(module.__all__) == len(set(module.__all__))
    assert set(module.__all__) <= set(dir(module))


# ----------------------------------------------------------------------------- routes


def test_routes_renders_every_map_and_condition_deterministically(routes_input):
    svg = render(routes_input)
    assert svg.startswith("<svg") and svg == render(routes_input)
    text = _svg_text(svg)
    for label in ("policy iteration", "A*(8)", "map 1", "map 2", "start", "goal"):
        assert label in text
    # Each panel's key gives each route's length and turns, from the runs.
    for cond in routes_input.conditions:
        for run in cond.runs():
            assert f"length {run.value('distance'):.2f}" in text
            assert f"{int(run.value('turns'))} turn" in text


def test_routes_draws_each_path_through_its_cells_slightly_off_centre(routes_input):
    fig = routes.routes_figure(routes_input)
    panel = fig.axes[0]  # map 1
    lines = [ln for ln in panel.lines if len(ln.get_xdata()) > 2]
    assert len(lines) == 2
    for line, cond in zip(lines, routes_input.conditions, strict=True):
        path = cond.instances[0].runs[0].output("path")
        centres = np.array(path, float)[:, ::-1] + 0.5
        drawn = np.column_stack((line.get_xdata(), line.get_ydata()))
        off = np.hypot(*(drawn - centres).T)
        assert off.max() < 0.4 and off.max() > 0  # off centre, but inside the cell
    assert lines[0].get_color() != lines[1].get_color()
    assert lines[0].get_linestyle() != lines[1].get_linestyle()


def test_offset_keeps_parallel_routes_a_constant_distance_apart():
    # An L with a diagonal leg: every segment of the shifted line is |d| from the original.
    xy = np.array([[0.5, 0.5], [3.5, 0.5], [5.5, 2.5], [5.5, 6.5]])
    d = 0.15
    out = common.offset_polyline(xy, d)
    for a, b, a2 in zip(xy[:-1], xy[1:], out[:-1], strict=True):
        u = (b - a) / np.hypot(*(b - a))
        w = a2 - a
        assert abs(abs(u[0] * w[1] - u[1] * w[0]) - d) < 1e-12


def test_routes_options_conditions_and_maps(routes_input):
    def again(**options):
        return FigureInput("c", "routes", options, routes_input.conditions, NO_RESULT)

    fig = routes.routes_figure(again(conditions=["astar"], maps=["map 2"]))
    (panel,) = [ax for ax in fig.axes if ax.get_title(loc="left")]
    assert panel.get_title(loc="left") == "map 2"
    assert len([ln for ln in panel.lines if len(ln.get_xdata()) > 2]) == 1
    fig = routes.routes_figure(again(maps=[{"builtin": {"map": 2}}]))  # a spec, by content
    assert [ax.get_title(loc="left") for ax in fig.axes if ax.get_title(loc="left")] == [
        "map 2"]
    with pytest.raises(FigureError, match=r"'conditions' must name .*got 'dqn'"):
        routes.routes_figure(again(conditions=["dqn"]))
    with pytest.raises(FigureError, match=r"'maps' must name .*got 'map 4'"):
        routes.routes_figure(again(maps=["map 4"]))
    with pytest.raises(FigureError, match=r"option must be one of .*got 'colour'"):
        routes.routes_figure(again(colour="red"))


def test_routes_on_inline_and_dynamic_maps():
    maps = [INLINE, DYNAMIC]
    figure = _input("routes", _cond("pi", "policy_iteration", maps, "PI"),
                    _cond("a4", "astar", maps, "A*(4)", actions=4))
    text = _svg_text(render(figure))
    assert "moving obstacle's cycle" in text and "ascii" in text and "map 3 dyn" in text


def test_routes_draw_deterministic_conditions_unless_named():
    dqn = _cond("dqn", "q_learning", [MAP1], "Q-learning", seeds=2, episodes=30)
    with pytest.raises(FigureError, match="no deterministic runs with a path"):
        routes.routes_figure(_input("routes", dqn))
    fig = routes.routes_figure(_input("routes", dqn, conditions=["dqn"]))
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert any(t.endswith("(seed 0)") for t in texts)  # the first seed's route


def test_routes_without_runs_is_a_clear_error():
    failed = FigureCondition("c", "pi", "PI", "policy_iteration", True, {}, (
        FigureInstance(1, "map 1", "d", resolve_map(1), (FigureRun("k", None, "boom", 0.0),)),))
    with pytest.raises(FigureError, match=r"routes: claim 'c' has no deterministic runs"):
        routes.routes_figure(_input("routes", failed))


# --------------------------------------------------------------------------- tracking


def test_tracking_renders_deterministically_and_matches_the_runs(tracking_input):
    svg = render(tracking_input)
    assert svg == render(tracking_input)
    text = _svg_text(svg)
    assert "PI tracked" in text and "A*(8) tracked" in text
    assert "speed v (m/s)" in text and "heading θ (°)" in text
    fig = tracking.tracking_figure(tracking_input)
    grid_ax, v_ax, th_ax = fig.axes[:3]
    goal_x, goal_y = 9.5, 9.5  # map 1's goal cell (9, 9), at its centre
    for k, cond in enumerate(tracking_input.conditions):
        (run,) = cond.runs()
        traj = grid_ax.lines[k]  # trajectories first, then the start and goal markers
        assert abs(traj.get_xdata()[-1] - goal_x) < 0.05
        assert abs(traj.get_ydata()[-1] - goal_y) < 0.05
        speed = [ln for ln in v_ax.lines if len(ln.get_xdata()) > 1][k]
        # Tracking the stored path again gives the stored time to goal.
        assert speed.get_xdata()[-1] == pytest.approx(run.value("time_to_goal"))
        heading = [ln for ln in th_ax.lines if len(ln.get_xdata()) > 1][k]
        assert heading.get_ydata()[-1] % 360 == pytest.approx(90, abs=1)  # last move: down
    assert len(fig.axes) == 3


@pytest.mark.parametrize("params", [{}, {"start_dy": 0.3, "start_dtheta": 0.4},
                                    {"v_max": 0.3, "start_dx": -0.2}])
def test_the_figures_simulation_is_the_runs(params):
    # The figure tracks the path again under the run's parameters, start offsets included
    # (the figure before tracked it from the cell's centre whatever the run's offset).
    (inst,) = _cond("t", "tracking", [MAP2], planner="astar", actions=8, **params).instances
    (run,) = inst.runs
    merged = {**dict(get_solver("tracking").defaults), "planner": "astar", "actions": 8,
              **params}
    again = tracking.simulate(run.output("path"), merged)
    for name in ("time_to_goal", "peak_error", "mean_error", "effort"):
        assert getattr(again, name) == pytest.approx(run.value(name)), name
    if any(k.startswith("start_") for k in params):
        centred = tracking.simulate(run.output("path"),
                                    {k: v for k, v in merged.items()
                                     if not k.startswith("start_")})
        assert centred.peak_error != pytest.approx(again.peak_error)


def test_tracking_needs_tracking_runs(routes_input):
    with pytest.raises(FigureError, match="no tracking runs with a path"):
        tracking.tracking_figure(FigureInput("c", "tracking", {}, routes_input.conditions,
                                             NO_RESULT))


# ---------------------------------------------------------------------------- scaling


def _means(cond: FigureCondition, metric: str = "expanded") -> dict[int, float]:
    per: dict[int, list[float]] = {}
    for inst in cond.instances:
        for run in inst.runs:
            per.setdefault(inst.instance.shape[0], []).append(run.value(metric))
    return {n: float(np.mean(v)) for n, v in sorted(per.items())}


def test_scaling_fits_growth_exponents_per_solver_line(scaling_input):
    svg = render(scaling_input)
    assert svg == render(scaling_input)
    (ax,) = scaling.scaling_figure(scaling_input).axes
    assert ax.get_xscale() == ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(labels) == 2 and labels[0].startswith("A*(4)") and labels[1].startswith("A*(8)")
    for label, cond in zip(labels, scaling_input.conditions, strict=True):
        means = _means(cond)
        slope = np.polyfit(np.log(list(means)), np.log(list(means.values())), 1)[0]
        assert f"n^{{{slope:.2f}}}" in label
    assert ax.get_ylabel() == "nodes expanded"


def test_scaling_legend_gives_the_exponents_interval_from_stats(scaling_input):
    from audit.stats import growth_exponent

    (ax,) = scaling.scaling_figure(scaling_input).axes
    label = ax.get_legend().get_texts()[1].get_text()  # A*(8)
    means = _means(scaling_input.conditions[1])
    fit = growth_exponent(np.array(list(means), float), np.array(list(means.values())))
    assert label.endswith(f"n^{{{fit.exponent:.2f}}}$ ± {(fit.ci[1] - fit.ci[0]) / 2:.2f}")
    again = FigureInput("c", "scaling", {"fit": False}, scaling_input.conditions,
                        scaling_input.result)
    (ax,) = scaling.scaling_figure(again).axes
    assert "n^" not in ax.get_legend().get_texts()[1].get_text()


def test_scaling_metric_list_gives_one_panel_each_and_checks_names(scaling_input):
    def again(**options):
        return FigureInput("c", "scaling", options, scaling_input.conditions,
                           scaling_input.result)

    fig = scaling.scaling_figure(again(metric=["expanded", "seconds"]))
    assert [ax.get_ylabel() for ax in fig.axes] == ["nodes expanded", "wall time (s)"]
    with pytest.raises(FigureError, match=r"'metric' must be a metric of the claim's runs.*"
                                          r"got 'sweeps'"):
        scaling.scaling_figure(again(metric="sweeps"))


def test_scaling_by_label_joins_conditions_whose_budget_grows_with_the_map():
    small, large = SCALING_MAPS[:2], SCALING_MAPS[2:3]  # scaled map 1 at 10, 20 | at 40
    a = _cond("a", "astar", small, "A* budget", actions=8)
    b = _cond("b", "astar", large, "A* budget", actions=8, tie_break="fifo")
    result = _result(metric="expanded")
    (ax,) = scaling.scaling_figure(_input("scaling", a, b, result=result, by="solver")).axes
    assert len(ax.get_legend().get_texts()) == 2  # split by the varying tie_break
    (ax,) = scaling.scaling_figure(_input("scaling", a, b, result=result, by="label",
                                          aggregate="median")).axes
    (label,) = [t.get_text() for t in ax.get_legend().get_texts()]
    assert label.startswith("A* budget") and " ± " in label  # three sizes: one fitted line
    with pytest.raises(FigureError, match="'aggregate' must be 'mean' or 'median'"):
        scaling.scaling_figure(_input("scaling", a, b, aggregate="max"))
    with pytest.raises(FigureError, match="'by' must be 'solver', 'condition' or 'label'"):
        scaling.scaling_figure(_input("scaling", a, b, by="map"))


def test_scaling_draws_a_run_two_conditions_share_once():
    a = _cond("a", "astar", SCALING_MAPS[:3], "one", actions=8)
    twin = FigureCondition("c", "twin", "one", a.solver, a.deterministic, a.params,
                           a.instances)
    result = _result(metric="expanded")
    for by in ("solver", "label"):
        (ax,) = scaling.scaling_figure(_input("scaling", a, twin, result=result, by=by)).axes
        faint = [ln for ln in ax.lines if ln.get_alpha() == 0.35]
        assert [len(ln.get_xdata()) for ln in faint] == [3], by


def test_engine_figures_are_the_domains_figures(write_claim, header):
    path = write_claim(header + """
id: fig-engine
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, {ascii: "S..#..\\n.#.#..\\n.#...G\\n"}]}
  astar: {solver: astar, maps: [1, {ascii: "S..#..\\n.#.#..\\n.#...G\\n"}], params: {actions: 8}}
method: pi
baseline: astar
metric: turns
difference: relative_reduction
per: map
require: every
expect: {range: [0, 100], reason: Any reduction.}
figures: [{kind: routes, options: {title: Routes, caption: Both routes.}}]
""")
    _, drawn = _verify(spec.load_claims([path]))
    band, fig = drawn["fig-engine"]
    assert (fig.kind, fig.title, fig.caption, fig.index, fig.error) == (
        "routes", "Routes", "Both routes.", 0, None)
    assert "map 1" in _svg_text(fig.svg) and "ascii" in _svg_text(fig.svg)
    assert fig.svg.startswith('<svg role="img" aria-label="Routes"')
    assert isinstance(band, RenderedFigure) and band.index is None


def test_figures_drawn_on_worker_processes_are_the_figures_drawn_here(write_claim,
                                                                       header) -> None:
    # A cold audit drew its figures one after another with every worker idle; drawn on the
    # workers (issue 19), each figure and each figure's error must be what the parent draws.
    from audit import figures as stage

    figs = "[{kind: bars}, {kind: bars, options: {group: part, groups: [q]}}]"
    claims = spec.load_claims([write_claim(_claim_text(header, f"toy-fig-{i}", figs))
                               for i in range(4)])
    assert stage.PARALLEL_FIGURES <= 4 * 3  # enough misses to go to the workers
    drawn: dict[int, dict] = {}
    for workers in (1, 2):
        drawn[workers] = {}
        engine.verify(claims, cache=Cache(enabled=False), jobs=workers,
                      on_figures=drawn[workers].update)
    assert drawn[1] == drawn[2]
    kinds = [(f.kind, f.error is None) for f in drawn[2]["toy-fig-0"]]
    assert kinds == [("band", True), ("bars", True), ("bars", False)]
