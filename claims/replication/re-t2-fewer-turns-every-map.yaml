id: re-t2-fewer-turns-every-map
title: Policy iteration makes fewer turns than A*(8) on every map
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 2 and Figure 1
statement: >-
  The two routes are the same length on every map [...] but the direction penalty in the
  reward function produces visibly fewer changes of heading.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: pi
baseline: astar8
metric: turns
difference: absolute
per: map
require: every
expect:
  range: [-1000, -1]
  reason: At least one turn fewer on each map (turn counts are integers).
tags: [replication, turns, table-2]
