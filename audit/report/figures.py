"""Render report figures as inline SVG: generic kinds here, domain kinds through the registry.

Every figure function has the registry's signature
``fn(runs: pandas.DataFrame, claim: dict, **options) -> matplotlib.figure.Figure``.
The generic kinds need no domain code:

* ``band``: a claim's per-item values against its tolerance band (drawn for every claim);
* ``bars``: per-item values from ``claim["items"]``, grouped by ``condition``;
* ``curve``: mean ± SEM of a runs-table metric against a parameter, one line per group;
* ``break_even``: cumulative cost of a one-off strategy against a per-use one.
"""

from __future__ import annotations

import contextlib
import fnmatch
import functools
import hashlib
import io
import json
import math
import re
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping
from typing import TYPE_CHECKING, Any

from markupsafe import escape

if TYPE_CHECKING:  # matplotlib and pandas are imported lazily, only when a figure is drawn.
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = [
    "BUILTIN_FIGURES",
    "FigureCache",
    "FigureError",
    "band_figure",
    "bars_figure",
    "break_even_figure",
    "curve_figure",
    "figure_key",
    "figure_to_svg",
    "render_band_plot",
    "render_figure",
]

FigureFn = Callable[..., "Figure"]


class FigureError(Exception):
    """A figure could not be drawn; the report shows the message instead of the figure."""


# Colours shared with the HTML stylesheet so a plot's band reads like the page's badges.
INK = "#1f2937"
MUTED = "#6b7280"
BAND = "#16a34a"
SERIES = ("#2563eb", "#ea580c", "#0d9488", "#9333ea", "#ca8a04", "#db2777")
LINESTYLES = ("-", "--", ":", "-.")

# Fixed hash salt and no date/creator metadata make the SVG byte-identical across runs (gold
# files, reproducible reports); text stays text (fonttype none) so the page stays small.
_RC: dict[str, Any] = {
    "svg.hashsalt": "audit-report",
    "svg.fonttype": "none",
    "font.family": "sans-serif",
    "font.sans-serif": ["DejaVu Sans", "Arial", "Helvetica"],
    "font.size": 8,
    "axes.titlesize": 9,
    "axes.titleweight": "bold",
    "axes.titlelocation": "left",
    "axes.labelsize": 8,
    "axes.labelcolor": INK,
    "axes.edgecolor": "#9ca3af",
    "axes.linewidth": 0.8,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "axes.grid.axis": "y",
    "grid.color": "#e5e7eb",
    "grid.linewidth": 0.6,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "xtick.color": "#4b5563",
    "ytick.color": "#4b5563",
    "legend.fontsize": 7,
    "legend.frameon": False,
    "text.usetex": False,
    "text.color": INK,
}
_SVG_METADATA = {"Date": None, "Creator": None}

BAND_SIZE = (4.0, 1.6)
FIGURE_SIZE = (6.4, 3.2)


def _matplotlib() -> Any:
    """Import matplotlib on first use, with the non-interactive Agg backend."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        # A report is rendered headless; never let a GUI backend be picked.
        matplotlib.use("Agg")
    return matplotlib


# Fixed margins rather than a layout engine: constrained/tight layout measure every text
# twice and made up most of the report's rendering time; these plots have a known shape.
BAND_MARGINS = {"left": 0.13, "right": 0.72, "bottom": 0.3, "top": 0.95}
FIGURE_MARGINS = {"left": 0.1, "right": 0.98, "bottom": 0.14, "top": 0.96}


def _new_figure(size: tuple[float, float], margins: Mapping[str, float] = FIGURE_MARGINS
                ) -> Figure:
    """Return a pyplot-free Figure, so no global figure registry grows while rendering."""
    _matplotlib()
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    fig.subplots_adjust(**margins)
    return fig


def _plain(text: Any) -> str:
    """Return text that matplotlib draws literally (no mathtext from claim-supplied `$`)."""
    return str(text).replace("$", r"\$")


def _short(text: Any, width: int = 14) -> str:
    """Shorten a tick label so long claim-supplied labels do not swamp a small plot."""
    s = _plain(text)
    return s if len(s) <= width else s[: width - 1] + "…"


def _finite(x: Any) -> float | None:
    """Return x as a finite float, or None."""
    if isinstance(x, bool) or x is None:
        return None if x is None else float(x)
    try:
        f = float(x)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


_ID = re.compile(r'\bid="([^"]+)"')


def figure_to_svg(fig: Figure, *, label: str = "") -> str:
    """Serialise a matplotlib figure to an SVG element ready to inline in HTML.

    The XML prolog, DOCTYPE and metadata are dropped, and every element id gets a prefix
    derived from the SVG's content, so several figures can share one page without clashing.
    """
    mpl = _matplotlib()
    buf = io.StringIO()
    with mpl.rc_context(_RC):
        fig.savefig(buf, format="svg", metadata=_SVG_METADATA)
    svg = buf.getvalue()
    svg = svg[svg.index("<svg"):]
    svg = re.sub(r"<metadata>.*?</metadata>\s*", "", svg, flags=re.S)
    prefix = "f" + hashlib.sha1(svg.encode("utf-8")).hexdigest()[:8] + "-"
    ids = set(_ID.findall(svg))
    if ids:
        svg = re.sub(
            r'(\bid="|url\(#|href="#)([^")]+)',
            lambda m: m.group(1) + (prefix + m.group(2) if m.group(2) in ids else m.group(2)),
            svg,
        )
    # Width/height in pt fix the size; CSS scales it down on narrow screens via the viewBox.
    aria = str(escape(label))
    svg = svg.replace("<svg ", f'<svg role="img" aria-label="{aria}" class="plot" ', 1)
    return svg.strip()


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Keep matplotlib's and NumPy's warnings about a figure's data off the user's terminal.

    A figure of empty or constant data ("No artists with labels", a mean of an empty slice)
    is still a correct figure; the warnings are scoped to drawing, not set process-wide.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=UserWarning, module=r"matplotlib(\.|$)")
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _close(fig: Any) -> None:
    """Release a figure that a domain function may have made through pyplot."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


# --------------------------------------------------------------------------- generic kinds


def _items(claim: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Return the claim's items that carry a finite numeric value."""
    out = []
    for item in claim.get("items") or []:
        v = _finite(item.get("value"))
        if v is not None:
            out.append({**item, "value": v})
    return out


def _band(claim: Mapping[str, Any]) -> tuple[float | None, float | None] | None:
    """Return the claim's band as (lo, hi) with None for an open end, or None."""
    band = claim.get("band")
    if not isinstance(band, list | tuple) or len(band) != 2:
        return None
    lo, hi = _finite(band[0]), _finite(band[1])
    return None if lo is None and hi is None else (lo, hi)


def band_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure | None:
    """Plot a claim's per-item values against its tolerance band; None if nothing to plot.

    A significance claim's items are each condition's values but its observed value is their
    difference: the difference, its CI and any band get an axis of their own on the right.
    """
    items = _items(claim)
    band = _band(claim)
    observed = _finite(claim.get("observed"))
    ci = (claim.get("evidence") or {}).get("ci")
    if not items and observed is None:
        return None
    fig = _new_figure(options.get("size", BAND_SIZE), BAND_MARGINS)
    own_axis = claim.get("kind") == "significance" and bool(items) and observed is not None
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
                color=SERIES[k % len(SERIES)], label=_short(cond, 18) if cond else None, zorder=3)
    n = max(len(items), 1)
    ax.set_xlim(-0.6, n - 0.5 + (0.9 if observed is not None and not own_axis else 0))
    values = [i["value"] for i in items] if not own_axis else []
    if observed is not None:
        x_obs = 0.0 if own_axis else n + 0.2
        label = "a − b" if own_axis else "observed"
        if isinstance(ci, list | tuple) and len(ci) == 2 and None not in ci:
            lo, hi = float(ci[0]), float(ci[1])
            dax.errorbar([x_obs], [observed], yerr=[[observed - lo], [hi - observed]], fmt="D",
                         ms=4, color=INK, capsize=2.5, lw=1, zorder=4, label=f"{label} ± CI")
            values += [lo, hi]
        else:
            dax.plot([x_obs], [observed], "D", ms=4, color=INK, zorder=4, label=label)
        values.append(observed)
    if own_axis:
        dax.set_xlim(-0.8, 0.8)
        dax.set_xticks([])
        dax.axhline(0.0, color=MUTED, lw=0.6, zorder=1)
        dax.set_ylabel("difference")
        values.append(0.0)
    published = _finite(claim.get("published"))
    if published is not None:
        dax.axhline(published, color=MUTED, lw=0.9, ls="--", zorder=2, label="published")
        values.append(published)
    if band is not None:
        # Open-ended bands are shaded to the edge of the data range.
        ymin, ymax = dax.get_ylim()
        lo = band[0] if band[0] is not None else min(ymin, band[1])
        hi = band[1] if band[1] is not None else max(ymax, band[0])
        if hi == lo:  # a zero-width band is still drawn, as a line
            dax.axhline(lo, color=BAND, lw=1.5, alpha=0.7, zorder=1, label="band")
        else:
            dax.axhspan(lo, hi, color=BAND, alpha=0.14, lw=0, zorder=1, label="band")
        values += [v for v in band if v is not None]
        span = (max(values) - min(values)) or max(abs(max(values)), 1.0)
        dax.set_ylim(min(values) - 0.12 * span, max(values) + 0.12 * span)
    if 0 < len(items) <= 12:
        ax.set_xticks(list(xs), [_short(i.get("label", "")) for i in items], rotation=30,
                      ha="right")
    else:
        ax.set_xticks([])
    ax.tick_params(axis="x", length=0)
    ylabel = claim.get("unit") or claim.get("metric") or ""
    ax.set_ylabel(_short(ylabel, 16))
    handles = [h for a in dict.fromkeys((ax, dax)) for h in a.get_legend_handles_labels()[0]]
    labels = [lab for a in dict.fromkeys((ax, dax)) for lab in a.get_legend_handles_labels()[1]]
    if handles:  # an unlabelled plot gets no (empty) legend, and no matplotlib warning
        dax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 1.0),
                   handlelength=1.2, borderaxespad=0.2)
    return fig


def bars_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw the claim's item values as bars, one bar group per label, one colour per condition."""
    key = options.get("category", "label")
    group = options.get("group", "condition")
    items = _items(claim)
    if options.get("groups"):
        # `groups: [...]` draws only these groups (e.g. two parts of an all-of claim).
        wanted = {str(g) for g in options["groups"]}
        items = [i for i in items if str(i.get(group) or "") in wanted]
    if not items:
        raise FigureError("bars: the claim has no items with numeric values")
    cats = list(dict.fromkeys(str(i.get(key, "")) for i in items))
    groups = list(dict.fromkeys(str(i.get(group) or "") for i in items))
    values = {(str(i.get(key, "")), str(i.get(group) or "")): i["value"] for i in items}
    fig = _new_figure(options.get("size", FIGURE_SIZE))
    ax = fig.add_subplot()
    width = 0.8 / len(groups)
    for k, g in enumerate(groups):
        xs = [c + (k - (len(groups) - 1) / 2) * width for c in range(len(cats))]
        ys = [values.get((cat, g), math.nan) for cat in cats]
        bars = ax.bar(xs, ys, width * 0.92, color=SERIES[k % len(SERIES)], label=_plain(g) or None,
                      zorder=3)
        ax.bar_label(bars, fmt=options.get("fmt", "%.1f"), fontsize=6.5, padding=1.5, color=INK)
    ax.axhline(0, color="#9ca3af", lw=0.8, zorder=2)
    band = _band(claim) if options.get("show_band") else None
    if band is not None and None not in band:
        ax.axhspan(band[0], band[1], color=BAND, alpha=0.14, lw=0, zorder=1, label="band")
    ax.set_xticks(range(len(cats)), [_plain(c) for c in cats])
    ax.tick_params(axis="x", length=0)
    ax.set_ylabel(_plain(options.get("ylabel", claim.get("unit") or "value")))
    if options.get("xlabel"):
        ax.set_xlabel(_plain(options["xlabel"]))
    if options.get("title"):
        ax.set_title(_plain(options["title"]))
    if any(groups):
        ax.legend(loc="best")
    return fig


def _column(df: pd.DataFrame, key: str) -> pd.Series:
    """Return a runs-table column, or a parameter from the canonical-JSON `params` column."""
    if key in df.columns:
        return df[key]
    if "params" not in df.columns:
        raise FigureError(f"'{key}' is neither a runs-table column nor a parameter")
    parsed = df["params"].map(lambda s: json.loads(s) if isinstance(s, str) and s else {})
    if not parsed.map(lambda p: key in p).any():
        raise FigureError(f"'{key}' is neither a runs-table column nor a parameter")
    return parsed.map(lambda p: p.get(key))


def _claim_runs(runs: pd.DataFrame, claim: Mapping[str, Any], options: Mapping[str, Any]
                ) -> pd.DataFrame:
    """Select the runs a figure draws: the claim's own unless `scope: all`; by claim and solver."""
    df = runs
    ids = claim.get("runs") or []
    if options.get("scope", "claim") != "all" and ids and "run_id" in df.columns:
        df = df[df["run_id"].isin(ids)]
    if options.get("claims") and "claim_ids" in df.columns:
        # `claims: "re-t7-*"` draws the runs of every claim whose id matches a pattern.
        patterns = options["claims"]
        patterns = [patterns] if isinstance(patterns, str) else list(patterns)
        df = df[df["claim_ids"].map(lambda cell: any(
            fnmatch.fnmatchcase(cid, pat) for cid in str(cell).split(";") for pat in patterns))]
    if options.get("solver") and "solver" in df.columns:
        df = df[df["solver"] == options["solver"]]
    if df.empty:
        raise FigureError("no runs to draw")
    return df


def curve_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw mean ± standard error of the mean of metric `y` against `x`, one line per `group`."""
    import pandas as pd

    try:
        x_key, y_key = options["x"], options["y"]
    except KeyError as exc:
        raise FigureError(f"curve: option {exc.args[0]!r} is required") from None
    group = options.get("group") or []
    group = [group] if isinstance(group, str) else list(group)
    src = _claim_runs(runs, claim, options)
    df = pd.DataFrame({"x": _column(src, x_key), "y": pd.to_numeric(_column(src, y_key),
                                                                     errors="coerce")})
    for g in group:
        df[g] = _column(src, g).astype(str)
    df = df.dropna(subset=["x", "y"])
    if df.empty:
        raise FigureError(f"curve: no numeric values of '{y_key}'")
    keys = [*group, "x"]
    stats = df.groupby(keys, sort=True)["y"].agg(["mean", "std", "count"]).reset_index()
    # SEM with n = 1 is undefined; draw no bar rather than a misleading zero-width one.
    stats["sem"] = (stats["std"] / stats["count"].pow(0.5)).fillna(0.0)
    fig = _new_figure(options.get("size", FIGURE_SIZE))
    ax = fig.add_subplot()
    first = list(dict.fromkeys(stats[group[0]])) if group else [""]
    second = list(dict.fromkeys(stats[group[1]])) if len(group) > 1 else [""]
    lines = stats.groupby(group, sort=False) if group else [((), stats)]
    for key, sub in lines:
        key = key if isinstance(key, tuple) else (key,)
        colour = SERIES[first.index(key[0]) % len(SERIES)] if group else SERIES[0]
        style = LINESTYLES[second.index(key[1]) % len(LINESTYLES)] if len(group) > 1 else "-"
        label = ", ".join(f"{g}={v}" for g, v in zip(group, key, strict=False)) or _plain(y_key)
        sub = sub.sort_values("x")
        ax.errorbar(sub["x"], sub["mean"], yerr=sub["sem"], color=colour, ls=style, marker="o",
                    ms=3.5, lw=1.4, capsize=2.5, label=_plain(label))
    ax.set_xlabel(_plain(options.get("xlabel", x_key)))
    ax.set_ylabel(_plain(options.get("ylabel", y_key)))
    if options.get("title"):
        ax.set_title(_plain(options["title"]))
    ax.legend(loc="best")
    return fig


def break_even_figure(runs: pd.DataFrame, claim: Mapping[str, Any], **options: Any) -> Figure:
    """Draw cumulative cost against uses for a one-off cost against a per-use cost.

    `one_off`, `per_use` and optional `one_off_per_use` are numbers or names of entries in
    the claim's evidence.
    """
    evidence = claim.get("evidence") or {}

    def value(name: str, default: float | None = None) -> float:
        raw = options.get(name, default)
        if isinstance(raw, str):
            raw = evidence.get(raw)
        v = _finite(raw)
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
    fig = _new_figure(options.get("size", FIGURE_SIZE))
    ax = fig.add_subplot()
    ns = [0, n_max]
    ax.plot(ns, [one_off + one_off_per_use * n for n in ns], color=SERIES[1], lw=1.6,
            label=_plain(labels[0]))
    ax.plot(ns, [per_use * n for n in ns], color=SERIES[0], lw=1.6, ls="--",
            label=_plain(labels[1]))
    ax.axvline(n_star, color=MUTED, lw=0.9, ls=":")
    ax.plot([n_star], [per_use * n_star], "o", color=INK, ms=4, zorder=4)
    ax.annotate(f"break-even ≈ {n_star:.0f}", (n_star, per_use * n_star), xytext=(6, -12),
                textcoords="offset points", fontsize=7.5, color=INK)
    ax.set_xlim(0, n_max)
    ax.set_ylim(0, None)
    ax.set_xlabel(_plain(options.get("xlabel", "uses")))
    ax.set_ylabel(_plain(options.get("ylabel", "cumulative cost")))
    if options.get("title"):
        ax.set_title(_plain(options["title"]))
    ax.legend(loc="upper left")
    return fig


BUILTIN_FIGURES: dict[str, FigureFn] = {
    "band": band_figure,
    "bars": bars_figure,
    "curve": curve_figure,
    "break_even": break_even_figure,
}


def _lookup(kind: str) -> FigureFn:
    """Return the figure function for kind: a built-in one, else a plugin's."""
    if kind in BUILTIN_FIGURES:
        return BUILTIN_FIGURES[kind]
    try:
        from audit.plugins import get_figure
    except ImportError:
        raise FigureError(f"unknown figure kind {kind!r} (no plugin API available)") from None
    try:
        return get_figure(kind)
    except KeyError as exc:
        # The registry's KeyError carries a full sentence (known names, suggestion); keep it.
        message = exc.args[0] if exc.args else f"unknown figure kind {kind!r}"
        raise FigureError(str(message)) from None


# Options that describe the figure's place in the report rather than its drawing: the page
# prints the title and caption itself, so the figure does not repeat them.
_REPORT_OPTIONS = frozenset({"caption", "title"})


def render_figure(kind: str, runs: pd.DataFrame, claim: Mapping[str, Any],
                  options: Mapping[str, Any] | None = None) -> str:
    """Draw figure `kind` for a claim and return it as an inline SVG element.

    Raises FigureError if the kind is unknown or the function returns no figure; any error
    raised by the figure function itself propagates for the caller to report.
    """
    options = dict(options or {})
    fn = _lookup(kind)
    mpl = _matplotlib()
    with mpl.rc_context(_RC), _quiet():
        fig = fn(runs, claim, **{k: v for k, v in options.items() if k not in _REPORT_OPTIONS})
    if fig is None:
        raise FigureError(f"figure {kind!r} returned no figure")
    try:
        return figure_to_svg(fig, label=str(options.get("title") or kind))
    finally:
        _close(fig)


def render_band_plot(runs: pd.DataFrame, claim: Mapping[str, Any]) -> str | None:
    """Return the claim's per-item band plot as inline SVG, or None if it has nothing to plot."""
    mpl = _matplotlib()
    with mpl.rc_context(_RC), _quiet():
        fig = band_figure(runs, claim)
    if fig is None:
        return None
    return figure_to_svg(fig, label=f"per-item values of {claim.get('id', '')} against the band")


# --------------------------------------------------------------------------- figure cache

FIGURE_CACHE_FORMAT = 1
# What a band plot draws of its claim (band_figure reads nothing else, and not the runs).
_BAND_INPUTS = ("id", "kind", "items", "band", "observed", "published", "unit", "metric")
@functools.cache
def _matplotlib_version() -> str | None:
    """Return matplotlib's installed version without importing it."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("matplotlib")
    except PackageNotFoundError:
        return None


def _failure_text(exc: BaseException) -> str:
    """Return why a figure failed, as the report shows it."""
    return str(exc) if isinstance(exc, FigureError) else f"{type(exc).__name__}: {exc}"


def figure_key(kind: str, options: Mapping[str, Any], data: Any, fn: Any = None) -> str:
    """Return the content address of a rendered figure.

    It names the figure kind, its options, the exact data it draws (`data`), the code that
    draws it (`cache.code_fingerprint` of this module and of the figure function's module:
    their source and that of the modules of their package they import, such as a domain's
    controller), matplotlib's and audit's versions: the SVG is a pure function of these.
    """
    from audit import __version__
    from audit.cache import code_fingerprint, digest

    module = getattr(fn, "__module__", None) or __name__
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


class FigureCache:
    """Rendered SVG kept in a cache folder, so an unchanged figure never imports matplotlib.

    `store` is an `audit.cache.Cache` (or anything with its `get`/`put`); the runs-table's
    content digest (`runs.attrs["content_digest"]`, set by the engine) stands for the runs
    a figure may read. Without it, figures that read runs are drawn every time.
    """

    def __init__(self, store: Any) -> None:
        self.store = store
        self.hits = 0
        self.misses = 0
        self._invalid_before = getattr(store, "invalid", 0)

    @property
    def damaged(self) -> int:
        """Return how many unusable figure entries this cache met (each drawn anew)."""
        return getattr(self.store, "invalid", 0) - self._invalid_before

    def _cached(self, key: str | None, draw: Callable[[], str | None]) -> str | None:
        """Return the SVG under `key`, drawing and storing it on a miss.

        A figure that cannot be drawn from its data is cached too, as its error, and raised
        again as a FigureError with the same text the report shows.
        """
        if key is not None and getattr(self.store, "enabled", True):
            hit = self.store.get(key, _check_entry)
            if hit is not None and "error" in hit:
                self.hits += 1
                raise FigureError(hit["error"])
            if hit is not None:
                self.hits += 1
                return hit["svg"]
        self.misses += 1
        try:
            svg = draw()
        except (MemoryError, OSError):
            raise  # may not happen again: not cached
        except Exception as exc:
            if key is not None:
                self.store.put(key, {"error": _failure_text(exc)})
            raise
        if key is not None:
            self.store.put(key, {"svg": svg})
        return svg

    def band_plot(self, runs: pd.DataFrame, claim: Mapping[str, Any]) -> str | None:
        """Return `render_band_plot(runs, claim)`, from the cache when its data is unchanged."""
        data = {k: claim.get(k) for k in _BAND_INPUTS}
        data["ci"] = (claim.get("evidence") or {}).get("ci")
        key = figure_key("band", {}, data, band_figure)
        return self._cached(key, lambda: render_band_plot(runs, claim))

    def figure(self, kind: str, runs: pd.DataFrame, claim: Mapping[str, Any],
               options: Mapping[str, Any] | None = None) -> str:
        """Return `render_figure(kind, runs, claim, options)`, from the cache when unchanged."""
        options = dict(options or {})
        runs_digest = getattr(runs, "attrs", {}).get("content_digest")
        key = None
        if runs_digest is not None:
            key = figure_key(kind, options, {"claim": claim, "runs": runs_digest}, _lookup(kind))
        svg = self._cached(key, lambda: render_figure(kind, runs, claim, options))
        assert svg is not None  # render_figure raises rather than return None
        return svg
