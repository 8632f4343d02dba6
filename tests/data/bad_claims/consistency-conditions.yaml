# bad claim: a consistency claim with conditions (nothing runs for it)
id: bad-consistency-conditions
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: consistency
items: {a: 1.0, b: 2.0}
aggregate: mean
published: 1.5
decimals: 1
conditions:
  m: {solver: toy_const, maps: [1]}
