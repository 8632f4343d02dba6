# bad claim: a negative slip probability
id: bad-slip-negative
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {slip: -0.1}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
