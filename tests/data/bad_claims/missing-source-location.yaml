# bad claim: a source without its location
id: bad-missing-source-location
title: A toy claim
source: {paper: toy-paper}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
