"""Tests of the command line: exit codes, one-line errors, outputs, interrupts."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

from audit import cli
from audit.errors import ExitCode

ROOT = Path(__file__).resolve().parents[1]
TOY = Path(__file__).parent / "data" / "toy_claims"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\n"
UNEXPECTED = HEAD + """\
id: toy-unexpected
kind: value
conditions: {m: {solver: toy_const, maps: [1]}}
condition: m
metric: score
expect: {value: 99, tolerance: {absolute: 0.1}, reason: wrong on purpose}
"""


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(TOY), env.get("PYTHONPATH", "")])
    return env


def test_public_names() -> None:
    for name in cli.__all__:
        assert hasattr(cli, name)


def test_import_and_help_are_light() -> None:
    # Start-up cost is the imports: neither `import audit.cli` nor `--help` may pull in the
    # numeric stack (how fast that is, is the benchmarks' business).
    code = ("import sys, contextlib, io, audit.cli\n"
            "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
            "    code = audit.cli.main(['--help'])\n"
            "heavy = [m for m in ('numpy', 'pandas', 'scipy', 'matplotlib', 'statsmodels')"
            " if m in sys.modules]\n"
            "print(code, 'verify' in out.getvalue(), heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_env(), cwd=ROOT, check=True)
    assert out.stdout.strip() == "0 True []"


@pytest.mark.parametrize("flag", ["-h", "--help"])
def test_short_and_long_help(flag: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main([flag]) == ExitCode.OK
    assert "verify" in capsys.readouterr().out
    assert cli.main(["verify", flag]) == ExitCode.OK
    assert "--select" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["verify", "validate", "list", "new", "schema", "solve",
                                     "solvers", "diff", "maps"])
def test_arguments_read_as_click_spells_them(command: str, capsys) -> None:
    # Typer 0.29 would print `{PATH}...` in the usage line and `PATH <list[Path]>` in the
    # Arguments list; `maps` comes from the grid world's plugin through the same hook.
    assert cli.main([command, "-h"]) == ExitCode.OK
    out = capsys.readouterr().out
    usage = out.splitlines()[0]
    assert usage.startswith(f"Usage: audit {command} [OPTIONS]") and "{" not in usage
    assert "<list[" not in out and "<path>" not in out.lower()


def test_a_missing_argument_is_named_plainly(capsys) -> None:
    assert cli.main(["verify"]) == ExitCode.USAGE
    err = capsys.readouterr().err
    assert "Usage: audit verify [OPTIONS] PATH..." in err and "'PATH'" in err


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    from audit import __version__

    assert cli.main(["--version"]) == ExitCode.OK
    assert capsys.readouterr().out.strip() == f"audit {__version__}"


def test_the_program_exits_with_mains_code_its_heap_frozen_for_shutdown() -> None:
    # `python -m audit` and the console script run `cli.run`: the collector's passes spaced
    # out, main's exit code, then the objects frozen so shutdown's collections skip them;
    # exit handlers still run.
    code = ("import atexit, gc, sys\n"
            "atexit.register(lambda: print('frozen', gc.get_freeze_count() > 0,"
            " gc.get_threshold()[0]))\n"
            "sys.argv = ['audit', 'no-such-command']\n"
            "from audit.cli import run\n"
            "run()\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=_env(), cwd=ROOT, check=False)
    assert out.returncode == ExitCode.USAGE and out.stdout.strip() == "frozen True 100000"


def test_main_leaves_the_collector_alone() -> None:
    import gc

    threshold = gc.get_threshold()
    assert cli.main(["--version"]) == ExitCode.OK and gc.get_freeze_count() == 0
    assert gc.get_threshold() == threshold


def test_verify_exits_0_and_writes_results(tmp_path: Path, capsys) -> None:
    out = tmp_path / "reports"
    code = cli.main(["verify", str(TOY), "--out", str(out), "--jobs", "1",
                     "--cache-dir", str(tmp_path / "c")])
    assert code == ExitCode.OK
    results = json.loads((out / "results.json").read_text())
    assert results["summary"]["unexpected"] == 0 and (out / "runs.csv").exists()
    text = capsys.readouterr().out
    assert "toy-significant" in text and "as expected" in text
    # A second verification is all cache hits.
    assert cli.main(["verify", str(TOY), "--out", str(out), "--jobs", "1",
                     "--cache-dir", str(tmp_path / "c")]) == ExitCode.OK
    again = json.loads((out / "results.json").read_text())
    assert again["cache"]["misses"] == 0 and again["cache"]["hits"] > 0


def test_verify_exits_1_on_an_unexpected_verdict(write_claim, tmp_path: Path) -> None:
    path = write_claim(UNEXPECTED)
    assert cli.main(["verify", str(path), "--out", str(tmp_path / "r"), "-j", "1"]) == \
        ExitCode.UNEXPECTED
    (c,) = json.loads((tmp_path / "r" / "results.json").read_text())["claims"]
    assert c["verdict"] == "not reproduced" and not c["as_expected"]


def test_a_claims_error_is_its_own_line_cold_and_cached(write_claim, header, tmp_path: Path,
                                                       capsys) -> None:
    # Found from outside: "errorou-ql-turns-100: ..." (the space was trimmed away), and no
    # line at all once the claim's result came from the cache.
    path = write_claim(header + "id: fails\nkind: value\nconditions: {m: {solver: toy_const, "
                       "maps: [1], params: {value: .nan}}}\ncondition: m\nmetric: score\n"
                       "expect: {value: 1, tolerance: {absolute: 1}, reason: r}\n")
    for _ in range(2):
        cli.main(["verify", str(path), "--out", str(tmp_path / "r"), "-j", "1",
                  "--cache-dir", str(tmp_path / "c")])
        out = capsys.readouterr().out
        assert "error fails: 'score' must be finite" in " ".join(out.split()), out


def test_expected_outcome_counts_as_expected(write_claim, tmp_path: Path) -> None:
    path = write_claim(UNEXPECTED + "expected: {verdict: not reproduced, reason: known}\n")
    assert cli.main(["verify", str(path), "--out", str(tmp_path / "r"), "-j", "1"]) == \
        ExitCode.OK


def test_verify_exits_2_on_a_bad_spec_without_writing(write_claim, tmp_path: Path,
                                                      capsys) -> None:
    path = write_claim(UNEXPECTED.replace("metric: score", "metrc: score"))
    out = tmp_path / "r"
    assert cli.main(["verify", str(path), "--out", str(out)]) == ExitCode.USAGE
    err = capsys.readouterr().err
    assert f"{path}:8: metrc: expected a known field (did you mean 'metric'?)" in err
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("command", ["validate", "verify"])
def test_a_path_that_does_not_exist_is_one_line_without_a_line_number(
        command: str, tmp_path: Path, capsys) -> None:
    # Found from outside: `missing:?: path: ...`, a line "?" that no editor or reader finds.
    missing = tmp_path / "missing"
    out = ["--out", str(tmp_path / "r")] if command == "verify" else []
    assert cli.main([command, str(missing), *out]) == ExitCode.USAGE
    assert capsys.readouterr().err.splitlines() == [
        f"{missing}: path: expected an existing file or folder, got nothing there",
        "audit: 1 error in claim files; nothing was run"]


def test_select_and_no_matches(tmp_path: Path, capsys) -> None:
    out = tmp_path / "r"
    assert cli.main(["verify", str(TOY), "--select", "consistency", "--out", str(out),
                     "--no-cache"]) == ExitCode.OK
    ids = {c["id"] for c in json.loads((out / "results.json").read_text())["claims"]}
    assert ids == {"toy-consistency-mean", "toy-consistency-endpoint"}
    assert not (tmp_path / "cache").exists()  # --no-cache wrote nothing
    assert cli.main(["verify", str(TOY), "--select", "nothing-*"]) == ExitCode.USAGE
    assert "'--select' must match" in capsys.readouterr().err


def test_usage_errors_exit_2(capsys, tmp_path: Path) -> None:
    assert cli.main(["verify"]) == ExitCode.USAGE
    assert cli.main(["verify", str(TOY), "--jobs", "many"]) == ExitCode.USAGE
    assert cli.main(["no-such-command"]) == ExitCode.USAGE
    assert cli.main(["verify", str(tmp_path / "missing")]) == ExitCode.USAGE
    assert cli.main(["--help"]) == ExitCode.OK
    assert "Traceback" not in capsys.readouterr().err


def test_validate_and_list(capsys, write_claim) -> None:
    assert cli.main(["validate", str(TOY)]) == ExitCode.OK
    assert "9 claims in" in capsys.readouterr().out
    assert cli.main(["list", str(TOY)]) == ExitCode.OK
    assert "toy-sensitivity" in capsys.readouterr().out
    bad = write_claim(HEAD + "id: x\nkind: value\n")
    assert cli.main(["validate", str(bad)]) == ExitCode.USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert all(line.startswith(str(bad)) for line in err[:-1]) and len(err) >= 3


def test_schema_is_a_valid_json_schema(capsys) -> None:
    assert cli.main(["schema"]) == ExitCode.OK
    schema = json.loads(capsys.readouterr().out)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for path in TOY.glob("*.yaml"):
        assert not list(validator.iter_errors(yaml.safe_load(path.read_text())))


@pytest.mark.parametrize("kind", ["value", "comparison", "significance", "consistency",
                                  "sensitivity", "all"])
def test_new_writes_a_starter_that_validates(tmp_path: Path, kind: str, capsys) -> None:
    assert cli.main(["new", f"starter-{kind}", "--kind", kind, "--dir", str(tmp_path)]) == 0
    path = tmp_path / f"starter-{kind}.yaml"
    assert path.read_text().startswith("# A claim")
    assert cli.main(["validate", str(path)]) == ExitCode.OK, capsys.readouterr().err
    assert cli.main(["new", f"starter-{kind}", "--dir", str(tmp_path)]) == ExitCode.USAGE


def test_new_rejects_bad_ids_and_kinds(tmp_path: Path) -> None:
    assert cli.main(["new", "Bad Id", "--dir", str(tmp_path)]) == ExitCode.USAGE
    assert cli.main(["new", "ok", "--kind", "nope", "--dir", str(tmp_path)]) == ExitCode.USAGE


def test_solve_prints_metrics(capsys) -> None:
    assert cli.main(["solve", "toy_const", "--map", "2", "--param", "actions=8", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["score"] == 11.0
    assert cli.main(["solve", "toy_normal", "--map", "{offset: 1.5}", "--seed", "3"]) == 0
    assert "score" in capsys.readouterr().out
    assert cli.main(["solve", "toy_const", "--map", "9"]) == ExitCode.USAGE
    assert cli.main(["solve", "toy_const", "--map", "1", "--param", "nope=1"]) == ExitCode.USAGE
    assert cli.main(["solve", "toy_cnst", "--map", "1"]) == ExitCode.USAGE
    assert "did you mean 'toy_const'" in capsys.readouterr().err


@pytest.mark.parametrize(("args", "needle"), [
    (["toy_normal", "--map", "1", "--seed", "-1"],
     "'--seed' must be a seed index between 0 and 999 (got -1)"),
    (["toy_normal", "--map", "1", "--seed", "1000"], "between 0 and 999 (got 1000)"),
    (["toy_normal", "--map", "1", "--seed", str(10**400)], "between 0 and 999 (got 1000"),
    (["toy_const", "--map", "1", "--seed", "5"],
     "'--seed' must be left out for a deterministic solver"),
])
def test_solve_refuses_a_seed_it_cannot_use(args: list[str], needle: str, capsys) -> None:
    # Found from outside: --seed -1 gave metrics, and a deterministic solver took --seed 5
    # silently (it runs once, without a seed).
    assert cli.main(["solve", *args]) == ExitCode.USAGE
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err and len(err) < 200


@pytest.mark.parametrize(("solver", "param", "needle"), [
    ("astar", "corner=strcit", "'--param corner' must be one of 'strict', 'loose', 'free'"),
    ("astar", "actions=6", "'--param actions' must be one of 4, 8 (got '6')"),
    ("astar", "actions=eight", "'--param actions' must be one of 4, 8"),
    ("policy_iteration", "gamma=nan", "'--param gamma' must be a number in [0, 1]"),
    ("policy_iteration", "theta=0", "'--param theta' must be a number in (0, inf)"),
    ("astar_under_slip", "slip=1.5", "'--param slip' must be a number in [0, 1]"),
    ("astar_under_slip", "trials=0", "'--param trials' must be an integer in [1, inf)"),
    ("q_learning", "alpha=inf", "'--param alpha' must be a number in (0, 1]"),
    ("tracking", "v_max=-1", "'--param v_max' must be a number in (0, inf)"),
    ("astar", "actoins=4", "did you mean 'actions'"),
    ("astar", "actions", "'--param' must be KEY=VALUE"),
    # Found from outside: 10**400 crashed (OverflowError), and its 401 digits were printed.
    ("cliff_sarsa", f"episodes={10**400}",
     "'--param episodes' must be an integer in [1, 1000000] (got '1000"),
    ("policy_iteration", f"theta={10**400}",
     "'--param theta' must be a number in (0, inf) (got '1000"),
])
def test_solve_refuses_a_bad_parameter_in_one_line(solver, param, needle, capsys) -> None:
    # Today a traceback (actions=6) or a silent fallback (corner=strcit ran the loose rule).
    assert cli.main(["solve", solver, "--map", "1", "--param", param]) == ExitCode.USAGE
    captured = capsys.readouterr()
    (line,) = captured.err.splitlines()
    assert needle in line and "Traceback" not in captured.err and captured.out == ""
    assert len(line) < 200  # a user's long value is shortened (audit.messages.show)


@pytest.mark.parametrize("second", ["actions=8", "actions=4"])
def test_solve_refuses_a_parameter_given_twice(second: str, capsys) -> None:
    # Found from outside: `--param actions=4 --param actions=8` silently ran with 8.
    argv = ["solve", "astar", "--map", "1", "--param", "actions=4", "--param", second]
    assert cli.main(argv) == ExitCode.USAGE
    captured = capsys.readouterr()
    (line,) = captured.err.splitlines()
    assert "'--param actions' must be given once" in line and captured.out == ""
    assert f"(got 'actions=4' and {second!r})" in line and "Traceback" not in captured.err


def test_solve_refuses_values_valid_alone_but_not_together(capsys) -> None:
    argv = ["solve", "q_learning", "--map", "1", "--param", "episodes=2",
            "--param", "epsilon_start=0.5", "--param", "epsilon_min=0.9"]
    assert cli.main(argv) == ExitCode.USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert "'--param epsilon_min' must be a number <= epsilon_start (0.5) (got 0.9)" in line


@pytest.mark.parametrize("rule, message", [
    (lambda p: [("value", "a number <= 5", repr(p["value"]))] if p["value"] > 5 else [],
     "'--param value' must be a number <= 5 (got 9.0)"),
    (lambda p: {}["boom"], "'toy_const' must declare a check_params that returns its problems"
                           " (got KeyError: 'boom' raised by it: a defect of the plugin)"),
])
def test_solve_applies_a_plugin_solvers_rules(monkeypatch, capsys, rule, message) -> None:
    # Found from outside: only the grid world's run-time wrapper held its rules, so
    # `audit solve` ran a plugin solver's lo=5, hi=2 to a negative width.
    from dataclasses import replace

    from audit import plugins

    plugins.load()
    info = plugins.get_solver("toy_const")
    monkeypatch.setattr(plugins, "get_solver", lambda name: replace(info, check_params=rule)
                        if name == "toy_const" else info)
    argv = ["solve", "toy_const", "--map", "1", "--param", "value=9"]
    assert cli.main(argv) == ExitCode.USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert line.endswith(message)


def test_solve_refuses_a_huge_map_before_building_it(capsys) -> None:
    argv = ["solve", "policy_iteration", "--map", "{random: {size: 990, density: 0.1}}"]
    assert cli.main(argv) == ExitCode.USAGE
    (line,) = capsys.readouterr().err.splitlines()
    assert "'--map' must be a 'size' in [2, 200]" in line


def test_solve_parses_values_by_the_declared_type(capsys) -> None:
    # `value` is declared a float: 8 is parsed as 8.0, not refused as an int.
    assert cli.main(["solve", "toy_const", "--map", "1", "--param", "value=8", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["score"] == 10.0
    assert cli.main(["solve", "astar", "--map", "1", "--param", "corner=strict",
                     "--param", "actions=8", "--json"]) == 0
    strict = json.loads(capsys.readouterr().out)
    assert cli.main(["solve", "astar", "--map", "1", "--param", "corner=loose", "--json"]) == 0
    assert strict["distance"] >= json.loads(capsys.readouterr().out)["distance"]


def test_solvers_lists_every_solver_from_its_declaration(capsys) -> None:
    from audit import plugins

    assert cli.main(["solvers"]) == ExitCode.OK
    text = capsys.readouterr().out
    infos = {n: i for n, i in plugins.solvers().items() if n == i.name}
    for name, info in infos.items():
        assert f"{name}  [{info.domain}, " in text, name
    assert "start_dx" in text and "a number in [-0.5, 0.5]" in text
    assert "deterministic" in text and "stochastic (seeded)" in text


def test_solvers_json_is_the_declaration(capsys) -> None:
    from audit import plugins

    assert cli.main(["solvers", "--json"]) == ExitCode.OK
    data = json.loads(capsys.readouterr().out)
    by_name = {s["name"]: s for s in data["solvers"]}
    infos = {n: i for n, i in plugins.solvers().items() if n == i.name}
    assert set(by_name) == set(infos)
    for name, info in infos.items():
        record = by_name[name]
        assert record["deterministic"] == info.deterministic
        assert [p["name"] for p in record["params"]] == [p.name for p in info.params]
        assert [(m["name"], m["kind"]) for m in record["metrics"]] == [
            (m.name, m.kind) for m in info.metric_info]
    gamma = next(p for p in by_name["policy_iteration"]["params"] if p["name"] == "gamma")
    assert (gamma["low"], gamma["high"], gamma["type"]) == (0.0, 1.0, "float")
    corner = next(p for p in by_name["astar"]["params"] if p["name"] == "corner")
    assert corner["choices"] == ["strict", "loose", "free"]
    success = next(m for m in by_name["astar"]["metrics"] if m["name"] == "success")
    assert success["kind"] == "binary"


def test_solvers_name_shows_one_solver_or_exits_2(capsys) -> None:
    assert cli.main(["solvers", "tracking"]) == ExitCode.OK
    out = capsys.readouterr().out
    assert out.startswith("tracking  [gridworld, deterministic]") and "astar  [" not in out
    assert "v_max" in out and "m/s" in out
    assert cli.main(["solvers", "trackng"]) == ExitCode.USAGE
    assert "did you mean 'tracking'" in capsys.readouterr().err


def test_new_writes_its_starter_from_the_declarations(tmp_path: Path) -> None:
    from audit import plugins

    for kind in ("value", "significance", "sensitivity"):
        cli.main(["new", f"s-{kind}", "--kind", kind, "--dir", str(tmp_path)])
        doc = yaml.safe_load((tmp_path / f"s-{kind}.yaml").read_text())
        for cond in doc["conditions"].values():
            info = plugins.get_solver(cond["solver"])
            assert doc["metric"] in info.metrics
            assert all(info.param(k) is not None for k in cond.get("params", {}))
        if kind == "sensitivity":
            param = info.param(doc["parameter"])
            assert param is not None and all(param.check(v) is None for v in doc["settings"])
            assert doc["settings"][0] != doc["settings"][1]


@pytest.mark.parametrize("kind", ["value", "significance"])
def test_new_writes_a_starter_for_the_domain_asked_for(tmp_path: Path, kind: str,
                                                       capsys) -> None:
    # Found from outside: a plugin's author always got a grid-world starter.
    from audit import plugins

    assert cli.main(["new", "s", "--kind", kind, "--domain", "toy", "--dir",
                     str(tmp_path)]) == ExitCode.OK
    doc = yaml.safe_load((tmp_path / "s.yaml").read_text())
    assert {plugins.get_solver(c["solver"]).domain for c in doc["conditions"].values()} == \
        {"toy"}
    assert cli.main(["new", "t", "--domain", "no-such", "--dir", str(tmp_path)]) == \
        ExitCode.USAGE
    assert "'--domain' must be a registered domain" in capsys.readouterr().err


def test_the_starter_names_no_solver_metric_or_map_of_its_own() -> None:
    import inspect

    source = inspect.getsource(cli._pick_solvers) + inspect.getsource(cli.starter_claim)
    for word in ("astar", "q_learning", "policy_iteration", '"distance"', "maps: [1]"):
        assert word not in source, word


def test_maps_draws_the_builtin_maps_or_says_why_not(capsys) -> None:
    try:
        import audit.domains.gridworld.maps  # noqa: F401
    except ImportError:
        assert cli.main(["maps"]) == ExitCode.USAGE
        assert "grid-world" in capsys.readouterr().err
    else:
        assert cli.main(["maps"]) == ExitCode.OK
        assert "map 4" in capsys.readouterr().out


SLOW = HEAD + """\
id: toy-slow
kind: value
conditions: {m: {solver: toy_slow, maps: [1, 2, 3, 4], params: {seconds: 3.0}}}
condition: m
metric: score
expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: exact}
"""


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupt_leaves_the_previous_report(tmp_path: Path, signum: int, code: int) -> None:
    claims = tmp_path / "slow.yaml"
    claims.write_text(SLOW)
    out = tmp_path / "reports"
    out.mkdir()
    (out / "results.json").write_text('{"previous": true}')
    proc = subprocess.Popen(
        [sys.executable, "-m", "audit", "verify", str(claims), "--out", str(out), "--jobs", "1",
         "--plugin", "toy_solvers", "--cache-dir", str(tmp_path / "c")],
        env=_env(), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 20
    while (time.time() < deadline and proc.poll() is None
           and not list((tmp_path / "c").rglob("*.json"))):
        time.sleep(0.05)  # wait until the first run is stored in the cache
    assert proc.poll() is None
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code, (proc.returncode, err)
    assert "Traceback" not in err
    # Found from outside: SIGINT ended silently (Typer returns 130 for Ctrl-C).
    assert err.rstrip().endswith("audit: interrupted" if code == 130 else "audit: terminated")
    assert json.loads((out / "results.json").read_text()) == {"previous": True}
    assert not list(tmp_path.glob(".reports.partial-*"))
    # The next run resumes from the cache: the finished run is not recomputed.
    cached = list((tmp_path / "c").rglob("*.json"))
    assert len(cached) >= 1


def test_counts_are_singular_for_one(write_claim, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_claim(UNEXPECTED)
    assert cli.main(["validate", str(path), "--plugin", "toy_solvers"]) == ExitCode.OK
    assert capsys.readouterr().out.strip() == "1 claim in 1 file is valid"


def test_list_never_breaks_an_id(write_claim, capsys: pytest.CaptureFixture[str],
                                 monkeypatch: pytest.MonkeyPatch) -> None:
    long_id = "toy-" + "x" * 70
    path = write_claim(UNEXPECTED.replace("toy-unexpected", long_id))
    monkeypatch.setenv("COLUMNS", "80")
    assert cli.main(["list", str(path), "--plugin", "toy_solvers"]) == ExitCode.OK
    assert long_id in capsys.readouterr().out


def test_verify_summary_never_breaks_an_id(write_claim, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str],
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    long_id = "toy-" + "y" * 60
    path = write_claim(UNEXPECTED.replace("toy-unexpected", long_id))
    monkeypatch.setenv("COLUMNS", "80")
    assert cli.main(["verify", str(path), "--plugin", "toy_solvers", "--out",
                     str(tmp_path / "r"), "-j", "1"]) == ExitCode.UNEXPECTED
    assert long_id in capsys.readouterr().out


# --------------------------------------------------------------------------- exit codes

GOOD = HEAD + """\
id: toy-good
kind: value
conditions: {m: {solver: toy_const, maps: [1]}}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: exact}
"""


@pytest.fixture
def crash_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Send crash reports (tempfile's folder) to a folder of the test's own."""
    import tempfile

    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1, err
    return err[0]


def test_an_internal_error_exits_3_with_its_traceback_in_a_file(
        write_claim, crash_dir: Path, tmp_path: Path, capsys,
        monkeypatch: pytest.MonkeyPatch) -> None:
    from audit import engine

    def broken(*args, **kwargs):
        return 1 / 0

    monkeypatch.setattr(engine, "verify", broken)
    code = cli.main(["verify", str(write_claim(GOOD)), "--out", str(tmp_path / "r")])
    assert code == ExitCode.INTERNAL == 3
    line = _one_line(capsys)
    assert line.startswith("audit: internal error: ZeroDivisionError: division by zero")
    (saved,) = crash_dir.glob("audit-crash-*.txt")
    assert f"traceback in {saved}" in line
    text = saved.read_text()
    assert "Traceback (most recent call last)" in text and "in broken" in text


def test_a_sys_exit_in_plugin_code_is_an_internal_error_not_success(
        crash_dir: Path, capsys) -> None:
    # `audit solve` runs the solver in-process; toy_exit calls sys.exit(0).
    code = cli.main(["solve", "toy_exit", "--map", "1", "--param", "code=0"])
    assert code == ExitCode.INTERNAL
    assert "something called sys.exit(0)" in _one_line(capsys)


def _refuse(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Make any run fail the test loudly, and record that it was attempted."""
    from audit import engine

    attempted: list[Any] = []

    def never(*args, **kwargs):
        attempted.append(args)
        raise AssertionError("a run started although the options were unusable")

    monkeypatch.setattr(engine, "verify", never)
    return attempted


@pytest.fixture
def afile(tmp_path: Path) -> Path:
    path = tmp_path / "afile"
    path.write_text("not a folder\n")
    return path


@pytest.mark.parametrize(("options", "message"), [
    (["--out", "{afile}"], "'--out' must be a folder (got '{afile}': a file)"),
    (["--out", "{afile}/sub"], "'--out' must be a folder (got '{afile}/sub':"),
    (["--out", "/"], "'--out' must be a folder below the file-system root (got '/')"),
    (["--out", "{cwd}"], "'--out' must be a folder of its own"),
    (["--out", "{tmp}"], "'--out' must be a folder of its own"),  # holds the claims
    (["--cache-dir", "{afile}"], "'--cache-dir' must be a folder (got '{afile}': a file)"),
    (["--cache-dir", "/dev/null"], "'--cache-dir' must be a folder (got '/dev/null': a "
                                   "character device)"),
    (["--cache-dir", "/"], "'--cache-dir' must be a folder below the file-system root"),
    (["--timeout", "nan"], "'--timeout' must be a finite number of seconds above 0 (got nan)"),
    (["--timeout", "inf"], "'--timeout' must be a finite number"),
    (["--timeout", "-1"], "'--timeout' must be a finite number"),
    (["--timeout", "0"], "'--timeout' must be a finite number"),
], ids=["out-file", "out-under-file", "out-root", "out-cwd", "out-holds-claims",
        "cache-file", "cache-devnull", "cache-root", "timeout-nan", "timeout-inf",
        "timeout-negative", "timeout-zero"])
def test_unusable_options_exit_2_with_one_line_before_any_run(
        write_claim, tmp_path: Path, afile: Path, capsys, monkeypatch: pytest.MonkeyPatch,
        options: list[str], message: str) -> None:
    claim = write_claim(GOOD)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    attempted = _refuse(monkeypatch)
    fill = {"afile": afile, "cwd": work, "tmp": tmp_path}
    options = [o.format(**fill) for o in options]
    assert cli.main(["verify", str(claim), "-j", "1", *options]) == ExitCode.USAGE
    assert f"audit: error: {message.format(**fill)}" in _one_line(capsys)
    assert attempted == [] and afile.read_text() == "not a folder\n"


@pytest.mark.parametrize("value", ["/dev/null", "{afile}"])
def test_an_unusable_audit_cache_dir_exits_2(write_claim, afile: Path, capsys, value: str,
                                             monkeypatch: pytest.MonkeyPatch,
                                             tmp_path: Path) -> None:
    monkeypatch.setenv("AUDIT_CACHE_DIR", value.format(afile=afile))
    attempted = _refuse(monkeypatch)
    assert cli.main(["verify", str(write_claim(GOOD)), "--out", str(tmp_path / "r")]) == 2
    assert _one_line(capsys).startswith("audit: error: 'AUDIT_CACHE_DIR' must be a folder")
    assert attempted == []


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize("option", ["--out", "--cache-dir"])
def test_a_folder_nobody_can_write_exits_2(write_claim, capsys, option: str,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    # procfs refuses new files even to root, unlike a chmod'ed folder.
    attempted = _refuse(monkeypatch)
    args = ["verify", str(write_claim(GOOD)), option, "/proc/audit-test-folder"]
    assert cli.main(args) == ExitCode.USAGE
    assert f"audit: error: '{option}' must be a folder audit can write in" in _one_line(capsys)
    assert attempted == []


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0,
                    reason="root writes into read-only folders (see the /proc test)")
@pytest.mark.parametrize("option", ["--out", "--cache-dir"])
def test_a_read_only_folder_exits_2(write_claim, tmp_path: Path, capsys, option: str,
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        attempted = _refuse(monkeypatch)
        args = ["verify", str(write_claim(GOOD)), option, str(locked / "sub")]
        assert cli.main(args) == ExitCode.USAGE
        assert "must be a folder audit can write in" in _one_line(capsys)
        assert attempted == []
    finally:
        locked.chmod(0o700)


def test_select_never_imports_the_plugin_of_a_claim_left_out(
        write_claim, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The plugin module ends the process when imported: with the old loader the verification
    # "succeeded" (exit 0) with nothing run and no report.
    (tmp_path / "exits_on_import.py").write_text(
        "from pathlib import Path\nimport sys\n"
        "Path(__file__).with_name('imported').write_text('yes')\nsys.exit(0)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    write_claim(GOOD)
    write_claim(GOOD.replace("toy-good", "toy-plugin").replace(
        "toy_const", "exits_on_import:solver"))
    out = tmp_path / "r"
    args = ["verify", str(tmp_path / "claims"), "--out", str(out), "-j", "1"]
    assert cli.main([*args, "--select", "toy-good"]) == ExitCode.OK
    assert not (tmp_path / "imported").exists()
    assert [c["id"] for c in json.loads((out / "results.json").read_text())["claims"]] == [
        "toy-good"]
    # Selected, the plugin is imported, and its exit is that claim's one-line error.
    assert cli.main([*args, "--select", "toy-plugin"]) == ExitCode.USAGE
    assert (tmp_path / "imported").exists()


def test_jobs_above_the_cores_are_capped_with_a_note(write_claim, tmp_path: Path, capsys,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from audit import engine, execution

    monkeypatch.setattr(execution, "usable_cores", lambda: 2)
    seen = []
    real = engine.verify

    def spy(*args, **kwargs):
        seen.append(kwargs["jobs"])
        return real(*args, **kwargs)

    monkeypatch.setattr(engine, "verify", spy)
    assert cli.main(["verify", str(write_claim(GOOD)), "--out", str(tmp_path / "r"),
                     "-j", "24"]) == ExitCode.OK
    assert seen == [2]
    assert "audit: note: '--jobs' 24 is more than the 2 usable cores; running 2 workers" in \
        capsys.readouterr().err
    assert execution.resolve_jobs(24) == 2 and execution.resolve_jobs(None) == 2


# --------------------------------------------------------------------------- issue 18

@pytest.mark.parametrize("where", ["outside/a/b", "../outside-tree/x"])
def test_new_refuses_to_create_a_tree_outside_the_working_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys, where: str) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    target = tmp_path / where if where.startswith("outside") else Path(where)
    assert cli.main(["new", "c", "--dir", str(target)]) == ExitCode.USAGE
    line = _one_line(capsys)
    assert "'--dir'" in line and "--parents" in line
    assert not (tmp_path / "outside").exists() and not (tmp_path / "outside-tree").exists()
    assert cli.main(["new", "c", "--dir", str(target), "--parents"]) == ExitCode.OK
    assert (work / target / "c.yaml").resolve().exists()


def test_new_creates_missing_folders_inside_the_working_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["new", "c", "--dir", "claims/new"]) == ExitCode.OK
    assert (tmp_path / "claims" / "new" / "c.yaml").exists()


def test_new_refuses_a_file_as_dir(tmp_path: Path, capsys) -> None:
    (tmp_path / "f").write_text("x")
    assert cli.main(["new", "c", "--dir", str(tmp_path / "f")]) == ExitCode.USAGE
    assert "a file" in _one_line(capsys)


def test_verify_compare_to_reports_what_changed(tmp_path: Path, capsys) -> None:
    args = ["verify", str(TOY), "-j", "1", "--cache-dir", str(tmp_path / "c")]
    assert cli.main([*args, "--out", str(tmp_path / "old")]) == ExitCode.OK
    old = json.loads((tmp_path / "old" / "results.json").read_text())
    first = old["claims"][0]
    first["observed"] = (first["observed"] or 0) + 1.0
    old["claims"].append({**first, "id": "retired-claim"})
    (tmp_path / "old" / "results.json").write_text(json.dumps(old))
    capsys.readouterr()
    assert cli.main([*args, "--out", str(tmp_path / "new"),
                     "--compare-to", str(tmp_path / "old")]) == ExitCode.OK
    out = capsys.readouterr().out
    assert "1 claim changed, 0 regressed, 1 no longer verified" in " ".join(out.split())
    new = json.loads((tmp_path / "new" / "results.json").read_text())
    compared = new["compared_to"]
    assert (compared["changed"], compared["regressed"], compared["removed"]) == (1, 0, 1)
    md = (tmp_path / "new" / "report.md").read_text(encoding="utf-8")
    assert "Changed since" in md and "unchanged" in md
    assert "changed: " in md
    # Found from outside: junit.xml said nothing of the comparison the README promises.
    junit = ET.parse(tmp_path / "new" / "junit.xml").getroot()
    (prop,) = junit.iter("property")
    assert prop.get("name") == "compared_to" and "1 claim changed" in prop.get("value")
    outs = [e.text or "" for e in junit.iter("system-out")]
    assert any("since the comparison: changed" in t for t in outs)
    assert any("since the comparison: unchanged" in t for t in outs)


def test_verify_compare_to_may_name_the_report_it_replaces(tmp_path: Path) -> None:
    args = ["verify", str(TOY), "-j", "1", "--cache-dir", str(tmp_path / "c"),
            "--out", str(tmp_path / "r")]
    assert cli.main(args) == ExitCode.OK
    assert cli.main([*args, "--compare-to", str(tmp_path / "r")]) == ExitCode.OK
    compared = json.loads((tmp_path / "r" / "results.json").read_text())["compared_to"]
    assert compared["changed"] == compared["regressed"] == 0


def test_verify_compare_to_a_missing_file_exits_2_before_running(tmp_path: Path,
                                                                 capsys) -> None:
    assert cli.main(["verify", str(TOY), "--out", str(tmp_path / "r"), "--compare-to",
                     str(tmp_path / "nothing")]) == ExitCode.USAGE
    assert "'--compare-to'" in _one_line(capsys)
    assert not (tmp_path / "r").exists()


def test_a_reader_that_closes_the_pipe_ends_the_command_quietly() -> None:
    # Found from outside: `audit solvers --json | head -c 100` was an internal error (exit
    # 3, a crash file): click turns the broken pipe into sys.exit(1).
    proc = subprocess.Popen([sys.executable, "-m", "audit", "solvers", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.read(10)  # more than a pipe's buffer follows
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait() == ExitCode.PIPE_CLOSED == 141
    assert err == ""


def test_a_verification_whose_reader_goes_away_still_writes_its_report(
        tmp_path: Path, audit_env: dict[str, str]) -> None:
    # Found from outside: `audit verify claims 2>&1 | head -1` ended with the pipe (141) and
    # never wrote the report: the verification outlives its terminal reader.
    out = tmp_path / "r"
    proc = subprocess.Popen(
        [sys.executable, "-m", "audit", "verify", str(TOY), "--plugin", "toy_solvers", "--out",
         str(out), "-j", "1", "--no-cache"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        env=audit_env)
    assert proc.stdout is not None
    proc.stdout.readline()
    proc.stdout.close()
    assert proc.wait() in (ExitCode.OK, ExitCode.UNEXPECTED)
    assert (out / "results.json").is_file() and (out / "index.html").is_file()


def test_solvers_says_which_outputs_are_not_scalar(capsys) -> None:
    # Found from outside: a Metric("trace", scalar=False) was listed as kind 'continuous',
    # and the JSON had no 'scalar' field, though validation refuses it as a claim's metric.
    from audit import registry
    from audit.params import Metric

    info = registry.SolverInfo("cli_traced", lambda m, *, seed=None: {"score": 1.0},
                               "toy", True, metric_info=(Metric("score"),
                                                         Metric("trace", scalar=False)))
    registry.register_solver(info, replace=True)
    try:
        assert cli.main(["solvers", "cli_traced"]) == ExitCode.OK
        (line,) = [ln for ln in capsys.readouterr().out.splitlines()
                   if ln.split()[:1] == ["trace"]]
        assert "output" in line and "never a claim's metric" in line
        assert cli.main(["solvers", "cli_traced", "--json"]) == ExitCode.OK
        (solver,) = json.loads(capsys.readouterr().out)["solvers"]
        assert {m["name"]: m["scalar"] for m in solver["metrics"]} == {"score": True,
                                                                      "trace": False}
    finally:
        registry.unregister("cli_traced")


@pytest.mark.parametrize(("kind", "first", "second"), [("comparison", "method", "baseline"),
                                                       ("significance", "a", "b")])
def test_a_starter_never_compares_a_condition_with_itself(kind: str, first: str, second: str,
                                                          tmp_path: Path) -> None:
    # Found from outside: both conditions were the same solver with the same parameters,
    # the same runs compared with themselves (the significance starter verified as an
    # unexpected inconclusive). The second now sets one parameter to another value.
    assert cli.main(["new", "s", "--kind", kind, "--dir", str(tmp_path),
                     "--plugin", "toy_solvers", "--domain", "toy"]) == ExitCode.OK
    doc = yaml.safe_load((tmp_path / "s.yaml").read_text())
    a, b = doc["conditions"][first], doc["conditions"][second]
    assert a["solver"] == b["solver"] and (a.get("params") or {}) != (b.get("params") or {})
    assert cli.main(["validate", str(tmp_path / "s.yaml")]) == ExitCode.OK


@pytest.mark.parametrize(("select", "needle"), [
    (["!toy*"], "'--select' must leave some claim (got ['!toy*']: every claim matches an"),
    (["nothing-like-it"], "'--select' must match a claim id or tag (got ['nothing-like-it'])"),
    # Found from outside: a typo beside a good pattern, or after '!', ran without a word.
    (["toy-value-*", "nomatch"], "'--select' must match a claim id or tag (got ['nomatch'])"),
    (["!nomatch"], "'--select' must match a claim id or tag to leave it out (got "
                   "['!nomatch']: no claim matches, so nothing is left out)"),
    (["toy-value-*", "!toy*"], "'--select' must leave some claim (got ['toy-value-*', "
                               "'!toy*']: every claim it includes matches an exclusion)"),
], ids=["all-excluded", "no-match", "one-of-two-no-match", "exclusion-no-match",
        "included-all-excluded"])
def test_a_selection_that_leaves_nothing_says_why(select: list[str], needle: str, capsys,
                                                  tmp_path: Path) -> None:
    # Found from outside: '!mine' (a tag every claim carries) was told it "must match a
    # claim id or tag", which it did.
    toy = Path(__file__).parent / "data" / "toy_claims"
    args = ["verify", str(toy), "--out", str(tmp_path / "r"), "--no-cache", "-j", "1"]
    for pattern in select:
        args += ["--select", pattern]
    assert cli.main(args) == ExitCode.USAGE
    assert needle in capsys.readouterr().err


@pytest.mark.parametrize(("args", "needle"), [
    (["--seeds", "abc"], "audit: error: '--seeds' must be an integer (got 'abc')"),
    (["--timeout", "soon"], "audit: error: '--timeout' must be a number (got 'soon')"),
    (["-j", "x"], "audit: error: '--jobs' must be an integer (got 'x')"),
    (["--jobs=y"], "audit: error: '--jobs' must be an integer (got 'y')"),
])
def test_an_option_value_of_the_wrong_type_is_one_project_line(args: list[str], needle: str,
                                                                capsys) -> None:
    # Found from outside: "Error: Invalid value for '--seeds': Input should be a valid
    # integer, ..." (click's form, without the value), where '--seeds 0' gave the
    # project's "audit: error: '--seeds' must be ... (got ...)".
    assert cli.main(["verify", str(TOY), *args]) == ExitCode.USAGE
    err = capsys.readouterr().err
    assert needle in err and "Invalid value" not in err


@pytest.mark.parametrize("where", ["missing/x.json", "."])
def test_schema_into_an_unwritable_path_is_a_usage_error(where: str, tmp_path: Path,
                                                        capsys) -> None:
    # Found from outside: an internal error (exit 3, a crash file) for a mistyped path.
    assert cli.main(["schema", "--out", str(tmp_path / where)]) == ExitCode.USAGE
    assert "'--out' must be a file path that can be written" in capsys.readouterr().err


def test_a_scheduler_that_is_no_address_is_a_usage_error(tmp_path: Path, capsys) -> None:
    # Found from outside: '--scheduler bogus' was "internal error: ValueError: missing port".
    code = cli.main(["verify", str(TOY), "--out", str(tmp_path / "r"), "--no-cache",
                     "--scheduler", "bogus"])
    assert code == ExitCode.USAGE
    err = capsys.readouterr().err
    assert "'--scheduler' must be 'local' or a scheduler address" in err
    assert "internal error" not in err


# ----------------------------------------------------------------- found from outside (h4)

@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize(("where", "needle"), [
    ("/proc", "'--dir' must be a folder audit can write in (got '/proc': "),
    ("{afile}/x", "'--dir' must be a folder audit can create (got '{afile}/x': Not a directory)"),
    ("/proc/audit-test-x", "'--dir' must be a folder audit can create (got "
                           "'/proc/audit-test-x': "),
], ids=["unwritable", "under-a-file", "uncreatable"])
def test_new_into_an_unusable_folder_is_one_usage_error(where: str, needle: str, afile: Path,
                                                        capsys) -> None:
    # Found from outside: OSError, NotADirectoryError and FileNotFoundError, exit 3 each.
    where = where.format(afile=afile)
    assert cli.main(["new", "q1", "--dir", where, "--parents"]) == ExitCode.USAGE
    line = _one_line(capsys)
    assert f"audit: error: {needle.format(afile=afile)}" in line and "internal" not in line


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_new_never_replaces_a_folder(tmp_path: Path, capsys, force: list[str]) -> None:
    # Found from outside: `--force` on a folder named ID.yaml was an IsADirectoryError (exit 3).
    (tmp_path / "n-value.yaml").mkdir()
    assert cli.main(["new", "n-value", "--dir", str(tmp_path), *force]) == ExitCode.USAGE
    assert (f"audit: error: 'ID' must not name a folder (got "
            f"'{tmp_path / 'n-value.yaml'}': a folder)") in _one_line(capsys)


def test_new_force_replaces_a_link_and_never_writes_through_it(tmp_path: Path, capsys) -> None:
    # Found from outside: `--force` wrote the starter into the link's target outside --dir.
    target = tmp_path / "outside.yaml"
    target.write_text("theirs\n")
    d = tmp_path / "d"
    d.mkdir()
    (d / "c.yaml").symlink_to(target)
    (d / "dangling.yaml").symlink_to(tmp_path / "nowhere.yaml")
    assert cli.main(["new", "dangling", "--dir", str(d)]) == ExitCode.USAGE  # something there
    assert not (tmp_path / "nowhere.yaml").exists()
    assert cli.main(["new", "c", "--dir", str(d), "--force"]) == ExitCode.OK
    assert target.read_text() == "theirs\n"
    assert not (d / "c.yaml").is_symlink() and (d / "c.yaml").read_text().startswith("# A claim")
    assert sorted(p.name for p in d.iterdir()) == ["c.yaml", "dangling.yaml"]  # no leftovers


def test_an_empty_cache_dir_is_refused_and_an_empty_variable_is_unset(
        write_claim, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    # Found from outside: `--cache-dir ''` filled the working folder with cache entries.
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    attempted = _refuse(monkeypatch)
    args = ["verify", str(write_claim(GOOD)), "-j", "1", "--out", str(tmp_path / "r")]
    for extra in ([], ["--no-cache"]):
        assert cli.main([*args, "--cache-dir", "", *extra]) == ExitCode.USAGE
        assert "audit: error: '--cache-dir' must be a folder path (got '')" in _one_line(capsys)
    assert attempted == [] and list(work.iterdir()) == []
    monkeypatch.undo()
    monkeypatch.chdir(work)
    monkeypatch.setenv("AUDIT_CACHE_DIR", "")
    assert cli.main(args) == ExitCode.OK
    assert sorted(p.name for p in work.iterdir()) == [".audit-cache"]


def test_compare_to_the_first_report_of_out_is_a_note(tmp_path: Path, capsys) -> None:
    # Found from outside: the README's CI line failed a lab's first run with exit 2.
    out = tmp_path / "reports"
    args = ["verify", str(TOY), "-j", "1", "--cache-dir", str(tmp_path / "c"),
            "--out", str(out)]
    assert cli.main([*args, "--compare-to", str(out)]) == ExitCode.OK
    err = capsys.readouterr().err
    assert (f"audit: note: '--compare-to' '{out}' holds no report yet (it is the '--out' "
            f"folder this run writes first): nothing to compare with yet") in err
    results = json.loads((out / "results.json").read_text())
    assert results.get("compared_to") is None
    # The second run compares with the first; a results.json path in --out counts the same.
    assert cli.main([*args, "--compare-to", str(out / "results.json")]) == ExitCode.OK
    assert "nothing to compare with" not in capsys.readouterr().err
    assert json.loads((out / "results.json").read_text())["compared_to"]["changed"] == 0
    # Any other missing path is a typo.
    assert cli.main([*args, "--compare-to", str(tmp_path / "report")]) == ExitCode.USAGE
