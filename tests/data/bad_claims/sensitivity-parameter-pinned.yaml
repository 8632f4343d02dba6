# bad claim: a sensitivity block sweeping a parameter its condition pins
id: bad-sensitivity-parameter-pinned
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1], params: {slip: 0.3}}
condition: m
metric: success
parameter: slip
settings: [0.0, 0.2]
min_difference: 0.5
