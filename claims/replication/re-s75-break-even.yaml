id: re-s75-break-even
title: The learned policy becomes the cheaper option after about 80 traversals
source:
  paper: "[Re] Reinforcement-Learning-Based Path Planning: A Reward Function Strategy"
  location: §7.5 and Figure 3
statement: >-
  Taking the measured figures — 34 612 interactions to train against 434 nodes per
  replanned traversal — the learned policy becomes the cheaper option after approximately
  80 repeated traversals of the same route.
kind: comparison
seeds: 15
conditions:
  ql: {solver: q_learning, maps: [1, 2, 3, 4], label: "Q-learning training"}
  replan: {solver: astar_under_slip, maps: [1, 2, 3, 4], params: {strategy: replan, slip: 0.2}, label: "A* replanning per traversal (slip 0.2)"}
method: ql
baseline: replan
metric: effort
difference: ratio
per: pooled
unit: traversals
expect:
  value: 80
  tolerance: {relative: 0.5}
  reason: >-
    The break-even count is training interactions over per-traversal nodes, both measured
    on reconstructed maps; ±50 % (40–120 traversals) keeps the engineering criterion
    ("tens of traversals, not thousands").
figures:
  - kind: break_even
    options:
      title: "Figure 3. Cumulative cost of learning vs replanning against traversals"
      one_off: mean_method      # measured training interactions (evidence key)
      per_use: mean_baseline    # measured nodes per replanned traversal (evidence key)
      labels: ["Q-learning: train once, then table look-up", "A*: replan every traversal"]
      xlabel: traversals        # the figure's neutral default is "uses"
expected:
  verdict: not reproduced
  reason: >-
    Under the specified observation (the learner sees the policy-iteration state: cell and
    previous heading) zero-initialised Q-learning has not converged at the 1000-episode
    budget: training costs about 193 000 interactions (vs 34 612
    published) while a replanned traversal at slip 0.2 costs under 300 nodes (vs 434), so
    the break-even is about 697 traversals, not 80. Both terms are measured, not fitted. Under the alternative cell-
    only observation it is 206 (docs/learning.md; `python -m benchmarks.tables
    --observation cell`).
# The claim's subject is a model-free learner against a model-based planner: the
# difference in 'model' is what it compares, not a mismatch (docs/findings.md).
contrast: [model]
tags: [replication, amortisation, section-7-5, figure-3]
