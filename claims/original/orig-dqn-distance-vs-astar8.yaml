id: orig-dqn-distance-vs-astar8
title: The deep Q-network's routes are 3.2 %–36 % shorter than A*(8)'s
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper Abstract and §2 (the distance claim, for the DQN)"
statement: >-
  The authors report that their reward function reduces [...] the total distance by
  between 3.2 % and 36 % relative to A*.
kind: comparison
seeds: 5
conditions:
  dqn: {solver: dqn, maps: [1, 2, 3, 4], label: "DQN"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: dqn
baseline: astar8
metric: distance
difference: relative_reduction
per: map
aggregate: mean
expect:
  range: [3.2, 36]
  reason: The published range, read as the span of the mean reduction; no widening.
expected:
  verdict: not reproduced
  reason: >-
    A*(8) returns a shortest eight-action path, so no eight-action method can be shorter
    on the same grid (the [Re] paper's §6 argument); the DQN measured here is at best
    equal: 19 of its 20 routes are exactly as long as A*(8)'s and one (map 2, seed 1) is
    longer, a mean reduction of -0.19 % whose interval [-0.73, 0.35] lies below the band.
    Moved twice. By issue 14 (statistics), from not reproduced to inconclusive: on the
    machine that expectation was written on every route equalled A*(8)'s, and runs that
    all agree give no interval. Back to not reproduced on 22 Dec 2026, when the DQN's
    matrix products left BLAS, whose CPU-specific kernels had made each run depend on
    the machine (on a CPU without AVX-512 the same seeds gave -0.73 %): the runs are now
    the same on every machine, and they are these (docs/dqn.md).
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [original, dqn, distance, baseline, slow]
