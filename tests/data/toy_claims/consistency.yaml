# The [Re] paper's Table 3 means, recomputed from its own per-map figures.
- id: toy-consistency-mean
  title: Table 3's mean distance reduction vs A*(4) follows from its rows
  source: {paper: re-2025, location: Table 3}
  statement: "Mean 26.1 % (rows 36.9, 26.1, 18.7, 22.8)."
  kind: consistency
  items:
    - {label: "map 1", value: 36.9}
    - {label: "map 2", value: 26.1}
    - {label: "map 3", value: 18.7}
    - {label: "map 4", value: 22.8}
  aggregate: mean
  published: 26.1
  decimals: 1
  tags: [toy, consistency]

- id: toy-consistency-endpoint
  title: The upper endpoint 36 % is map 1 vs A*(4)
  source: {paper: re-2025, location: Section 7.1}
  statement: "The upper figure of 36 % corresponds to Map 1 measured against A* with four actions (36.9 %)."
  kind: consistency
  items: {"map 1 vs A*(4)": 36.9, "map 3 vs A*(8)": 3.2}
  check: item
  item: "map 1 vs A*(4)"
  published: 36
  decimals: 1
  published_decimals: 0
  tolerance: {absolute: 1.0}
  reason: The abstract truncates 36.9 to 36.
  tags: [toy, consistency]
