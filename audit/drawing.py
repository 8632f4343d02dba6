"""Drawing helpers every figure shares: the house style, a pyplot-free Figure, SVG output.

The core's generic kinds (`audit.charts`) and the domains' figures draw with these, so a
plugin's figure looks like the report's own and nothing here is written twice. matplotlib
is imported on first use, never when this module is imported.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import re
import sys
import warnings
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any

from audit.cache import finite

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "BAND",
    "FIGURE_MARGINS",
    "FIGURE_SIZE",
    "INK",
    "LINESTYLES",
    "MUTED",
    "SERIES",
    "STYLE",
    "FigureError",
    "close",
    "finite",
    "matplotlib",
    "new_figure",
    "plain",
    "quiet",
    "short",
    "to_svg",
]

class FigureError(ValueError):
    """A figure cannot be drawn from its input; the report shows the message in its place."""


# Colours shared with the HTML stylesheet so a plot's band reads like the page's badges.
INK = "#1f2937"
MUTED = "#6b7280"
BAND = "#16a34a"
SERIES = ("#2563eb", "#ea580c", "#0d9488", "#9333ea", "#ca8a04", "#db2777")
LINESTYLES = ("-", "--", ":", "-.")

# Fixed hash salt and no date/creator metadata make the SVG byte-identical across runs (gold
# files, reproducible reports); text stays text (fonttype none) so the page stays small.
STYLE: dict[str, Any] = {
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

FIGURE_SIZE = (6.4, 3.2)
# Fixed margins rather than a layout engine: constrained/tight layout measure every text
# twice and made up most of the report's rendering time; these plots have a known shape.
FIGURE_MARGINS = {"left": 0.1, "right": 0.98, "bottom": 0.14, "top": 0.96}


def matplotlib() -> Any:
    """Import matplotlib on first use, with the non-interactive Agg backend."""
    import matplotlib as mpl

    if "matplotlib.pyplot" not in sys.modules:
        # Figures are drawn headless; never let a GUI backend be picked.
        mpl.use("Agg")
    return mpl


def new_figure(size: tuple[float, float], margins: Mapping[str, float] | None = None
               ) -> Figure:
    """Return a pyplot-free Figure of `size` inches, so no global figure registry grows.

    `margins` (left, right, bottom, top as fractions) are applied for plots with subplots;
    a figure that places its axes itself passes none.
    """
    matplotlib()
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    if margins is not None:
        fig.subplots_adjust(**margins)
    return fig


def plain(text: Any) -> str:
    """Return text that matplotlib draws literally (no mathtext from claim-supplied `$`)."""
    return str(text).replace("$", r"\$")


def short(text: Any, width: int = 14) -> str:
    """Shorten a tick label so long claim-supplied labels do not swamp a small plot."""
    s = plain(text)
    return s if len(s) <= width else s[: width - 1] + "…"




_ID = re.compile(r'\bid="([^"]+)"')


def to_svg(fig: Figure, *, label: str = "") -> str:
    """Serialise a matplotlib figure to one `<svg>` element, labelled for screen readers.

    The XML prolog, DOCTYPE and metadata are dropped, and every element id gets a prefix
    derived from the SVG's content, so several figures can share one page without clashing.
    """
    from markupsafe import escape

    mpl = matplotlib()
    buf = io.StringIO()
    with mpl.rc_context(STYLE):
        # The drawn extent, not the figure's: fixed margins cut a first panel's title, long
        # y labels and a right-hand legend off in 16 of the library's 47 plots (found from
        # outside). The SVG scales to its box, so the size it ends up is not a layout input.
        fig.savefig(buf, format="svg", metadata=_SVG_METADATA,
                    bbox_inches=_tight_box(fig, pad=0.04))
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


def _tight_box(fig: Figure, *, pad: float) -> Any:
    """Return the figure's drawn extent in inches, padded, as `bbox_inches="tight"` finds it.

    Measured with the SVG renderer the figure is written with (so the same text metrics and
    the same box), but without the layout pass savefig makes for "tight": a whole draw of
    the figure with its output switched off, which took 30 % of drawing a report's figures.
    """
    from matplotlib.backends.backend_svg import RendererSVG

    dpi = fig.dpi
    fig.set_dpi(72)  # the SVG backend's own, at which savefig measures
    try:
        renderer = RendererSVG(fig.get_figwidth() * 72, fig.get_figheight() * 72,
                               io.StringIO(), image_dpi=72)
        return fig.get_tightbbox(renderer).padded(pad)
    finally:
        fig.set_dpi(dpi)


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Keep matplotlib's and NumPy's warnings about a figure's data off the user's terminal.

    A figure of empty or constant data ("No artists with labels", a mean of an empty slice)
    is still a correct figure; the warnings are scoped to drawing, not set process-wide.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=UserWarning, module=r"matplotlib(\.|$)")
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def close(fig: Any) -> None:
    """Release a figure that a plugin's function may have made through pyplot."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)
