# bad claim: a 300 x 300 random map (over the 200 limit)
id: bad-random-map-over-limit
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{random: {size: 300, density: 0.2, seed: 0}}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
