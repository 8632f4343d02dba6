# bad claim: Q-learning's exploration floor above its start
id: bad-epsilon-min-above-start
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
seeds: 3
conditions:
  ql:
    solver: q_learning
    maps: [1]
    params: {episodes: 50, epsilon_start: 0.2,
             epsilon_min: 0.5}
condition: ql
metric: success
expect: {range: [0.5, 1.0], reason: r}
