# bad claim: a condition that gives both maps and instances
id: bad-maps-and-instances
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
seeds: 5
conditions:
  m: {solver: toy_normal, maps: [1], instances: [2]}
condition: m
metric: score
expect: {value: 0.0, tolerance: {absolute: 1.0}, reason: r}
