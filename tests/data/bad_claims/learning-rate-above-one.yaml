# bad claim: a learning rate above 1
id: bad-learning-rate-above-one
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {alpha: 2.0}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
