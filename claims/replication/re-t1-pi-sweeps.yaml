id: re-t1-pi-sweeps
title: Policy iteration needs a mean of 542 evaluation sweeps (range 536–549)
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 1 and §6
statement: >-
  Our policy-iteration sweep counts range from 536 to 549 with a mean of 542, against the
  average of 550 reported by the original authors.
kind: all
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
metric: sweeps
unit: sweeps
parts:
  - kind: value
    label: mean sweeps
    condition: pi
    aggregate: mean
    expect:
      value: 542
      tolerance: {relative: 0.1}
      reason: ±10 % around the [Re] paper's mean, for reconstructed maps.
  - kind: value
    label: fewest sweeps
    condition: pi
    aggregate: min
    expect:
      range: [482, 604]
      reason: The published range 536–549, widened by 10 % each side.
  - kind: value
    label: most sweeps
    condition: pi
    aggregate: max
    expect:
      range: [482, 604]
      reason: The published range 536–549, widened by 10 % each side.
expected:
  verdict: not reproduced
  reason: >-
    Measured here: 3251–7076 sweeps (mean about 5500) with the textbook threshold
    θ = 1e-6 (docs/maps.md). The [Re] paper does not publish its threshold, initial policy
    or evaluation scheme, each of which moves the count by thousands; the fragile_spec
    check shows θ alone moves it by a factor of two.
tags: [replication, policy-iteration, effort, table-1]
