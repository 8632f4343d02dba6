id: orig-distance-range-vs-astar8
title: Distance reduced by 3.2 %–36 % relative to A* with the same eight actions
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper Abstract and §2"
statement: >-
  The authors report that their reward function reduces [...] the total distance by
  between 3.2 % and 36 % relative to A*.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
method: pi
baseline: astar8
metric: distance
difference: relative_reduction
per: map
aggregate: mean
expect:
  range: [3.2, 36]
  reason: The published range, read as the span of the mean reduction; no widening.
expected:
  verdict: not reproduced
  reason: >-
    The [Re] paper (§6.1, Table 2) measures 0.0 % on every map against the action-matched
    A*(8): on a deterministic grid both methods return an optimal path, so no length is
    left to save. Recomputed from the original's own table the matched mean is 1.8 %
    (Table 3). The range is only met against the four-action baseline
    (orig-distance-range-vs-astar4).
tags: [original, headline, distance, baseline, table-2]
