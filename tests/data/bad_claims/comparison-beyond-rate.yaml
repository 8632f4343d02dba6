# bad claim: an absolute difference of success rates in percentage points
id: bad-comparison-beyond-rate
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: comparison
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1]}
  b: {solver: astar_under_slip, maps: [1], params: {strategy: plan_once}}
method: m
baseline: b
metric: success
difference: absolute
expect: {value: 40, tolerance: {absolute: 5}, reason: r}
