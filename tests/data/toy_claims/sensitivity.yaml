id: toy-sensitivity
title: The success probability moves the success rate
source: {paper: toy-paper, location: Table 5}
statement: Success moves from 10 % to 90 % between the two settings.
kind: sensitivity
seeds: 20
conditions:
  method: {solver: toy_bernoulli, maps: [1, 2]}
condition: method
metric: success
parameter: p
settings: [0.95, 0.05]
min_difference: 0.5
direction: greater
tags: [toy]
