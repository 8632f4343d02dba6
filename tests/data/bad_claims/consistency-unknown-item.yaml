# bad claim: check: item naming no item
id: bad-consistency-unknown-item
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: consistency
items: {"map 1": 36.9, "map 2": 26.1}
published: 31.5
decimals: 1
check: item
item: map 3
