id: toy-all
title: Both endpoints of a published range
source: {paper: toy-paper, location: Abstract}
statement: "Reduces the score by 20 % and scores 12.5."
kind: all
conditions:
  method: {solver: toy_const, maps: [1], params: {actions: 8}}
  baseline: {solver: toy_const, maps: [1], params: {actions: 4}}
metric: score
parts:
  - kind: comparison
    label: reduction
    method: method
    baseline: baseline
    expect: {value: 20, tolerance: {absolute: 0.5}, reason: Rounded to integer per cent.}
  - kind: value
    label: baseline value
    condition: baseline
    expect: {value: 12.5, tolerance: {absolute: 0.05}, reason: One decimal.}
expected:
  verdict: reproduced
  reason: Both parts hold by construction.
tags: [toy]
