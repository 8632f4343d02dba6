- id: toy-significant
  title: A higher mean is significantly higher
  source: {paper: toy-paper, location: Table 4}
  statement: The method's score is significantly higher (p < 0.001).
  kind: significance
  seeds: 10
  conditions:
    high: {solver: toy_normal, maps: [1, 2], params: {mean: 2.0}}
    low: {solver: toy_normal, maps: [1, 2], params: {mean: 0.0}}
  a: high
  b: low
  metric: score
  alternative: two-sided
  permutations: 20000
  alpha: 0.05
  expect: significant
  direction: greater
  tags: [toy, stats]

- id: toy-not-significant
  title: A tiny mean difference is not significant
  source: {paper: toy-paper, location: Table 4}
  statement: No difference after convergence (p = 1.0, n.s.).
  kind: significance
  seeds: 10
  conditions:
    a: {solver: toy_normal, maps: [1, 2], params: {mean: 0.0}}
    b: {solver: toy_normal, maps: [1, 2], params: {mean: 0.01}}
  a: a
  b: b
  metric: score
  expect: not significant
  margin: 1.0  # a difference under one sd counts as none
  tags: [toy, stats]
