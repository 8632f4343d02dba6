# bad claim: a consistency claim with a metric (it reads published numbers only)
id: bad-consistency-metric
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: consistency
items: {a: 1.0, b: 2.0}
aggregate: mean
published: 1.5
decimals: 1
metric: score
