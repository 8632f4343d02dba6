# Claims of a made-up paper about a nearest-centroid classifier (the plugin's worked example).
- id: toy-nc-near-bayes
  title: Nearest centroid reaches the Bayes accuracy on 50 000-point blobs
  source: {paper: toy-benchmark-2026, location: Table 1}
  statement: On two Gaussian classes two standard deviations apart, the nearest-centroid
    classifier reaches 84.1 % accuracy.
  tags: [example]
  conditions:
    nc:
      solver: nearest_centroid
      instances: [{blobs: {size: 50000, separation: 2.0}}]
      params: {batch_size: 200000}
      label: Nearest centroid
    # Drawn for contrast only: no part reads it, the figure shows it.
    bayes: {solver: bayes_rate, instances: [{blobs: {size: 50000, separation: 2.0}}], label: Bayes rate}
  kind: value
  condition: nc
  metric: accuracy
  expect:
    value: 0.841
    tolerance: {absolute: 0.01}
    reason: The table rounds to one decimal of a percentage; 0.01 allows sampling error.
  figures:
    - kind: toybench_accuracy
      options: {title: "Accuracy per seed against the Bayes rate"}

- id: toy-bayes-rate
  title: The Bayes accuracy at separation 2 is 84.1 %
  source: {paper: toy-benchmark-2026, location: Section 2}
  statement: The best possible accuracy at a separation of two standard deviations is 84.1 %.
  tags: [example]
  conditions:
    bayes: {solver: bayes_rate, instances: [{blobs: {size: 50000, separation: 2.0}}]}
  kind: value
  condition: bayes
  metric: accuracy
  expect:
    value: 0.841
    tolerance: {absolute: 0.0005}
    reason: Phi(1) = 0.8413 rounded to three decimals.

- id: toy-nc-beats-bayes
  title: Nearest centroid beats the Bayes accuracy (it cannot)
  source: {paper: toy-benchmark-2026, location: Abstract}
  statement: Our classifier reaches 90 % accuracy at a separation of two.
  tags: [example]
  conditions:
    nc: {solver: nearest_centroid, instances: [{blobs: {size: 50000, separation: 2.0}}]}
  kind: value
  condition: nc
  metric: accuracy
  expect:
    value: 0.90
    tolerance: {absolute: 0.01}
    reason: The abstract's rounding.
  expected:
    verdict: not reproduced
    reason: No classifier beats the Bayes rate, Phi(1) = 0.841.
