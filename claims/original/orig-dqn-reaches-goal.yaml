id: orig-dqn-reaches-goal
title: The deep Q-network learns a route to the goal on every map
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper §4 (the second method) and the original's results table"
statement: >-
  The second is a deep Q-network with 1000 episodes, learning rate 10^-3, ε decaying from
  1.0 to 0.01 at 0.995 per episode, a target-network update every 10 steps and a replay
  memory of 10 000 transitions, using two fully connected hidden layers of 64 units.
kind: value
seeds: 5
conditions:
  dqn: {solver: dqn, maps: [1, 2, 3, 4], label: "DQN"}
condition: dqn
metric: reached
aggregate: mean
expect:
  range: [0.9, 1.0]
  reason: >-
    The original reports a route (distance and turns) for its DQN on every map, so its
    greedy policy reaches the goal; at least 90 % of (map, seed) runs must.
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics): all 20 runs (5 seeds x 4 maps) reach
    the goal, but a stochastic solver's sample is never exact; the Wilson interval of
    20/20 is [0.839, 1], which straddles the band's lower edge 0.9. The report gives the
    seeds per map at which the band decision has 80 % power (about 36).
tags: [original, dqn, slow]
