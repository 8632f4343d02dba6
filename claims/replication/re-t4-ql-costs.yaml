id: re-t4-ql-costs
title: Removing the model costs longer paths, more turns and tens of thousands of visits
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 4 and §7.2
statement: >-
  Removing the transition model carries a measurable cost: paths are longer, turn counts
  higher, and the number of environment interactions rises from a few hundred sweeps to
  tens of thousands.
kind: all
seeds: 15
conditions:
  ql: {solver: q_learning, maps: [1, 2, 3, 4], label: "Q-learning"}
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
parts:
  - kind: value
    label: the learned greedy route reaches the goal
    condition: ql
    metric: reached
    aggregate: mean
    expect:
      range: [0.9, 1.0]
      reason: >-
        Table 4 reports a route (distance and turns) for Q-learning on every map and seed, so
        its greedy policy reaches the goal; at least 90 % of runs must.
  - kind: comparison
    label: longer paths on every map
    method: ql
    baseline: pi
    metric: distance
    difference: absolute
    per: map
    require: every
    expect:
      range: [0.0001, 1000]
      reason: "Table 4: Q-learning's mean distance exceeds policy iteration's on every map."
  - kind: comparison
    label: more turns on every map
    method: ql
    baseline: pi
    metric: turns
    difference: absolute
    per: map
    require: every
    expect:
      range: [0.0001, 1000]
      reason: "Table 4: Q-learning's mean turns exceed policy iteration's on every map."
  - kind: value
    label: tens of thousands of state visits
    condition: ql
    metric: visits
    aggregate: mean
    expect:
      range: [10000, 99999]
      reason: '"Tens of thousands" (Table 4: 27 354–37 927 per map).'
expected:
  verdict: not reproduced
  reason: >-
    Under the specified observation (the learner sees the policy-iteration state: cell and
    previous heading) zero-initialised Q-learning has not converged at the 1000-episode
    budget: its greedy route reaches the goal in 4 of 60 runs (none on maps
    1 and 3) and it uses
    about 193 000 state visits, not tens of thousands (docs/learning.md). Where a route
    exists it is longer and turns more, as the [Re] paper says. Under the alternative
    cell-only observation every run reaches the goal with policy iteration's route (see
    the fragile_spec finding under --sensitivity).
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [replication, q-learning, model-free, table-4]
