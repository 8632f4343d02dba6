id: orig-dqn-superior-to-astar
title: The deep Q-network shows superior path quality to classic A* (matched, 8 actions)
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: Abstract
statement: RL algorithms show superior performance compared to classic A*.
notes: >-
  Made precise as for orig-rl-superior-to-astar: against A*(8), no longer on any map (to
  1 %, a learner's tolerance) and fewer turns on average.
kind: all
seeds: 5
conditions:
  dqn: {solver: dqn, maps: [1, 2, 3, 4], label: "DQN"}
  astar8: {solver: astar, maps: [1, 2, 3, 4], params: {actions: 8}, label: "A* (8 actions)"}
parts:
  - kind: comparison
    label: no longer on any map
    method: dqn
    baseline: astar8
    metric: distance
    difference: relative_reduction
    per: map
    require: every
    expect:
      range: [-1, 100]
      reason: Not more than 1 % longer on any map.
  - kind: comparison
    label: fewer turns on average
    method: dqn
    baseline: astar8
    metric: turns
    difference: relative_reduction
    per: map
    aggregate: mean
    expect:
      range: [1, 100]
      reason: A mean reduction of at least one per cent; "superior" needs some gain.
expected:
  verdict: inconclusive
  reason: >-
    Moved from reproduced by issue 14 (statistics). Since 22 Dec 2026 the DQN's runs are
    the same on every machine (its matrix products left BLAS, docs/dqn.md): the turns part
    is reproduced (42 % fewer on average, inside [1, 100]); "no longer on any map" is not
    decided: on maps 1, 3 and 4 every route is exactly as long as A*(8)'s (runs that all
    agree give no interval), and on map 2 one route of five is longer, an interval of
    [-2.9, 1.4] % that straddles the band's edge -1. Before, on the machine this was
    written on, every route was as long as A*(8)'s with 45 % fewer turns in every seed,
    and neither part could be decided. (With raw seeds 0-4: distance reduction 0
    everywhere and turns 43 %, bootstrap CI [40, 45].)
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [original, dqn, headline, slow]
