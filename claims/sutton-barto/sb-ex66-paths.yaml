# Example 6.6's learned routes (docs/cliffwalking.md). The book's graph of this example is
# unnumbered (p. 132; the book's Figure 6.4 is the backup diagrams of p. 134). Instance:
# `maps: [cliff]`, Gymnasium's CliffWalking-v1 grid. 50 seeds each (the `runs` choice).
- id: sb-ex66-qlearning-optimal-path
  title: Q-learning's greedy policy walks the 13-step optimal route along the cliff's edge
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132"}
  statement: >-
    After an initial transient, Q-learning learns values for the optimal policy, that which
    travels right along the edge of the cliff.
  kind: all
  seeds: 50
  conditions:
    # Sarsa first: the paths figure draws the conditions in this order, in the colours
    # of the learning-curves figure (sb-ex66-online-sarsa-better).
    sarsa: {solver: cliff_sarsa, maps: [cliff], label: "Sarsa"}
    ql: {solver: cliff_q_learning, maps: [cliff], label: "Q-learning"}
  metric: greedy_return
  parts:
    - kind: value
      label: "greedy return -13 in every run"
      condition: ql
      aggregate: min
      expect: {range: [-13, -13], reason: "The optimal route: 13 moves of -1 (the least return over the runs)."}
    - kind: value
      label: "greedy route of 13 steps in every run"
      condition: ql
      metric: greedy_steps
      aggregate: max
      expect: {range: [13, 13], reason: "Up, eleven steps right along the edge, down (the longest route over the runs)."}
    - kind: value
      label: "along the edge: all ten cells above the cliff in every run"
      condition: ql
      metric: edge_cells
      aggregate: min
      expect: {range: [10, 10], reason: "The edge is the ten cells directly above the cliff."}
  figures:
    - kind: cliff_paths
      options: {title: "Example 6.6: greedy paths after 500 episodes (most common path over 50 seeds)"}
  expected:
    verdict: inconclusive
    reason: >-
      Moved from reproduced by issue 14 (statistics): Q-learning's greedy route returns
      -13 in 13 steps along the cliff edge in all 50 runs, but the learner is stochastic
      and a sample whose runs all agree has no estimable spread, so no interval can put
      the min or max of every future run inside the band: inconclusive, flagged
      zero_variance (docs/statistics.md).
  tags: [sutton-barto, example-6-6]

- id: sb-ex66-sarsa-longer-path
  title: Sarsa's greedy policy never takes the 13-step edge route
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132"}
  statement: >-
    Sarsa, on the other hand, takes the action selection into account and learns the longer
    but safer path through the upper part of the grid.
  notes: >-
    The "longer" half of the sentence: no run's greedy walk is the 13-step optimal route.
    The "safer" half is sb-ex66-sarsa-safe-route.
  kind: value
  seeds: 50
  conditions:
    sarsa: {solver: cliff_sarsa, maps: [cliff], label: "Sarsa"}
  condition: sarsa
  metric: greedy_steps
  aggregate: min
  expect: {range: [14, 48], reason: "Longer than the 13-step optimal route in every run (48 steps: the greedy walk loops)."}
  expected:
    verdict: inconclusive
    reason: >-
      Moved from reproduced by issue 14 (statistics, 22 Dec 2026): the interval of a min of
      stochastic runs was a bootstrap, which cannot bound an extreme (Bickel & Freedman);
      it is now one-sided, the population's min at most the smallest run. Measured: the
      shortest of the 50 greedy walks is 17 steps, so the runs never refute the claim, and
      no sample can confirm that no seed would give the 13-step route (50 of 50 bound that
      rate below 6 %, not at 0).
  tags: [sutton-barto, example-6-6]

- id: sb-ex66-sarsa-safe-route
  title: Sarsa's greedy policy reaches the goal through the upper part of the grid in every run
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132"}
  statement: >-
    Sarsa, on the other hand, takes the action selection into account and learns the longer
    but safer path through the upper part of the grid.
  kind: value
  seeds: 50
  conditions:
    sarsa: {solver: cliff_sarsa, maps: [cliff], label: "Sarsa"}
  condition: sarsa
  metric: safe_route
  aggregate: mean
  expect: {range: [1, 1], reason: "The sentence is about what Sarsa learns, not about some runs: every run."}
  expected:
    verdict: not reproduced
    reason: >-
      Measured (runs.csv of `audit verify claims/ --select sb-ex66-sarsa-safe-route`):
      35 of 50 greedy walks reach the goal without an edge cell (15 to 19 steps); in 10
      the greedy policy loops, because with the constant step size 0.5 the value of an
      action that bumps into a wall is stale and ranks first; 5 walks touch the edge.
      Sarsa's behaviour is safe (sb-ex66-online-sarsa-better); its greedy read-out after
      500 episodes is not, in every run.
  tags: [sutton-barto, example-6-6]
