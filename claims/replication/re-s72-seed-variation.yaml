id: re-s72-seed-variation
title: A 1.75-turn advantage is within Q-learning's run-to-run seed variation
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §7.2
statement: >-
  The run-to-run standard deviation of the stochastic learner is ± 1.93 turns and
  ± 1.65 m. The mean turn advantage claimed in the original study relative to its matched
  baseline is 1.75 turns. [...] for any stochastic result reported from a single run, an
  effect of this size cannot be separated from seed variation.
kind: value
seeds: 15
conditions:
  ql: {solver: q_learning, maps: [1, 2, 3, 4], label: "Q-learning"}
condition: ql
metric: turns
aggregate: std
# A run whose greedy policy never reaches the goal has no turn count; such runs are left
# out (and counted in the evidence) rather than making the spread undefined.
missing: drop
expect:
  range: [1.75, 1000]
  reason: >-
    The claim holds when the seed-to-seed standard deviation of turns (pooled over the
    four maps' runs) is at least the 1.75-turn effect.
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics): `missing: drop` leaves out the runs
    whose greedy policy never reaches the goal, 56 of the 60 here (54 with the seeds
    before issue 14), far more than the 25 % a claim may drop, so the spread rests on 4
    runs and the claim is inconclusive. The spread is now the pooled within-map sd (the
    old figure mixed differences between maps into seed variation); on the runs left it
    is 2.06 turns, with the chi-square 95 % CI [1.07, 12.96], which straddles the band's
    edge 1.75 as well.
tags: [replication, q-learning, seeds, section-7-2]
