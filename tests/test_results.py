"""Tests of the typed results: the JSON codec, format 1, damaged entries, findings not mutation."""

from __future__ import annotations

import dataclasses
import json
import typing
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import records

from audit import checks, evaluation, execution, plan, registry, spec, verdict
from audit import results as results_mod
from audit.cache import Cache
from audit.results import (
    RESULTS_FORMAT,
    ClaimResult,
    Evidence,
    Finding,
    Item,
    Part,
    Results,
    VariantResult,
    load_results,
    results_text,
)

DATA = Path(__file__).parent / "data"
TOY = DATA / "toy_claims"
FIXTURE = DATA / "report_fixture_results.json"

_SLOW = settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def test_public_names() -> None:
    assert len(results_mod.__all__) == len(set(results_mod.__all__))
    for name in results_mod.__all__:
        assert hasattr(results_mod, name), name


def test_the_verdicts_are_the_verdict_modules() -> None:
    assert typing.get_args(results_mod.Verdict) == verdict.VERDICTS


# --------------------------------------------------------------------------- round trips

@_SLOW
@given(records(Results))
def test_results_survive_results_json_unchanged(results: Results) -> None:
    text = results_text(results)
    data = json.loads(text)
    assert data["format"] == RESULTS_FORMAT and next(iter(data)) == "format"
    assert Results.from_json(data) == results
    assert results_text(Results.from_json(data)) == text


@_SLOW
@given(st.sampled_from([ClaimResult, Evidence, Part, Item, VariantResult, Finding]).flatmap(
    records))
def test_every_record_survives_its_json_unchanged(record) -> None:
    back = type(record).from_json(json.loads(json.dumps(record.to_json(), allow_nan=False)))
    assert back == record


@_SLOW
@given(records(ClaimResult))
def test_the_evaluated_fields_survive_the_claim_result_cache(result: ClaimResult) -> None:
    # The cache stores what evaluation decided; the rest comes from the claim file again.
    skeleton = ClaimResult(id=result.id, verdict="error", expected_verdict=result.expected_verdict)
    restored = skeleton.with_evaluated(json.loads(json.dumps(result.evaluated_json())))
    for name in results_mod.EVALUATED:
        assert getattr(restored, name) == getattr(result, name)
    assert restored.as_expected == (result.verdict == result.expected_verdict)


def test_sparse_records_leave_out_what_is_unset() -> None:
    ev = Evidence(aggregate=1.5, ci=(1.0, None))
    assert ev.to_json() == {"aggregate": 1.5, "ci": [1.0, None]}
    assert Item(label="map 1", value=2.0).to_json() == {"label": "map 1", "value": 2.0}
    # A claim result lists every field, set or not (what readers of results.json expect).
    assert set(ClaimResult(id="c", verdict="error").to_json()) == {
        f.name for f in dataclasses.fields(ClaimResult)}


def test_records_are_frozen() -> None:
    result = ClaimResult(id="c", verdict="reproduced")
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.verdict = "not reproduced"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.evidence.p_value = 0.5  # type: ignore[misc]


# --------------------------------------------------------------------------- the previous format

def test_a_format_1_file_is_read_and_written_again_as_format_2(tmp_path: Path) -> None:
    old = json.loads(FIXTURE.read_text(encoding="utf-8"))
    assert old["format"] == 1
    results = load_results(FIXTURE)
    assert [c.id for c in results.claims] == [c["id"] for c in old["claims"]]
    assert [c.verdict for c in results.claims] == [c["verdict"] for c in old["claims"]]
    assert [c.observed for c in results.claims] == [c["observed"] for c in old["claims"]]
    assert results.seeds.default == {"*": old["seeds"]["default"]}  # one count, all domains
    # Fields format 1 wrote that format 2 does not model are kept, not lost.
    extras = {k for c in results.claims for k in c.evidence.extra}
    assert extras == {"baseline", "replan_nodes", "training_visits", "note"}
    path = tmp_path / "results.json"
    path.write_text(results_text(results), encoding="utf-8")
    assert json.loads(path.read_text())["format"] == 2 and load_results(path) == results


def test_format_1_variants_keep_the_choice_reason_apart() -> None:
    variant = {"label": "mode='wild'", "choice": "mode", "value": "calm", "alternative": "wild",
               "reason": "the paper does not say", "verdict": "error", "error": "boom"}
    doc = {"format": 1, "claims": [{"id": "c", "verdict": "reproduced", "evidence": {
        "sensitivity": [variant], "p_adjusted": {}, "ci": None}}]}
    (claim,) = Results.from_json(doc).claims
    (v,) = claim.evidence.sensitivity
    assert (v.choice_reason, v.reason, v.error) == ("the paper does not say", "", "boom")
    assert claim.evidence.p_adjusted is None and claim.evidence.ci is None


# --------------------------------------------------------------------------- damaged entries

GOOD = {"id": "c", "verdict": "reproduced", "band": [0.0, 1.0], "observed": 0.5}


@pytest.mark.parametrize(("claim", "field"), [
    ({**GOOD, "verdict": "splendid"}, "claims[0].verdict"),
    ({**GOOD, "observed": "0.5"}, "claims[0].observed"),
    ({**GOOD, "observed": float("nan")}, "claims[0].observed"),
    ({**GOOD, "band": [0.0]}, "claims[0].band"),
    ({**GOOD, "band": [0.0, "1"]}, "claims[0].band"),
    ({**GOOD, "colour": "red"}, "claims[0].colour"),
    ({k: v for k, v in GOOD.items() if k != "id"}, "claims[0].id"),
    ({**GOOD, "evidence": {"p_value": "small"}}, "claims[0].evidence.p_value"),
    ({**GOOD, "evidence": {"parts": [{"label": "p", "verdict": "reproduced"}]}},
     "claims[0].evidence.parts[0].kind"),
    ({**GOOD, "items": [{"label": "m", "n": 1.5}]}, "claims[0].items[0].n"),
    ({**GOOD, "findings": [{"kind": "k", "message": "m", "severity": "dire"}]},
     "claims[0].findings[0].severity"),
    ({**GOOD, "tags": "one"}, "claims[0].tags"),
], ids=lambda x: x if isinstance(x, str) else "")
def test_a_damaged_results_entry_is_refused_naming_its_field(claim: dict, field: str) -> None:
    with pytest.raises(ValueError) as caught:
        Results.from_json({"format": 2, "claims": [claim]})
    assert str(caught.value).startswith(f"'{field}' must be"), caught.value


def test_a_newer_format_is_refused_not_guessed() -> None:
    with pytest.raises(ValueError, match=r"'format' must be one of \[1, 2\] \(got 3"):
        Results.from_json({"format": 3, "claims": []})


def test_the_cache_reads_exactly_the_evaluated_fields() -> None:
    result = ClaimResult(id="c", verdict="reproduced", observed=1.0)
    payload = result.evaluated_json()
    with pytest.raises(ValueError, match="must hold exactly"):
        result.with_evaluated({**payload, "title": "t"})
    with pytest.raises(ValueError, match="must hold exactly"):
        result.with_evaluated({k: v for k, v in payload.items() if k != "reason"})
    with pytest.raises(ValueError, match=r"'evidence\.ci' must be"):
        result.with_evaluated({**payload, "evidence": {"ci": [1.0]}})


# --------------------------------------------------------------------------- checks return findings

@pytest.fixture(scope="module")
def evaluated():
    """The toy claims evaluated (no checks run yet), with what the checks consult."""
    claims = spec.load_claims([TOY])
    p = plan.plan(claims)
    records_ = execution.execute(p.requests, p.maps, cache=Cache(enabled=False), jobs=1)
    ctx = checks.CheckContext(runs=results_mod.build_runs_table(p, records_), plan=p)
    with evaluation.quiet_libraries():
        found, own = evaluation.evaluate_all(p, records_, None, ctx, Cache(enabled=False),
                                             sensitivity=False)
    return found, own, ctx


def test_evaluation_attaches_no_findings(evaluated) -> None:
    found, own, _ = evaluated
    assert all(r.findings == () for r in found)
    assert any(fs for per_claim in own for fs in per_claim.values())  # the toy comparison's


def test_checks_return_findings_and_never_change_a_result(evaluated) -> None:
    found, _, ctx = evaluated
    before = [r.to_json() for r in found]
    adjusted = checks.adjust_family(found)
    ctx = dataclasses.replace(ctx, results=tuple(adjusted))
    fns, _family = checks.all_checks()
    for res in adjusted:
        for kind, fn in fns.items():
            out = fn(res, ctx)
            assert all(isinstance(f, Finding) and f.kind == kind for f in out), (kind, out)
    per_claim = checks.run_checks(adjusted, ctx)
    assert len(per_claim) == len(adjusted) and any(per_claim)
    assert [r.to_json() for r in found] == before  # nothing written into the results
    assert all(r.findings == () for r in adjusted)
    # The family step makes new results: p adjusted where there is a significance test.
    sig = [r for r in adjusted if r.kind == "significance"]
    assert sig and all(r.evidence.p_adjusted is not None for r in sig)
    assert all(r.evidence.p_adjusted is None for r in found if r.kind == "significance")


def test_a_check_that_tries_to_write_into_a_result_is_a_check_error(
        evaluated, monkeypatch: pytest.MonkeyPatch) -> None:
    found, _, ctx = evaluated

    def meddle(result, ctx):
        result.findings = (Finding(kind="meddle", message="written in"),)
        return []

    monkeypatch.setitem(checks.CHECKS, "meddle", meddle)
    res = found[0]
    (errors,) = [f for f in checks.run_checks([res], ctx)[0] if f.kind == "check_error"]
    assert "meddle failed: FrozenInstanceError" in errors.message
    assert res.findings == ()


@pytest.mark.parametrize(("returned", "expected"), [
    ([{"kind": "note", "message": "m"}], [Finding(kind="note", message="m")]),
    ([{"kind": "note", "message": "m", "severity": "high", "detail": 1}],
     [Finding(kind="note", message="m", severity="high")]),
    ([Finding(kind="note", message="typed")], [Finding(kind="note", message="typed")]),
])
def test_a_plugins_check_may_return_mappings(evaluated, monkeypatch: pytest.MonkeyPatch,
                                             returned, expected) -> None:
    found, _, ctx = evaluated
    monkeypatch.setitem(registry._checks, "note",
                        registry.CheckInfo("note", lambda result, ctx: returned))
    (per_claim,) = checks.run_checks([found[0]], ctx)
    assert [f for f in per_claim if f.kind == "note"] == expected


@pytest.mark.parametrize("returned", [[{"kind": "note"}], ["a string"], 42])
def test_a_plugins_check_returning_garbage_is_a_check_error(
        evaluated, monkeypatch: pytest.MonkeyPatch, returned) -> None:
    found, _, ctx = evaluated
    monkeypatch.setitem(registry._checks, "note",
                        registry.CheckInfo("note", lambda result, ctx: returned))
    (per_claim,) = checks.run_checks([found[0]], ctx)
    (error,) = [f for f in per_claim if f.kind == "check_error"]
    assert error.message.startswith("note failed: ")


def test_the_choices_in_force_are_those_of_the_solvers_that_ran() -> None:
    # Found from outside: a verification of A* claims listed the DQN's optimiser and the
    # robot's gains among its "unstated choices in force" (54 rows).
    from audit.results import choices

    root = Path(__file__).resolve().parent.parent / "claims"
    astar = {c.name for c in choices(plan.plan(spec.load_claims(
        [root / "replication" / "re-t1-astar4-longer.yaml"])))}
    assert {"corner", "tie_break"} <= astar
    assert not {n for n in astar if n.startswith(("dqn.", "tracking."))}
    assert "alpha" not in astar  # Q-learning's, and no Q-learning ran
    every = {(c.domain, c.name) for c in choices(plan.plan(spec.load_claims([root])))}
    assert {("gridworld", "dqn.learning_rate"), ("gridworld", "alpha"),
            ("cliffwalking", "runs")} <= every  # a protocol choice belongs to no solver


def test_the_choices_in_force_name_the_claims_that_set_their_own_value(write_claim, header
                                                                       ) -> None:
    # Found from outside: the table listed 'mode calm' (a default) as in force beside a
    # claim that ran 'wild', with nothing saying so, and no domain to tell two 'alpha's apart.
    from audit import engine, spec
    from audit.cache import Cache

    body = """\
id: wild-one
kind: value
seeds: 3
conditions: {m: {solver: toy_normal, maps: [1], params: {mode: wild}}}
condition: m
metric: score
expect: {range: [-100, 100], reason: r}
"""
    calm = body.replace("wild-one", "calm-one").replace("{mode: wild}", "{}")
    claims = spec.load_claims([write_claim(header + body), write_claim(header + calm)])
    results, _ = engine.verify(claims, cache=Cache(enabled=False), jobs=1)
    (mode,) = [c for c in results.choices if c.name == "mode"]
    assert mode.domain == "toy" and mode.value == "calm" and mode.set_by == ("wild-one",)
