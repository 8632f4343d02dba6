"""Tests of the feedback while `audit verify` runs: typed engine events, lines, the bar."""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from audit import cli, engine, evaluation, progress
from audit.cache import Cache
from audit.errors import ExitCode
from audit.progress import ClaimEvaluated, RunsProgress
from audit.spec import load_claims

ROOT = Path(__file__).resolve().parents[1]
TOY = Path(__file__).parent / "data" / "toy_claims"


def _event(verdict: str, expected: str, *, cached: bool = False) -> ClaimEvaluated:
    return ClaimEvaluated("re-t1-pi-sweeps", verdict, expected, verdict == expected, 0.42, 1, 3,
                          cached=cached)


@pytest.mark.parametrize(("event", "line"), [
    (_event("reproduced", "reproduced"), "re-t1-pi-sweeps ....... reproduced  0.4 s"),
    (_event("not reproduced", "not reproduced"),
     "re-t1-pi-sweeps ....... not reproduced (expected)  0.4 s"),
    (_event("inconclusive", "reproduced"),
     "re-t1-pi-sweeps ....... inconclusive (unexpected; expected reproduced)  0.4 s"),
    (_event("error", "reproduced"), "re-t1-pi-sweeps ....... error  0.4 s"),
    (_event("reproduced", "reproduced", cached=True),
     "re-t1-pi-sweeps ....... reproduced  cached"),
])
def test_claim_line_is_like_pytest_verbose(event: ClaimEvaluated, line: str) -> None:
    assert progress.claim_line(event, width=20) == line


def test_claim_line_shows_a_hostile_id_inert() -> None:
    event = ClaimEvaluated("a\x1b[2Jb", "reproduced", "reproduced", True, 0.0, 1, 1)
    assert "\x1b" not in progress.claim_line(event, width=5)


def test_running_text_names_the_claims_in_flight() -> None:
    remaining = (("a", 3), ("b", 1), ("c", 2), ("d", 9))
    assert progress.running_text(remaining) == "a (3 left), b (1 left), c (2 left) and 1 more"


def test_engine_reports_typed_events_and_never_prints(capsys, tmp_path: Path) -> None:
    claims = load_claims([TOY])
    events: list[object] = []
    engine.verify(claims, cache=Cache(tmp_path / "c"), jobs=1, on_progress=events.append)
    assert capsys.readouterr() == ("", "")
    runs = [e for e in events if isinstance(e, RunsProgress)]
    done = [e for e in events if isinstance(e, ClaimEvaluated)]
    assert runs[0].done == 0 and runs[-1].done == runs[-1].total > 0
    assert [e.done for e in runs] == sorted(e.done for e in runs)
    # At the start every claim with runs is in flight; at the end none is.
    assert {cid for cid, _ in runs[0].remaining} <= {c.id for c in claims}
    assert runs[0].remaining and not runs[-1].remaining
    for event in runs:
        assert all(n > 0 for _, n in event.remaining)
    # Every claim is reported once, in order, after every run.
    assert [e.claim_id for e in done] == [c.id for c in claims]
    assert [e.index for e in done] == list(range(1, len(claims) + 1))
    assert events.index(done[0]) > events.index(runs[-1])
    assert all(e.count == len(claims) and e.seconds >= 0 for e in done)


def test_off_a_terminal_verify_prints_a_line_per_claim(tmp_path: Path, capsys) -> None:
    assert cli.main(["verify", str(TOY), "--out", str(tmp_path / "r"), "-j", "1",
                     "--cache-dir", str(tmp_path / "c")]) == ExitCode.OK
    err = capsys.readouterr().err
    results = json.loads((tmp_path / "r" / "results.json").read_text())
    for claim in results["claims"]:
        pattern = rf"^{re.escape(claim['id'])} \.+ {re.escape(claim['verdict'])}.*  [\d.]+ s$"
        assert re.search(pattern, err, re.M), (claim["id"], err)
    assert re.search(r"^runs: \d+ needed, 0 in the cache$", err, re.M), err
    assert re.search(r"^runs (\d+)/\1 · \d+ s$", err, re.M), err


def test_a_long_stretch_of_runs_prints_a_runs_line() -> None:
    out = io.StringIO()
    with progress.LineProgress(["slow-claim"], out, interval=0.05) as reporter:
        reporter(RunsProgress(0, 10, (), (("slow-claim", 10),)))
        reporter(RunsProgress(3, 10, ("k1", "k2", "k3"), (("slow-claim", 7),)))
        deadline = time.monotonic() + 10
        while "running: slow-claim (7 left)" not in out.getvalue() \
                and time.monotonic() < deadline:
            time.sleep(0.02)
    lines = out.getvalue().splitlines()
    assert lines[0] == "runs: 10 needed, 0 in the cache"
    assert any(re.fullmatch(r"runs 3/10 · \d+ s · running: slow-claim \(7 left\)", ln)
               for ln in lines), lines


def test_no_runs_line_while_nothing_runs() -> None:
    out = io.StringIO()
    with progress.LineProgress(["c"], out, interval=0.01) as reporter:
        reporter(RunsProgress(4, 4, ("a", "b", "c", "d")))
        time.sleep(0.1)
    assert out.getvalue() == "runs: 4 needed, 4 in the cache\n"


def test_on_a_terminal_the_bar_shows_eta_and_the_claims_in_flight() -> None:
    from rich.console import Console

    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=160, color_system=None)
    with progress.BarProgress(console) as bar:
        bar(RunsProgress(0, 20, (), (("dqn-claim", 20),)))
        bar(RunsProgress(5, 20, ("a",) * 5, (("dqn-claim", 15),)))
        bar._bar.refresh()
        text = buf.getvalue()
    assert "5/20" in text and "ETA" in text and "running: dqn-claim (15 left)" in text


def test_progress_for_picks_the_bar_only_on_a_terminal() -> None:
    assert isinstance(progress.progress_for(["a"], io.StringIO()), progress.LineProgress)


def test_verify_in_library_use_leaves_no_warning_and_the_filters_alone(tmp_path: Path) -> None:
    # A fresh process: statsmodels' first import is where its "always" filters come from.
    code = (
        "import sys, warnings; sys.path.insert(0, 'tests/data/toy_claims')\n"
        "import toy_solvers\n"
        "warnings.simplefilter('always')\n"
        "from audit import engine; from audit.cache import Cache; "
        "from audit.spec import load_claims\n"
        f"engine.verify(load_claims([{str(TOY)!r}]), cache=Cache({str(tmp_path)!r}), jobs=1)\n"
        "from audit import stats\n"
        "[stats.seeds_for_power(e) for e in (1e-9, 7.07, 10, 50)]\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Warning" not in proc.stderr, proc.stderr


def test_quiet_libraries_is_scoped() -> None:
    import warnings

    import numpy as np

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with evaluation.quiet_libraries():
            np.mean(np.array([]))
        assert not caught
        np.mean(np.array([]))  # outside: the user's filters apply again
        assert any(issubclass(w.category, RuntimeWarning) for w in caught)


@pytest.mark.parametrize("bad", ["\x1b[31m", "\u202e", "\ud800", "\x9b", "\n\t"])
def test_running_text_shows_controls_as_escapes(bad: str) -> None:
    text = progress.running_text(((f"a{bad}b", 1),))
    assert text.isprintable() and text.startswith("a") and "b (1 left)" in text
