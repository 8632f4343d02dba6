# bad claim: a significance part inheriting its claim's median (the test compares means)
id: bad-significance-part-median
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: all
seeds: 5
metric: score
aggregate: median
conditions:
  a: {solver: toy_normal, maps: [1]}
  b: {solver: toy_normal, maps: [1], params: {mean: 1.0}}
parts:
  - {kind: significance, a: a, b: b, expect: significant}
