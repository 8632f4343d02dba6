# bad claim: a significance test of one seed on one map (one run a side)
id: bad-significance-one-seed
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: significance
conditions:
  a: {solver: toy_normal, maps: [1], seeds: 1}
  b: {solver: toy_normal, maps: [1], params: {mean: 1.0}}
a: a
b: b
metric: score
expect: significant
