# bad claim: a band in percent on a success rate (values in [0, 1])
id: bad-range-outside-rate
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1]}
condition: m
metric: success
expect: {range: [50, 100], reason: r}
