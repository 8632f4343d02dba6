id: re-t2-turn-reduction
title: A 41.5 % mean turn reduction against the action-matched A*(8)
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 2 and §6.1
statement: >-
  Our reproduction yields a mean reduction of 41.5 % against the matched baseline,
  compared with the 50 % reported.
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
unit: "%"
expect:
  value: 41.5
  tolerance: {absolute: 10}
  reason: >-
    Both studies use reconstructed maps; per-map reductions of Table 2 span 28.6–60 %, so a
    mean within ±10 percentage points is the same finding on other layouts.
tags: [replication, turns, table-2]
