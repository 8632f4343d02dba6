# bad claim: a consistency part of an 'all' claim inheriting the claim's aggregate: std
id: bad-consistency-part-inherits-std
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: all
aggregate: std
parts:
  - {kind: consistency, items: {"map 1": 36.9, "map 2": 26.1}, published: 31.5, decimals: 1}
