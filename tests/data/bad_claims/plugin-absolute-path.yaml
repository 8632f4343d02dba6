# bad claim: a plugin solver given as an absolute path
id: bad-plugin-absolute-path
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: /tmp/x:y, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
