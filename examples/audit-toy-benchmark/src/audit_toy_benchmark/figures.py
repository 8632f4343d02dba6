"""The benchmark's figure: each condition's accuracy per seed (imported by the hook only).

A figure function receives one `audit.figures.FigureInput`: the claim's conditions as the
plan resolved them, each with its datasets and its runs, found by run key. matplotlib is
imported by `audit.drawing.new_figure`, when the figure is drawn.
"""

from __future__ import annotations

from typing import Any

from audit.drawing import FigureError, new_figure, plain
from audit.figures import FigureInput

__all__ = ["FIGURES", "accuracy_figure"]


def accuracy_figure(figure: FigureInput) -> Any:
    """Draw each condition's accuracy per seed: one row of dots per condition and dataset."""
    fig = new_figure((6.4, 2.4), {"left": 0.27, "right": 0.97, "bottom": 0.22, "top": 0.95})
    ax = fig.add_subplot()
    rows = []
    for cond in figure.conditions:  # every condition of the claim, also one no part reads
        for inst in cond.instances:
            values = [run.value("accuracy") for run in inst.runs if run.error is None]
            values = [v for v in values if v is not None]
            if values:
                y = len(rows)
                ax.plot(values, [y] * len(values), "o", ms=4, alpha=0.7)
                runs = f"{len(values)} run" + ("" if len(values) == 1 else "s")
                rows.append(plain(f"{cond.label}\n{inst.label}, {runs}"))
    if not rows:
        raise FigureError(f"claim {figure.claim_id!r} has no accuracy to draw")
    ax.set_yticks(range(len(rows)), rows)
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_xlabel(plain(figure.options.get("xlabel", "test accuracy")))
    return fig


FIGURES = {"toybench_accuracy": accuracy_figure}
