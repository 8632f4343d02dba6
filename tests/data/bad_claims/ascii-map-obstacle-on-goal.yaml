# bad claim: an inline map whose moving obstacle patrols the goal
id: bad-ascii-map-obstacle-on-goal
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{ascii: {text: "S..\n...\n..G", dynamic: [[2, 1], [2, 2]]}}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
