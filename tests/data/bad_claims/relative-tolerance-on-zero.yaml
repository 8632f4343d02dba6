# bad claim: a relative tolerance around a published 0 (an empty band)
id: bad-relative-tolerance-on-zero
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: 0, tolerance: {relative: 0.05}, reason: rounding}
