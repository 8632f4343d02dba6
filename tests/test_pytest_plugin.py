"""Tests of the pytest plugin: `pytest --audit` collects claims as items."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

# Imported here, in the outer session: pytester's in-process runs drop the modules an inner
# run imported, so each inner run would import PyYAML afresh, while libyaml's C parser (an
# extension module, never re-initialised) keeps emitting the first import's event classes,
# which the new composer does not recognise (this file alone failed 3 tests that way).
import audit.documents  # noqa: F401
from audit import pytest_plugin
from audit.results import ClaimResult

pytest_plugins = ["pytester"]

TOY = Path(__file__).parent / "data" / "toy_claims"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\ntags: [toy]\n"


def _claim(cid: str, value: float, expected: str | None = None, tags: str = "") -> str:
    text = HEAD + textwrap.dedent(f"""\
        id: {cid}
        kind: value
        conditions: {{m: {{solver: toy_const, maps: [1]}}}}
        condition: m
        metric: score
        expect: {{value: {value}, tolerance: {{absolute: 0.1}}, reason: stated}}
        """)
    if expected:
        text += f"expected: {{verdict: {expected}, reason: known on purpose}}\n"
    if tags:
        text = text.replace("tags: [toy]", f"tags: [toy, {tags}]")
    return text


@pytest.fixture
def claims_dir(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.syspath_prepend(str(TOY))
    monkeypatch.setenv("PYTHONPATH", str(TOY))  # for the subprocess and xdist workers
    pytester.makeconftest("import toy_solvers  # registers the toy solvers\n")
    d = pytester.mkdir("claims")
    # toy_const scores 12.5 on map 1 with its default 4 actions.
    (d / "good.yaml").write_text(_claim("toy-good", 12.5, tags="fast"), encoding="utf-8")
    (d / "known.yaml").write_text(_claim("toy-known", 99, "not reproduced"), encoding="utf-8")
    (d / "bad.yaml").write_text(_claim("toy-bad", 99), encoding="utf-8")
    return d


def test_inert_without_the_flag(pytester: pytest.Pytester, claims_dir: Path) -> None:
    result = pytester.runpytest("claims", "-p", "no:cacheprovider")
    result.assert_outcomes()  # nothing collected: YAML files are not tests by default


def test_verdicts_become_outcomes(pytester: pytest.Pytester, claims_dir: Path) -> None:
    result = pytester.runpytest("--audit", "claims", "-rxf")
    result.assert_outcomes(passed=1, xfailed=1, failed=1)
    out = result.stdout.str()
    assert "bad.yaml:1: toy-bad: not reproduced (expected reproduced); observed 12.5; " \
        "band [98.9, 99.1]" in out
    assert "toy-known - not reproduced (expected): known on purpose" in out
    assert "Traceback" not in out


def test_k_selects_by_id_and_tag(pytester: pytest.Pytester, claims_dir: Path) -> None:
    pytester.runpytest("--audit", "claims", "-k", "fast").assert_outcomes(passed=1)
    pytester.runpytest("--audit", "claims", "-k", "toy-known").assert_outcomes(xfailed=1)


def test_error_verdict_is_an_error(pytester: pytest.Pytester, claims_dir: Path) -> None:
    text = _claim("toy-err", 1).replace("maps: [1]", "maps: [1], params: {undefined_on: 1}")
    (claims_dir / "err.yaml").write_text(text, encoding="utf-8")
    result = pytester.runpytest("--audit", "claims/err.yaml")
    result.assert_outcomes(errors=1)
    # Found from outside: the error printed ~530 lines of pytest's own frames.
    out = result.stdout.str()
    assert "err.yaml:1: toy-err: " in out and "_pytest" not in out
    assert len(out.splitlines()) < 20


def test_one_id_in_two_files_is_a_collection_error(pytester: pytest.Pytester,
                                                   claims_dir: Path) -> None:
    # Found from outside: two files of one id ran as two passing items, where `audit
    # verify` refuses them.
    (claims_dir / "again.yaml").write_text(_claim("toy-good", 12.5), encoding="utf-8")
    result = pytester.runpytest("--audit", "claims/good.yaml", "claims/again.yaml")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*again.yaml:1: id: expected an id unique across claim "
                                 "files, got 'toy-good', already used at *good.yaml:1*"])


@pytest.mark.parametrize("seeds", ["0", "-3", "1001"])
def test_unusable_audit_seeds_are_one_usage_error(pytester: pytest.Pytester, claims_dir: Path,
                                                  seeds: str) -> None:
    # Found from outside: --audit-seeds 0 errored every claim with 3 442 lines of traceback.
    result = pytester.runpytest("--audit", "claims", f"--audit-seeds={seeds}")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*'--audit-seeds' must be between 1 and 1000 (got {seeds})*"])


def test_invalid_file_is_a_collection_error(pytester: pytest.Pytester,
                                            claims_dir: Path) -> None:
    (claims_dir / "broken.yaml").write_text(_claim("toy-x", 1).replace("kind: value",
                                                                       "kind: valeu"))
    result = pytester.runpytest("--audit", "claims/broken.yaml")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*broken.yaml:*kind*"])
    assert "Traceback" not in result.stdout.str()


def test_junit_and_last_failed(pytester: pytest.Pytester, claims_dir: Path) -> None:
    result = pytester.runpytest("--audit", "claims", "--junitxml=out.xml")
    result.assert_outcomes(passed=1, xfailed=1, failed=1)
    xml = (pytester.path / "out.xml").read_text()
    assert 'name="toy-bad"' in xml and 'name="toy-good"' in xml
    pytester.runpytest("--audit", "claims", "--lf").assert_outcomes(failed=1)


def test_runs_in_xdist_workers(pytester: pytest.Pytester, claims_dir: Path) -> None:
    result = pytester.runpytest_subprocess("--audit", "claims", "-n", "2", "-p",
                                           "no:cacheprovider")
    result.assert_outcomes(passed=1, xfailed=1, failed=1)


def test_summary_formats_intervals_and_p() -> None:
    text = pytest_plugin.summary(ClaimResult.from_json(
        {"id": "c", "verdict": "inconclusive", "expected_verdict": "reproduced",
         "observed": 0.029744767742, "band": [0.0, 0.05],
         "evidence": {"ci": [0.0123456, 0.0456789], "p_value": 0.0312}}))
    assert text == ("inconclusive (expected reproduced); observed 0.02974; band [0, 0.05]; "
                    "interval [0.01235, 0.04568]; p = 0.0312")


def test_summary_says_why_an_inconclusive_claim_is_undecided() -> None:
    # Found from outside: an inconclusive failure was one line of numbers, without the
    # reason or the seeds that would decide that the report gives.
    text = pytest_plugin.summary(ClaimResult.from_json(
        {"id": "c", "verdict": "inconclusive", "expected_verdict": "reproduced",
         "observed": 0.5, "band": [0.0, 1.0], "evidence": {"ci": [0.2, 1.2]},
         "reason": "95 % CI [0.2, 1.2] straddles the band [0, 1]; about 9 seeds per map "
                   "give 80% power to decide"}))
    assert text.endswith("; because 95 % CI [0.2, 1.2] straddles the band [0, 1]; about 9 "
                         "seeds per map give 80% power to decide")


@pytest.mark.parametrize(("options", "env", "needle"), [
    (["--audit-cache-dir={afile}"], None, "'--audit-cache-dir' must be a folder (got "
                                          "'{afile}': a file)"),
    (["--audit-cache-dir="], None, "'--audit-cache-dir' must be a folder path (got '')"),
    ([], "{afile}", "'AUDIT_CACHE_DIR' must be a folder (got '{afile}': a file)"),
    (["--audit-jobs=-5"], None, "'--audit-jobs' must be a positive number, 0 or -1 for all "
                                "(got -5)"),
], ids=["cache-file", "cache-empty", "env-file", "jobs-negative"])
def test_unusable_audit_options_are_one_usage_error(pytester: pytest.Pytester,
                                                    claims_dir: Path,
                                                    monkeypatch: pytest.MonkeyPatch,
                                                    options: list[str], env: str | None,
                                                    needle: str) -> None:
    # Found from outside: a cache folder that is a file errored every claim with ~700 lines
    # of traceback each, and --audit-jobs -5 passed, where `audit verify` refuses both.
    afile = pytester.path / "afile"
    afile.write_text("x\n")
    if env is not None:
        monkeypatch.setenv("AUDIT_CACHE_DIR", env.format(afile=afile))
    result = pytester.runpytest("--audit", "claims", *(o.format(afile=afile) for o in options))
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines([f"*{needle.format(afile=afile)}*"])
    assert "Traceback" not in result.stderr.str() + result.stdout.str()


def test_an_all_claims_failure_shows_each_parts_evidence() -> None:
    # Found from outside: "observed -; band -; because slip 0.0 succeeds: inconclusive; ..."
    # without the parts' values and bands that junit.xml and report.md give.
    part = {"kind": "value", "observed": 0.2625, "band": [0.0, 0.05]}
    text = pytest_plugin.summary(ClaimResult.from_json(
        {"id": "c", "kind": "all", "verdict": "not reproduced",
         "expected_verdict": "reproduced",
         "reason": "slip 0.0: reproduced; slip 0.1: not reproduced",
         "evidence": {"parts": [
             {**part, "label": "slip 0.0", "verdict": "reproduced", "observed": 0.01},
             {**part, "label": "slip 0.1", "verdict": "not reproduced"}]}}))
    assert text == ("not reproduced (expected reproduced); slip 0.0: reproduced (0.01, band "
                    "[0, 0.05]); slip 0.1: not reproduced (0.2625, band [0, 0.05])")


def test_a_folder_without_claims_says_so(pytester: pytest.Pytester, claims_dir: Path) -> None:
    # Found from outside: `pytest --audit empty/` was exit 5 with "no tests ran" alone.
    pytester.mkdir("empty")
    result = pytester.runpytest("--audit", "empty")
    assert result.ret == pytest.ExitCode.NO_TESTS_COLLECTED
    result.stdout.fnmatch_lines(["audit: no claim files (*.yaml, *.yml) under empty"])
