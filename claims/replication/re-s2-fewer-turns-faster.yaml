id: re-s2-fewer-turns-faster
title: Tracked by a differential-drive robot, the fewer-turn route is faster and gentler
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §2 (motivation)
statement: >-
  Turning is a meaningful cost for a differential-drive robot: each direction change
  requires deceleration, rotation and reacceleration, so a path with fewer turns is faster
  and mechanically gentler even when its geometric length is unchanged.
notes: >-
  Nobody measured this for these paths. Both routes are tracked by the same Lyapunov
  (Kanayama) controller under the same limits (docs/tracking.md); "gentler" is read as less
  integrated squared angular acceleration.
kind: all
conditions:
  pi: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: policy_iteration}, label: "Policy iteration, tracked"}
  astar8: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: astar, actions: 8}, label: "A*(8), tracked"}
parts:
  - kind: comparison
    label: faster on every map
    method: pi
    baseline: astar8
    metric: time_to_goal
    difference: absolute
    per: map
    require: every
    expect: {range: [-1000, -0.01], reason: "Strictly less time to goal, beyond the 0.01 s control step."}
  - kind: comparison
    label: gentler on every map
    method: pi
    baseline: astar8
    metric: effort
    difference: absolute
    per: map
    require: every
    expect: {range: [-1000000, -0.001], reason: "Strictly less integrated squared angular acceleration."}
  - kind: comparison
    label: equally long
    method: pi
    baseline: astar8
    metric: path_distance
    difference: absolute
    per: map
    require: every
    expect: {value: 0, tolerance: {absolute: 0.005}, reason: "The premise: geometric length unchanged."}
figures:
  - kind: tracking
    options:
      conditions: [pi, astar8]
      title: "Tracked trajectories, speed and heading of the two routes"
tags: [replication, tracking, turns]
