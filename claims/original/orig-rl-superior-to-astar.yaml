# "Superior performance" made precise: against the action-matched A*(8), the learned
# method's path is no longer on any map and has fewer turns on average. Computational
# effort is judged separately (re-t6-ql-under-slip, re-s75-unknown-map).
id: orig-rl-superior-to-astar
title: RL shows superior path quality to classic A* (matched, 8 actions)
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: Abstract
statement: RL algorithms show superior performance compared to classic A*.
kind: all
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
parts:
  - kind: comparison
    label: no longer on any map
    method: pi
    baseline: astar8
    metric: distance
    difference: relative_reduction
    per: map
    require: every
    expect:
      range: [-0.05, 100]
      reason: Not longer, to Table 1's rounding (a reduction of at least -0.05 %).
  - kind: comparison
    label: fewer turns on average
    method: pi
    baseline: astar8
    metric: turns
    difference: relative_reduction
    per: map
    aggregate: mean
    expect:
      range: [1, 100]
      reason: A mean reduction of at least one per cent; "superior" needs some gain.
tags: [original, headline, table-2]
