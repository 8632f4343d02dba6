# bad claim: a comparison of a condition against itself
id: bad-comparison-baseline-equals-method
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: comparison
conditions:
  m: {solver: toy_const, maps: [1, 2]}
  b: {solver: toy_const, maps: [1, 2], params: {actions: 8}}
method: m
baseline: [b, m]
metric: score
expect: {range: [10, 30], reason: r}
