# bad claim: a map spec of an unknown kind
id: bad-unknown-map-kind
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [{hexagon: 3}]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
