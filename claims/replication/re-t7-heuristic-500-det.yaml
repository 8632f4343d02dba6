id: re-t7-heuristic-500-det
title: "Heuristic initialisation does not significantly change success at 500 episodes, deterministic execution"
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 7 and Figure 4
statement: >-
  Table 7, slip 0.0, 500 episodes: zero init. 1.000 ± 0.000, heuristic init. 1.000 ± 0.000, difference
  0.000, p 1.000 n.s. (15 seeds x 4 maps per cell, two-sided permutation test, 20 000 permutations).
kind: significance
seeds: 15
conditions:
  heuristic: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 500, slip: 0.0, init: heuristic}, label: "Heuristic init."}
  zero: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 500, slip: 0.0, init: zero}, label: "Zero init."}
a: heuristic
b: zero
metric: success
alternative: two-sided
permutations: 20000
alpha: 0.05
expect: not significant
expected:
  verdict: not reproduced
  reason: >-
    Under the specified observation (the learner sees the policy-iteration state: cell and
    previous heading) zero-initialised Q-learning has not converged at the 1000-episode
    budget: at 500 episodes zero initialisation reaches 0.017 success against 0.317 for the
    heuristic (mid-p = 0.00005, permutation test stratified by map, 20 000 permutations), so the gap the [Re] paper finds
    closed by this budget is still open. The heuristic's gain in sample efficiency
    reproduces; the convergence of both by this budget does not (under the cell-only
    observation too: docs/learning.md).
tags: [replication, q-learning, heuristic-init, table-7]
