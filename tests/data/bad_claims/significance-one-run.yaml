# bad claim: a significance test against a deterministic solver on one map (one run)
id: bad-significance-one-run
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: significance
seeds: 5
conditions:
  a: {solver: toy_normal, maps: [1]}
  b: {solver: toy_const, maps: [1]}
a: a
b: b
metric: score
expect: significant
