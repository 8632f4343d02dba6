id: re-t1-pi-distance-equals-astar8
title: Policy iteration's paths are exactly as long as A*(8)'s on every map
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 1, §6 and Figure 1
statement: >-
  The distances produced by policy iteration are identical to those produced by A* with
  the same eight actions on every map. This is the expected result: on a deterministic
  shortest-path problem, both methods converge to an optimal path.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: pi
baseline: astar8
metric: distance
difference: absolute
per: map
require: every
unit: m
expect:
  value: 0
  tolerance: {absolute: 0.005}
  reason: Table 1 prints distances to two decimals; equal to that precision.
figures:
  - kind: routes
    options:
      conditions: [pi, astar8]
      title: "Figure 1. The four maps with the route of policy iteration and of A*(8)"
tags: [replication, distance, table-1, figure-1]
