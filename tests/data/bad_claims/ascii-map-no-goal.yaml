# bad claim: an inline map without a goal
id: bad-ascii-map-no-goal
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{ascii: "S..\n.#.\n..."}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
