"""Tests for audit.domains.gridworld.figures: the routes, tracking and scaling figures."""

from __future__ import annotations

import hashlib
import json
import re

import numpy as np
import pandas as pd
import pytest

from audit.cache import canonical_json
from audit.domains.gridworld import figures as gw_figures
from audit.domains.gridworld.maps import map_label, resolve_map
from audit.plugins import figures, get_figure, get_solver
from audit.report.figures import render_figure

MAP1, MAP2 = 1, 2
DYNAMIC = {"builtin": {"map": 3, "dynamic": True}}
INLINE = {"ascii": "S..#..\n.#.#..\n.#...G\n"}


def _row(solver: str, spec, claim_id: str, **params) -> dict:
    """Run a solver through the registry and return its runs-table row, as the engine does."""
    info = get_solver(solver)
    grid = resolve_map(spec)
    merged = {**dict(info.defaults), **params}
    metrics = info.fn(grid, seed=None, **merged)
    run_id = hashlib.sha256(canonical_json([solver, grid.digest(), merged]).encode()).hexdigest()
    row = {"run_id": run_id[:16], "claim_ids": claim_id, "solver": solver,
           "instance": map_label(spec), "params": canonical_json(merged), "seed": None,
           "cache_hit": False, "instance_digest": grid.digest(), "seconds": 0.01, "error": None}
    for k, v in metrics.items():
        row[k] = json.dumps(v) if isinstance(v, list) else v
    return row


def _table(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    df["seed"] = df["seed"].astype("Int64")
    return df


def _claim(claim_id: str, df: pd.DataFrame, conditions: dict | None = None, **extra) -> dict:
    claim = {"id": claim_id, "runs": list(df["run_id"]), "metric": "turns", **extra}
    if conditions is not None:
        claim["conditions"] = conditions
    return claim


def _cond(solver: str, maps: list, label: str, **params) -> dict:
    return {"solver": solver, "maps": maps, "label": label, "params": params}


@pytest.fixture(scope="module")
def routes_data() -> tuple[pd.DataFrame, dict]:
    maps = [MAP1, MAP2]
    rows = [_row("policy_iteration", m, "c-routes") for m in maps]
    rows += [_row("astar", m, "c-routes", actions=8) for m in maps]
    df = _table(rows)
    conditions = {"pi": _cond("policy_iteration", maps, "policy iteration"),
                  "astar8": _cond("astar", maps, "A*(8)", actions=8)}
    return df, _claim("c-routes", df, conditions)


@pytest.fixture(scope="module")
def tracking_data() -> tuple[pd.DataFrame, dict]:
    rows = [_row("tracking", MAP1, "c-track", planner="policy_iteration"),
            _row("tracking", MAP1, "c-track", planner="astar", actions=8)]
    df = _table(rows)
    conditions = {"pi": _cond("tracking", [MAP1], "PI tracked", planner="policy_iteration"),
                  "astar": _cond("tracking", [MAP1], "A*(8) tracked", planner="astar",
                                 actions=8)}
    return df, _claim("c-track", df, conditions, metric="time_to_goal")


SCALING_MAPS = [{"scaled": {"map": 1, "size": n}} for n in (10, 20, 40)] + [
    {"random": {"size": n, "density": 0.2, "seed": 1}} for n in (10, 20, 40)]
SIZES = {resolve_map(m).digest(): resolve_map(m).shape[0] for m in SCALING_MAPS}


@pytest.fixture(scope="module")
def scaling_data() -> tuple[pd.DataFrame, dict]:
    maps = SCALING_MAPS
    rows = [_row("astar", m, "c-scale", actions=a) for a in (4, 8) for m in maps]
    df = _table(rows)
    return df, _claim("c-scale", df, None, metric="expanded")


def _svg_text(svg: str) -> str:
    """Return the text drawn in an SVG (fonttype none keeps labels as <text> elements)."""
    return " ".join(re.findall(r">([^<>]+)</text>", svg))


# ------------------------------------------------------------------------ registration


def test_figures_are_registered_through_the_plugin_api():
    for name, fn in (("routes", gw_figures.routes_figure),
                     ("tracking", gw_figures.tracking_figure),
                     ("scaling", gw_figures.scaling_figure)):
        assert get_figure(name) is fn
        assert name in figures()


def test_all_names_are_public():
    assert set(gw_figures.__all__) <= set(dir(gw_figures))


# ----------------------------------------------------------------------------- routes


def test_routes_renders_every_map_and_condition_deterministically(routes_data):
    df, claim = routes_data
    svg = render_figure("routes", df, claim)
    assert svg.startswith("<svg") and svg == render_figure("routes", df, claim)
    text = _svg_text(svg)
    for label in ("policy iteration", "A*(8)", "map 1", "map 2", "start", "goal"):
        assert label in text
    # Each panel's key gives each route's length and turns, from the runs table.
    for _, row in df.iterrows():
        assert f"length {row['distance']:.2f}" in text
        turns = int(row["turns"])
        assert f"{turns} turn" in text


def test_routes_draws_each_path_through_its_cells_slightly_off_centre(routes_data):
    df, claim = routes_data
    fig = gw_figures.routes_figure(df, claim)
    panel = fig.axes[0]  # map 1
    routes = [ln for ln in panel.lines if len(ln.get_xdata()) > 2]
    assert len(routes) == 2
    for line, solver in zip(routes, ("policy_iteration", "astar"), strict=True):
        mine = df[(df["solver"] == solver) & (df["instance"] == "map 1")]
        path = json.loads(mine["path"].iloc[0])
        centres = np.array(path, float)[:, ::-1] + 0.5
        drawn = np.column_stack((line.get_xdata(), line.get_ydata()))
        off = np.hypot(*(drawn - centres).T)
        assert off.max() < 0.4 and off.max() > 0  # off centre, but inside the cell
    assert routes[0].get_color() != routes[1].get_color()
    assert routes[0].get_linestyle() != routes[1].get_linestyle()


def test_offset_keeps_parallel_routes_a_constant_distance_apart():
    # An L with a diagonal leg: every segment of the shifted line is |d| from the original.
    xy = np.array([[0.5, 0.5], [3.5, 0.5], [5.5, 2.5], [5.5, 6.5]])
    d = 0.15
    out = gw_figures._offset_polyline(xy, d)
    for a, b, a2 in zip(xy[:-1], xy[1:], out[:-1], strict=True):
        u = (b - a) / np.hypot(*(b - a))
        w = a2 - a
        assert abs(abs(u[0] * w[1] - u[1] * w[0]) - d) < 1e-12


def test_routes_from_map_labels_alone(routes_data):
    # A results file without conditions or yaml: the maps come from the runs' labels.
    df, claim = routes_data
    bare = {"id": claim["id"], "runs": claim["runs"]}
    text = _svg_text(render_figure("routes", df, bare))
    assert "map 1" in text and "A*(8)" in text and "policy iteration" in text


def test_routes_reads_conditions_from_the_claim_yaml(routes_data):
    df, claim = routes_data
    yaml_text = """
id: c-routes
conditions:
  pi: {solver: policy_iteration, maps: [1, 2], label: "PI (yaml)"}
  astar8: {solver: astar, maps: [1, 2], params: {actions: 8}, label: "A* eight"}
"""
    text = _svg_text(render_figure("routes", df, {"id": "c-routes", "runs": claim["runs"],
                                                  "yaml": yaml_text}))
    assert "PI (yaml)" in text and "A* eight" in text


def test_routes_option_conditions_and_maps(routes_data):
    df, claim = routes_data
    fig = gw_figures.routes_figure(df, claim, conditions=["astar"], maps=["map 2"])
    (panel,) = [ax for ax in fig.axes if ax.get_title(loc="left")]
    assert panel.get_title(loc="left") == "map 2"
    assert len([ln for ln in panel.lines if len(ln.get_xdata()) > 2]) == 1
    with pytest.raises(ValueError, match=r"'conditions' must name .*got 'dqn'"):
        gw_figures.routes_figure(df, claim, conditions=["dqn"])
    with pytest.raises(ValueError, match=r"'maps' must name .*got 'map 4'"):
        gw_figures.routes_figure(df, claim, maps=["map 4"])
    with pytest.raises(ValueError, match=r"option must be one of .*got 'colour'"):
        gw_figures.routes_figure(df, claim, colour="red")


def test_routes_on_inline_and_dynamic_maps():
    rows = [_row(s, m, "c-odd", **p) for m in (INLINE, DYNAMIC)
            for s, p in (("policy_iteration", {}), ("astar", {"actions": 4}))]
    df = _table(rows)
    conditions = {"pi": _cond("policy_iteration", [INLINE, DYNAMIC], "PI"),
                  "a4": _cond("astar", [INLINE, DYNAMIC], "A*(4)", actions=4)}
    svg = render_figure("routes", df, _claim("c-odd", df, conditions))
    text = _svg_text(svg)
    assert "moving obstacle's cycle" in text and "ascii" in text and "map 3 dyn" in text


# --------------------------------------------------------------------------- tracking


def test_tracking_renders_deterministically_and_matches_the_runs(tracking_data):
    df, claim = tracking_data
    svg = render_figure("tracking", df, claim)
    assert svg == render_figure("tracking", df, claim)
    text = _svg_text(svg)
    assert "PI tracked" in text and "A*(8) tracked" in text
    assert "speed v (m/s)" in text and "heading θ (°)" in text
    fig = gw_figures.tracking_figure(df, claim)
    grid_ax, v_ax, th_ax = fig.axes[:3]
    goal_x, goal_y = 9.5, 9.5  # map 1's goal cell (9, 9), at its centre
    for k, row in enumerate(df.itertuples()):
        traj = grid_ax.lines[k]  # trajectories first, then the start and goal markers
        assert abs(traj.get_xdata()[-1] - goal_x) < 0.05
        assert abs(traj.get_ydata()[-1] - goal_y) < 0.05
        speed = [ln for ln in v_ax.lines if len(ln.get_xdata()) > 1][k]
        # Re-tracking the stored path gives the stored time to goal.
        assert speed.get_xdata()[-1] == pytest.approx(row.time_to_goal)
        heading = [ln for ln in th_ax.lines if len(ln.get_xdata()) > 1][k]
        assert heading.get_ydata()[-1] % 360 == pytest.approx(90, abs=1)  # last move: down
    assert len(fig.axes) == 3


def test_tracking_needs_tracking_runs(routes_data):
    df, claim = routes_data
    with pytest.raises(ValueError, match="no tracking runs"):
        render_figure("tracking", df, claim)


# ---------------------------------------------------------------------------- scaling


def test_scaling_fits_growth_exponents_per_solver_line(scaling_data):
    df, claim = scaling_data
    svg = render_figure("scaling", df, claim)
    assert svg == render_figure("scaling", df, claim)
    fig = gw_figures.scaling_figure(df, claim)
    (ax,) = fig.axes
    assert ax.get_xscale() == ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(labels) == 2 and labels[0].startswith("A*(4)") and labels[1].startswith("A*(8)")
    size = df["instance_digest"].map(SIZES)
    for label, actions in zip(labels, (4, 8), strict=True):
        mine = df["params"].map(lambda p, a=actions: json.loads(p)["actions"] == a)
        means = df[mine].groupby(size[mine])["expanded"].mean()  # over the maps of a size
        slope = np.polyfit(np.log(means.index), np.log(means.values), 1)[0]
        assert f"n^{{{slope:.2f}}}" in label
    assert ax.get_ylabel() == "nodes expanded"


def test_scaling_legend_gives_the_exponents_interval_from_stats(scaling_data):
    from audit.stats import growth_exponent

    df, claim = scaling_data
    (ax,) = gw_figures.scaling_figure(df, claim).axes
    label = ax.get_legend().get_texts()[1].get_text()  # A*(8)
    mine = df["params"].map(lambda p: json.loads(p)["actions"] == 8)
    size = df["instance_digest"].map(SIZES)
    means = df[mine].groupby(size[mine])["expanded"].mean()
    fit = growth_exponent(means.index.to_numpy(float), means.to_numpy(float))
    assert label.endswith(f"n^{{{fit.exponent:.2f}}}$ ± {(fit.ci[1] - fit.ci[0]) / 2:.2f}")
    (ax,) = gw_figures.scaling_figure(df, claim, fit=False).axes
    assert "n^" not in ax.get_legend().get_texts()[1].get_text()


def test_scaling_metric_list_gives_one_panel_each_and_checks_names(scaling_data):
    df, claim = scaling_data
    fig = gw_figures.scaling_figure(df, claim, metric=["expanded", "seconds"])
    assert [ax.get_ylabel() for ax in fig.axes] == ["nodes expanded", "wall time (s)"]
    with pytest.raises(ValueError, match=r"'metric' must be a runs-table column.*got 'sweeps'"):
        gw_figures.scaling_figure(df, claim, metric="sweeps")


def test_scaling_by_label_joins_conditions_whose_budget_grows_with_the_map():
    small, large = SCALING_MAPS[:2], SCALING_MAPS[2:3]  # scaled map 1 at 10, 20 | at 40
    rows = [_row("astar", m, "c-label", actions=8) for m in small]
    rows += [_row("astar", m, "c-label", actions=8, tie_break="fifo") for m in large]
    df = _table(rows)
    conditions = {"a": _cond("astar", small, "A* budget", actions=8),
                  "b": _cond("astar", large, "A* budget", actions=8, tie_break="fifo")}
    claim = _claim("c-label", df, conditions, metric="expanded")
    (ax,) = gw_figures.scaling_figure(df, claim, by="solver").axes
    assert len(ax.get_legend().get_texts()) == 2  # split by the varying tie_break
    (ax,) = gw_figures.scaling_figure(df, claim, by="label", aggregate="median").axes
    (label,) = [t.get_text() for t in ax.get_legend().get_texts()]
    assert label.startswith("A* budget") and " ± " in label  # three sizes: one fitted line
    with pytest.raises(ValueError, match="'aggregate' must be 'mean' or 'median'"):
        gw_figures.scaling_figure(df, claim, aggregate="max")
    with pytest.raises(ValueError, match="'by' must be 'solver', 'condition' or 'label'"):
        gw_figures.scaling_figure(df, claim, by="map")


# ---------------------------------------------------------------- no runs, the engine


@pytest.mark.parametrize("kind", ["routes", "tracking", "scaling"])
def test_a_claim_without_matching_runs_is_a_clear_value_error(kind, routes_data):
    df, _ = routes_data
    claim = {"id": "nobody", "runs": ["0000000000000000"]}
    with pytest.raises(ValueError, match=rf"{kind}: claim 'nobody' has no successful runs"):
        render_figure(kind, df, claim)


def test_figures_from_the_engines_runs_table_and_its_csv(write_claim, header, tmp_path):
    from audit.engine import verify
    from audit.spec import load_claims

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
figures: [{kind: routes}]
""")
    results, runs = verify(load_claims([path]), jobs=1)
    (claim,) = results["claims"]
    svg = render_figure("routes", runs, claim)
    assert "map 1" in _svg_text(svg) and "ascii" in _svg_text(svg)
    runs.to_csv(tmp_path / "runs.csv", index=False)
    assert render_figure("routes", pd.read_csv(tmp_path / "runs.csv"), claim) == svg


# --------------------------------------------------------------------------- figure cache keys

def _edited(monkeypatch: pytest.MonkeyPatch, module: str) -> None:
    """Make the fingerprint see `module`'s source as edited (as a new process would)."""
    from audit import cache

    real = cache._module_code.__wrapped__

    def code(name: str):
        digest, imports = real(name)
        return ("0" * 64 if name == module else digest), imports

    cache.code_fingerprint.cache_clear()
    monkeypatch.setattr(cache, "_module_code", code)
    monkeypatch.setattr(cache, "code_fingerprint", cache.code_fingerprint.__wrapped__)


@pytest.mark.parametrize(("module", "changes"), [
    ("audit.domains.gridworld.tracking", True),  # the controller the figure simulates
    ("audit.domains.gridworld.figures", True),
    ("audit.report.figures", True),
    ("audit.domains.gridworld.dqn", False),  # nothing the tracking figure draws with
])
def test_a_figure_key_names_the_code_that_draws_it(monkeypatch: pytest.MonkeyPatch,
                                                   module: str, changes: bool) -> None:
    from audit.cache import code_fingerprint
    from audit.report.figures import figure_key

    fn = get_figure("tracking")
    data = {"claim": {"id": "c"}, "runs": "d" * 64}
    code_fingerprint.cache_clear()
    before = figure_key("tracking", {}, data, fn)
    _edited(monkeypatch, module)
    assert (figure_key("tracking", {}, data, fn) != before) is changes
    monkeypatch.undo()
    code_fingerprint.cache_clear()
