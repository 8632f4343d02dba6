# bad claim: an 'all' claim with no parts
id: bad-all-empty-parts
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: all
parts: []
