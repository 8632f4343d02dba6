# bad claim: a plain string instead of a claim
just a claim, honestly
