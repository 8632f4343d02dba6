# bad claim: a comparison per map whose method and baseline run no map in common
id: bad-comparison-maps-disjoint
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: comparison
conditions:
  pi: {solver: policy_iteration, maps: [1, 2]}
  a4: {solver: astar, maps: [3, 4], params: {actions: 4}}
method: pi
baseline: a4
metric: distance
per: map
expect: {range: [3.2, 36], reason: r}
