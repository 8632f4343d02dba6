id: re-t7-heuristic-100-slip
title: "Heuristic initialisation significantly improves success at 100 episodes, slip 0.2"
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 7 and Figure 4
statement: >-
  Table 7, slip 0.2, 100 episodes: zero init. 0.313 ± 0.349, heuristic init. 0.584 ± 0.366, difference
  +0.271, p 0.0002 *** (15 seeds x 4 maps per cell, two-sided permutation test, 20 000 permutations).
kind: significance
seeds: 15
conditions:
  heuristic: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 100, slip: 0.2, init: heuristic}, label: "Heuristic init."}
  zero: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 100, slip: 0.2, init: zero}, label: "Zero init."}
a: heuristic
b: zero
metric: success
alternative: two-sided
permutations: 20000
alpha: 0.05
expect: significant
direction: greater
tags: [replication, q-learning, heuristic-init, table-7]
