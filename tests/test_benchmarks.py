"""Tests for benchmarks/: the harness and the plain-Python references as oracles."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from audit.domains.gridworld.dp import evaluate_policy, policy_iteration
from audit.domains.gridworld.maps import load_map
from audit.domains.gridworld.model import Rules, build_model
from benchmarks import harness
from benchmarks.reference import evaluate_policy_reference, policy_iteration_reference


@pytest.mark.parametrize("rules", [Rules(), Rules(slip=0.2), Rules(slip=0.3, collision="terminal")],
                         ids=["deterministic", "slip", "terminal"])
def test_policy_evaluation_reference_equals_product(rules: Rules) -> None:
    model = build_model(load_map(2), rules)
    policy = np.random.default_rng(0).integers(0, 8, model.n_states)
    values, sweeps = evaluate_policy(model, policy, 0.99, 1e-6)
    ref_values, ref_sweeps = evaluate_policy_reference(model, policy.tolist(), 0.99, 1e-6)
    assert sweeps == ref_sweeps
    assert np.array_equal(values, np.array(ref_values))


def test_policy_iteration_reference_equals_product() -> None:
    model = build_model(load_map(4), Rules(slip=0.3, collision="terminal"))
    result = policy_iteration(model)
    values, policy, sweeps = policy_iteration_reference(model)
    assert result.sweeps == sweeps
    assert np.array_equal(result.policy, np.array(policy))
    assert np.array_equal(result.values, np.array(values))


def test_harness_measures_a_registered_case(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(harness, "CASES", {})
    monkeypatch.setattr(harness, "CASE_MODULES", [])
    harness.case(
        name="toy", description="sum a list", product=lambda xs: sum(xs),
        reference=lambda xs: sum(list(xs)), check=lambda a, b: None if a == b else 1 / 0,
        work=lambda out: 100, unit="items", target="ratio > 0", met=lambda m: m.ratio > 0,
        repeats=3, reference_repeats=2,
    )(lambda quick: list(range(100)))
    (m,) = harness.run_cases(["toy"])
    assert m.ratio and m.ratio > 0 and m.met
    assert m.throughput == pytest.approx(100 / m.product_s)
    assert "toy" in harness.table([m])


def test_harness_skips_a_case_that_cannot_run(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(harness, "CASES", {})
    monkeypatch.setattr(harness, "CASE_MODULES", [])

    def setup(quick: bool) -> None:
        harness.skip("needs a GPU")

    harness.case(name="gpu", description="", product=lambda ctx: None)(setup)
    (m,) = harness.run_cases(["gpu"])
    assert m.skipped == "needs a GPU"


def test_run_writes_json(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from benchmarks import run

    out = tmp_path / "bench.json"
    assert run.main(["--quick", "--only", "astar_map2", "--json", str(out)]) == 0
    payload = json.loads(out.read_text())
    assert payload["format"] == harness.FORMAT_VERSION
    assert payload["cases"][0]["name"] == "astar_map2"


def test_harness_skips_slow_cases_in_quick_mode_and_keeps_figures(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(harness, "CASES", {})
    monkeypatch.setattr(harness, "CASE_MODULES", [])
    calls: list[int] = []

    def product(ctx: list[int]) -> int:
        calls.append(1)
        return len(calls)

    harness.case(name="slow", description="", product=product, slow=True)(lambda quick: [])
    harness.case(name="fig", description="", product=product, warmup=False, repeats=3,
                 figures=lambda out: {"calls": out}, met=lambda m: None)(lambda quick: [])
    slow, fig = harness.run_cases(["slow", "fig"], quick=True)
    assert slow.skipped and "quick" in slow.skipped
    # quick: repeats // 3 = 1 call, no warm-up; figures keep the max over the timed calls
    assert len(calls) == 1 and fig.figures == {"calls": 1} and fig.met is None
    calls.clear()
    (fig,) = harness.run_cases(["fig"])
    assert len(calls) == 3 and fig.figures == {"calls": 3}
    assert "calls 3" in harness.table([fig])


def test_verify_cases_measure_a_process_tree() -> None:
    import os
    import subprocess
    import sys

    from benchmarks import cases_verify

    # A sleeping child's resident set is stable, so the tree (this process plus the child)
    # must hold at least it; comparing this process with itself raced its own allocations.
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        own = cases_verify._rss(child.pid)
        assert own > 0
        assert cases_verify._tree_rss(os.getpid()) > own
    finally:
        child.kill()
        child.wait()
    assert {"verify_cold", "verify_warm", "verify_peak_memory"} <= set(harness.CASES)
    assert harness.CASES["verify_peak_memory"].slow


def test_dqn_case_is_slow() -> None:
    from benchmarks import cases_dqn  # noqa: F401

    assert harness.CASES["dqn_map1"].slow and harness.CASES["dqn_map1"].repeats == 3


def test_tables_take_the_observation(capsys: pytest.CaptureFixture[str]) -> None:
    from benchmarks import tables

    raw = tables.run_protocol(seeds=1, observation="cell")
    assert raw["observation"] == "cell"
    assert all(r.observation == "cell" for runs in raw["ql"].values() for r in runs)
    text, summary = tables.report(raw)
    assert "observation: 'cell'" in text and summary["observation"] == "cell"
    with pytest.raises(SystemExit):
        tables.main(["--observation", "heading"])


def test_scaling_study_measures_and_fits_each_series() -> None:
    from benchmarks import scaling

    assert len(scaling.maps_of_size(20)) == 7
    rows = scaling.measure([10, 20], seeds=1, ql_max_size=10)
    got = {(r.series, r.size) for r in rows}
    assert ("A*(8)", 20) in got and ("policy iteration", 20) in got
    assert ("Q-learning, 50 episodes per cell", 10) in got
    assert ("Q-learning, 50 episodes per cell", 20) not in got  # beyond --ql-max-size
    text, summary = scaling.report(rows)
    assert "| 20×20 | A*(8) | 7 |" in text
    fit = summary["fits"]["A*(8)"]
    assert fit["effort"]["exponent"] > 1 and fit["interactive_up_to"] == 20
    assert summary["fits"]["Q-learning, 50 episodes per cell"]["effort"] is None  # one size


def test_schedule_replay_puts_a_long_tail_first() -> None:
    # The replay of issue 19: 20 one-second runs in one count-sized chunk handed out last
    # leave one worker busy long after the other; longest first they spread over both.
    from audit import execution, plan
    from benchmarks import schedule

    cheap = [plan.RunRequest(f"a{i:063x}", "q_learning", 1, "m", "d", {}, i)
             for i in range(140)]
    dear = [plan.RunRequest(f"b{i:063x}", "dqn", 1, "m", "d", {}, i) for i in range(20)]
    runs = cheap + dear

    def seconds(r: plan.RunRequest) -> float:
        return 1.0 if r.solver == "dqn" else 0.01

    old = schedule.makespan(schedule.count_chunks(runs, 2), seconds, 2)
    new = schedule.makespan(execution._chunks(runs, 2), seconds, 2)
    assert old >= 20.0  # the DQN chunk (20 runs) on one worker, after the cheap ones
    assert new <= (20 + 1.4) / 2 + 1.0  # within one run of the ideal split


def _report(folder: Path, ids: list[str], seconds: list[str], *, title: str = "t",
            created: str = "2026-01-01T00:00:00+00:00") -> Path:
    """Write a small report folder naming runs `ids` (the files warm.compare_reports reads)."""
    folder.mkdir()
    rows = "".join(f"{i},c,astar,map 1,{{}},,True,d{n:015d},{s}\n"
                   for n, (i, s) in enumerate(zip(ids, seconds, strict=True)))
    (folder / "runs.csv").write_text("run_id,claim_ids,solver,instance,params,seed,cache_hit,"
                                     "instance_digest,seconds\n" + rows)
    (folder / "results.json").write_text(json.dumps(
        {"created": created, "wall_time_s": 1.0, "environment": {"git_commit": "x"},
         "claims": [{"id": "c", "title": title, "runs": ids}]}))
    (folder / "index.html").write_text(f"<td>{' '.join(ids)}</td><dd>{created}</dd>")
    (folder / "report.md").write_text(f"- Date: {created[:10]} {created[11:16]} UTC\n")
    (folder / "junit.xml").write_text(f'<testsuites time="{seconds[0]}"/>')
    return folder


def test_warm_comparison_tells_volatile_fields_renamed_runs_and_real_changes(
        tmp_path: Path) -> None:
    from benchmarks.warm import compare_reports

    ids, new_ids = ["a" * 16, "b" * 16], ["c" * 16, "d" * 16]
    before = _report(tmp_path / "before", ids, ["0.5", "0.25"])
    same = _report(tmp_path / "same", ids, ["0.5", "0.25"], created="2026-02-02T10:11:12+00:00")
    assert compare_reports(before, same) == ([], {})
    renamed = _report(tmp_path / "renamed", new_ids, ["0.5", "0.75"])
    assert compare_reports(before, renamed) == (["runs.csv"], {"run_id": 2, "seconds": 1})
    changed = _report(tmp_path / "changed", ids, ["0.5", "0.25"], title="another")
    assert compare_reports(before, changed) == (["results.json"], {})
