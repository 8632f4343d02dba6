# bad claim: an infinite start offset
id: bad-offset-inf
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: tracking, maps: [1], params: {start_dy: -.inf}}
condition: m
metric: time_to_goal
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
