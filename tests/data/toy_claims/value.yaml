# Deterministic and stochastic value claims in one file (a list of claims).
- id: toy-value-deterministic
  title: The constant solver scores 12.5 on map 1
  source: {paper: toy-paper, location: Table 1}
  statement: The method scores 12.5.
  kind: value
  conditions:
    method: {solver: toy_const, maps: [1]}
  condition: method
  metric: score
  expect:
    value: 12.5
    tolerance: {absolute: 0.05}
    reason: The table rounds to one decimal.
  tags: [toy, deterministic]

- id: toy-value-stochastic
  title: The normal solver scores 5.5 on average over two maps
  source: {paper: toy-paper, location: Table 2}
  statement: The mean score is 5.5.
  kind: value
  seeds: 12
  conditions:
    method: {solver: toy_normal, maps: [1, 2], params: {mean: 5.0, sd: 0.2}}
  condition: method
  metric: score
  expect:
    value: 5.5
    tolerance: {relative: 0.1}
    reason: Ten per cent covers the run-to-run spread the paper reports.
  tags: [toy, stochastic]
