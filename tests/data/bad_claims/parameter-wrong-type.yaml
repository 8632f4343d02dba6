# bad claim: a parameter of the wrong type
id: bad-parameter-wrong-type
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1], params: {actions: eight}}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
