id: re-t7-heuristic-250-slip
title: "Heuristic initialisation does not significantly change success at 250 episodes, slip 0.2"
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 7 and Figure 4
statement: >-
  Table 7, slip 0.2, 250 episodes: zero init. 0.707 ± 0.376, heuristic init. 0.820 ± 0.331, difference
  +0.113, p 0.089 n.s. (15 seeds x 4 maps per cell, two-sided permutation test, 20 000 permutations).
kind: significance
seeds: 15
conditions:
  heuristic: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 250, slip: 0.2, init: heuristic}, label: "Heuristic init."}
  zero: {solver: q_learning, maps: [1, 2, 3, 4], params: {episodes: 250, slip: 0.2, init: zero}, label: "Zero init."}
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
    budget: at 250 episodes zero initialisation reaches 0.271 success against 0.732 for the
    heuristic (p = 0.0001, permutation test stratified by map, 20 000 permutations), so the gap the [Re] paper finds
    closed by this budget is still open. The heuristic's gain in sample efficiency
    reproduces; the convergence of both by this budget does not (under the cell-only
    observation too: docs/learning.md).
tags: [replication, q-learning, heuristic-init, table-7]
