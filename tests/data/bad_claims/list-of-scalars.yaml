# bad claim: a list whose item is not a claim
- 42
