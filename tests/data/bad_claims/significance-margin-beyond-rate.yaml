# bad claim: an equivalence margin wider than any difference of two success rates
id: bad-significance-margin-beyond-rate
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
expect: not significant
margin: 1.5
