# bad claim: a comparison whose method names no condition
id: bad-comparison-unknown-method
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: comparison
conditions:
  method: {solver: toy_const, maps: [1], params: {actions: 8}}
  baseline: {solver: toy_const, maps: [1], params: {actions: 4}}
method: pi
baseline: baseline
metric: score
expect: {range: [19.5, 20.5], reason: The published range.}
