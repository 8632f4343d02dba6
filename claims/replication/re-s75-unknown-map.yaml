id: re-s75-unknown-map
title: Optimistic replanning on an unknown map always reaches the goal, ~291 nodes against ~34 612 Q-learning visits
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §7.5
statement: >-
  Under this comparison, optimistic replanning reached the goal on every trial with a mean
  of 291 node expansions, against 34 612 state visits for Q-learning at the same success
  rate.
kind: all
seeds: 15
conditions:
  unknown: {solver: optimistic_replanning, maps: [1, 2, 3, 4], label: "Optimistic replanning"}
  ql: {solver: q_learning, maps: [1, 2, 3, 4], label: "Q-learning"}
parts:
  - kind: value
    label: reaches the goal on every map
    condition: unknown
    metric: success
    aggregate: min
    expect: {range: [1.0, 1.0], reason: "Every trial succeeds."}
  - kind: value
    label: mean node expansions
    condition: unknown
    metric: expanded
    expect:
      value: 291
      tolerance: {relative: 0.5}
      reason: >-
        Node counts depend on the layouts, which are reconstructions; ±50 % keeps the
        order of magnitude, which is what the comparison rests on.
  - kind: comparison
    label: Q-learning needs two orders of magnitude more interactions
    method: ql
    baseline: unknown
    metric: effort
    difference: ratio
    per: pooled
    expect:
      range: [30, 3000]
      reason: The published 34 612 / 291 = 119, within a factor of four either way.
expected:
  verdict: not reproduced
  reason: >-
    Measured: optimistic replanning reaches the goal on all four maps, and Q-learning
    needs about 3 000 times its interactions, as the [Re] paper argues; but it expands 65
    nodes on average (95 / 46 / 66 / 52 per map), not about 291. Node counts are a
    property of the layouts, which are reconstructions (docs/maps.md), and of the
    replanning trigger (replanning before every step instead gives 90-168).
# The claim's subject (the [Re] paper §7.5: "the strongest argument for a model-free
# method is that it requires no map") is a model-free learner against a planner that starts
# without the map: 'model' and 'information' are what it compares (docs/findings.md).
contrast: [model, information]
tags: [replication, unknown-map, replanning, section-7-5]
