# bad claim: a comparison whose baseline names no condition
id: bad-comparison-unknown-baseline
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: comparison
conditions:
  method: {solver: toy_const, maps: [1], params: {actions: 8}}
  baseline: {solver: toy_const, maps: [1], params: {actions: 4}}
method: method
baseline: basline
metric: score
expect: {range: [19.5, 20.5], reason: The published range.}
