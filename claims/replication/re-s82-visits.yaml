id: re-s82-visits
title: Heuristic initialisation needs fewer state visits at 250 and 500 episodes
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §8.2
statement: >-
  Interaction counts are correspondingly lower at matched episode budgets: at 250 episodes
  on the deterministic maps, 12 651 state visits against 16 504, and at 500 episodes,
  16 910 against 20 761.
kind: all
seeds: 15
metric: visits
conditions:
  h250: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 250, init: heuristic}}
  z250: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 250, init: zero}}
  h500: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 500, init: heuristic}}
  z500: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 500, init: zero}}
parts:
  - kind: comparison
    label: fewer visits at 250 episodes
    method: h250
    baseline: z250
    difference: relative_reduction
    per: pooled
    expect: {range: [0.1, 100], reason: "Fewer visits: any reduction beyond 0.1 % (published: 23.3 %)."}
  - kind: comparison
    label: fewer visits at 500 episodes
    method: h500
    baseline: z500
    difference: relative_reduction
    per: pooled
    expect: {range: [0.1, 100], reason: "Fewer visits: any reduction beyond 0.1 % (published: 18.5 %)."}
tags: [replication, q-learning, heuristic-init, section-8-2]
