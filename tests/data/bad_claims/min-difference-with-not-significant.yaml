# bad claim: a minimum difference of interest with expect: not significant (its margin is that)
id: bad-min-difference-not-significant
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
expect: not significant
min_difference: 0.1
