id: re-t7-heuristic-100-det
title: "Heuristic initialisation significantly improves success at 100 episodes, deterministic execution"
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 7 and Figure 4
statement: >-
  Table 7, slip 0.0, 100 episodes: zero init. 0.033 ± 0.181, heuristic init. 0.683 ± 0.469, difference
  +0.650, p < 0.001 *** (15 seeds x 4 maps per cell, two-sided permutation test, 20 000 permutations).
kind: significance
seeds: 15
conditions:
  heuristic: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 100, slip: 0.0, init: heuristic}, label: "Heuristic init."}
  zero: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 100, slip: 0.0, init: zero}, label: "Zero init."}
a: heuristic
b: zero
metric: success
alternative: two-sided
permutations: 20000
alpha: 0.05
expect: significant
direction: greater
figures:
  - kind: curve
    options:
      title: "Figure 4. Success rate by initialisation against episodes (error bars: SEM)"
      scope: all
      claims: "re-t7-*"
      solver: q_learning
      x: episodes
      y: success
      group: [init, slip]
tags: [replication, q-learning, heuristic-init, table-7]
