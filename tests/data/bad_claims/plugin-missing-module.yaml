# bad claim: a plugin solver whose module does not exist
id: bad-plugin-missing-module
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
kind: value
conditions:
  m: {solver: no_such_audit_plugin_xyz:run, maps: [1]}
condition: m
metric: score
expect: {value: 12.5, tolerance: {absolute: 0.1}, reason: rounding}
