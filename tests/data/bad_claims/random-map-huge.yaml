# bad claim: a 10**6 x 10**6 random map
id: bad-random-map-huge
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{random: {size: 1000000, density: 0.2, seed: 0}}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
