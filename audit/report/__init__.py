"""The reproducibility report: HTML, Markdown, JSON, CSV and JUnit from the typed results.

Data flows one way: results (`audit.results.Results`) + runs table + the figure stage's
rendered figures -> view-models (viewmodels.py) -> one renderer per format -> files written
atomically by output.py. The report reads nothing else and draws nothing: no matplotlib, no
domain.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from audit.report.csvreport import render_csv
from audit.report.html import render_html
from audit.report.jsonreport import FORMAT_VERSION, render_json
from audit.report.junit import render_junit
from audit.report.markdown import render_markdown
from audit.report.output import write_atomic
from audit.report.viewmodels import STATISTICS_FILE, ReportVM, build_report, calibration_document
from audit.table import RunsTable, as_table

if TYPE_CHECKING:
    from audit.figures import RenderedFigure
    from audit.results import Results

__all__ = [
    "FORMAT_VERSION",
    "REPORT_FILES",
    "STATISTICS_FILE",
    "ReportVM",
    "build_report",
    "write_atomic",
    "write_report",
]

REPORT_FILES = ("results.json", "runs.csv", "junit.xml", "report.md", "index.html")


def write_report(results: Results, runs: RunsTable, out_dir: Path, *,
                 figures: Mapping[str, Sequence[RenderedFigure]] | None = None) -> list[Path]:
    """Render every report format and write them into out_dir; return the paths written.

    `figures` is the figure stage's claim id -> rendered figures (`engine.verify`'s
    `on_figures`); without it the report has no figures. `runs` may also be a pandas
    DataFrame of the same columns (read with its dtypes). Everything is rendered in memory
    before the first file is touched, and each file is replaced atomically, so a render
    that fails (or is interrupted) leaves the previous report as it was. The statistics'
    calibration page, where audit's docs/ has it, is written beside the pages that link it
    (STATISTICS_FILE), so the folder is whole wherever it goes.
    """
    out_dir = Path(out_dir)
    runs = as_table(runs)
    vm = build_report(results, runs, figures=figures)
    rendered: dict[str, str | bytes] = {
        "results.json": render_json(results),
        "runs.csv": render_csv(runs),
        "junit.xml": render_junit(vm, results),
        "report.md": render_markdown(vm),
        "index.html": render_html(vm),
    }
    doc = calibration_document(results)
    if doc is not None:
        rendered[STATISTICS_FILE] = doc.read_bytes()
    return [write_atomic(out_dir / name, content) for name, content in rendered.items()]
