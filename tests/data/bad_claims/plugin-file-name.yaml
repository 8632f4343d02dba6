# bad claim: a plugin solver given as a file name (evil.py:run)
id: bad-plugin-file-name
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: evil.py:run, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
