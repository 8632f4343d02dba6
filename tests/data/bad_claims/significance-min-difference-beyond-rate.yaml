# bad claim: a least difference no two success rates can have
id: bad-significance-minimum-beyond-rate
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: significance
seeds: 5
conditions:
  a: {solver: astar_under_slip, maps: [1], params: {strategy: plan_once, slip: 0.1}}
  b: {solver: astar_under_slip, maps: [1], params: {strategy: replan, slip: 0.1}}
a: a
b: b
metric: success
expect: significant
min_difference: 2
