# bad claim: a NaN slip probability
id: bad-slip-nan
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: dqn, maps: [1], params: {slip: .nan}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
