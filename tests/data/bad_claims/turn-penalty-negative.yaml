# bad claim: a negative turn penalty (a reward for turning)
id: bad-turn-penalty-negative
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: policy_iteration, maps: [1], params: {turn_penalty: -1.0}}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
