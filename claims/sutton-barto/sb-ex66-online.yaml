# Example 6.6's online performance (the sum of rewards per episode while learning), over
# the last 100 of 500 episodes (the `window` choice), 50 seeds each.
- id: sb-ex66-online-sarsa-better
  title: Sarsa's online performance is better than Q-learning's
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132, and its graph"}
  statement: >-
    Although Q-learning actually learns the values of the optimal policy, its online
    performance is worse than that of Sarsa, which learns the roundabout policy.
  kind: significance
  seeds: 50
  conditions:
    sarsa: {solver: cliff_sarsa, maps: [cliff], label: "Sarsa"}
    ql: {solver: cliff_q_learning, maps: [cliff], label: "Q-learning"}
  a: sarsa
  b: ql
  metric: late_return
  alternative: greater
  permutations: 20000
  alpha: 0.05
  expect: significant
  direction: greater
  figures:
    - kind: cliff_curves
      options: {title: "Example 6.6: sum of rewards during episode (alpha 0.5, epsilon 0.1; median of 50 seeds, 25-75 % band, moving average of 10 episodes)"}
  tags: [sutton-barto, example-6-6]

- id: sb-ex66-online-qlearning-value
  title: "At the right of the graph Q-learning's sum of rewards is about -50"
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132, its graph (value read off the plot)"}
  statement: >-
    The graph to the right shows the performance of the Sarsa and Q-learning methods with
    epsilon-greedy action selection, epsilon = 0.1. (Read off the graph at 500 episodes:
    Q-learning about -50.)
  kind: value
  seeds: 50
  conditions:
    ql: {solver: cliff_q_learning, maps: [cliff], label: "Q-learning"}
  condition: ql
  metric: late_return
  expect: {value: -50, tolerance: {absolute: 5}, reason: "Read off a plot whose y axis is ticked every 25: good to about a fifth of a tick."}
  tags: [sutton-barto, example-6-6]

- id: sb-ex66-online-sarsa-value
  title: "At the right of the graph Sarsa's sum of rewards is about -25"
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132, its graph (value read off the plot)"}
  statement: >-
    The graph to the right shows the performance of the Sarsa and Q-learning methods with
    epsilon-greedy action selection, epsilon = 0.1. (Read off the graph at 500 episodes:
    Sarsa about -25.)
  kind: value
  seeds: 50
  conditions:
    sarsa: {solver: cliff_sarsa, maps: [cliff], label: "Sarsa"}
  condition: sarsa
  metric: late_return
  expect: {value: -25, tolerance: {absolute: 5}, reason: "Read off a plot whose y axis is ticked every 25: good to about a fifth of a tick."}
  expected:
    verdict: reproduced
    reason: >-
      Moved from inconclusive by issue 14 (statistics): with each run's own seed stream,
      50 seeds give -28.0 with the studentised-bootstrap interval of a mean (which follows
      skewed returns; the BCa interval before undercovered at small n) [-29.7, -26.6],
      inside the band [-30, -20] (the Student-t interval was [-29.5, -26.5]). Before:
      -28.5, bootstrap CI [-31.1, -26.7] across the edge at -30. The number of runs is the
      `runs` choice, fixed for every sb- claim, not raised for this one.
  tags: [sutton-barto, example-6-6]

- id: sb-ex66-decay-optimal
  title: With epsilon gradually reduced, both methods' greedy policies are optimal
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "Example 6.6, p. 132"}
  statement: >-
    Of course, if epsilon were gradually reduced, then both methods would asymptotically
    converge to the optimal policy.
  notes: >-
    Epsilon decays linearly from 0.1 to 0 over 5 000 episodes (the decay_schedule and
    decay.episodes choices); the optimal policy's greedy walk returns -13.
  kind: all
  seeds: 50
  conditions:
    sarsa: {solver: cliff_sarsa, maps: [cliff], params: {epsilon_decay: true, episodes: 5000}, label: "Sarsa, epsilon to 0"}
    ql: {solver: cliff_q_learning, maps: [cliff], params: {epsilon_decay: true, episodes: 5000}, label: "Q-learning, epsilon to 0"}
  metric: greedy_return
  aggregate: min
  parts:
    - kind: value
      label: "Sarsa's greedy return -13 in every run"
      condition: sarsa
      expect: {range: [-13, -13], reason: "The optimal route's return."}
    - kind: value
      label: "Q-learning's greedy return -13 in every run"
      condition: ql
      expect: {range: [-13, -13], reason: "The optimal route's return."}
  expected:
    verdict: not reproduced
    reason: >-
      Measured: Q-learning's greedy return is -13 in all 50 runs, Sarsa's in none (-17 in
      46, -19 in 2, -15 in 2); likewise at 500 and 2 000 episodes. As epsilon falls the
      edge route is no longer explored, so Sarsa keeps the low values it learned for it
      while exploring (seed 0: stepping right from the cell above the start is valued -30
      to -70, against -12 on the optimal route): convergence to the optimal policy needs
      exploration that never stops (GLIE) and decreasing step sizes, which a constant
      alpha of 0.5 and a schedule reaching 0 lack. GLIE's epsilon / k is the
      decay_schedule choice's alternative (3 of 50 runs optimal at 5 000 episodes).
  tags: [sutton-barto, example-6-6]
