# bad claim: 10**9 Q-learning episodes
id: bad-episodes-huge
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: q_learning, maps: [1], params: {episodes: 1000000000}}
condition: m
metric: success
expect: {range: [0.5, 1], reason: a rate}
