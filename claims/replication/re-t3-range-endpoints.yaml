id: re-t3-range-endpoints
title: The published 3.2 %–36 % range spans two different baselines
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §7.1 and Table 3
statement: >-
  The upper figure of 36 % corresponds to Map 1 measured against A* with four actions
  (36.9 %); the lower figure of 3.2 % corresponds to Map 3 measured against A* with eight
  actions (3.19 %).
kind: all
parts:
  - kind: consistency
    label: upper endpoint is map 1 vs A*(4)
    items: {map 1 vs A*(4): 36.9, map 2 vs A*(4): 26.1, map 3 vs A*(4): 18.7, map 4 vs A*(4): 22.8}
    check: item
    item: map 1 vs A*(4)
    published: 36
    decimals: 1
    published_decimals: 0
    tolerance: {absolute: 1.0}
    reason: The abstract quotes 36.9 % truncated to 36 %.
  - kind: consistency
    label: the A*(4) column's maximum is the upper endpoint
    items: {map 1: 36.9, map 2: 26.1, map 3: 18.7, map 4: 22.8}
    aggregate: max
    published: 36
    decimals: 1
    published_decimals: 0
    tolerance: {absolute: 1.0}
    reason: The abstract quotes 36.9 % truncated to 36 %.
  - kind: consistency
    label: lower endpoint is map 3 vs A*(8)
    items: {map 1 vs A*(8): 0.0, map 2 vs A*(8): 4.2, map 3 vs A*(8): 3.19, map 4 vs A*(8): 0.0}
    check: item
    item: map 3 vs A*(8)
    published: 3.2
    decimals: 2
    published_decimals: 1
  - kind: consistency
    label: the A*(4) column cannot give the lower endpoint (its minimum is 18.7 %)
    items: {map 1: 36.9, map 2: 26.1, map 3: 18.7, map 4: 22.8}
    aggregate: min
    published: 18.7
    decimals: 1
tags: [replication, consistency, baseline, table-3]
