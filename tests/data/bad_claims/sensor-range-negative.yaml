# bad claim: a negative sensor range
id: bad-sensor-range-negative
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: optimistic_replanning, maps: [1], params: {sensor_range: -1}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
