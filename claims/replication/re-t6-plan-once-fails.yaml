id: re-t6-plan-once-fails
title: A* planned once and executed open-loop fails under any slip of 0.1 or more
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 6 and §7.4
statement: "A* plan-once: 100 % at slip 0.0, 0 % at slip 0.1, 0.2, 0.3 and 0.4."
kind: all
seeds: 15
metric: success
conditions:
  s0: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: plan_once, slip: 0.0}}
  s1: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: plan_once, slip: 0.1}}
  s2: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: plan_once, slip: 0.2}}
  s3: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: plan_once, slip: 0.3}}
  s4: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: plan_once, slip: 0.4}}
parts:
  - {kind: value, label: slip 0.0 succeeds, condition: s0, expect: {range: [0.99, 1.0], reason: "100 % (Table 6)."}}
  - {kind: value, label: slip 0.1 fails, condition: s1, expect: {range: [0.0, 0.05], reason: "0 % (Table 6), to one trial in twenty."}}
  - {kind: value, label: slip 0.2 fails, condition: s2, expect: {range: [0.0, 0.05], reason: "0 % (Table 6), to one trial in twenty."}}
  - {kind: value, label: slip 0.3 fails, condition: s3, expect: {range: [0.0, 0.05], reason: "0 % (Table 6), to one trial in twenty."}}
  - {kind: value, label: slip 0.4 fails, condition: s4, expect: {range: [0.0, 0.05], reason: "0 % (Table 6), to one trial in twenty."}}
expected:
  verdict: not reproduced
  reason: >-
    Measured: open-loop A* succeeds in 26 % of trials at slip 0.1 and
    6.5 % at slip 0.2. An
    open-loop executor fails only when a slip fires, so it succeeds with probability about
    (1 - slip)^n for a route of n moves: 0.9^14 = 23 % at slip 0.1. The published 0 % at
    slip 0.1 is not attainable with the slip model the [Re] paper describes (§7.4).
tags: [replication, execution-noise, table-6]
