id: re-t5-collision-outcome
title: Whether a collision ends the episode moves stochastic success from ~100 % to ~0 %
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 5 and §7.3
statement: >-
  A single unstated modelling decision moves the success rate of a stochastic variant
  across the entire available range.
kind: all
seeds: 15
conditions:
  slip2: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.2}, label: "Q-learning, slip 0.2"}
  slip3: {solver: q_learning, maps: [1, 2, 3, 4], params: {slip: 0.3}, label: "Q-learning, slip 0.3"}
metric: success
parts:
  - kind: sensitivity
    label: slip 0.2, recoverable vs terminal
    condition: slip2
    parameter: collision
    settings: [recoverable, terminal]
    min_difference: 0.7
    direction: greater
  - kind: sensitivity
    label: slip 0.3, recoverable vs terminal
    condition: slip3
    parameter: collision
    settings: [recoverable, terminal]
    min_difference: 0.7
    direction: greater
notes: >-
  The [Re] paper measures 100 % vs 25 % (slip 0.2) and 100 % vs 0 % (slip 0.3): differences
  of 75 and 100 points. "Across the entire range" is read as at least 70 points.
expected:
  verdict: not reproduced
  reason: >-
    Under the specified observation (the learner sees the policy-iteration state: cell and
    previous heading) zero-initialised Q-learning has not converged at the 1000-episode
    budget: with recoverable collisions success is only 40 % (slip 0.2) and 31 % (slip
    0.3), against under 1 % when a collision ends the episode (gaps of 39 and 31 points). The direction of the effect
    reproduces, its size (at least 70 points) does not; under the cell-only observation
    the gap is 93 and 95 points (docs/learning.md).
tags: [replication, q-learning, unstated-spec, sensitivity, table-5]
