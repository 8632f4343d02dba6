# bad claim: a misspelt grid-world solver
id: bad-unknown-solver-grid
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: polcy_iteration, maps: [1]}
condition: m
metric: distance
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
