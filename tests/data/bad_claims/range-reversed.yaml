# bad claim: a range [hi, lo]
id: bad-range-reversed
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {range: [36, 3.2], reason: rounding}
