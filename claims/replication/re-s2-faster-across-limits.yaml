id: re-s2-faster-across-limits
title: The fewer-turn route stays faster across the robot's speed and acceleration limits
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §2 (motivation)
statement: >-
  A path with fewer turns is faster and mechanically gentler even when its geometric length
  is unchanged.
notes: >-
  The limits are unpublished (docs/tracking.md); the claim is checked at half and at double
  the default linear speed, and at half the default angular speed and acceleration.
kind: all
conditions:
  pi_slow: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: policy_iteration, v_max: 0.25}}
  a8_slow: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: astar, actions: 8, v_max: 0.25}}
  pi_fast: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: policy_iteration, v_max: 1.0, a_max: 1.0}}
  a8_fast: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: astar, actions: 8, v_max: 1.0, a_max: 1.0}}
  pi_sluggish: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: policy_iteration, omega_max: 0.7853981633974483, alpha_max: 1.5707963267948966}}
  a8_sluggish: {solver: tracking, maps: [1, 2, 3, 4], params: {planner: astar, actions: 8, omega_max: 0.7853981633974483, alpha_max: 1.5707963267948966}}
metric: time_to_goal
parts:
  - {kind: comparison, label: "v_max 0.25 m/s", method: pi_slow, baseline: a8_slow, difference: absolute, per: map, require: every, expect: {range: [-1000, -0.01], reason: "Strictly faster on every map."}}
  - {kind: comparison, label: "v_max 1 m/s, a_max 1 m/s²", method: pi_fast, baseline: a8_fast, difference: absolute, per: map, require: every, expect: {range: [-1000, -0.01], reason: "Strictly faster on every map."}}
  - {kind: comparison, label: "ω_max π/4 rad/s, α_max π/2 rad/s²", method: pi_sluggish, baseline: a8_sluggish, difference: absolute, per: map, require: every, expect: {range: [-1000, -0.01], reason: "Strictly faster on every map."}}
tags: [replication, tracking, sensitivity]
