# bad claim: a consistency check of a standard deviation
id: bad-consistency-std
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: consistency
items: {"map 1": 36.9, "map 2": 26.1}
published: 31.5
decimals: 1
aggregate: std
