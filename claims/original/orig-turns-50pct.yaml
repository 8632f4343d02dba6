# The original study's headline turn claim, checked against the action-matched baseline.
id: orig-turns-50pct
title: The reward function halves the number of turns relative to A*
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper §2 and Abstract"
statement: >-
  The authors report that their reward function reduces the number of turns by 50 %
  [...] relative to A*.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: pi
baseline: astar8
metric: turns
difference: relative_reduction
per: map
aggregate: mean
expect:
  value: 50
  tolerance: {absolute: 10}
  reason: >-
    Our maps are reconstructions, so per-map turn counts differ from the original's; the
    [Re] paper calls its 41.5 % on its own reconstructions "recovered", so a band of ±10
    percentage points is the resolution at which the claim can be judged here.
tags: [original, headline, turns, table-2]
