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
  verdict: reproduced
  reason: >-
    Measured with the float32 DQN (issue 19, DQNConfig.dtype): every one of the 20 runs at
    5 seeds (and of 32 at 8) has A*(8)'s distance, so the per-map distance reduction is 0,
    CI [0, 0], and fewer turns holds (43 %, CI [40, 45]; at 8 seeds CI [41.875, 45]). The
    float64 implementation before it drew a different sample of runs from the same seeds,
    three of them up to 1.9 % longer, and was inconclusive (distance CI [-1.9, 0] across
    the -1 % edge): at 5 seeds this verdict rests on whether a run keeps a detour.
tags: [original, dqn, headline, slow]
