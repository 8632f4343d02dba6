# bad claim: a sensitivity claim of a parameter the solver lacks
id: bad-sensitivity-unknown-parameter
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: toy_bernoulli, maps: [1]}
condition: m
metric: success
parameter: q
settings: [0.95, 0.05]
min_difference: 0.5
