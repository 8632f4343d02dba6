id: orig-lyapunov-tracking
title: The Lyapunov-based controller tracks the planned routes to the goal
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper §10 (the trajectory-tracking controller of the original study)"
statement: >-
  The deep Q-network results and the Lyapunov trajectory-tracking controller of the
  original study are outside the scope of this work.
notes: >-
  The original follows its planned paths with a Lyapunov-designed tracking controller for a
  differential-drive robot. Checked here: starting 14 cm and 0.2 rad off the first cell's
  centre, the robot follows every planned route to the goal with a mean tracking error
  under 5 cm (docs/tracking.md; the Lyapunov decrease itself is tested in
  tests/test_tracking.py).
kind: all
conditions:
  pi:
    solver: tracking
    maps: [1, 2, 3, 4]
    params: {planner: policy_iteration, start_dx: 0.1, start_dy: -0.1, start_dtheta: 0.2}
parts:
  - {kind: value, label: reaches the goal, condition: pi, metric: reached, aggregate: min, expect: {range: [1, 1], reason: "Every route is followed to the goal."}}
  - {kind: value, label: small tracking error, condition: pi, metric: mean_error, aggregate: max, expect: {range: [0, 0.05], reason: "Within 5 cm, a twentieth of a cell."}}
tags: [original, tracking]
