# bad claim: an infinite learning rate
id: bad-learning-rate-inf
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {alpha: .inf}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
