id: re-t3-map4-more-turns
title: On map 4 the original method makes more turns than A*(4) (six against four)
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §7.1 and Table 3
statement: >-
  We also note that on Map 4 the learned method uses more turns than A* with four actions
  — six against four — which the summary statement does not disclose.
kind: all
parts:
  - kind: consistency
    label: Table 3's -50.0 % is (4 - 6) / 4
    items: {A*(4) turns minus learned turns: -2}
    aggregate: sum
    published: -2
    decimals: 0
  - kind: consistency
    label: the printed reduction on map 4 is negative (more turns)
    items: {map 1: 70.0, map 2: 20.0, map 3: 20.0, map 4: -50.0}
    check: item
    item: map 4
    published: -50.0
    decimals: 1
tags: [replication, consistency, turns, table-3]
