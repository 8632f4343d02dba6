id: toy-comparison
title: Eight actions reduce the score by 20 % relative to four
source: {paper: toy-paper, location: Table 3}
statement: The method reduces the score by 20 % relative to the baseline.
kind: comparison
conditions:
  method: {solver: toy_const, maps: [1, 2], params: {actions: 8}, label: "8 actions"}
  baseline: {solver: toy_planner, maps: [1, 2], params: {actions: 4}, label: "4 actions"}
method: method
baseline: baseline
metric: score
difference: relative_reduction
per: map
require: every
expect:
  range: [19.5, 20.5]
  reason: The published range.
tags: [toy]
