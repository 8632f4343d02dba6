# bad claim: a sensitivity setting of the wrong type
id: bad-sensitivity-setting-wrong-type
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: toy_bernoulli, maps: [1]}
condition: m
metric: success
parameter: p
settings: [0.95, high]
min_difference: 0.5
