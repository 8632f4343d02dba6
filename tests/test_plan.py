"""Tests of planning: a plugin's instance digests and capabilities are held to their contract.

A plugin that breaks it makes the claims that use it an error naming the plugin's function,
not numbers from merged instances or a made-up baseline mismatch.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from audit import cli, plan, plugins, registry
from audit.cli import ExitCode

CLAIM = """\
id: c
kind: comparison
conditions:
  a: {solver: plan_a, maps: [1, 2]}
  b: {solver: plan_b, maps: [1, 2]}
method: a
baseline: b
metric: score
difference: absolute
expect: {value: 0, tolerance: {absolute: 1}, reason: r}
"""


def _score(m: Any, *, seed: int | None = None) -> dict[str, float]:
    return {"score": float(m)}


def _register(digest: Any, capabilities: Any = None) -> None:
    registry.register_domain(registry.DomainInfo("plandom", int, digest, str))
    for name in ("plan_a", "plan_b"):
        registry.register_solver(registry.SolverInfo(
            name, _score, "plandom", True, metrics=("score",),
            **({"capabilities": capabilities} if capabilities and name == "plan_a" else {})),
            replace=True)


@pytest.fixture(autouse=True)
def _cleanup():
    yield
    for name in ("plan_a", "plan_b"):
        registry.unregister(name)
    registry._domains.pop("plandom", None)


@pytest.mark.parametrize("digest", [lambda m: 42, lambda m: "", lambda m: None])
def test_a_digest_that_is_not_a_text_is_refused(write_claim, header, tmp_path, digest) -> None:
    # Found from outside: a digest of 42 for every instance merged three mazes' runs into
    # one, silently (map C's length came out as B's).
    _register(digest)
    code = cli.main(["verify", str(write_claim(header + CLAIM)), "--out", str(tmp_path / "r"),
                     "-j", "1", "--no-cache"])
    assert code == ExitCode.UNEXPECTED
    assert "'map_digest' of domain plandom must return a non-empty string" in _error(tmp_path)


def test_a_capabilities_function_that_raises_is_refused(write_claim, header, tmp_path,
                                                        capsys) -> None:
    # Found from outside: read as "declares nothing", it made up a baseline mismatch.
    def broken(params: dict[str, Any]) -> dict[str, Any]:
        return {"model": params["model"]}

    _register(lambda m: f"digest-{m}", broken)
    code = cli.main(["verify", str(write_claim(header + CLAIM)), "--out", str(tmp_path / "r"),
                     "-j", "1", "--no-cache"])
    assert code == ExitCode.UNEXPECTED
    error = _error(tmp_path)
    assert "'capabilities' of solver plan_a must answer for its parameters" in error
    assert "KeyError" in error and "baseline_mismatch" not in capsys.readouterr().out


def test_capabilities_that_raise_fail_only_the_claims_that_read_them(write_claim, header,
                                                                     tmp_path) -> None:
    # Found from outside: a value claim, which reads no capability, aborted the whole
    # verification (exit 2, no report) after its runs had run: the claim-result key read
    # the capabilities of every condition.
    _register(lambda m: f"digest-{m}", lambda params: 1 / 0)
    value = ("id: v\nkind: value\nconditions: {a: {solver: plan_a, maps: [1, 2]}}\n"
             "condition: a\nmetric: score\nexpect: {range: [0, 5], reason: r}\n")
    code = cli.main(["verify", str(write_claim(header + CLAIM, "c.yaml")),
                     str(write_claim(header + value, "v.yaml")), "--out", str(tmp_path / "r"),
                     "-j", "1", "--cache-dir", str(tmp_path / "cache")])
    assert code == ExitCode.UNEXPECTED  # the comparison is an error, the value claim is not
    claims = {c["id"]: c for c in json.loads((tmp_path / "r" / "results.json").read_text())
              ["claims"]}
    assert claims["v"]["verdict"] == "reproduced"
    assert claims["c"]["verdict"] == "error" and "must answer" in claims["c"]["error"]


def _error(tmp_path: Path) -> str:
    (claim,) = json.loads((tmp_path / "r" / "results.json").read_text())["claims"]
    assert claim["verdict"] == "error"
    return str(claim["error"] or claim["reason"])


def test_a_run_key_names_the_versions_of_the_packages_its_numbers_rest_on(monkeypatch) -> None:
    # Found from outside: the DQN's numbers moved with the BLAS kernel under it; a run
    # cached under other versions of NumPy or of its domain's packages (Numba) was served
    # as this environment's. The run itself (identity, seed) stays what it is.
    plugins.load()
    info = plugins.get_solver("q_learning")
    assert set(plan.package_versions(info)) == {"numpy", "numba", "gymnasium"}
    key, seed = plan.run_key(info, "d", {"a": 1}, 0), plan.run_seed("q_learning", "d", {"a": 1}, 0)
    identity = plan.run_identity(info, "d", {"a": 1}, 0)
    real = plan._version
    monkeypatch.setattr(plan, "_version", lambda n: "0.0" if n == "numba" else real(n))
    assert plan.run_key(info, "d", {"a": 1}, 0) != key
    assert plan.run_seed("q_learning", "d", {"a": 1}, 0) == seed
    assert plan.run_identity(info, "d", {"a": 1}, 0) == identity
    namer = plan._RunNamer(info, {"a": 1}, plan.solver_fingerprint(info))
    assert namer.name("d", 0) == (plan.run_key(info, "d", {"a": 1}, 0), seed)


SENSITIVITY = """\
id: s
kind: sensitivity
seeds: 3
conditions:
  m: {solver: toy_normal, maps: [1]}
  shown: {solver: toy_const, maps: [2]}
condition: m
metric: score
parameter: mean
settings: [1.0, 2.0]
min_difference: 0.1
"""


@pytest.mark.parametrize(("figures", "drawn"), [("", False), ("figures: [{kind: bars}]\n", True)])
def test_a_condition_no_block_reads_is_run_only_for_a_figure(write_claim, header, figures,
                                                             drawn) -> None:
    # Found from outside: a sensitivity claim's condition at its default setting (and a
    # condition shown for contrast) ran 12 runs no claim listed (runs.csv: claim_ids '').
    from audit import spec

    (lc,) = spec.load_claims([write_claim(header + SENSITIVITY + figures)])
    planned = plan.plan([lc])
    (cp,) = planned.claims
    unread = {k for name in ("m", "shown") for k in cp.conditions[name].all_keys()}
    assert set(planned.claim_ids_by_key()) == set(planned.requests)  # each run has a claim
    assert (unread <= set(planned.requests)) is drawn
    assert (unread <= set(cp.run_keys())) is drawn
    assert len(planned.requests) == 6 + (4 if drawn else 0)  # two settings × 3 seeds


def test_an_int_for_a_float_parameter_is_the_same_run_as_its_float(write_claim, header) -> None:
    # Found from outside: `c: 2` and `c: 2.0` of a float parameter were two runs, with
    # different seeds (so different numbers), and the solver was handed the int.
    from audit import spec
    from audit.params import Metric, Param

    def solve(m: Any, *, seed: int | None = None, c: float = 2.0) -> dict[str, float]:
        return {"score": float(seed or 0)}

    registry.register_domain(registry.DomainInfo("plandom", int, lambda m: f"m{m}", str))
    registry.register_solver(registry.SolverInfo(
        "plan_a", solve, "plandom", False, params=(Param("c", float, 2.0, "c", low=0),),
        metric_info=(Metric("score", "continuous"),)), replace=True)
    files = [write_claim(header + f"""\
id: c{i}
kind: value
conditions:
  a: {{solver: plan_a, maps: [1], params: {{c: {value}}}}}
condition: a
metric: score
expect: {{range: [0, 1000000], reason: r}}
""") for i, value in enumerate(("2", "2.0"))]
    keys = plan.plan(spec.load_claims(files)).requests
    assert len(keys) == plugins.default_seeds("plandom")  # one set of runs, not two
    assert all(isinstance(r.params["c"], float) for r in keys.values())
