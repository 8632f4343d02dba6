# bad claim: a published value of NaN
id: bad-wrong-type-value-nan
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: .nan, tolerance: {absolute: 0.1}, reason: rounding}
