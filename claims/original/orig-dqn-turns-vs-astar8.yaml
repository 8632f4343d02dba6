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
  verdict: reproduced
  reason: >-
    Measured with the float32 DQN (issue 19, DQNConfig.dtype): at 5 seeds per map a mean
    reduction of 43 % with 95 % CI [40, 45], inside the band [40, 60] with its lower edge
    on the band's; at 8 seeds (`--seeds 8`) 43.75 %, CI [41.875, 45]. The float64
    implementation before it drew a different sample of runs from the same seeds and gave
    42.75 %, CI [39.5, 45] at 5 seeds (inconclusive): at 5 seeds the verdict is on the edge.
figures:
  - kind: routes
    options:
      conditions: [dqn, astar8]
      title: "The DQN's greedy route against A*(8)'s"
tags: [original, dqn, turns, slow]
