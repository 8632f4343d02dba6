"""The findings' precision set: for every finding kind, claims where it must fire and where
it must not, on the grid world and on a synthetic plugin (tests/data/toy_claims/synth_plugin.py).

Each case is a small claim verified end to end. `docs/findings.md` carries the table these
cases make (`precision_table()`); a test keeps the two equal.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

from audit import engine, plugins, spec
from audit.cache import Cache

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "findings.md"
HEAD = "title: t\nsource: {paper: p, location: l}\nstatement: s\n"
GRID = "grid world"
SYNTH = "synthetic plugin"


@dataclass(frozen=True)
class Case:
    """One claim (or a list of claims: the first is checked) and whether `kind` must fire."""

    kind: str
    name: str
    domain: str
    fires: bool
    body: str
    sensitivity: bool = False
    contains: str = ""  # text the finding's message must contain when it fires
    severity: str = "low"  # "high": the finding questions the verdict (when it fires)

    @property
    def id(self) -> str:
        return f"{self.kind}:{'fire' if self.fires else 'quiet'}:{self.name}"


def _cond(solver: str, params: str = "", *, instances: str = "[{level: 0}]") -> str:
    return f"{{solver: {solver}, instances: {instances}, params: {{{params}}}}}"


_SLIP = "{solver: astar_under_slip, maps: [1], params: {strategy: %s, slip: %s}}"

CASES: tuple[Case, ...] = (
    # ------------------------------------------------------------------ zero_variance
    Case("zero_variance", "score with sd 0 (other metrics vary): too few seeds", SYNTH, True, f"""
kind: value
seeds: 6
conditions: {{m: {_cond("synth_learner", "sd: 0.0, mean: 2.5")}}}
condition: m
metric: score
expect: {{value: 2.5, tolerance: {{absolute: 0.5}}, reason: r}}
""", contains="too few to show"),
    Case("zero_variance", "a solver that ignores its seed", SYNTH, True, f"""
kind: value
seeds: 6
conditions: {{m: {_cond("synth_learner", "seeded: false")}}}
condition: m
metric: score
expect: {{value: 0.0, tolerance: {{absolute: 3}}, reason: r}}
""", contains="ignore its seed"),
    Case("zero_variance", "steps of A* under slip 0 (nothing random: ignores its seed)", GRID,
         True, f"""
kind: value
seeds: 5
conditions: {{m: {_SLIP % ("plan_once", 0.0)}}}
condition: m
metric: steps
expect: {{value: 14, tolerance: {{absolute: 10}}, reason: r}}
""", contains="ignore its seed"),
    Case("zero_variance", "score with sd 0 on one of two instances: the pooled interval "
         "rests on the other", SYNTH, True, f"""
kind: value
seeds: 6
conditions: {{m: {_cond("synth_patchy", instances="[{level: 0}, {level: 1}]")}}}
condition: m
metric: score
expect: {{value: 0.5, tolerance: {{absolute: 3}}, reason: r}}
""", contains="1 of its 2 instances (level 1)"),
    Case("zero_variance", "score with sd 0 on one of two instances, decided on each: "
         "undecided there", SYNTH, True, f"""
kind: comparison
seeds: 6
conditions:
  a: {_cond("synth_patchy", "mean: 5", instances="[{level: 0}, {level: 1}]")}
  b: {_cond("synth_learner", "mean: 0", instances="[{level: 0}, {level: 1}]")}
method: a
baseline: b
metric: score
difference: absolute
require: every
expect: {{range: [0, 10], reason: r}}
""", contains="has no interval and is undecided"),
    Case("zero_variance", "success 1 in 15 of 15 runs (a Wilson interval, not exact)", SYNTH,
         False, f"""
kind: value
seeds: 15
conditions: {{m: {_cond("synth_learner", "p: 1.0")}}}
condition: m
metric: success
expect: {{range: [0.9, 1.0], reason: r}}
"""),
    Case("zero_variance", "success of replanning A* at slip 0, 15 of 15", GRID, False, f"""
kind: value
seeds: 15
conditions: {{m: {_SLIP % ("replan", 0.0)}}}
condition: m
metric: success
expect: {{range: [0.99, 1.0], reason: r}}
"""),
    Case("zero_variance", "a score that varies", SYNTH, False, f"""
kind: value
seeds: 6
conditions: {{m: {_cond("synth_learner")}}}
condition: m
metric: score
expect: {{value: 0.0, tolerance: {{absolute: 3}}, reason: r}}
"""),
    # ------------------------------------------------------------------ underpowered
    Case("underpowered", "a 0.3 effect at 4 seeds, sd 1", SYNTH, True, f"""
kind: comparison
seeds: 4
conditions:
  a: {_cond("synth_learner", "mean: 0.3")}
  b: {_cond("synth_learner")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 0.3, tolerance: {{absolute: 0.5}}, reason: r}}
""", contains="seeds per map are needed"),
    Case("underpowered", "replanning's success in [0.99, 1] at slip 0.1, 15 seeds: open",
         GRID, True, f"""
kind: value
seeds: 15
conditions: {{m: {_SLIP % ("replan", 0.1)}}}
condition: m
metric: success
expect: {{range: [0.99, 1.0], reason: r}}
""", contains="effect of interest"),
    Case("underpowered", "a 0.3 effect at 4 seeds 'significant': not found", SYNTH, True, f"""
kind: significance
seeds: 4
conditions:
  a: {_cond("synth_learner", "mean: 0.3")}
  b: {_cond("synth_learner")}
a: a
b: b
metric: score
expect: significant
min_difference: 0.3
""", contains="the stated minimum difference 0.3"),
    Case("underpowered", "open-loop A* at slip 0.1 'fails' (band [0, 0.05]): refuted by its "
         "interval", GRID, False, f"""
kind: value
seeds: 15
conditions: {{m: {_SLIP % ("plan_once", 0.1)}}}
condition: m
metric: success
expect: {{range: [0.0, 0.05], reason: r}}
"""),
    Case("underpowered", "'not significant' with a margin (a small effect is expected)", SYNTH,
         False, f"""
kind: significance
seeds: 6
conditions:
  a: {_cond("synth_learner", "mean: 0.1")}
  b: {_cond("synth_learner")}
a: a
b: b
metric: score
expect: not significant
margin: 0.2
"""),
    Case("underpowered", "replanning at slip 0.1 and 0.2 'not significantly different'", GRID,
         False, f"""
kind: significance
seeds: 8
conditions:
  a: {_SLIP % ("replan", 0.1)}
  b: {_SLIP % ("replan", 0.2)}
a: a
b: b
metric: success
expect: not significant
margin: 0.05
"""),
    Case("underpowered", "a 5-sd effect at 10 seeds", SYNTH, False, f"""
kind: comparison
seeds: 10
conditions:
  a: {_cond("synth_learner", "mean: 5.0")}
  b: {_cond("synth_learner")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 5.0, tolerance: {{absolute: 3}}, reason: r}}
"""),
    # ---------------------------------------------------------- effect_within_seed_variation
    Case("effect_within_seed_variation", "a published 0.3 against sd 1", SYNTH, True, f"""
kind: comparison
seeds: 6
conditions:
  a: {_cond("synth_learner", "mean: 0.3")}
  b: {_cond("synth_learner")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 0.3, tolerance: {{absolute: 1}}, reason: r}}
""", contains="smaller than its run-to-run sd"),
    Case("effect_within_seed_variation", "open-loop success, slip 0.2 vs 0.1: published -0.05",
         GRID, True, f"""
kind: comparison
seeds: 10
conditions:
  a: {_SLIP % ("plan_once", 0.2)}
  b: {_SLIP % ("plan_once", 0.1)}
method: a
baseline: b
metric: success
difference: absolute
expect: {{value: -0.05, tolerance: {{absolute: 0.3}}, reason: r}}
""", contains="published effect"),
    Case("effect_within_seed_variation", "a published difference of 0", SYNTH, False, f"""
kind: comparison
seeds: 6
conditions:
  a: {_cond("synth_learner")}
  b: {{solver: synth_learner, instances: [{{level: 0}}], seeds: 7}}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 0, tolerance: {{absolute: 2}}, reason: r}}
"""),
    Case("effect_within_seed_variation", "'not significant' with a small observed effect",
         SYNTH, False, f"""
kind: significance
seeds: 6
conditions:
  a: {_cond("synth_learner", "mean: 0.1")}
  b: {_cond("synth_learner")}
a: a
b: b
metric: score
expect: not significant
margin: 0.2
"""),
    Case("effect_within_seed_variation", "open-loop success, slip 0.2 vs 0.1: published 0",
         GRID, False, f"""
kind: comparison
seeds: 10
conditions:
  a: {_SLIP % ("plan_once", 0.2)}
  b: {_SLIP % ("plan_once", 0.1)}
method: a
baseline: b
metric: success
difference: absolute
expect: {{value: 0, tolerance: {{absolute: 0.3}}, reason: r}}
"""),
    Case("effect_within_seed_variation", "a published 5 against sd 1", SYNTH, False, f"""
kind: comparison
seeds: 6
conditions:
  a: {_cond("synth_learner", "mean: 5.0")}
  b: {_cond("synth_learner")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 5.0, tolerance: {{absolute: 3}}, reason: r}}
"""),
    # ------------------------------------------------------------------ unstable_p
    Case("unstable_p", "alpha inside p's Monte-Carlo interval at 200 000 permutations",
         SYNTH, True, """
kind: significance
seeds: 15
conditions:
  a: {solver: synth_learner, instances: [{level: 0}], params: {mean: 0.75}}
  b: {solver: synth_learner, instances: [{level: 0}], params: {}}
a: a
b: b
metric: score
permutations: 200000
alpha: ALPHA_STRADDLE
expect: significant
""", contains="still straddles", severity="high"),
    Case("unstable_p", "a p of about 1e-4 at alpha 0.05", SYNTH, False, f"""
kind: significance
seeds: 10
conditions:
  a: {_cond("synth_learner", "mean: 3.0")}
  b: {_cond("synth_learner")}
a: a
b: b
metric: score
expect: significant
"""),
    Case("unstable_p", "open-loop success, slip 0.1 against 0.4", GRID, False, f"""
kind: significance
seeds: 10
conditions:
  a: {_SLIP % ("plan_once", 0.1)}
  b: {_SLIP % ("plan_once", 0.4)}
a: a
b: b
metric: success
expect: significant
"""),
    # ------------------------------------------------------------------ multiple_testing
    Case("multiple_testing", "p below alpha alone, above it after Holm over 2 tests", SYNTH,
         True, """
- id: first
  kind: significance
  seeds: 10
  conditions:
    a: {solver: synth_learner, instances: [{level: 0}], params: {mean: 0.75}}
    b: {solver: synth_learner, instances: [{level: 0}], params: {}}
  a: a
  b: b
  metric: score
  permutations: 200000
  alpha: ALPHA_FAMILY
  expect: significant
- id: second
  kind: significance
  seeds: 10
  conditions:
    a: {solver: synth_learner, instances: [{level: 0}], params: {mean: 0.1}}
    b: {solver: synth_learner, instances: [{level: 0}], params: {}}
  a: a
  b: b
  metric: noise
  alpha: ALPHA_FAMILY
  expect: significant
""", contains="Holm", severity="high"),
    Case("multiple_testing", "the same test alone (a family of one)", SYNTH, False, """
kind: significance
seeds: 10
conditions:
  a: {solver: synth_learner, instances: [{level: 0}], params: {mean: 0.75}}
  b: {solver: synth_learner, instances: [{level: 0}], params: {}}
a: a
b: b
metric: score
permutations: 200000
alpha: ALPHA_FAMILY
expect: significant
"""),
    Case("multiple_testing", "two p of about 1e-4 in a family of 2", GRID, False, f"""
- id: first
  kind: significance
  seeds: 10
  conditions:
    a: {_SLIP % ("plan_once", 0.1)}
    b: {_SLIP % ("plan_once", 0.4)}
  a: a
  b: b
  metric: success
  expect: significant
- id: second
  kind: significance
  seeds: 10
  conditions:
    a: {_SLIP % ("plan_once", 0.0)}
    b: {_SLIP % ("plan_once", 0.3)}
  a: a
  b: b
  metric: success
  expect: significant
"""),
    # ------------------------------------------------------------------ baseline_mismatch
    Case("baseline_mismatch", "policy iteration (8 actions) against A*(4): the matched A*(8) "
         "flips the verdict", GRID, True, """
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4]}
  astar4: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 4}}
method: pi
baseline: astar4
metric: distance
per: map
require: every
expect: {range: [3.2, 36], reason: r}
""", contains="the verdict would be not reproduced (observed 0) instead of reproduced",
         severity="high"),
    Case("baseline_mismatch", "learner (8 actions) against planner (4), contrast [model]",
         SYNTH, True, f"""
kind: comparison
seeds: 4
conditions:
  a: {_cond("synth_learner", "mean: 1.0")}
  b: {_cond("synth_planner", "mean: 1.0")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 0, tolerance: {{absolute: 3}}, reason: r}}
contrast: [model]
""", contains="actions 8 vs 4"),
    Case("baseline_mismatch", "learner (8 actions) against a planner (4) whose matched "
         "runs fail: unknown, not a flip", SYNTH, True, f"""
kind: comparison
seeds: 4
conditions:
  a: {_cond("synth_learner", "mean: 1.0")}
  b: {_cond("synth_brittle", "mean: 1.0")}
method: a
baseline: b
metric: score
difference: absolute
contrast: [model]
expect: {{range: [-5, 5], reason: r}}
""", contains="could not be evaluated, so whether the verdict holds against it is unknown"),
    Case("baseline_mismatch", "A*(4) against A*(8): an ablation of the action set", GRID,
         False, """
kind: comparison
conditions:
  astar4: {solver: astar, maps: [1, 2], params: {actions: 4}}
  astar8: {solver: astar, maps: [1, 2], params: {actions: 8}}
method: astar4
baseline: astar8
metric: distance
difference: absolute
expect: {range: [0.01, 1000], reason: r}
"""),
    Case("baseline_mismatch", "policy iteration against the matched A*(8)", GRID, False, """
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2]}
  astar8: {solver: astar, maps: [1, 2], params: {actions: 8}}
method: pi
baseline: astar8
metric: distance
expect: {value: 0, tolerance: {absolute: 1}, reason: r}
"""),
    Case("baseline_mismatch", "Q-learning against policy iteration, contrast [model]", GRID,
         False, """
kind: comparison
seeds: 2
conditions:
  ql: {solver: q_learning, maps: [1], params: {episodes: 50}}
  pi: {solver: policy_iteration, maps: [1]}
method: ql
baseline: pi
metric: effort
difference: absolute
expect: {range: [-1000000000, 1000000000], reason: r}
contrast: [model]
"""),
    Case("baseline_mismatch", "learner against planner, contrast [actions, model]", SYNTH,
         False, f"""
kind: comparison
seeds: 4
conditions:
  a: {_cond("synth_learner", "mean: 1.0")}
  b: {_cond("synth_planner", "mean: 1.0")}
method: a
baseline: b
metric: score
difference: absolute
expect: {{value: 0, tolerance: {{absolute: 3}}, reason: r}}
contrast: [actions, model]
"""),
    # ------------------------------------------------------------------ fragile_spec
    Case("fragile_spec", "a success rate that the 'wild' mode turns into its complement",
         SYNTH, True, f"""
kind: value
seeds: 20
conditions: {{m: {_cond("synth_learner", "p: 0.95")}}}
condition: m
metric: success
expect: {{range: [0.7, 1.0], reason: r}}
""", sensitivity=True, contains="mode is 'wild' instead of 'calm'", severity="high"),
    Case("fragile_spec", "policy iteration's routes as long as A*(8)'s: the strict corner "
         "rule flips it", GRID, True, """
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4]}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}}
method: pi
baseline: astar8
metric: distance
difference: absolute
per: map
require: every
expect: {value: 0, tolerance: {absolute: 0.001}, reason: r}
""", sensitivity=True, contains="corner is 'strict' instead of 'free'", severity="high"),
    Case("fragile_spec", "a score the mode does not touch, near its band's edge: the "
         "alternative's fresh seeds flip it", SYNTH, True, f"""
kind: value
seeds: 8
conditions: {{m: {_cond("synth_learner", "mean: 0.5")}}}
condition: m
metric: score
expect: {{range: [-1.5, 1.5], reason: r}}
""", sensitivity=True, contains="within the seed noise", severity="low"),
    Case("fragile_spec", "A*(4) longer than A*(8), under every alternative", GRID, False, """
kind: comparison
conditions:
  astar4: {solver: astar, maps: [1, 2], params: {actions: 4}}
  astar8: {solver: astar, maps: [1, 2], params: {actions: 8}}
method: astar4
baseline: astar8
metric: distance
difference: absolute
per: map
require: every
expect: {range: [0.01, 1000], reason: r}
""", sensitivity=True),
    Case("fragile_spec", "the same claim with the mode pinned by the claim", SYNTH, False, f"""
kind: value
seeds: 20
conditions: {{m: {_cond("synth_learner", "p: 0.95, mode: calm")}}}
condition: m
metric: success
expect: {{range: [0.7, 1.0], reason: r}}
""", sensitivity=True),
    # ------------------------------------------------------------------ fitted_target
    Case("fitted_target", "the planner's score on the instance fitted to it", SYNTH, True, f"""
kind: value
conditions: {{m: {_cond("synth_planner", instances="[{level: 7}]")}}}
condition: m
metric: score
expect: {{value: 7.0, tolerance: {{absolute: 0.1}}, reason: r}}
""", contains="the synthetic paper's Table 1", severity="high"),
    # Not reproduced: the fit failing is shown, but it does not question the verdict.
    Case("fitted_target", "the fitted score against a band it misses", SYNTH, True, f"""
kind: value
conditions: {{m: {_cond("synth_planner", instances="[{level: 7}]")}}}
condition: m
metric: score
expect: {{value: 9.0, tolerance: {{absolute: 0.1}}, reason: r}}
""", contains="the synthetic paper's Table 1"),
    Case("fitted_target", "A*(8)'s length on map 1, which the map was built to give", GRID,
         True, """
kind: value
conditions: {m: {solver: astar, maps: [1], params: {actions: 8}}}
condition: m
metric: distance
expect: {value: 18.73, tolerance: {absolute: 0.005}, reason: r}
""", contains="Table 1's A* lengths", severity="high"),
    Case("fitted_target", "the same planner on an instance not fitted", SYNTH, False, f"""
kind: value
conditions: {{m: {_cond("synth_planner", instances="[{level: 3}]")}}}
condition: m
metric: score
expect: {{value: 3.0, tolerance: {{absolute: 0.1}}, reason: r}}
"""),
    Case("fitted_target", "the learner against the fitted planner (one side is evidence)",
         SYNTH, False, f"""
kind: comparison
conditions:
  a: {_cond("synth_learner", "sd: 0.1", instances="[{level: 7}]")}
  b: {_cond("synth_planner", instances="[{level: 7}]")}
method: a
baseline: b
metric: score
difference: absolute
contrast: [actions, model]
expect: {{value: 0.0, tolerance: {{absolute: 0.5}}, reason: r}}
"""),
    Case("fitted_target", "policy iteration's length against A*(8)'s on map 1", GRID, False, """
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1]}
  astar8: {solver: astar, maps: [1], params: {actions: 8}}
method: pi
baseline: astar8
metric: distance
difference: absolute
expect: {value: 0, tolerance: {absolute: 0.005}, reason: r}
"""),
    Case("fitted_target", "A*(8)'s length under the strict corner rule, not the fit's", GRID,
         False, """
kind: value
conditions: {m: {solver: astar, maps: [1], params: {actions: 8, corner: strict}}}
condition: m
metric: distance
expect: {range: [0, 100], reason: r}
"""),
    Case("fragile_spec", "the planner's score, which no choice touches", SYNTH, False, f"""
kind: value
conditions: {{m: {_cond("synth_planner", "mean: 2.0")}}}
condition: m
metric: score
expect: {{value: 2.0, tolerance: {{absolute: 0.1}}, reason: r}}
""", sensitivity=True),
)

# Alphas placed from measured p-values (the samples are fixed by the run seeds, the
# permutations by the evidence, so the p-values are too). ALPHA_STRADDLE lies inside the
# 99 % Monte-Carlo interval of p = 0.0023 at 200 000 permutations (15 + 15 runs: too many
# arrangements to enumerate). ALPHA_FAMILY is above the exact p = 0.01838 of 10 + 10 runs
# (C(20, 10) = 184 756 arrangements, enumerated) but below Holm's 2 p = 0.0368.
ALPHAS = {"ALPHA_STRADDLE": "0.0023", "ALPHA_FAMILY": "0.03"}
KINDS = ("baseline_mismatch", "fragile_spec", "unstable_p", "multiple_testing",
         "underpowered", "effect_within_seed_variation", "zero_variance", "fitted_target")


@pytest.fixture(scope="module", autouse=True)
def _synth_plugin() -> None:
    plugins.load_plugin_module("synth_plugin")


def _body(case: Case) -> str:
    text = textwrap.dedent(case.body).lstrip("\n")
    for key, value in ALPHAS.items():
        text = text.replace(key, value)
    if text.startswith("- "):  # a list of claims: each gets the common header
        return text.replace("- id: ", "- " + textwrap.indent(HEAD, "  ").lstrip() + "  id: ")
    return HEAD + "id: case\n" + text


def _verify(case: Case, tmp_path: Path) -> dict:
    path = tmp_path / "claim.yaml"
    path.write_text(_body(case), encoding="utf-8")
    results, _ = engine.verify(spec.load_claims([path]), cache=Cache(enabled=False), jobs=1,
                               sensitivity=case.sensitivity)
    return results.claims[0]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_finding_fires_exactly_where_it_must(case: Case, tmp_path: Path) -> None:
    claim = _verify(case, tmp_path)
    assert claim.verdict != "error", claim.reason
    found = [f for f in claim.findings if f.kind == case.kind]
    if case.fires:
        assert found, f"{case.kind} did not fire: {claim.findings}"
        assert any(case.contains in f.message for f in found), found
        assert {f.severity for f in found} == {case.severity}, found
    else:
        assert not found, found


def test_every_kind_has_cases_both_ways_on_both_kinds_of_solver() -> None:
    for kind in KINDS:
        mine = [c for c in CASES if c.kind == kind]
        assert any(c.fires for c in mine) and any(not c.fires for c in mine), kind
        assert {c.domain for c in mine} >= {SYNTH}, kind
    assert {c.domain for c in CASES} == {GRID, SYNTH}


def precision_table() -> str:
    """Return the Markdown table of the precision set: kind, must fire, must not, result."""
    rows = ["| kind | must fire | must not fire | result |", "|---|---|---|---|"]
    for kind in KINDS:
        mine = [c for c in CASES if c.kind == kind]

        def cell(cases: list[Case]) -> str:
            return "<br>".join(f"{c.name} ({c.domain})" for c in cases)

        n = len(mine)
        rows.append(f"| `{kind}` | {cell([c for c in mine if c.fires])} | "
                    f"{cell([c for c in mine if not c.fires])} | {n} of {n} pass |")
    return "\n".join(rows) + "\n"


def test_docs_carry_the_precision_table() -> None:
    text = DOCS.read_text(encoding="utf-8")
    assert precision_table() in text, "docs/findings.md: paste precision_table() again"
