# bad claim: a file with only comments
# nothing here
# still nothing
