"""Tests of `audit diff`: which claims changed, regressions, formats and exit codes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from audit import cli
from audit.diff import compare, format_changes, load_results
from audit.errors import ExitCode, UsageError
from audit.results import RESULTS_FORMAT, Results, results_text


def _claim(cid: str, verdict: str = "reproduced", as_expected: bool = True,
           observed: Any = 1.0) -> dict[str, Any]:
    return {"id": cid, "verdict": verdict, "as_expected": as_expected, "observed": observed}


def _doc(*claims: dict[str, Any]) -> dict[str, Any]:
    """Return a results document of format 1 holding `claims` (as an earlier audit wrote)."""
    return {"format": 1, "claims": list(claims)}


def _results(*claims: dict[str, Any]) -> Results:
    return Results.from_json(_doc(*claims))


def _write(path: Path, data: dict[str, Any]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def test_identical_results_have_no_change() -> None:
    r = _results(_claim("a"), _claim("b", "not reproduced", True, 3.0))
    assert compare(r, r) == []
    # Found from outside: "no claim changed" read as nothing changed, while claims'
    # inputs and intervals had; the message names the three things diff compares.
    assert format_changes([], old_name="a", new_name="b") == (
        "no claim's verdict, as-expected status or observed value changed between a and b\n")
    assert "no claim changed" not in format_changes([], fmt="md")


@pytest.mark.parametrize(
    ("old", "new", "status"),
    [
        (_claim("a"), _claim("a", "not reproduced", False), "regressed"),
        (_claim("a", "inconclusive", False), _claim("a"), "fixed"),
        (_claim("a", observed=1.0), _claim("a", observed=1.5), "changed"),
        (_claim("a", "not reproduced", True), _claim("a", "inconclusive", True), "changed"),
        (_claim("a", observed=None), _claim("a", observed=2.0), "changed"),
    ],
)
def test_each_kind_of_change(old: dict, new: dict, status: str) -> None:
    (change,) = compare(_results(old), _results(new))
    assert change.status == status
    assert change.regressed == (status == "regressed")


def test_added_and_removed_claims_are_listed_but_not_regressions() -> None:
    changes = compare(_results(_claim("gone")), _results(_claim("new")))
    assert [(c.id, c.status) for c in changes] == [("new", "added"), ("gone", "removed")]
    assert not any(c.regressed for c in changes)
    # Found from outside: seven claims removed read "8 claims changed, 0 regressed".
    assert "2 claims changed (1 removed, 1 added), 0 regressed" in format_changes(changes)


def test_a_claim_added_with_an_unexpected_verdict_is_a_regression(tmp_path: Path) -> None:
    # Found from outside: a gate passed (exit 0) a new claim that fails.
    old, new = _results(_claim("a")), _results(_claim("a"), _claim("b", "inconclusive", False))
    (change,) = compare(old, new)
    assert (change.status, change.regressed) == ("added", True)
    assert "1 claim changed (1 added), 1 regressed" in format_changes([change])
    paths = [_write(tmp_path / f"{name}.json", _doc(*claims)) for name, claims in
             (("old", [_claim("a")]), ("new", [_claim("a"), _claim("b", "inconclusive", False)]))]
    assert cli.main(["diff", *map(str, paths)]) == ExitCode.UNEXPECTED


def test_a_rounding_difference_is_not_a_change() -> None:
    assert compare(_results(_claim("a", observed=0.1 + 0.2)),
                   _results(_claim("a", observed=0.3))) == []


@given(st.lists(st.tuples(st.sampled_from(["reproduced", "not reproduced", "inconclusive"]),
                          st.booleans(), st.floats(-1e6, 1e6)), max_size=8))
def test_a_result_compared_with_itself_never_changes(rows: list) -> None:
    r = _results(*(_claim(f"c{i}", v, e, x) for i, (v, e, x) in enumerate(rows)))
    assert compare(r, r) == []


def test_markdown_table_escapes_pipes_and_counts_regressions() -> None:
    changes = compare(_results(_claim("a|b")), _results(_claim("a|b", "error", False)))
    text = format_changes(changes, fmt="md")
    assert text.startswith("| claim | change |")
    assert "a\\|b" in text
    assert "1 claim changed, 1 regressed" in text


def test_load_results_reads_a_report_folder(tmp_path: Path) -> None:
    _write(tmp_path / "rep" / "results.json", _doc(_claim("a")))
    assert load_results(tmp_path / "rep").claims[0].id == "a"


def test_a_file_of_the_previous_format_compares_with_a_current_one(tmp_path: Path) -> None:
    old = _write(tmp_path / "old.json", _doc(_claim("a"), _claim("b")))
    current = _results(_claim("a"), _claim("b", "not reproduced", False, 0.2))
    new = tmp_path / "new.json"
    new.write_text(results_text(current), encoding="utf-8")
    assert json.loads(new.read_text())["format"] == RESULTS_FORMAT == 2
    (change,) = compare(load_results(old), load_results(new))
    assert (change.id, change.status, change.new_observed) == ("b", "regressed", 0.2)


@pytest.mark.parametrize(("doc", "match"), [
    ({"format": 3, "claims": []}, r"'format' must be one of \[1, 2\] \(got 3"),
    ({"format": 2, "claims": [{"id": "a", "verdict": "splendid"}]},
     r"'claims\[0\]\.verdict' must be one of"),
    ({"format": 2, "claims": [{"id": "a", "verdict": "reproduced", "colour": "red"}]},
     r"'claims\[0\]\.colour' must be a field of ClaimResult"),
])
def test_a_damaged_or_newer_results_file_is_refused_in_one_line(tmp_path: Path, doc: dict,
                                                                 match: str) -> None:
    with pytest.raises(UsageError, match=match):
        load_results(_write(tmp_path / "results.json", doc))


@pytest.mark.parametrize("content", [None, "not json", "[1, 2]", '{"claims": 3}'])
def test_load_results_refuses_what_is_not_a_results_file(tmp_path: Path,
                                                         content: str | None) -> None:
    path = tmp_path / "results.json"
    if content is not None:
        path.write_text(content, encoding="utf-8")
    with pytest.raises(UsageError, match=r"results\.json"):
        load_results(path)


def test_cli_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    old = _write(tmp_path / "old" / "results.json", _doc(_claim("a"), _claim("b")))
    same = _write(tmp_path / "same.json", _doc(_claim("a"), _claim("b")))
    worse = _write(tmp_path / "worse.json",
                   _doc(_claim("a"), _claim("b", "not reproduced", False, 0.2)))
    assert cli.main(["diff", str(old), str(same)]) == ExitCode.OK
    assert cli.main(["diff", str(tmp_path / "old"), str(worse)]) == ExitCode.UNEXPECTED
    out = capsys.readouterr().out
    assert "regressed" in out and "not reproduced · unexpected" in out
    assert cli.main(["diff", str(old), str(worse), "--format", "md"]) == ExitCode.UNEXPECTED
    assert "| b | regressed |" in capsys.readouterr().out
    assert cli.main(["diff", str(old), str(tmp_path / "missing")]) == ExitCode.USAGE
    assert cli.main(["diff", str(old), str(same), "--format", "html"]) == ExitCode.USAGE


def test_a_change_outside_verdict_status_and_observed_is_not_called_no_change(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Found from outside: claims whose bands moved printed "no claim changed"; diff
    # compares three things only, and its message now says which.
    old = _write(tmp_path / "old.json", _doc({**_claim("a"), "band": [0.0, 1.0]}))
    new = _write(tmp_path / "new.json", _doc({**_claim("a"), "band": [0.0, 2.0]}))
    assert cli.main(["diff", str(old), str(new)]) == ExitCode.OK
    out = capsys.readouterr().out
    assert out == (f"no claim's verdict, as-expected status or observed value changed "
                   f"between {old} and {new}\n")
