# bad claim: a least difference in percent between two success rates
id: bad-sensitivity-beyond-rate
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1], params: {strategy: plan_once}}
condition: m
metric: success
parameter: slip
settings: [0.0, 0.3]
min_difference: 30
