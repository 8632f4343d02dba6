# bad claim: an infinite discount
id: bad-gamma-inf
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: value_iteration, maps: [1], params: {gamma: .inf}}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
