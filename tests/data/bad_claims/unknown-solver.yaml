# bad claim: a misspelt solver
id: bad-unknown-solver
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_cnst, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
