id: re-t6-replan-robust
title: A* replanning after every step succeeds at every slip from 0 to 0.4
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 6 and §7.4
statement: >-
  A planner that replans after each step is unaffected by execution noise across the range
  tested, at a cost of a few hundred node expansions.
kind: all
seeds: 15
metric: success
conditions:
  s0: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.0}}
  s1: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.1}}
  s2: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.2}}
  s3: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.3}}
  s4: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.4}}
parts:
  - {kind: value, label: slip 0.0, condition: s0, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - {kind: value, label: slip 0.1, condition: s1, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - {kind: value, label: slip 0.2, condition: s2, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - {kind: value, label: slip 0.3, condition: s3, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - {kind: value, label: slip 0.4, condition: s4, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - kind: value
    label: a few hundred nodes per traversal at slip 0.4
    condition: s4
    metric: expanded
    expect:
      range: [100, 999]
      reason: '"A few hundred node expansions" (Table 6: 285–620).'
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics): replanning succeeds in all 60 runs at
    every slip, but 60 of 60 of a stochastic solver is a Wilson interval [0.94, 1], which
    cannot show a success rate of at least 99 % (the band); about 1 500 seeds per map
    would give the band decision 80 % power. The node-expansion part is reproduced.
tags: [replication, execution-noise, replanning, table-6]
