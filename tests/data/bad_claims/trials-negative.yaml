# bad claim: a negative number of trials
id: bad-trials-negative
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar_under_slip, maps: [1], params: {trials: -5}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
