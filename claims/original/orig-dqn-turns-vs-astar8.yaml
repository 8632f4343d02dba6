id: orig-dqn-turns-vs-astar8
title: The deep Q-network's routes have fewer turns than A*(8)'s
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper §2 and Abstract (the turn claim, for the DQN)"
statement: >-
  The authors report that their reward function reduces the number of turns by 50 %
  [...] relative to A*.
kind: comparison
seeds: 5
conditions:
  dqn: {solver: dqn, maps: [1, 2, 3, 4], label: "DQN"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: dqn
baseline: astar8
metric: turns
difference: relative_reduction
per: map
aggregate: mean
expect:
  value: 50
  tolerance: {absolute: 10}
  reason: >-
    The headline 50 %, with the ±10 points that reconstructed maps allow
    (as for orig-turns-50pct).
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics), and inconclusive for another reason
    since 22 Dec 2026, when the DQN's matrix products left BLAS so that a run is the same
    on every machine (docs/dqn.md). Before, on the machine this was written on, the DQN
    made the same number of turns in every seed on every map: no spread, no interval.
    Now the turns vary (map 1: 4 in four seeds, 5 in one; map 2: 2 in four, 4 in one) and
    the mean reduction is 42 %, 95 % CI [36.5, 47.5] (delta-method t), which straddles
    the band's lower edge 40. With raw seeds 0-4 it was 43 %, bootstrap CI [40, 45].
figures:
  - kind: routes
    options:
      conditions: [dqn, astar8]
      title: "The DQN's greedy route against A*(8)'s"
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [original, dqn, turns, slow]
