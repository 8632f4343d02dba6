# bad claim: the same map listed twice in one condition
id: bad-map-listed-twice
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1, 2, 1]}
condition: m
metric: success
expect: {range: [0.5, 1], reason: r}
