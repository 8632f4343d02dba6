# bad claim: a map scaled to 10**6 x 10**6
id: bad-scaled-map-huge
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{scaled: {map: 1, size: 1000000}}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
