# bad claim: a verbatim tag on a mapping
id: bad-tag-verbatim
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
notes: !<tag:example.com,2024:thing> {a: 1}
