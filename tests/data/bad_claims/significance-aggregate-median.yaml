# bad claim: a significance test of medians (the test compares means; the median was ignored)
id: bad-significance-median
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: significance
seeds: 5
conditions:
  a: {solver: toy_normal, maps: [1]}
  b: {solver: toy_normal, maps: [1], params: {mean: 1.0}}
a: a
b: b
metric: score
expect: significant
aggregate: median
