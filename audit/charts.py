"""The core's generic figure kinds: they need no domain code, only a `FigureInput`.

* ``band``: a claim's per-item values against its tolerance band (drawn for every claim);
* ``bars``: per-item values of the claim's outcome, grouped by ``condition``;
* ``curve``: mean ± SEM of a run metric against a parameter, one line per group;
* ``break_even``: cumulative cost of a one-off strategy against a per-use one.

Each is `fn(figure: FigureInput) -> matplotlib Figure` (band: or None, nothing to plot),
and raises `FigureError` when its input cannot be drawn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from audit.drawing import (
    BAND,
    FIGURE_MARGINS,
    FIGURE_SIZE,
    INK,
    LINESTYLES,
    MUTED,
    SERIES,
    FigureError,
    finite,
    new_figure,
    plain,
    short,
)

if TYPE_CHECKING:  # matplotlib is imported lazily, only when a figure is drawn.
    from matplotlib.figure import Figure

    from audit.figures import FigureCondition, FigureInput, FigureResult, FigureRun

__all__ = [
    "BAND_SIZE",
    "CHARTS",
    "band_figure",
    "bars_figure",
    "break_even_figure",
    "curve_figure",
]

BAND_SIZE = (4.0, 1.6)
BAND_MARGINS = {"left": 0.13, "right": 0.72, "bottom": 0.3, "top": 0.95}


def _interval(ax: Any, x: float, observed: float, ci: Any, *, capsize: float) -> None:
    """Draw an interval's bar at x, its y limits set: an open end runs to the axis' edge."""
    ymin, ymax = ax.get_ylim()
    lo = ci[0] if ci[0] is not None else ymin
    hi = ci[1] if ci[1] is not None else ymax
    # A bootstrap interval need not hold its estimate, and matplotlib refuses a negative bar.
    ax.errorbar([x], [observed], yerr=[[max(observed - lo, 0.0)], [max(hi - observed, 0.0)]],
                fmt="none", ecolor=INK, capsize=capsize, lw=1, zorder=4)
    ax.set_ylim(ymin, ymax)


def _shade(ax: Any, band: Any, kind: str | None) -> None:
    """Shade the region a claim's value must reach: its band, or outside it for a sensitivity.

    Open ends run to the axis' edge (its limits set first). A two-sided sensitivity claim's
    band [-m, m] is what the difference must leave: shaded as a band it read as the target
    (found from outside), so the two regions beyond it are shaded instead.
    """
    ymin, ymax = ax.get_ylim()
    lo = band[0] if band[0] is not None else min(ymin, band[1])
    hi = band[1] if band[1] is not None else max(ymax, band[0])
    if kind == "sensitivity" and band[0] is not None and band[1] is not None and lo == -hi < 0:
        ax.axhspan(min(ymin, lo), lo, color=BAND, alpha=0.14, lw=0, zorder=1,
                   label="|difference| ≥ m")
        ax.axhspan(hi, max(ymax, hi), color=BAND, alpha=0.14, lw=0, zorder=1)
        ax.set_ylim(ymin, ymax)
    elif hi == lo:  # a zero-width band is still drawn, as a line
        ax.axhline(lo, color=BAND, lw=1.5, alpha=0.7, zorder=1, label="band")
    else:
        ax.axhspan(lo, hi, color=BAND, alpha=0.14, lw=0, zorder=1, label="band")


def _items(result: FigureResult) -> list[dict[str, Any]]:
    """Return the outcome's items that carry a finite numeric value."""
    out = []
    for item in result.items:
        v = finite(item.get("value"))
        if v is not None:
            out.append({**item, "value": v})
    return out


def band_figure(figure: FigureInput) -> Figure | None:
    """Plot a claim's per-item values against its tolerance band; None if nothing to plot.

    A significance claim's items are each condition's values but its observed value is their
    difference: the difference, its CI and any band get an axis of their own on the right.
    """
    result, options = figure.result, figure.options
    parts = result.evidence.get("parts") if result.kind == "all" else None
    if parts:
        return _parts_figure(parts, options)
    items = _items(result)
    band = result.band
    observed = result.observed
    ci = result.ci
    if not items and observed is None:
        return None
    fig = new_figure(options.get("size", BAND_SIZE), BAND_MARGINS)
    own_axis = result.kind == "significance" and bool(items) and observed is not None
    if own_axis:
        ax, dax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [max(len(items), 2), 1.2],
                                                  "wspace": 0.7})
    else:
        ax = dax = fig.add_subplot()
    conditions = list(dict.fromkeys(str(i.get("condition") or "") for i in items))
    xs = range(len(items))
    for k, cond in enumerate(conditions):
        pts = [(x, i["value"]) for x, i in zip(xs, items, strict=True)
               if str(i.get("condition") or "") == cond]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", ms=3.5,
                color=SERIES[k % len(SERIES)], label=short(cond, 18) if cond else None, zorder=3)
    n = max(len(items), 1)
    ax.set_xlim(-0.6, n - 0.5 + (0.9 if observed is not None and not own_axis else 0))
    values = [i["value"] for i in items] if not own_axis else []
    if observed is not None:
        x_obs = 0.0 if own_axis else n + 0.2
        label = "a − b" if own_axis else "observed"
        dax.plot([x_obs], [observed], "D", ms=4, color=INK, zorder=4,
                 label=f"{label} ± CI" if ci is not None else label)
        values += [observed, *(e for e in ci or () if e is not None)]
    if own_axis:
        dax.set_xlim(-0.8, 0.8)
        dax.set_xticks([])
        dax.axhline(0.0, color=MUTED, lw=0.6, zorder=1)
        dax.set_ylabel("difference")
        values.append(0.0)
    published = finite(result.published)
    if published is not None:
        dax.axhline(published, color=MUTED, lw=0.9, ls="--", zorder=2, label="published")
        values.append(published)
    if band is not None:
        values += [v for v in band if v is not None]
    if band is not None or ci is not None:  # the interval's ends in view, not only the data
        span = (max(values) - min(values)) or max(abs(max(values)), 1.0)
        dax.set_ylim(min(values) - 0.12 * span, max(values) + 0.12 * span)
    if band is not None:
        _shade(dax, band, result.kind)
    if observed is not None and ci is not None:
        _interval(dax, x_obs, observed, ci, capsize=2.5)
    if 0 < len(items) <= 12:
        ax.set_xticks(list(xs), [short(i.get("label", "")) for i in items], rotation=30,
                      ha="right")
    else:
        ax.set_xticks([])
    ax.tick_params(axis="x", length=0)
    for a in dict.fromkeys((ax, dax)):
        # Values all near 24 must read 24, not ±0.005 beside an offset label "+2.4e1"
        # that the top margin can cut off.
        a.ticklabel_format(axis="y", useOffset=False)
    ylabel = result.unit or result.metric or ""
    ax.set_ylabel(short(ylabel, 16))
    handles = [h for a in dict.fromkeys((ax, dax)) for h in a.get_legend_handles_labels()[0]]
    labels = [lab for a in dict.fromkeys((ax, dax)) for lab in a.get_legend_handles_labels()[1]]
    if handles:  # an unlabelled plot gets no (empty) legend, and no matplotlib warning
        dax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 1.0),
                   handlelength=1.2, borderaxespad=0.2)
    return fig


def _parts_figure(parts: Any, options: Mapping[str, Any]) -> Figure | None:
    """Plot an all-of claim one panel per part: its items, observed value ± CI and band.

    One axis for every part put a distance, a difference of turns and published items on
    one scale with no band (found from outside): each part has its own metric and band.
    """
    # A part that erred keeps its panel, saying so: left out, 4 parts drew 2 panels.
    shown = [p for p in parts if p.get("observed") is not None or p.get("items")
             or p.get("error")]
    if all(p.get("error") for p in shown):
        return None
    size = options.get("size", (BAND_SIZE[0], 0.35 + 1.05 * len(shown)))
    fig = new_figure(size, {"left": 0.13, "right": 0.72, "bottom": 0.06, "top": 0.97})
    axes = fig.subplots(len(shown), 1, squeeze=False, gridspec_kw={"hspace": 0.9})[:, 0]
    for ax, part in zip(axes, shown, strict=True):
        if part.get("error") and part.get("observed") is None:
            ax.text(0.5, 0.5, "error: not evaluated", transform=ax.transAxes, ha="center",
                    va="center", color=MUTED, fontsize=7)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(short(str(part.get("label") or ""), 60), fontsize=7, loc="left")
            continue
        # A significance part's items are each condition's values, its observed value their
        # difference: the difference alone is drawn, against its band.
        items = [] if part.get("kind") == "significance" else [
            i for i in part.get("items") or () if finite(i.get("value")) is not None]
        values = [float(i["value"]) for i in items]
        ax.plot(range(len(items)), values, "o", ms=3, color=SERIES[0], zorder=3,
                label="items" if items else None)
        obs, ci, band = part.get("observed"), part.get("ci"), part.get("band")
        x_obs = len(items) + 0.2
        if obs is not None:
            ax.plot([x_obs], [obs], "D", ms=3.5, color=INK, zorder=4,
                    label="observed ± CI" if ci else "observed")
            values += [obs, *(e for e in ci or () if e is not None)]
        if band:
            values += [v for v in band if v is not None]
        if values:
            span = (max(values) - min(values)) or max(abs(max(values)), 1.0)
            ax.set_ylim(min(values) - 0.15 * span, max(values) + 0.15 * span)
        if band:
            _shade(ax, band, part.get("kind"))
        if obs is not None and ci:
            _interval(ax, x_obs, obs, ci, capsize=2)
        ax.set_xlim(-0.6, x_obs + 0.6)
        ax.set_xticks([])
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_title(short(str(part.get("label") or ""), 60), fontsize=7, loc="left")
        ax.set_ylabel(short(str(part.get("metric") or ""), 12))
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if handles:
        axes[0].legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 1.0),
                       handlelength=1.2, borderaxespad=0.2)
    return fig


def bars_figure(figure: FigureInput) -> Figure:
    """Draw the claim's item values as bars, one bar group per label, one colour per condition."""
    result, options = figure.result, figure.options
    key = options.get("category", "label")
    group = options.get("group", "condition")
    items = _items(result)
    if options.get("groups"):
        # `groups: [...]` draws only these groups (e.g. two parts of an all-of claim).
        wanted = {str(g) for g in options["groups"]}
        items = [i for i in items if str(i.get(group) or "") in wanted]
    if not items:
        raise FigureError("bars: the claim has no items with numeric values")
    cats = list(dict.fromkeys(str(i.get(key, "")) for i in items))
    groups = list(dict.fromkeys(str(i.get(group) or "") for i in items))
    values = {(str(i.get(key, "")), str(i.get(group) or "")): i["value"] for i in items}
    fig = new_figure(options.get("size", FIGURE_SIZE), FIGURE_MARGINS)
    ax = fig.add_subplot()
    width = 0.8 / len(groups)
    for k, g in enumerate(groups):
        xs = [c + (k - (len(groups) - 1) / 2) * width for c in range(len(cats))]
        ys = [values.get((cat, g), math.nan) for cat in cats]
        bars = ax.bar(xs, ys, width * 0.92, color=SERIES[k % len(SERIES)], label=plain(g) or None,
                      zorder=3)
        ax.bar_label(bars, fmt=options.get("fmt", "%.1f"), fontsize=6.5, padding=1.5, color=INK)
    ax.axhline(0, color="#9ca3af", lw=0.8, zorder=2)
    band = result.band if options.get("show_band") else None
    if band is not None and None not in band:
        ax.axhspan(band[0], band[1], color=BAND, alpha=0.14, lw=0, zorder=1, label="band")
    ax.set_xticks(range(len(cats)), [plain(c) for c in cats])
    ax.tick_params(axis="x", length=0)
    ax.set_ylabel(plain(options.get("ylabel", result.unit or "value")))
    if options.get("xlabel"):
        ax.set_xlabel(plain(options["xlabel"]))
    if any(groups):
        ax.legend(loc="best")
    return fig


# A run's fields other than its metrics and its condition's parameters, by name.
_RUN_FIELDS = {
    "seed": lambda cond, inst, run: run.seed,
    "solver": lambda cond, inst, run: cond.solver,
    "instance": lambda cond, inst, run: inst.label,
    "condition": lambda cond, inst, run: cond.label,
}


def _field(cond: FigureCondition, inst: Any, run: FigureRun, key: str) -> Any:
    """Return `key` of a run: a metric, `seconds`, a run field, or a condition parameter."""
    if key in run.metrics:
        return run.metrics[key]
    if key == "seconds":
        return run.seconds
    if key in _RUN_FIELDS:
        return _RUN_FIELDS[key](cond, inst, run)
    if key in cond.params:
        return cond.params[key]
    raise FigureError(f"'{key}' is neither a metric of the runs nor a parameter")


def curve_figure(figure: FigureInput) -> Figure:
    """Draw mean ± standard error of the mean of metric `y` against `x`, one line per `group`.

    `x`, `y` and each `group` name a metric of the runs, `seconds`, `seed`, `solver`,
    `instance`, `condition` or a parameter of their condition; `solver` keeps one solver's
    runs. A run shared by several conditions (of several claims, with `claims`) counts once.
    """
    import pandas as pd

    options = figure.options
    try:
        x_key, y_key = options["x"], options["y"]
    except KeyError as exc:
        raise FigureError(f"curve: option {exc.args[0]!r} is required") from None
    group = options.get("group") or []
    group = [group] if isinstance(group, str) else list(group)
    rows: list[dict[str, Any]] = []
    seen: set[str] = set()
    for cond in figure.conditions:
        if options.get("solver") and cond.solver != options["solver"]:
            continue
        for inst in cond.instances:
            for run in inst.runs:
                if run.key in seen or run.error is not None:
                    continue
                seen.add(run.key)
                row = {"x": _field(cond, inst, run, x_key),
                       "y": finite(_field(cond, inst, run, y_key))}
                for g in group:
                    row[g] = str(_field(cond, inst, run, g))
                rows.append(row)
    if not rows:
        raise FigureError("no runs to draw")
    df = pd.DataFrame(rows, columns=["x", "y", *group]).dropna(subset=["x", "y"])
    if df.empty:
        raise FigureError(f"curve: no numeric values of '{y_key}'")
    keys = [*group, "x"]
    stats = df.groupby(keys, sort=True)["y"].agg(["mean", "std", "count"]).reset_index()
    # SEM with n = 1 is undefined; draw no bar rather than a misleading zero-width one.
    stats["sem"] = (stats["std"] / stats["count"].pow(0.5)).fillna(0.0)
    fig = new_figure(options.get("size", FIGURE_SIZE), FIGURE_MARGINS)
    ax = fig.add_subplot()
    first = list(dict.fromkeys(stats[group[0]])) if group else [""]
    second = list(dict.fromkeys(stats[group[1]])) if len(group) > 1 else [""]
    lines = stats.groupby(group, sort=False) if group else [((), stats)]
    for key, sub in lines:
        key = key if isinstance(key, tuple) else (key,)
        colour = SERIES[first.index(key[0]) % len(SERIES)] if group else SERIES[0]
        style = LINESTYLES[second.index(key[1]) % len(LINESTYLES)] if len(group) > 1 else "-"
        label = ", ".join(f"{g}={v}" for g, v in zip(group, key, strict=False)) or plain(y_key)
        sub = sub.sort_values("x")
        ax.errorbar(sub["x"], sub["mean"], yerr=sub["sem"], color=colour, ls=style, marker="o",
                    ms=3.5, lw=1.4, capsize=2.5, label=plain(label))
    ax.set_xlabel(plain(options.get("xlabel", x_key)))
    ax.set_ylabel(plain(options.get("ylabel", y_key)))
    # Beside the axes, not on them, with handles long enough to show each line's dashes:
    # inside, "best" covered a line's last point and its error bar, and the short handles
    # drew every style solid (found from outside, Figure 4).
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), handlelength=3.2,
              frameon=False, borderaxespad=0.0)
    return fig


def break_even_figure(figure: FigureInput) -> Figure:
    """Draw cumulative cost against uses for a one-off cost against a per-use cost.

    `one_off`, `per_use` and optional `one_off_per_use` are numbers or names of entries in
    the claim's evidence.
    """
    options: Mapping[str, Any] = figure.options
    evidence = figure.result.evidence

    def value(name: str, default: float | None = None) -> float:
        raw = options.get(name, default)
        if isinstance(raw, str):
            raw = evidence.get(raw)
        v = finite(raw)
        if v is None:
            raise FigureError(f"break_even: '{name}' must be a number or an evidence key "
                              f"(got {options.get(name)!r})")
        return v

    one_off, per_use = value("one_off"), value("per_use")
    one_off_per_use = value("one_off_per_use", 0.0)
    if per_use <= one_off_per_use:
        raise FigureError("break_even: the per-use cost never exceeds the one-off strategy's")
    n_star = one_off / (per_use - one_off_per_use)
    n_max = int(options.get("max_n") or max(10, math.ceil(n_star * 2.2)))
    labels = options.get("labels") or ["one-off", "per use"]
    fig = new_figure(options.get("size", FIGURE_SIZE), FIGURE_MARGINS)
    ax = fig.add_subplot()
    ns = [0, n_max]
    ax.plot(ns, [one_off + one_off_per_use * n for n in ns], color=SERIES[1], lw=1.6,
            label=plain(labels[0]))
    ax.plot(ns, [per_use * n for n in ns], color=SERIES[0], lw=1.6, ls="--",
            label=plain(labels[1]))
    ax.axvline(n_star, color=MUTED, lw=0.9, ls=":")
    ax.plot([n_star], [per_use * n_star], "o", color=INK, ms=4, zorder=4)
    ax.annotate(f"break-even ≈ {n_star:.0f}", (n_star, per_use * n_star), xytext=(6, -12),
                textcoords="offset points", fontsize=7.5, color=INK)
    ax.set_xlim(0, n_max)
    ax.set_ylim(0, None)
    ax.set_xlabel(plain(options.get("xlabel", "uses")))
    ax.set_ylabel(plain(options.get("ylabel", "cumulative cost")))
    ax.legend(loc="upper left")
    return fig


CHARTS: dict[str, Any] = {
    "band": band_figure,
    "bars": bars_figure,
    "curve": curve_figure,
    "break_even": break_even_figure,
}
