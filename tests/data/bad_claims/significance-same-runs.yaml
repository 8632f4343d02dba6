# bad claim: b runs what a runs under another name (a test of a sample against itself)
id: bad-significance-same-runs
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: significance
seeds: 5
conditions:
  a: {solver: toy_normal, maps: [1, 2]}
  b: {solver: toy_normal, maps: [2, 1], params: {mean: 0.0}}
a: a
b: b
metric: score
expect: significant
