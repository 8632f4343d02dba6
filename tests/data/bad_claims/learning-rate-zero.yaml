# bad claim: a zero learning rate (learns nothing)
id: bad-learning-rate-zero
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {alpha: 0.0}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
