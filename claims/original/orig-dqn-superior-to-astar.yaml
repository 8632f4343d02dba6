id: orig-dqn-superior-to-astar
title: The deep Q-network shows superior path quality to classic A* (matched, 8 actions)
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: Abstract
statement: RL algorithms show superior performance compared to classic A*.
notes: >-
  Made precise as for orig-rl-superior-to-astar: against A*(8), no longer on any map (to
  1 %, a learner's tolerance) and fewer turns on average.
kind: all
seeds: 5
conditions:
  dqn: {solver: dqn, maps: [1, 2, 3, 4], label: "DQN"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
parts:
  - kind: comparison
    label: no longer on any map
    method: dqn
    baseline: astar8
    metric: distance
    difference: relative_reduction
    per: map
    require: every
    expect:
      range: [-1, 100]
      reason: Not more than 1 % longer on any map.
  - kind: comparison
    label: fewer turns on average
    method: dqn
    baseline: astar8
    metric: turns
    difference: relative_reduction
    per: map
    aggregate: mean
    expect:
      range: [1, 100]
      reason: A mean reduction of at least one per cent; "superior" needs some gain.
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics). With each run's own seed stream every
    float32 DQN route is exactly as long as A*(8)'s and makes 45 % fewer turns, in every
    seed on every map. A stochastic solver whose runs all agree has no estimable spread,
    so neither part can be decided: inconclusive, flagged zero_variance. (With raw seeds
    0-4: distance reduction 0 everywhere and turns 43 %, bootstrap CI [40, 45].)
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [original, dqn, headline, slow]
