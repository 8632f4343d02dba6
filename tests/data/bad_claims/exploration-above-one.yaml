# bad claim: an exploration floor above 1
id: bad-exploration-above-one
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {epsilon_min: 1.5}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
