# Table 3 is computed by the [Re] paper from the original study's own results table; this
# claim needs no runs: it checks that the printed means follow from the printed rows.
id: re-t3-published-means
title: Table 3's means follow from its per-map rows
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: Table 3 and §7.1
statement: >-
  Improvement recomputed from the original study's published results table [...]
  Mean 26.1 % (distance vs A*(4)), 1.8 % (distance vs A*(8)), 15.0 % (turns vs A*(4)),
  26.0 % (turns vs A*(8)).
kind: all
parts:
  - kind: consistency
    label: distance vs A*(4)
    items: {map 1: 36.9, map 2: 26.1, map 3: 18.7, map 4: 22.8}
    aggregate: mean
    published: 26.1
    decimals: 1
  - kind: consistency
    label: distance vs A*(8)
    items: {map 1: 0.0, map 2: 4.2, map 3: 3.2, map 4: 0.0}
    aggregate: mean
    published: 1.8
    decimals: 1
  - kind: consistency
    label: turns vs A*(4)
    items: {map 1: 70.0, map 2: 20.0, map 3: 20.0, map 4: -50.0}
    aggregate: mean
    published: 15.0
    decimals: 1
  - kind: consistency
    label: turns vs A*(8)
    items: {map 1: 25.0, map 2: 42.9, map 3: 11.1, map 4: 25.0}
    aggregate: mean
    published: 26.0
    decimals: 1
figures:
  - kind: bars
    options:
      title: "Figure 2. The published distance improvement against each A* baseline"
      group: part
      groups: [distance vs A*(4), distance vs A*(8)]
      ylabel: distance reduction (%)
tags: [replication, consistency, baseline, table-3, figure-2]
