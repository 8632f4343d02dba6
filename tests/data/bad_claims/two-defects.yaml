# bad claim: two defects, a misspelt field and a wrong metric name; both must be reported
id: bad-two-defects
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: astar, maps: [1]}
condition: m
metric: distanse
expect: {value: 12.5, tolerence: {absolute: 0.1}, reason: rounding}
