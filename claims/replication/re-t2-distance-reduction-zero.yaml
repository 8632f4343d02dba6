id: re-t2-distance-reduction-zero
title: 0 % distance reduction against the action-matched A*(8)
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 2 and §6.1
statement: >-
  The distance-reduction result is not recovered under a matched comparison. The
  reduction is 0 % on every map, because both methods return an optimal path.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: pi
baseline: astar8
metric: distance
difference: relative_reduction
per: map
require: every
unit: "%"
expect:
  value: 0
  tolerance: {absolute: 0.05}
  reason: Table 2 prints one decimal (0.0 %).
tags: [replication, distance, table-2]
