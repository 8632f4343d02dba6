id: re-t1-astar4-longer
title: A*(4) paths are longer than A*(8) paths on every map
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §3.1 and Table 1
statement: >-
  An agent restricted to four actions cannot move diagonally and must traverse two sides
  of every triangle, so its optimal path is necessarily longer than that of an
  eight-action agent on the same grid.
kind: comparison
conditions:
  astar4: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 4}, label: "A* (4 actions)"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: astar4
baseline: astar8
metric: distance
difference: absolute
per: map
require: every
unit: m
expect:
  range: [0.01, 1000]
  reason: Strictly longer, beyond Table 1's two-decimal rounding.
tags: [replication, distance, baseline, table-1]
