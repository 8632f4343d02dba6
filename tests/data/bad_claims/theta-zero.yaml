# bad claim: a zero convergence threshold (never converges)
id: bad-theta-zero
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: policy_iteration, maps: [1], params: {theta: 0.0}}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
