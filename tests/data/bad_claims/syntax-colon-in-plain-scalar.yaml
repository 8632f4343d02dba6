# bad claim: an unquoted 'key: value' inside a value
id: bad-syntax-colon-in-plain-scalar
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The result: 12.5 turns: fewer
kind: value
conditions:
  m: {solver: toy_const, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
