id: re-t6-ql-under-slip
title: Q-learning trained under slip succeeds 100/100/100/95/90 % at two to three orders of magnitude more effort
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 6 and §7.4
statement: >-
  The learned policy matches it at low noise and falls behind at higher noise, while
  expending two to three orders of magnitude more interactions throughout.
kind: all
seeds: 15
conditions:
  q0: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.0}}
  q1: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.1}}
  q2: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.2}}
  q3: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.3}}
  q4: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.4}}
  r0: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.0}}
  r4: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.4}}
parts:
  - {kind: value, label: success at slip 0.0, condition: q0, metric: success, expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: "100 % (Table 6) ± 10 points."}}
  - {kind: value, label: success at slip 0.1, condition: q1, metric: success, expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: "100 % (Table 6) ± 10 points."}}
  - {kind: value, label: success at slip 0.2, condition: q2, metric: success, expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: "100 % (Table 6) ± 10 points."}}
  - {kind: value, label: success at slip 0.3, condition: q3, metric: success, expect: {value: 0.95, tolerance: {absolute: 0.1}, reason: "95 % (Table 6) ± 10 points."}}
  - {kind: value, label: success at slip 0.4, condition: q4, metric: success, expect: {value: 0.90, tolerance: {absolute: 0.1}, reason: "90 % (Table 6) ± 10 points."}}
  - kind: comparison
    label: effort ratio at slip 0.0
    method: q0
    baseline: r0
    metric: effort
    difference: ratio
    per: pooled
    expect: {range: [100, 9999], reason: "Two to three orders of magnitude: a ratio of 10^2 to just under 10^4."}
  - kind: comparison
    label: effort ratio at slip 0.4
    method: q4
    baseline: r4
    metric: effort
    difference: ratio
    per: pooled
    expect: {range: [100, 9999], reason: "Two to three orders of magnitude: a ratio of 10^2 to just under 10^4."}
expected:
  verdict: not reproduced
  reason: >-
    Under the specified observation (the learner sees the policy-iteration state: cell and
    previous heading) zero-initialised Q-learning has not converged at the 1000-episode
    budget: success is 7 / 37 / 40 / 31 / 29 % at slip 0 / 0.1 / 0.2 / 0.3 /
    0.4, not 100
    / 100 / 100 / 95 / 90 %. The effort part reproduces (795 and 802 times replanning's nodes at slip 0 and 0.4). Under the cell-only observation success is 100 / 92 / 93 / 95 / 88 %
    (docs/learning.md).
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [replication, q-learning, execution-noise, table-6]
