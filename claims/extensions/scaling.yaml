# The scaling study (issue 8): the [Re] paper's solvers on grids of 10×10 to 100×100.
#
# Maps: the four reconstructed maps scaled by nearest-cell resampling (docs/maps.md) and
# three random maps at obstacle density 0.2 (map seeds 0, 1, 2), at each size. What each
# solver runs is bounded by the cold-run budget of `audit verify claims/` (docs/scaling.md
# has every size measured, with the commands): A*(8) at every size; policy iteration at
# 10-50 on all seven maps and at 100 on one (1-5 s a run there); Q-learning, whose
# budget grows with the map (50 episodes per cell), at 10 and 20 on all seven maps with
# two seeds and at 50 on one map with one seed (1.5-7 s a run; 100×100 takes ~37 s).
# Each map spec is anchored once (&m50a) and reused (*m50a). At 10×10 the scaled maps are
# the built-in maps 1-4, so those runs are shared with the Table 1 claims. To study your
# own maps, copy this file and replace the specs (docs/scaling.md).
- id: ext-scaling-beyond-10x10
  title: A*, policy iteration and Q-learning still reach the goal beyond 10×10
  source:
    paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
    location: §10 Limitations
  statement: >-
    All experiments use a 10×10 grid. Scalability to larger environments is untested.
  notes: >-
    An extension, not a published result: the study the [Re] paper left untested. Checked
    are what stays true at every size measured (each solver reaches the goal on every map
    and seed) and that policy iteration's sweep count grows more slowly than the grid side.
    The growth of effort and wall time is drawn, with fitted exponents, in the scaling
    figure; wall time is machine-dependent, so it is shown, never checked.
  kind: all
  conditions:
    astar8:
      solver: astar
      params: {actions: 8}
      label: "A*(8)"
      maps: &all_sizes [
        &m10a {scaled: {map: 1, size: 10}}, &m10b {scaled: {map: 2, size: 10}},
        &m10c {scaled: {map: 3, size: 10}}, &m10d {scaled: {map: 4, size: 10}},
        &r10a {random: {size: 10, density: 0.2, seed: 0}},
        &r10b {random: {size: 10, density: 0.2, seed: 1}},
        &r10c {random: {size: 10, density: 0.2, seed: 2}},
        &m20a {scaled: {map: 1, size: 20}}, &m20b {scaled: {map: 2, size: 20}},
        &m20c {scaled: {map: 3, size: 20}}, &m20d {scaled: {map: 4, size: 20}},
        &r20a {random: {size: 20, density: 0.2, seed: 0}},
        &r20b {random: {size: 20, density: 0.2, seed: 1}},
        &r20c {random: {size: 20, density: 0.2, seed: 2}},
        &m50a {scaled: {map: 1, size: 50}}, &m50b {scaled: {map: 2, size: 50}},
        &m50c {scaled: {map: 3, size: 50}}, &m50d {scaled: {map: 4, size: 50}},
        &r50a {random: {size: 50, density: 0.2, seed: 0}},
        &r50b {random: {size: 50, density: 0.2, seed: 1}},
        &r50c {random: {size: 50, density: 0.2, seed: 2}},
        &m100a {scaled: {map: 1, size: 100}}, {scaled: {map: 2, size: 100}},
        {scaled: {map: 3, size: 100}}, {scaled: {map: 4, size: 100}},
        {random: {size: 100, density: 0.2, seed: 0}},
        {random: {size: 100, density: 0.2, seed: 1}},
        {random: {size: 100, density: 0.2, seed: 2}}]
    pi:
      solver: policy_iteration
      label: "policy iteration"
      maps: [*m10a, *m10b, *m10c, *m10d, *r10a, *r10b, *r10c,
             *m20a, *m20b, *m20c, *m20d, *r20a, *r20b, *r20c,
             *m50a, *m50b, *m50c, *m50d, *r50a, *r50b, *r50c,
             *m100a]
    pi10:
      solver: policy_iteration
      label: "policy iteration"
      maps: &size10 [*m10a, *m10b, *m10c, *m10d, *r10a, *r10b, *r10c]
    pi50:
      solver: policy_iteration
      label: "policy iteration"
      maps: [*m50a, *m50b, *m50c, *m50d, *r50a, *r50b, *r50c]
    # Q-learning's budget is 50 episodes per cell: the default 1000 episodes reach the goal
    # in only some runs already at 10×10 and in none at 20×20 (docs/scaling.md).
    ql10:
      solver: q_learning
      params: {episodes: 5000}
      seeds: 2
      label: "Q-learning, 50 episodes per cell"
      maps: *size10
    ql20:
      solver: q_learning
      params: {episodes: 20000}
      seeds: 2
      label: "Q-learning, 50 episodes per cell"
      maps: [*m20a, *m20b, *m20c, *m20d, *r20a, *r20b, *r20c]
    ql50:
      solver: q_learning
      params: {episodes: 125000}
      seeds: 1
      label: "Q-learning, 50 episodes per cell"
      maps: [*r50a]
  metric: success
  aggregate: min
  parts:
    - kind: value
      label: "A*(8) reaches the goal on every map, 10×10 to 100×100"
      condition: astar8
      expect: {range: [1, 1], reason: "Every run reaches the goal (success is 0 or 1)."}
    - kind: value
      label: "policy iteration reaches the goal on every map to 50×50, and at 100×100"
      condition: pi
      expect: {range: [1, 1], reason: "Every run reaches the goal (success is 0 or 1)."}
    - kind: value
      label: "Q-learning reaches the goal in every run at 10×10"
      condition: ql10
      expect: {range: [1, 1], reason: "Every seed's greedy policy reaches the goal."}
    - kind: value
      label: "Q-learning reaches the goal in every run at 20×20"
      condition: ql20
      expect: {range: [1, 1], reason: "Every seed's greedy policy reaches the goal."}
    - kind: value
      label: "Q-learning reaches the goal at 50×50"
      condition: ql50
      expect: {range: [1, 1], reason: "The greedy policy reaches the goal."}
    - kind: comparison
      label: "policy iteration's sweeps grow more slowly than the grid side, 10×10 to 50×50"
      method: pi50
      baseline: pi10
      metric: sweeps
      aggregate: mean
      difference: ratio
      per: pooled
      expect:
        range: [0, 5]
        reason: >-
          Growth slower than the side n (exponent below 1) is a ratio below 50 / 10 = 5 of
          the mean sweeps over the seven maps of each size. Each evaluation's sweep count is
          bounded by the discount's contraction, whatever the number of states; only the
          number of improvement steps can grow with the route.
  expected:
    verdict: inconclusive
    reason: >-
      Moved from reproduced by issue 14 (statistics): the deterministic parts hold (A*(8)
      and policy iteration reach the goal on every map; policy iteration's sweeps grow
      more slowly than the side), but Q-learning is stochastic: that every one of its runs
      reached the goal at 10×10 and 20×20 shows no spread to build an interval from, and
      the 50×50 part is a single run of a stochastic solver. Neither establishes that
      every run would reach the goal.
  figures:
    - kind: scaling
      options:
        metric: [effort, seconds]
        by: label
        aggregate: median
        title: "Effort and wall time against grid size (median per size), with growth exponents"
  tags: [extension, scaling, limitations]

- id: ext-scaling-pi-distance
  title: Policy iteration's route stays as short as A*(8)'s beyond 10×10
  source:
    paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
    location: §6 (Table 1) and §10 Limitations
  statement: >-
    The distances produced by policy iteration are identical to those produced by A* with
    the same eight actions on every map. This is the expected result: on a deterministic
    shortest-path problem, both methods converge to an optimal path.
  notes: >-
    Table 1's finding, checked on the scaling study's maps (the same runs as
    ext-scaling-beyond-10x10, so it costs nothing more). Policy iteration maximises the
    return discounted by γ = 0.99, whose horizon 1 / (1 − γ) = 100 steps is about a
    50×50 route's length: far moves cost less than near turns, and the optimal policy
    trades distance for fewer early turns. At γ = 0.999 five of the seven 50×50 routes
    are A*(8)'s; the turn penalty lengthens the other two (docs/scaling.md).
  kind: comparison
  conditions:
    pi:
      solver: policy_iteration
      label: "policy iteration"
      maps: [*m10a, *m10b, *m10c, *m10d, *r10a, *r10b, *r10c,
             *m20a, *m20b, *m20c, *m20d, *r20a, *r20b, *r20c,
             *m50a, *m50b, *m50c, *m50d, *r50a, *r50b, *r50c,
             *m100a]
    astar8: {solver: astar, params: {actions: 8}, label: "A*(8)", maps: *all_sizes}
  method: pi
  baseline: astar8
  metric: distance
  difference: absolute
  per: map
  require: every
  unit: cells
  expect:
    value: 0
    tolerance: {absolute: 0.005}
    reason: Table 1 prints distances to two decimals; equal to that precision.
  expected:
    verdict: not reproduced
    reason: >-
      Measured (`audit solve policy_iteration --map '{"scaled": {"map": 1, "size": 50}}'`
      against `audit solve astar --map ...`): equal on every 10×10 map, longer on scaled
      map 4 at 20×20 (31.56 against 31.21), on five of the seven 50×50 maps by up to
      9.4 cells (scaled map 1: 105.36 against 95.98) and on scaled map 1 at 100×100 by
      30.5 cells. With `--param gamma=0.999 --param turn_penalty=0` every 50×50 route
      is A*(8)'s (docs/scaling.md).
  figures:
    - kind: routes
      options:
        conditions: [pi, astar8]
        maps: [*m50a, *r50b]
        title: "Policy iteration's longer routes at 50×50 (γ = 0.99), against A*(8)'s"
  tags: [extension, scaling, distance, table-1]
