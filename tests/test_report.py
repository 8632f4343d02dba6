"""Tests for audit.report: gold files, injection, atomic writes, JUnit semantics, figures."""

from __future__ import annotations

import copy
import dataclasses
import functools
import importlib
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import audit.report
from audit.figures import RenderedFigure
from audit.report import REPORT_FILES, build_report, write_atomic, write_report
from audit.report import html as html_mod
from audit.report.markdown import md_escape
from audit.results import ClaimResult, Part, Results, Seeds

DATA = Path(__file__).parent / "data"
GOLD = DATA / "report_gold"
RESULTS = DATA / "report_fixture_results.json"
RUNS = DATA / "report_fixture_runs.csv"
# What the figure stage drew for the fixture's claims (small stand-in SVG; the gold files
# keep only where each figure goes), and the one it could not draw.
FIGURES = DATA / "report_fixture_figures.json"
INJECTED_ID = 'inject-<b>&"x"</b>'
SCRIPT = '<script>window.__pwned=1;document.title="PWNED";alert(1)</script>'


def load_results() -> dict:
    """Return the fixture's results document (format 1, as an earlier audit wrote it)."""
    return json.loads(RESULTS.read_text(encoding="utf-8"))


def load_figures() -> dict[str, tuple[RenderedFigure, ...]]:
    data = json.loads(FIGURES.read_text(encoding="utf-8"))
    return {cid: tuple(RenderedFigure(**f) for f in figs) for cid, figs in data.items()}


def R(doc: dict) -> Results:
    """Return a results document read as the typed results the report renders."""
    return Results.from_json(doc)


def C(claim: dict) -> ClaimResult:
    """Return one claim result read from its JSON form."""
    return ClaimResult.from_json(claim)


def load_runs() -> pd.DataFrame:
    runs = pd.read_csv(RUNS)
    # As the engine marks them: the non-scalar outputs, JSON text (hidden from tables).
    runs.attrs["json_columns"] = [c for c in ("path", "curve") if c in runs.columns]
    return runs


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    write_report(R(load_results()), load_runs(), out, figures=load_figures())
    return out


@pytest.fixture(scope="module")
def page(report_dir: Path) -> str:
    return (report_dir / "index.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def markdown(report_dir: Path) -> str:
    return (report_dir / "report.md").read_text(encoding="utf-8")


# --------------------------------------------------------------------------- gold files

_SCRUBS = [
    # A figure's SVG depends on the matplotlib and FreeType versions; its determinism is
    # tested separately, so the gold file keeps only where each figure goes.
    (re.compile(r"data:image/svg\+xml;base64,[A-Za-z0-9+/=]+"), "data:image/svg+xml;base64,<SVG>"),
    # The unknown-figure message lists whatever figures the domains have registered.
    (re.compile(r"(could not be drawn: )[^<]*"), r"\1<FIGURE-ERROR>"),
    (re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?([+-]\d\d:\d\d|Z)?"), "<ISO-DATE>"),
    (re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d( UTC[+-]?[\d:]*)?"), "<DATE>"),
    (re.compile(r"\b\d+(\.\d+)? s\b|\b\d+ min \d+ s\b|\b\d+ h \d+ min\b"), "<DURATION>"),
    (re.compile(r"\b\d+\.\d+\.\d+(\.\w+)*\b"), "<VERSION>"),
    (re.compile(r"\b[0-9a-f]{40}\b|\b[0-9a-f]{12}\b"), "<COMMIT>"),
]


def scrub(text: str) -> str:
    """Replace the volatile parts of a report (dates, durations, versions, commit, SVG)."""
    for pattern, replacement in _SCRUBS:
        text = pattern.sub(replacement, text)
    return text


def check_gold(name: str, actual: str) -> None:
    gold = GOLD / name
    actual = scrub(actual)
    if os.environ.get("UPDATE_GOLD") == "1":
        gold.parent.mkdir(parents=True, exist_ok=True)
        gold.write_text(actual, encoding="utf-8")
        return
    assert gold.exists(), f"no gold file {gold}; run with UPDATE_GOLD=1 to create it"
    expected = gold.read_text(encoding="utf-8")
    if actual != expected:
        import difflib

        diff = "".join(list(difflib.unified_diff(
            expected.splitlines(keepends=True), actual.splitlines(keepends=True),
            "gold", "actual"))[:80])
        pytest.fail(f"{name} differs from its gold file (UPDATE_GOLD=1 to accept):\n{diff}")


def test_html_matches_gold(page: str) -> None:
    check_gold("index.html", page)


def test_markdown_matches_gold(markdown: str) -> None:
    check_gold("report.md", markdown)


def test_scrub_removes_volatile_parts() -> None:
    text = "2025-01-15T10:30:00+00:00 · 2025-01-15 10:30 UTC · 12.3 s · 3.11.7 · " + "a" * 40
    assert scrub(text) == "<ISO-DATE> · <DATE> · <DURATION> · <VERSION> · <COMMIT>"


def test_gold_is_stable_when_volatile_fields_change() -> None:
    results = load_results()
    results["created"] = "2031-12-31T23:59:59+00:00"
    results["wall_time_s"] = 4321.0
    results["audit_version"] = "9.8.7"
    results["environment"]["git_commit"] = "f" * 40
    results["environment"]["python"] = "3.13.1"
    vm = build_report(R(results), load_runs(), figures=load_figures())
    again = build_report(R(load_results()), load_runs(), figures=load_figures())
    assert scrub(html_mod.render_html(vm)) == scrub(html_mod.render_html(again))


# --------------------------------------------------------------------------- content


def test_write_report_writes_every_format(tmp_path: Path) -> None:
    paths = write_report(R(load_results()), load_runs(), tmp_path)
    assert [p.name for p in paths] == list(REPORT_FILES)
    assert all(p.stat().st_size > 0 for p in paths)
    assert not list(tmp_path.glob(".*.tmp")), "temporary files left behind"


class _Rows(HTMLParser):
    """Collect the text of each <tr class="claim-row"> of the claims table."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[str] = []
        self._in = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "tr" and ("class", "claim-row") in attrs:
            self._in = True
            self.rows.append("")

    def handle_endtag(self, tag: str) -> None:
        if tag == "tr":
            self._in = False

    def handle_data(self, data: str) -> None:
        if self._in:
            self.rows[-1] += data


def test_every_claim_id_appears_in_the_claims_table(page: str) -> None:
    parser = _Rows()
    parser.feed(page)
    ids = [c["id"] for c in load_results()["claims"]]
    assert len(parser.rows) == len(ids)
    for claim_id, row in zip(ids, parser.rows, strict=True):
        assert claim_id in row


def test_markdown_table_lists_every_claim(markdown: str) -> None:
    for claim in load_results()["claims"]:
        assert md_escape(claim["id"]) in markdown


def test_page_shows_header_summary_choices_and_figures(page: str) -> None:
    results = load_results()
    for paper in results["papers"]:
        assert str(html_escape(paper)) in page
    for choice in results["choices"]:
        assert choice["name"] in page
    for label in ("Summary", "Findings that matter most", "Unstated choices in force", "Figures"):
        assert label in page
    assert "not reproduced<span class=\"note\"> · expected</span>" in page
    assert "inconclusive<span class=\"note\"> · unexpected</span>" in page
    # Figures 2-4 are drawn by the generic kinds; the unknown kind becomes a note.
    assert page.count('<figure class="card"') == 4
    # One band plot per claim with something to plot (all but the errored one), plus Figs 2-4.
    assert page.count('class="plot"') == 13 + 3
    assert "could not be drawn" in page
    assert "0123456789ab" in page and "12.3 s" in page


# The one way a figure reaches the page: an image from a base64 SVG `data:` URI, which a
# browser never runs as a document (no script, no navigation), whatever the SVG holds.
FIGURE_IMG = re.compile(r'<img class="plot" src="data:image/svg\+xml;base64,[A-Za-z0-9+/]+=*" '
                        r'alt="[^"<>]*">')


def test_page_is_self_contained(page: str) -> None:
    assert not re.search(r"<(script|link|iframe|object|embed|svg)\b", page, re.I)
    imgs = re.findall(r"<img\b[^>]*>", page, re.I)
    assert imgs and all(FIGURE_IMG.fullmatch(tag) for tag in imgs), imgs[:1]
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page, re.I)
    assert "@import" not in page and "url(http" not in page
    assert "<?xml" not in page
    csp = re.search(r'Content-Security-Policy" content="([^"]*)"', page)[1]
    for directive in ("default-src 'none'", "img-src data:", "base-uri 'none'",
                      "form-action 'none'"):
        assert directive in csp


def test_ids_are_unique_across_the_page(page: str) -> None:
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))


# --------------------------------------------------------------------------- injection


class _Tags(HTMLParser):
    """Collect every tag and attribute name the browser would build."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: set[str] = set()
        self.attrs: set[str] = set()
        self.img_srcs: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.add(tag)
        self.attrs.update(name for name, _ in attrs)
        if tag == "img":
            self.img_srcs.append(dict(attrs).get("src") or "")


def html_escape(text: str) -> str:
    from markupsafe import escape

    return str(escape(text))


def test_injection_is_inert_in_html(page: str) -> None:
    parser = _Tags()
    parser.feed(page)
    assert not parser.tags & {"script", "svg", "iframe", "object", "embed", "form", "base"}
    assert all(src.startswith("data:image/svg+xml;base64,") for src in parser.img_srcs)
    assert not {a for a in parser.attrs if a.startswith("on")}
    assert html_escape(SCRIPT) in page
    assert html_escape(INJECTED_ID) in page
    # The claim file's own "</pre><script>" cannot close the <pre> it is shown in.
    assert "&lt;/pre&gt;&lt;script&gt;window.__pwned=3" in page


def test_injection_is_inert_in_markdown(markdown: str) -> None:
    assert "<script" not in markdown and "<img" not in markdown and "<b>" not in markdown
    assert "&lt;script&gt;" in markdown
    assert "\\*\\*bold\\*\\*" in markdown and "**bold**" not in markdown
    assert "@someone" not in markdown  # no @-mention from claim text in a PR comment
    # Every claims-table row has exactly eight cells: no claim text adds a column.
    rows = [ln for ln in markdown.splitlines() if ln.startswith("| **")]
    assert len(rows) == len(load_results()["claims"])
    for row in rows:
        assert len(re.findall(r"(?<!\\)\|", row)) == 9, row


def test_injection_is_inert_in_junit(report_dir: Path) -> None:
    root = ET.parse(report_dir / "junit.xml").getroot()
    cases = {c.get("name"): c for c in root.iter("testcase")}
    case = cases[INJECTED_ID]
    out = case.find("system-out").text
    assert SCRIPT in out and "]]>" in out and '"quoted"' in out
    assert case.get("classname").endswith("claims/replication/<evil>&.yaml")


def test_injection_round_trips_in_json_and_csv(report_dir: Path) -> None:
    written = json.loads((report_dir / "results.json").read_text(encoding="utf-8"))
    assert written["format"] == 2 and R(written) == R(load_results())
    pd.testing.assert_frame_equal(pd.read_csv(report_dir / "runs.csv"), load_runs())


# The table body as the template printed it cell by cell before `table_rows` (issue 19).
_ROWS_LOOP = """{% for row in rows %}
<tr>{% for cell in row %}<td>{{ cell }}</td>{% endfor %}</tr>
{% endfor %}
"""


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.text(st.sampled_from(list("a<>&\"' \x1b\u202e\x9b\n")) | st.characters(
    exclude_categories=("Cs",)), max_size=6) | st.integers(), min_size=1, max_size=4),
    max_size=5))
def test_table_rows_print_each_cell_as_the_template_loop_did(rows: list) -> None:
    assert html_mod.table_rows(rows) == _rows_loop().render(rows=rows)


@functools.cache
def _rows_loop():
    return html_mod.environment().from_string(_ROWS_LOOP)


@settings(max_examples=300, deadline=None)
@given(st.text())
def test_md_escape_never_leaves_markup(text: str) -> None:
    out = md_escape(text)
    assert "\n" not in out and "<" not in out and ">" not in out
    assert not re.search(r"(?<!\\)[|*_`\[\]]", out.replace("\\\\", ""))


# --------------------------------------------------------------------------- JUnit semantics


def test_junit_maps_verdicts_to_outcomes(report_dir: Path) -> None:
    root = ET.parse(report_dir / "junit.xml").getroot()
    suite = root.find("testsuite")
    claims = {c["id"]: c for c in load_results()["claims"]}
    assert int(suite.get("tests")) == len(claims)
    for case in suite.iter("testcase"):
        claim = claims[case.get("name")]
        children = {child.tag for child in case} - {"system-out"}
        if claim["verdict"] == "error":
            assert children == {"error"}
        elif not claim["as_expected"]:
            assert children == {"failure"}
        elif claim["verdict"] != "reproduced":
            assert children == {"skipped"}
            assert claim["expected_reason"] in case.find("skipped").get("message")
        else:
            assert children == set()
    assert suite.get("failures") == "2" and suite.get("errors") == "1"
    assert suite.get("skipped") == "3"


# --------------------------------------------------------------------------- atomic writes


_RENDER = ("import sys\n"
           "sys.path.insert(0, {tests!r})\n"
           "from test_report import R, load_figures, load_results, load_runs\n"
           "from audit.report import build_report, html, markdown\n"
           "vm = build_report(R(load_results()), load_runs(), figures=load_figures())\n"
           "print(len(html.render_html(vm)), len(markdown.render_markdown(vm)))\n"
           "sys.stdout.write(html.render_html(vm) + markdown.render_markdown(vm))\n")


def _render_in_a_process(tmp: Path) -> str:
    """Render the fixture's page and Markdown in a fresh process whose temporary dir is `tmp`."""
    env = {**os.environ, "TMPDIR": str(tmp)}
    code = _RENDER.format(tests=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=Path(__file__).parents[1])
    return out.stdout


def test_templates_compiled_by_an_earlier_run_render_the_same(tmp_path: Path) -> None:
    # The compiled templates are kept between runs (issue 19), in Jinja's private folder
    # under the temporary directory; a run that reads them renders exactly what a compile does.
    first = _render_in_a_process(tmp_path)
    (folder,) = tmp_path.glob("_jinja2-cache-*")
    kept = sorted(folder.glob("__audit_*.cache"))
    assert len(kept) == 3 and oct(folder.stat().st_mode & 0o777) == "0o700"
    assert _render_in_a_process(tmp_path) == first
    for entry in kept:  # damaged entries: compiled again, rendered the same
        entry.write_bytes(entry.read_bytes()[:40])
    assert _render_in_a_process(tmp_path) == first
    elsewhere = tmp_path / "other"
    elsewhere.mkdir()
    (elsewhere / folder.name).write_text("not a folder")  # Jinja refuses it: no cache
    assert _render_in_a_process(elsewhere) == first


def test_failed_render_leaves_previous_report_intact(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    write_report(R(load_results()), load_runs(), tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    from jinja2 import ChoiceLoader, DictLoader, Environment

    def boom() -> str:
        raise RuntimeError("template failed mid-way")

    real = html_mod.environment()
    env = Environment(autoescape=True, loader=ChoiceLoader([
        DictLoader({html_mod.TEMPLATE: "<html>{{ r.header.date }} half a page {{ boom() }}"}),
        real.loader,
    ]))
    env.globals["boom"] = boom
    monkeypatch.setattr(html_mod, "environment", lambda: env)
    changed = load_results()
    changed["claims"][0]["title"] = "a different title"
    with pytest.raises(RuntimeError, match="mid-way"):
        write_report(R(changed), load_runs(), tmp_path)
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before


def test_write_atomic_keeps_old_file_when_a_stream_fails(tmp_path: Path) -> None:
    target = tmp_path / "index.html"
    target.write_text("old report", encoding="utf-8")

    def chunks():
        yield "new report, first half"
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, chunks())
    assert target.read_text(encoding="utf-8") == "old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html"]


def test_write_atomic_cleans_up_on_interrupt(tmp_path: Path) -> None:
    target = tmp_path / "report.md"
    target.write_text("old", encoding="utf-8")

    def chunks():
        yield b"partial"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, chunks())
    assert target.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]


def test_write_atomic_replaces_and_is_readable(tmp_path: Path) -> None:
    target = tmp_path / "sub" / "runs.csv"
    write_atomic(target, "a,b\n")
    write_atomic(target, b"c,d\n")
    assert target.read_bytes() == b"c,d\n"
    assert target.stat().st_mode & 0o777 == 0o644


# --------------------------------------------------------------------------- figures


def test_given_figures_are_images_and_a_failed_one_a_note(tmp_path: Path) -> None:
    results = R(load_results())
    claim = results.claims[0].id
    svg = '<svg xmlns="http://www.w3.org/2000/svg"><script>alert(1)</script></svg>'
    figures = {claim: (RenderedFigure("band", "per-item values", svg),
                       RenderedFigure("bars", "Bars", None, "ValueError: cannot draw <this>",
                                      "", 0),
                       RenderedFigure("routes", "Routes", svg, None, "Both routes.", 1))}
    write_report(results, load_runs(), tmp_path, figures=figures)
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    assert "ValueError: cannot draw &lt;this&gt;" in page and "Both routes." in page
    assert page.count('<img class="plot" src="data:image/svg+xml;base64,') == 2
    assert "<script" not in page  # the SVG is an image's data, never markup
    vm = build_report(results, load_runs(), figures=figures)
    first = vm.claims[0]
    assert first.plot is not None and first.plot.alt == "per-item values"
    assert [(f.kind, f.error is None) for f in first.figures] == [("bars", False),
                                                                   ("routes", True)]
    assert vm.figures == first.figures


def test_without_figures_the_report_has_none() -> None:
    vm = build_report(R(load_results()), load_runs())
    assert vm.figures == () and all(c.plot is None for c in vm.claims)


# --------------------------------------------------------------------------- robustness


def test_minimal_results_render(tmp_path: Path) -> None:
    results = {"format": 1, "claims": []}
    write_report(R(results), pd.DataFrame(), tmp_path)
    assert "0 claims" in (tmp_path / "index.html").read_text(encoding="utf-8")
    assert ET.parse(tmp_path / "junit.xml").getroot().get("tests") == "0"


def test_claim_with_missing_optional_fields_renders(tmp_path: Path) -> None:
    results = {"format": 1, "claims": [{"id": "bare", "verdict": "error", "error": "boom"}]}
    write_report(R(results), pd.DataFrame(columns=["run_id"]), tmp_path)
    assert "boom" in (tmp_path / "index.html").read_text(encoding="utf-8")


def test_json_report_is_strict(tmp_path: Path) -> None:
    from dataclasses import replace

    import numpy as np

    results = R(load_results())
    first = results.claims[0]
    # Records built by hand may hold a NaN or a NumPy scalar: results.json stays strict JSON.
    first = replace(first, observed=float("nan"),
                    evidence=replace(first.evidence, n=np.int64(4)))
    write_report(replace(results, claims=(first, *results.claims[1:])), load_runs(), tmp_path)
    text = (tmp_path / "results.json").read_text(encoding="utf-8")
    data = json.loads(text)
    assert data["claims"][0]["observed"] is None and data["claims"][0]["evidence"]["n"] == 4
    assert "NaN" not in text


def test_rendering_forty_claims(tmp_path: Path) -> None:
    results = load_results()
    claims = []
    for k in range(3):
        for claim in results["claims"]:
            claim = copy.deepcopy(claim)
            claim["id"] = f"{claim['id']}-{k}"
            claims.append(claim)
    results["claims"] = claims[:40]
    write_report(R(results), load_runs(), tmp_path)
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    # Every claim has its evidence section, copies included, each with its own anchor.
    anchors = re.findall(r'<article class="card claim" id="([^"]+)"', page)
    assert len(anchors) == 40 == len(set(anchors))


def test_badges_mark_expected_and_unexpected_outcomes() -> None:
    vm = build_report(R(load_results()), load_runs(), figures=load_figures())
    labels = {c.row.id: c.row.badge.label for c in vm.claims}
    assert labels["pi-sweeps-550"] == "reproduced"
    assert labels["distance-reduction-range"] == "not reproduced · expected"
    assert labels["heuristic-init-250-slip"] == "inconclusive · unexpected"
    assert labels["dqn-training-time"] == "error"
    counts = {c.verdict: c.count for c in vm.summary.counts}
    assert counts == {"reproduced": 8, "not reproduced": 2, "inconclusive": 3, "error": 1}
    assert vm.summary.top_findings[0].kind == "baseline_mismatch"


def test_templates_ship_as_package_data() -> None:
    from importlib.resources import files

    names = {p.name for p in files("audit.report").joinpath("templates").iterdir()}
    assert {"index.html.j2", "report.md.j2", "report.css.j2"} <= names


@pytest.mark.parametrize("module", [
    "audit.report", "audit.report.output", "audit.report.viewmodels", "audit.report.html",
    "audit.report.markdown", "audit.report.jsonreport", "audit.report.csvreport",
    "audit.report.junit",
])
def test_public_names_are_curated(module: str) -> None:
    mod = importlib.import_module(module)
    assert len(mod.__all__) == len(set(mod.__all__))
    for name in mod.__all__:
        assert hasattr(mod, name), f"{module}.__all__ names missing {name!r}"


def test_write_report_signature() -> None:
    import inspect

    params = inspect.signature(audit.report.write_report).parameters
    assert list(params)[:3] == ["results", "runs", "out_dir"]
    assert all(p.kind is p.KEYWORD_ONLY for p in list(params.values())[3:])


def test_findings_that_question_a_verdict_rank_first() -> None:
    from audit.report.viewmodels import _finding_rank

    high = _finding_rank("baseline_mismatch", "high")
    low = _finding_rank("baseline_mismatch", "low")
    assert high < _finding_rank("unstable_p", "high") < low
    # A low-severity mismatch no longer outranks what questions a verdict.
    assert _finding_rank("fragile_spec", None) < low
    assert _finding_rank("zero_variance", None) > _finding_rank("fragile_spec", None)


def _with_findings(findings_by_claim: dict[str, list[dict]]) -> dict:
    results = load_results()
    for c in results["claims"]:
        c["findings"] = findings_by_claim.get(c["id"], [])
    results["summary"].pop("findings", None)
    return results


def test_summary_lists_only_findings_that_question_a_verdict() -> None:
    results = _with_findings({
        "pi-sweeps-550": [{"kind": "baseline_mismatch", "severity": "low", "message": "m-low"},
                          {"kind": "zero_variance", "severity": "low", "message": "z"}],
        "distance-reduction-range": [{"kind": "underpowered", "severity": "low",
                                      "message": "u"},
                                     {"kind": "unstable_p", "severity": "high",
                                      "message": "p straddles"},
                                     {"kind": "baseline_mismatch", "severity": "high",
                                      "message": "m-high"}]})
    vm = build_report(R(results), load_runs(), figures=load_figures())
    assert [f.message for f in vm.summary.top_findings] == ["m-high", "p straddles"]
    assert [f.message for f in vm.summary.all_findings][:2] == ["m-high", "p straddles"]


def test_summary_says_none_when_no_finding_questions_a_verdict(tmp_path) -> None:
    results = _with_findings({"pi-sweeps-550": [
        {"kind": "baseline_mismatch", "severity": "low", "message": "m-low"},
        {"kind": "underpowered", "severity": "low", "message": "u"}]})
    vm = build_report(R(results), load_runs(), figures=load_figures())
    assert vm.summary.top_findings == ()
    write_report(R(results), load_runs(), tmp_path)
    html = (tmp_path / "index.html").read_text(encoding="utf-8")
    summary = html[html.index("Findings that matter most"):]
    assert "None: no finding questions a verdict (2 qualify the evidence" in summary[:400]


def test_parts_and_variants_are_rows_not_json() -> None:
    from audit.report.viewmodels import _evidence

    claim = C({"id": "all", "kind": "all", "verdict": "not reproduced", "evidence": {
        "parts": [{"label": "slip 0.1", "kind": "value", "verdict": "not reproduced",
                   "observed": 0.24, "band": [0.0, 0.05],
                   "evidence": {"ci": [0.21, 0.26], "ci_method": "Korn-Graubard"}}],
        "matched_baseline": [{"label": "matched", "verdict": "not reproduced", "observed": 0.0,
                              "band": [3.2, 36]}],
        "sensitivity": [{"label": "collision = 'terminal'", "verdict": "reproduced"}],
    }})
    rows = {r.label: r for r in _evidence(claim)}
    part = rows["Part: slip 0.1"]
    assert part.value == "not reproduced"
    # The interval names its method, as a single claim's does (issue 14).
    assert "observed 0.24" in part.note and "CI [0.21, 0.26] (Korn-Graubard)" in part.note
    assert rows["Matched baseline"].note.startswith("observed 0")
    assert rows["Under collision = 'terminal'"].value == "reproduced"
    assert not any("{" in r.value for r in rows.values())


def test_the_sample_row_counts_runs_once_and_none_for_published_numbers() -> None:
    # Found from outside: an all-of claim of 4 runs read "1 seed · n = 12" (three parts'
    # n added up) and a consistency claim "n = 14 · deterministic" with nothing run.
    from audit.report.viewmodels import _evidence

    parts = [{"label": f"p{i}", "kind": "value", "verdict": "reproduced",
              "evidence": {"n": 4}} for i in range(3)]
    claim = C({"id": "all", "kind": "all", "verdict": "reproduced",
               "runs": ["r1", "r2", "r3", "r4"],
               "evidence": {"seeds_run": 1, "n": 12, "deterministic": True, "parts": parts}})
    (row,) = [r for r in _evidence(claim) if r.label == "Sample"]
    assert row.value == "1 seed · 4 runs"
    table = C({"id": "t", "kind": "consistency", "verdict": "reproduced",
               "evidence": {"n": 14, "deterministic": True}})
    (row,) = [r for r in _evidence(table) if r.label == "Sample"]
    assert row.value == "14 published numbers" and row.note == "no runs"


def test_all_claims_show_how_many_parts_reproduced() -> None:
    from audit.report.viewmodels import _observed_text

    claim = C({"id": "a", "verdict": "not reproduced", "observed": None, "evidence": {"parts": [
        {"label": "x", "kind": "value", "verdict": "reproduced"},
        {"label": "y", "kind": "value", "verdict": "not reproduced"}]}})
    assert _observed_text(claim, None) == "1 of 2 parts reproduced"
    assert _observed_text(C({"id": "v", "verdict": "reproduced", "observed": 2.5}),
                          None) == "2.5"


@pytest.mark.parametrize(
    ("seeds", "text"),
    [
        ({"default": {"gridworld": 15}, "override": None, "used": [15]}, "15 per instance"),
        ({"default": {"gridworld": 15}, "override": None, "used": [5, 15, 60]},
         "5–60 per instance, by claim (default 15)"),
        ({"default": {"gridworld": 15, "toy": 10}, "override": None, "used": [5, 15]},
         "5–15 per instance, by claim (default gridworld: 15, toy: 10)"),
        ({"default": {"gridworld": 15}, "override": 3, "used": [3]},
         "3 per instance (overridden on the command line)"),
        ({"default": {"gridworld": 15}, "override": None}, "15 per stochastic claim"),
    ],
)
def test_header_seeds_say_what_was_run(seeds: dict, text: str) -> None:
    from audit.report.viewmodels import _seed_text

    assert _seed_text(Seeds.from_json(seeds)) == text


# --------------------------------------------------------------------------- issue 18

_SIGNIFICANCE = {
    "id": "sig", "kind": "significance", "verdict": "reproduced", "observed": 0.05,
    "reason": "p = 0.0495 < alpha = 0.05", "published": None, "band": None,
    "items": [{"label": "map 1", "condition": "a", "value": 0.85},
              {"label": "map 1", "condition": "b", "value": 0.8},
              {"label": "map 2", "condition": "a", "value": 0.65},
              {"label": "map 2", "condition": "b", "value": 0.6}],
    "evidence": {"statistic": 0.05, "aggregate": 0.05, "ci": [0.0004, 0.0996],
                 "ci_level": 0.95, "p_value": 0.0495, "p_kind": "permutation",
                 "p_interval": [0.0, 0.0002821199772501434], "p_level": 0.99,
                 "p_adjusted": {"holm": 0.099, "bh": 0.0743, "family_size": 3},
                 "observed_effect": {"name": "difference / pooled within-map sd",
                                     "value": 0.74}, "alpha": 0.05},
}


def test_a_significance_claim_says_why_in_its_row() -> None:
    from audit.report.viewmodels import _row

    why = _row(C(_SIGNIFICANCE), "a").why
    for needle in ("difference 0.05", "95 % CI [0.0004, 0.0996]", "standardised 0.74",
                   "p = 0.0495", "Holm 0.099", "BH 0.0743", "α = 0.05"):
        assert needle in why, (needle, why)
    assert "family" not in why


def test_an_all_claim_row_shows_its_parts_verdicts() -> None:
    from audit.report.viewmodels import _row

    claim = C({"id": "all", "kind": "all", "verdict": "not reproduced", "observed": None,
               "evidence": {"parts": [
                   {"label": "mean sweeps", "kind": "value", "verdict": "not reproduced",
                    "observed": 5475.0, "band": [487.8, 596.2]},
                   {"label": "fewest", "kind": "value", "verdict": "reproduced",
                    "observed": None, "band": None}]}})
    assert _row(claim, "a").why == ("mean sweeps: not reproduced (5\u202f475, band "
                                    "[487.8, 596.2]); fewest: reproduced")


@pytest.mark.parametrize(("lo", "hi", "text"), [
    (0.0, 0.0002821199772501434, "[0, 0.0002821]"),
    (0.02974476774229607, 0.0412, "[0.02974, 0.0412]"),
    (26.05, 26.150000000000002, "[26.05, 26.15]"),
    (1.00001, 1.00002, "[1.00001, 1.00002]"),  # more digits only where four print one number
    (None, 3.0, "[—, 3]"),
])
def test_intervals_are_printed_at_the_precision_of_the_data(lo, hi, text) -> None:
    from audit.report.viewmodels import fmt_interval

    assert fmt_interval(lo, hi) == text


@pytest.mark.parametrize(("ci", "method", "text"), [
    ((None, 17.0), "one-sided: the population's min is at most the smallest run", "(−∞, 17]"),
    ((1.8, None), "one-sided: the population's max is at least the largest run", "[1.8, ∞)"),
    ((0.2, 0.4), "t", "[0.2, 0.4]"),
    ((None, 0.4), "t", None),  # a missing end of a two-sided interval: nothing to show
])
def test_a_one_sided_interval_reads_as_one(ci, method, text) -> None:
    # Found from outside: "95 % CI [—, 17]" in the evidence, and the part's line dropped the
    # interval, leaving a point inside its band with a verdict of inconclusive unexplained.
    from audit.report.viewmodels import _outcome_note, fmt_ci

    assert fmt_ci(ci, method) == text
    part = Part(label="p", kind="value", verdict="inconclusive", observed=17.0,
                band=(14.0, 48.0))
    note = _outcome_note(part, ci, method)
    assert (f"CI {text}" in note) if text else "CI" not in note


def test_a_two_sided_sensitivity_claims_band_is_the_region_to_leave() -> None:
    # Found from outside: "band [-1, 1]" beside an observed 3 that was reproduced.
    from audit.report.viewmodels import fmt_claim_band

    assert fmt_claim_band("sensitivity", (-1.0, 1.0)) == "|difference| ≥ 1"
    assert fmt_claim_band("sensitivity", (0.2, None)) == "≥ 0.2"
    assert fmt_claim_band("value", (-1.0, 1.0)) == "[-1, 1]"


def test_an_all_of_claim_without_its_own_band_shows_none() -> None:
    # Found from outside: "Published —" and "Band — —" above the parts that have them.
    from audit.report.viewmodels import _evidence
    from audit.results import Evidence

    part = Part(label="p", kind="value", verdict="reproduced", observed=1.0, band=(0.9, 1.0))
    claim = ClaimResult(id="c", kind="all", verdict="reproduced",
                        evidence=Evidence(parts=(part,)))
    labels = [row.label for row in _evidence(claim)]
    assert "Band" not in labels and "Published" not in labels and "Part: p" in labels
    # Nor a significance test, which has neither (found from outside: "Band — —").
    test = ClaimResult(id="s", kind="significance", verdict="reproduced",
                       evidence=Evidence(p_value=0.01, alpha=0.05))
    labels = [row.label for row in _evidence(test)]
    assert "Band" not in labels and "Published" not in labels


def test_a_part_downgraded_by_holm_says_so() -> None:
    # Found from outside: "a vs b: inconclusive (0.53, band [-2, 2])", no word of Holm.
    from audit.report.viewmodels import _outcome_note, _part_why

    note = "not reproduced unadjusted, but not after Holm across the 2 parts (p = 0.0848)"
    # The note is the part's own field, not read back out of its reason's text.
    part = Part(label="a vs b", kind="comparison", verdict="inconclusive", observed=0.53,
                band=(-2.0, 2.0), reason="r", holm_note=note)
    assert note in _part_why(part) and note in _outcome_note(part, None)


def test_the_p_interval_is_a_readable_note_not_a_json_dump() -> None:
    from audit.report.viewmodels import _evidence

    rows = {r.label: r for r in _evidence(C(_SIGNIFICANCE))}
    assert "99 % Monte-Carlo interval [0, 0.000282]" in rows["p-value"].note
    assert "p interval" not in rows
    assert rows["Adjusted p"].value == "Holm 0.099 · BH 0.0743"
    assert rows["Adjusted p"].note == "over a family of 3 tests"
    assert rows["Observed effect size"].value == "0.74"


def test_no_page_prints_a_float_at_full_precision(page: str, markdown: str) -> None:
    for text in (page, markdown):
        assert not re.search(r"\d\.\d{9,}", re.sub(r"data:image[^\"]+", "", text))


def _compared(status: str, **change) -> dict:
    results = load_results()
    first = results["claims"][0]["id"]
    results["compared_to"] = {"source": "reports-old", "created": "2026-01-02T03:04:05+00:00",
                              "changes": [{"id": first, "status": status, **change},
                                          {"id": "gone", "status": "removed"}]}
    return results


def test_compare_to_adds_a_changed_since_column(tmp_path: Path) -> None:
    results = _compared("regressed", old_verdict="reproduced", new_verdict="not reproduced",
                        old_observed=1.0, new_observed=2.0)
    vm = build_report(R(results), load_runs(), figures=load_figures())
    assert vm.claims[0].row.changed == "regressed: reproduced → not reproduced"
    assert {c.row.changed for c in vm.claims[1:]} == {"unchanged"}
    assert vm.summary.compared.startswith("Since reports-old (2026-01-02 03:04 UTC): "
                                          "1 claim changed, 1 regressed; 1 no longer verified")
    write_report(R(results), load_runs(), tmp_path)
    md = (tmp_path / "report.md").read_text(encoding="utf-8")
    page = (tmp_path / "index.html").read_text(encoding="utf-8")
    assert "| Changed since |" in md and "regressed: reproduced → not reproduced" in md
    assert ">Changed since</th>" in page and 'class="changed regressed"' in page
    assert "1 claim changed, 1 regressed" in md and "1 claim changed, 1 regressed" in page


def test_an_observed_change_shows_both_values() -> None:
    results = _compared("changed", old_verdict="reproduced", new_verdict="reproduced",
                        old_observed=0.41, new_observed=0.45)
    row = build_report(R(results), load_runs(), figures=load_figures()).claims[0].row
    assert row.changed == "changed: 0.41 → 0.45"


def test_without_compare_to_there_is_no_changed_column(page: str, markdown: str) -> None:
    assert "Changed since" not in page and "Changed since" not in markdown


def test_the_header_says_how_many_calibration_cells_meet_their_target() -> None:
    from audit.report.viewmodels import _header
    from audit.results import Calibration

    results = dataclasses.replace(R(load_results()), calibration=Calibration(
        false_positives=0.051, coverage=0.942, coverage_range=(0.817, 1.0), cells=71,
        cells_met=62, reps=2000, command="python -m benchmarks.calibration --write",
        doc="docs/statistics.md"))
    (item,) = [m for m in _header(results).meta if m.label == "Statistics"]
    # The averages alone would hide the nine cells that miss.
    assert "false positives 5.1 %" in item.value
    assert item.value.startswith("62 of 71 calibration cells on target; ")
    # Found from outside: "coverage 95 %" read as every cell's, where they ran 81.7-100 %.
    assert "coverage 94.2 % on average (81.7–100 % across cells)" in item.value


def _calibrated(doc: str = "docs/statistics.md") -> Results:
    from audit.results import Calibration

    return dataclasses.replace(R(load_results()), calibration=Calibration(
        false_positives=0.051, coverage=0.942, cells=71, cells_met=62, reps=2000,
        command="python -m benchmarks.calibration --write", doc=doc))


def test_the_report_carries_its_statistics_document_and_links_it_beside_itself(
        tmp_path) -> None:
    # Found from outside: "../docs/statistics.md" was broken for a report outside reports/,
    # then file:///work/main/docs/statistics.md for one in a pull-request comment or on
    # another machine. The report folder now holds the document: it goes where the report goes.
    doc = Path(__file__).resolve().parent.parent / "docs" / "statistics.md"
    (item,) = [m for m in build_report(_calibrated(), load_runs()).header.meta
               if m.label == "Statistics"]
    assert item.href == "statistics.md"
    out = tmp_path / "a" / "b"
    paths = write_report(_calibrated(), load_runs(), out)
    assert [p.name for p in paths] == [*REPORT_FILES, "statistics.md"]
    assert (out / "statistics.md").read_bytes() == doc.read_bytes()
    page = (out / "index.html").read_text("utf-8")
    markdown = (out / "report.md").read_text("utf-8")
    assert '<a href="statistics.md">62 of' in page and "](statistics.md)" in markdown
    assert "file:" not in page and "file:" not in markdown


@pytest.mark.parametrize("doc", ["docs/no-such-page.md", "README.md", "../../etc/passwd",
                                 "/etc/passwd", "docs"])
def test_a_calibration_document_not_in_the_docs_is_neither_copied_nor_linked(
        tmp_path, doc: str) -> None:
    # results.json names the document: a report copies only a page of audit's own docs/.
    (item,) = [m for m in build_report(_calibrated(doc), load_runs()).header.meta
               if m.label == "Statistics"]
    assert item.href == ""
    paths = write_report(_calibrated(doc), load_runs(), tmp_path)
    assert [p.name for p in paths] == list(REPORT_FILES)
    assert not (tmp_path / "statistics.md").exists()


def test_an_undecided_significance_test_says_why_in_every_report(write_claim, header,
                                                                  tmp_path: Path) -> None:
    # Found from outside: "cannot reach alpha" reached results.json only; the pages showed
    # "p = 0.05 (mid-p); α = 0.05" beside "inconclusive", with "± 0 Monte-Carlo s.e." and
    # "permutations tried [5000]" for a test that enumerated its 20 arrangements.
    from audit import cli

    body = """\
id: few
kind: significance
seeds: 3
conditions:
  a: {solver: toy_normal, maps: [1], params: {mean: 5.0}}
  b: {solver: toy_normal, maps: [1], params: {mean: 0.0}}
a: a
b: b
metric: score
expect: significant
"""
    value = """\
id: near
kind: value
seeds: 4
conditions: {m: {solver: toy_normal, maps: [1]}}
condition: m
metric: score
expect: {range: [0.5, 10], reason: r}
"""
    out = tmp_path / "r"
    cli.main(["verify", str(write_claim(header + body)), str(write_claim(header + value)),
              "--out", str(out), "-j", "1", "--no-cache"])
    for name in ("index.html", "report.md", "junit.xml"):
        text = (out / name).read_text(encoding="utf-8")
        assert "cannot reach alpha" in text, name
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "exact: all 20 arrangements of the runs" in html
    assert "Monte-Carlo s.e." not in html and "permutations tried" not in html
    junit = (out / "junit.xml").read_text(encoding="utf-8")
    # ("Power: 1 seeds needed: 6" ran the value into its note)
    assert re.search(r"Power: [\d.]+ \(seeds needed: \d+\)", junit), junit


def test_a_claims_numbers_are_printed_with_the_digits_that_tell_them_apart(
        write_claim, header, tmp_path: Path) -> None:
    # Found from outside: "observed 18.73 vs published 18.73; band [18.728, 18.73] -> not
    # reproduced": at four digits the observed value seemed to sit inside its band.
    from audit import cli
    from audit.report.viewmodels import resolving_digits

    assert resolving_digits(18.7279, 18.729, [18.728, 18.730]) == 6
    assert resolving_digits(0.5, [0.4, 0.6]) == 4 and resolving_digits(None, [1, None]) == 4
    body = """\
id: close
kind: value
conditions: {m: {solver: toy_const, maps: [2], params: {actions: 8}}}
condition: m
metric: score
expect: {value: 11.0004, tolerance: {absolute: 0.0003}, reason: r}
"""
    out = tmp_path / "r"
    cli.main(["verify", str(write_claim(header + body)), "--out", str(out), "-j", "1",
              "--no-cache"])
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "| 11 | 11.0004 | ± 0.0003 |" in md  # observed, published, tolerance
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "<dt>Published</dt><dd>11.0004" in html
    assert "<dt>Band</dt><dd>[11.0001, 11.0007]" in html


def test_a_verification_without_the_cache_says_so(write_claim, header, tmp_path: Path) -> None:
    # Found from outside: with --no-cache the header read "0 hits · 44 misses", like a cold
    # cache; and "1 misses".
    from audit import cli

    body = ("id: v\nkind: value\nconditions: {m: {solver: toy_const, maps: [1]}}\n"
            "condition: m\nmetric: score\nexpect: {range: [0, 100], reason: r}\n")
    path = write_claim(header + body)
    cli.main(["verify", str(path), "--out", str(tmp_path / "a"), "-j", "1", "--no-cache"])
    assert "disabled (--no-cache)" in (tmp_path / "a" / "report.md").read_text("utf-8")
    assert json.loads((tmp_path / "a" / "results.json").read_text())["cache"]["disabled"]
    cli.main(["verify", str(path), "--out", str(tmp_path / "b"), "-j", "1",
              "--cache-dir", str(tmp_path / "c")])
    md = (tmp_path / "b" / "report.md").read_text("utf-8")
    assert "0 hits · 1 miss" in md and "disabled" not in md
    assert json.loads((tmp_path / "b" / "results.json").read_text())["cache"]["disabled"] is False


def test_a_junit_case_times_its_share_of_the_runs_computed_now(write_claim, header,
                                                                tmp_path: Path) -> None:
    # Found from outside: every <testcase> had time="0" while the terminal and the suite
    # gave durations. A claim's time is its runs' computing time, shared runs shared out.
    import pandas as pd

    from audit.report.viewmodels import _RunsIndex
    from audit.table import as_table

    index = _RunsIndex(as_table(pd.DataFrame({
        "run_id": ["r1", "r2", "r3"], "claim_ids": ["a;b", "a", "a"],
        "cache_hit": [False, True, False], "seconds": [2.0, 1.0, 0.5]})))
    assert index.computed_seconds(["r1", "r2", "r3"]) == pytest.approx(1.5)
    assert index.computed_seconds(["r1"]) == pytest.approx(1.0)
    from audit import cli

    body = """\
id: {id}
kind: value
seeds: 3
conditions: {{m: {{solver: toy_normal, maps: [1]}}}}
condition: m
metric: score
expect: {{range: [-10, 10], reason: r}}
"""
    out = tmp_path / "r"
    cli.main(["verify", *(str(write_claim(header + body.format(id=i))) for i in ("a", "b")),
              "--out", str(out), "-j", "1", "--no-cache"])
    runs = pd.read_csv(out / "runs.csv")
    cases = list(ET.parse(out / "junit.xml").getroot().iter("testcase"))
    times = [float(c.get("time")) for c in cases]
    # Both claims read the same three runs: each carries half of their time.
    assert times[0] == pytest.approx(times[1], abs=1e-3)
    assert sum(times) == pytest.approx(float(runs["seconds"].sum()), abs=2e-3)


def test_a_full_disk_under_the_report_is_one_line_not_a_crash(tmp_path: Path) -> None:
    # Found from outside: ENOSPC while writing the report was exit 3, "a bug in audit".
    import errno

    from audit.errors import ExitCode, UsageError
    from audit.report.output import publish

    out = tmp_path / "reports"
    publish(out, lambda staging: (staging / "index.html").write_text("old"))

    def full(staging: Path) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(UsageError, match="No space left on device") as raised:
        publish(out, full)
    assert raised.value.exit_code == ExitCode.USAGE
    assert (out / "index.html").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".reports.tmp")] == []


def test_an_errored_part_says_why_in_its_line() -> None:
    # Found from outside: report.md read "longer paths on every map: error" with no reason.
    from audit.report.viewmodels import _part_why

    part = Part(label="longer paths", kind="comparison", verdict="error",
                reason="'distance' must be finite in some run on map 1 (got none of 15)")
    assert _part_why(part) == ("longer paths: error ('distance' must be finite in some run "
                               "on map 1 (got none of 15))")


def test_a_consistency_part_reads_as_interval_arithmetic_not_a_ci() -> None:
    # Found from outside: "observed 1.85, CI [1.8, 1.9], band [1.75, 1.85]" read as an
    # interval sticking out of its band, yet reproduced: the rule is that the two meet.
    from audit.report.viewmodels import _outcome_note, _part_why

    part = Part(label="distance vs A*(8)", kind="consistency", verdict="reproduced",
                observed=1.85, band=(1.75, 1.85))
    note = _outcome_note(part, (1.8, 1.9))
    assert "CI" not in note and "recomputed from the rounded items: [1.8, 1.9]" in note
    assert "consistent where the two meet" in note
    assert "published value's rounding [1.75, 1.85]" in _part_why(part)


def test_evidence_says_what_its_less_obvious_fields_are() -> None:
    # Found from outside: "p outside 1" read as a p of 1, "mean a" as nothing in particular;
    # an all-of claim whose parts ran 1 and 2 seeds read "1 seed"; "at most 93.3 %" read as
    # a bound of a share that is exact.
    from audit.report.viewmodels import _evidence

    sig = copy.deepcopy(_SIGNIFICANCE)
    sig["evidence"].update({"p_outside": 1.0, "mean_a": 0.75, "mean_b": 0.7})
    labels = {r.label for r in _evidence(C(sig))}
    assert {"p of 'the truth is inside the band' (small: outside)", "mean of condition a",
            "mean of condition b"} <= labels and "p outside" not in labels
    parts = [{"label": f"p{s}", "kind": "value", "verdict": "inconclusive",
              "evidence": {"seeds_run": s, "n": s}} for s in (1, 2)]
    claim = C({"id": "a", "kind": "all", "verdict": "inconclusive", "runs": ["r1", "r2"],
               "evidence": {"seeds_run": 1, "parts": parts, "dropped_runs": 56,
                            "dropped_share": 56 / 60, "dropped_condition": "ql"}})
    (sample,) = [r for r in _evidence(claim) if r.label == "Sample"]
    assert sample.value.startswith("1–2 seeds (by part)")
    assert "56 dropped (93.3 % of ql's runs)" in sample.value and "at most" not in sample.value


def test_a_p_at_the_permutations_resolution_is_not_shown_with_a_larger_error() -> None:
    # Found from outside: "p-value 5e-5 ± 7.1e-5 Monte-Carlo s.e.", an error above the value.
    from audit.report.viewmodels import _evidence

    sig = copy.deepcopy(_SIGNIFICANCE)
    sig["evidence"].update({"p_value": 5e-5, "p_mc_se": 7.1e-5, "permutations": 20000,
                            "p_interval": [0.0, 0.00023]})
    (row,) = [r for r in _evidence(C(sig)) if r.label == "p-value"]
    assert "±" not in row.note and "at the resolution of 20\u202f000 permutations" in row.note
    assert "Monte-Carlo interval [0, 0.00023]" in row.note


def test_a_part_decided_item_by_item_cites_its_items_not_the_aggregate() -> None:
    # Found from outside: "no longer on any map: inconclusive (-0.1943, band [-1, 100])",
    # an aggregate inside its band, where the part is decided map by map.
    from audit.report.viewmodels import _outcome_note, _part_why
    from audit.results import Evidence

    reason = "not decided against the band [-1, 100]: map 1 vs astar8, map 2 vs astar8"
    part = Part(label="no longer on any map", kind="comparison", verdict="inconclusive",
                observed=-0.1943, band=(-1.0, 100.0), reason=reason,
                evidence=Evidence(require="every", ci=(-0.73, 0.35)))
    assert _part_why(part) == f"no longer on any map: inconclusive ({reason})"
    assert f"decided item by item: {reason}" in _outcome_note(part, part.evidence.ci)


def test_the_sample_row_names_each_conditions_seeds_where_they_differ() -> None:
    # Found from outside: 20 seeds against 8 read "Sample 8 seeds · n = 56".
    from audit.report.viewmodels import _evidence
    from audit.results import Evidence

    claim = ClaimResult(id="s", kind="significance", verdict="reproduced", evidence=Evidence(
        seeds_run=8, n=56, seeds_by_condition={"heur": 20, "zero": 8}, p_value=0.01))
    (row,) = [r for r in _evidence(claim) if r.label == "Sample"]
    assert row.value.startswith("20 (heur) and 8 (zero) seeds per map · n = 56")
