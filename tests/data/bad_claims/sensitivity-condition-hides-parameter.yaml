# bad claim: a misspelt condition must not hide a misspelt parameter
id: bad-sensitivity-two-misspellings
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: toy_bernoulli, maps: [1]}
condition: mm
metric: success
parameter: pp
settings: [0.95, 0.05]
min_difference: 0.5
