# bad claim: a sensitivity block with three settings (it compares exactly two)
id: bad-sensitivity-three-settings
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: sensitivity
seeds: 5
conditions:
  m: {solver: astar_under_slip, maps: [1]}
condition: m
metric: success
parameter: slip
settings: [0.1, 0.2, 0.3]
min_difference: 0.5
