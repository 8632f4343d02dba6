id: orig-pi-550-iterations
title: Policy iteration converges in about 550 iterations
source:
  paper: Jaramillo-Martínez et al. 2024 (Appl. Sci. 14(17) 7654), as quoted by the [Re] paper
  location: "[Re] paper §4 (hyperparameter table headed \"Policy Iteration\")"
statement: >-
  The tabular method is policy iteration [...] with a discount factor of 0.99 and a
  reported average of 550 iterations.
kind: value
conditions:
  pi: {solver: policy_iteration, maps: [1, 2, 3, 4], label: "Policy iteration"}
condition: pi
metric: sweeps
aggregate: mean
unit: sweeps
expect:
  value: 550
  tolerance: {relative: 0.1}
  reason: >-
    "About 550" on maps we had to reconstruct: ±10 % (495–605) admits the [Re] paper's
    536–549 and differences of layout, not a different convergence regime.
expected:
  verdict: not reproduced
  reason: >-
    Our measurement (docs/maps.md): with the unpublished evaluation threshold fixed at the
    textbook θ = 1e-6, a zero initial value table and an all-east initial policy, policy
    iteration needs 3251–7076 evaluation sweeps (9–11 improvement steps). The count is a
    property of those unstated choices (θ = 1e-3 gives 1876–3638), not of the method, and
    we do not tune θ toward the published figure.
tags: [original, policy-iteration, effort, table-1]
