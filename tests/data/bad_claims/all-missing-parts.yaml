# bad claim: an 'all' claim without parts
id: bad-all-missing-parts
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: all
metric: score
