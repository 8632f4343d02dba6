"""Render junit.xml: one test case per claim, so CI systems show claims as tests."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING, Any

from audit.report.viewmodels import ReportVM

if TYPE_CHECKING:
    from audit.results import Results

__all__ = ["render_junit"]

# XML 1.0 cannot carry most control characters even escaped; ElementTree would write them
# and produce a file no parser accepts, so they are replaced.
_INVALID_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def _x(text: Any) -> str:
    """Return text that XML 1.0 can carry."""
    return _INVALID_XML.sub("\ufffd", str(text))


def _details(claim: Any) -> str:
    """Return a plain-text summary of a claim's evidence for the test case's output."""
    lines = [f"{claim.row.id}: {claim.row.badge.label}",
             f"statement: {claim.row.statement}",
             f"source: {claim.row.paper} {claim.row.location}".rstrip(),
             f"observed {claim.row.observed} vs published {claim.row.published}; "
             f"band {claim.row.band} ({claim.row.tolerance})"]
    if claim.row.why:
        lines.append(f"why: {claim.row.why}")
    if claim.row.changed:  # with --compare-to
        lines.append(f"since the comparison: {claim.row.changed}")
    lines += [f"{e.label}: {e.value}" + (f" ({e.note})" if e.note else "")
              for e in claim.evidence]
    lines += [f"finding [{f.kind}]: {f.message}" for f in claim.findings]
    return "\n".join(lines) + "\n"


def render_junit(vm: ReportVM, results: Results | None = None) -> str:
    """Render the claims as a JUnit XML test suite.

    Passing: reproduced as expected. Skipped (xfail-like): an expected non-reproduction,
    with its reason. Failure: any other unexpected verdict. Error: the claim could not be
    evaluated.
    """
    wall = float(results.wall_time_s or 0.0) if results is not None else 0.0
    created = results.created if results is not None else None
    suites = ET.Element("testsuites", name="audit")
    suite = ET.SubElement(suites, "testsuite", name="audit verify", timestamp=_x(created or ""))
    if vm.summary.compared:  # --compare-to: what changed since the baseline, for CI to show
        props = ET.SubElement(suite, "properties")
        ET.SubElement(props, "property", name="compared_to", value=_x(vm.summary.compared))
    counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for claim in vm.claims:
        row = claim.row
        classname = " / ".join(p for p in (row.paper, claim.file) if p) or "audit"
        case = ET.SubElement(suite, "testcase", classname=_x(classname), name=_x(row.id),
                             time=f"{claim.seconds:.3f}")
        counts["tests"] += 1
        verdict = row.badge.verdict
        if verdict == "error":
            el = ET.SubElement(case, "error", message=_x(claim.error or "claim not evaluated"),
                               type="error")
            el.text = _x(claim.error)
            counts["errors"] += 1
        elif not row.as_expected:
            expected = claim.expected_verdict or "reproduced"
            el = ET.SubElement(case, "failure", type=_x(verdict),
                               message=_x(f"{verdict}, expected {expected}"))
            el.text = _x(_details(claim))
            counts["failures"] += 1
        elif verdict != "reproduced":
            reason = claim.expected_reason or f"expected {verdict}"
            ET.SubElement(case, "skipped", message=_x(f"{verdict} (expected): {reason}"))
            counts["skipped"] += 1
        out = ET.SubElement(case, "system-out")
        out.text = _x(_details(claim))
    for key, value in counts.items():
        suite.set(key, str(value))
        suites.set(key, str(value))
    # A case's time is its share of the runs computed now (a cached run cost nothing); the
    # suite's is the verification's wall time, which the parallel runs do not add up to.
    suite.set("time", f"{wall:.3f}")
    suites.set("time", f"{wall:.3f}")
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"
