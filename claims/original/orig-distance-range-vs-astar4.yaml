id: orig-distance-range-vs-astar4
title: Distance reduced by 3.2 %–36 % relative to A* with four actions
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper Abstract, §2 and §7.1"
statement: >-
  The authors report that their reward function reduces [...] the total distance by
  between 3.2 % and 36 % relative to A*.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar4: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 4}, label: "A* (4 actions)"}
method: pi
baseline: astar4
metric: distance
difference: relative_reduction
per: map
require: every
expect:
  range: [3.2, 36]
  reason: The published range, required of every map; no widening.
tags: [original, headline, distance, baseline, table-3]
