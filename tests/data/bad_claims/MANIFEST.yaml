# One malformed claim file per entry, one defect each (tests/test_bad_claims.py).
# file: the path given to `audit validate` / `audit verify`; error_file: the file the
# error names, when not `file`; line, field: where the one-line error points
# (line null: any line); expect: text the message contains. A file with several defects
# lists them under `errors:` instead, each {line, field, expect}: all must be reported.
- file: syntax-unclosed-flow.yaml
  line: 12
  field: yaml
  expect: valid YAML
  category: yaml
  defect: a flow sequence that is never closed
- file: syntax-unterminated-quote.yaml
  line: 3
  field: yaml
  expect: valid YAML
  category: yaml
  defect: a double-quoted scalar that never ends
- file: syntax-bad-indent.yaml
  line: 4
  field: yaml
  expect: valid YAML
  category: yaml
  defect: a key indented under a scalar
- file: syntax-colon-in-plain-scalar.yaml
  line: 5
  field: yaml
  expect: valid YAML
  category: yaml
  defect: 'an unquoted ''key: value'' inside a value'
- file: syntax-two-documents.yaml
  line: 12
  field: yaml
  expect: valid YAML
  category: yaml
  defect: two YAML documents in one file
- file: syntax-mapping-key.yaml
  line: 12
  field: yaml
  expect: a scalar key
  category: yaml
  defect: a sequence used as a mapping key
- file: tab-indentation.yaml
  line: 8
  field: indentation
  expect: spaces
  category: yaml
  defect: a tab in the indentation
- file: duplicate-key.yaml
  line: 12
  field: metric
  expect: each key once
  category: yaml
  defect: the same key twice in the claim
- file: duplicate-key-nested.yaml
  line: 9
  field: m
  expect: each key once
  category: yaml
  defect: the same condition name twice
- file: empty.yaml
  line: 1
  field: (document)
  expect: an empty file
  category: yaml
  defect: an empty file
- file: comments-only.yaml
  line: 1
  field: (document)
  expect: an empty file
  category: yaml
  defect: a file with only comments
- file: scalar-document.yaml
  line: 1
  field: (document)
  expect: a claim mapping or a list of claims
  category: yaml
  defect: a plain string instead of a claim
- file: list-of-scalars.yaml
  line: 2
  field: '[0]'
  expect: a claim mapping
  category: yaml
  defect: a list whose item is not a claim
- file: control-character.yaml
  line: 3
  field: yaml
  expect: printable text
  category: yaml
  defect: a control character (BEL) in a scalar
- file: alias-bomb.yaml
  line: 8
  field: yaml
  expect: alias bomb
  category: yaml
  defect: 'billion laughs: nine levels of ten aliases each'
- file: alias-many.yaml
  line: 13
  field: yaml
  expect: at most 200 aliases
  category: yaml
  defect: more than 200 aliases
- file: alias-recursive.yaml
  line: 12
  field: yaml
  expect: no recursive aliases
  category: yaml
  defect: an alias that contains itself
- file: tag-python-object-apply.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: '!!python/object/apply:os.system (would create a marker file)'
- file: tag-python-object-new.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: '!!python/object/new:subprocess.Popen'
- file: tag-python-name.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: '!!python/name:os.system'
- file: tag-python-module.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: '!!python/module:os'
- file: tag-custom.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: an application tag !secret
- file: tag-include.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: an !include tag naming another file
- file: tag-binary.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: a !!binary scalar
- file: tag-set.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: a !!set collection
- file: tag-verbatim.yaml
  line: 12
  field: yaml
  expect: without tags
  category: yaml
  defect: a verbatim tag on a mapping
- file: deep-nesting.yaml
  line: 12
  field: yaml
  expect: nesting at most 40 levels
  category: yaml
  defect: flow lists nested 100 levels deep
- file: deep-nesting-block.yaml
  line: 51
  field: yaml
  expect: nesting at most 40 levels
  category: yaml
  defect: block mappings nested 60 levels deep
- file: unknown-key-typo.yaml
  line: 10
  field: metrc
  expect: did you mean 'metric'
  category: model
  defect: '''metrc'' instead of ''metric'''
- file: unknown-key-nested.yaml
  line: 11
  field: expect.valeu
  expect: did you mean 'value'
  category: model
  defect: '''valeu'' inside expect'
- file: unknown-key-condition.yaml
  line: 8
  field: conditions.m.param
  expect: did you mean 'params'
  category: model
  defect: '''param'' instead of ''params'' in a condition'
- file: unknown-key-unrelated.yaml
  line: 12
  field: colour
  expect: a known field
  category: model
  defect: a key no model has
- file: wrong-type-seeds-string.yaml
  line: 12
  field: seeds
  expect: integer
  category: model
  defect: seeds given as a string
- file: wrong-type-seeds-bool.yaml
  line: 12
  field: seeds
  expect: integer
  category: model
  defect: seeds given as a boolean
- file: wrong-type-seeds-float.yaml
  line: 12
  field: seeds
  expect: integer
  category: model
  defect: seeds given as a fraction
- file: wrong-type-maps-scalar.yaml
  line: 8
  field: conditions.m.maps
  expect: list
  category: model
  defect: maps given as one number, not a list
- file: wrong-type-title-list.yaml
  line: 3
  field: title
  expect: string
  category: model
  defect: title given as a list
- file: wrong-type-tags-string.yaml
  line: 12
  field: tags
  expect: list
  category: model
  defect: tags given as one string
- file: wrong-type-source-string.yaml
  line: 4
  field: source
  expect: a mapping of fields
  category: model
  defect: source given as a string
- file: wrong-type-expect-value-string.yaml
  line: 11
  field: expect.value
  expect: number
  category: model
  defect: a published value given as text
- file: wrong-type-conditions-list.yaml
  line: 7
  field: conditions
  expect: 'a mapping (key: value)'
  category: model
  defect: conditions given as a list
- file: wrong-type-solver-number.yaml
  line: 8
  field: conditions.m.solver
  expect: string
  category: model
  defect: a solver given as a number
- file: wrong-type-value-nan.yaml
  line: 11
  field: expect.value
  expect: finite
  category: model
  defect: a published value of NaN
- file: wrong-type-tolerance-inf.yaml
  line: 11
  field: expect.tolerance.absolute
  expect: finite
  category: model
  defect: an infinite tolerance
- file: missing-title.yaml
  line: 2
  field: title
  expect: required field
  category: model
  defect: no title
- file: missing-expect.yaml
  line: 2
  field: expect
  expect: required field
  category: model
  defect: a value claim without expect
- file: missing-kind.yaml
  line: 2
  field: kind
  expect: a 'kind'
  category: model
  defect: no kind
- file: missing-source-location.yaml
  line: 4
  field: source.location
  expect: required field
  category: model
  defect: a source without its location
- file: missing-reason.yaml
  line: 11
  field: expect.reason
  expect: required field
  category: model
  defect: an expectation without its reason
- file: missing-tolerance.yaml
  line: 11
  field: expect
  expect: a 'tolerance' with 'value'
  category: model
  defect: a published value without a tolerance
- file: bad-kind.yaml
  line: 6
  field: kind
  expect: one of
  category: model
  defect: a misspelt kind
- file: bad-id-slug.yaml
  line: 2
  field: id
  expect: a lower-case slug (letters a-z, digits, '.', '_' or '-', starting with a letter or digit), got 'Bad Id Slug'
  category: model
  defect: an id that is not a slug
- file: bad-aggregate.yaml
  line: 12
  field: aggregate
  expect: '''mean'''
  category: model
  defect: an aggregate that does not exist
- file: tolerance-both.yaml
  line: 11
  field: expect.tolerance
  expect: exactly one of
  category: model
  defect: both an absolute and a relative tolerance
- file: value-and-range.yaml
  line: 11
  field: expect
  expect: exactly one of 'value' or 'range'
  category: model
  defect: both value and range
- file: range-reversed.yaml
  line: 11
  field: expect
  expect: lo <= hi
  category: model
  defect: a range [hi, lo]
- file: relative-tolerance-on-zero.yaml
  line: 11
  field: expect
  expect: an 'absolute' tolerance around a published 0
  category: model
  defect: a relative tolerance around a published 0 (an empty band)
- file: expected-verdict-bad.yaml
  line: 12
  field: expected.verdict
  expect: '''reproduced'''
  category: model
  defect: an expected verdict that is not a verdict
- file: expected-verdict-error.yaml
  line: 12
  field: expected.verdict
  expect: '''reproduced'''
  category: model
  defect: '''error'' as an expected verdict'
- file: all-empty-parts.yaml
  line: 7
  field: parts
  expect: at least 1 item, got an empty list
  category: model
  defect: an 'all' claim with no parts
- file: all-missing-parts.yaml
  line: 2
  field: parts
  expect: required field
  category: model
  defect: an 'all' claim without parts
- file: list-item-missing-kind.yaml
  line: 12
  field: '[1].kind'
  expect: a 'kind'
  category: model
  defect: the second claim of a list has no kind
- file: seeds-negative.yaml
  line: 12
  field: seeds
  expect: a number >= 1
  category: bounds
  defect: negative seeds
- file: seeds-zero.yaml
  line: 12
  field: seeds
  expect: a number >= 1
  category: bounds
  defect: zero seeds
- file: seeds-huge.yaml
  line: 12
  field: seeds
  expect: a number <= 1000
  category: bounds
  defect: 100 000 seeds
- file: seeds-condition-negative.yaml
  line: 8
  field: conditions.m.seeds
  expect: a number >= 1
  category: bounds
  defect: negative seeds on a condition
- file: tolerance-negative.yaml
  line: 11
  field: expect.tolerance.absolute
  expect: a number >= 0
  category: bounds
  defect: a negative absolute tolerance
- file: tolerance-relative-negative.yaml
  line: 11
  field: expect.tolerance.relative
  expect: a number >= 0
  category: bounds
  defect: a negative relative tolerance
- file: alpha-zero.yaml
  line: 15
  field: alpha
  expect: a number > 0
  category: bounds
  defect: alpha 0
- file: margin-with-significant.yaml
  line: 15
  field: margin
  expect: "no 'margin' with expect: significant"
  category: model
  defect: an equivalence margin on a claim of a difference (was ignored silently)
- file: significance-aggregate-median.yaml
  line: 15
  field: aggregate
  expect: "aggregate: mean (a significance test compares means)"
  category: model
  defect: a significance test of medians, which tested means in its name
- file: min-difference-with-not-significant.yaml
  line: 15
  field: min_difference
  expect: "no 'min_difference' with expect: not significant"
  category: model
  defect: a minimum difference of interest on a claim of no difference (its margin is that)
- file: direction-with-not-significant.yaml
  line: 15
  field: direction
  expect: "no 'direction' with expect: not significant"
  category: model
  defect: a direction on a claim of no difference (was ignored silently)
- file: direction-against-alternative.yaml
  line: 16
  field: direction
  expect: "a 'direction' that agrees with alternative: less"
  category: model
  defect: a direction a one-sided test cannot find (the claim could never reproduce)
- file: maps-and-instances.yaml
  line: 9
  field: conditions.m
  expect: "exactly one of 'instances' or 'maps'"
  category: model
  defect: both spellings of the instances field (read as "unknown field 'maps'")
- file: alpha-one.yaml
  line: 15
  field: alpha
  expect: a number < 1
  category: bounds
  defect: alpha 1
- file: alpha-above-one.yaml
  line: 15
  field: alpha
  expect: a number < 1
  category: bounds
  defect: alpha 1.5
- file: permutations-huge.yaml
  line: 15
  field: permutations
  expect: a number <= 1000000
  category: bounds
  defect: 10**9 permutations
- file: permutations-few.yaml
  line: 15
  field: permutations
  expect: a number >= 100
  category: bounds
  defect: 10 permutations
- file: episodes-huge.yaml
  line: 8
  field: conditions.m.params.episodes
  expect: an integer in [1, 1000000]
  category: bounds
  defect: 10**9 Q-learning episodes
- file: episodes-zero.yaml
  line: 8
  field: conditions.m.params.episodes
  expect: an integer in [1, 1000000]
  category: bounds
  defect: zero Q-learning episodes
- file: random-map-huge.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a 'size' in [2, 200]
  category: bounds
  defect: a 10**6 x 10**6 random map
- file: random-map-over-limit.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a 'size' in [2, 200]
  category: bounds
  defect: a 300 x 300 random map (over the 200 limit)
- file: scaled-map-huge.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a 'size' in [10, 200]
  category: bounds
  defect: a map scaled to 10**6 x 10**6
- file: too-many-runs.yaml
  line: 8
  field: conditions
  expect: at most 200000 runs
  category: bounds
  defect: three conditions of 70 maps x 1000 seeds (210 000 runs)
- file: maps-empty.yaml
  line: 8
  field: conditions.m.maps
  expect: at least 1 item, got an empty list
  category: bounds
  defect: a condition with no maps
- file: consistency-decimals.yaml
  line: 9
  field: decimals
  expect: a number <= 12
  category: bounds
  defect: 13 decimals (at most 12)
- file: unknown-solver.yaml
  line: 8
  field: conditions.m.solver
  expect: did you mean 'toy_const'
  category: references
  defect: a misspelt solver
- file: unknown-solver-grid.yaml
  line: 8
  field: conditions.m.solver
  expect: did you mean 'policy_iteration'
  category: references
  defect: a misspelt grid-world solver
- file: unknown-metric.yaml
  line: 10
  field: metric
  expect: did you mean 'score'
  category: references
  defect: a misspelt metric
- file: unknown-parameter.yaml
  line: 8
  field: conditions.m.params.actoins
  expect: did you mean 'actions'
  category: references
  defect: a misspelt solver parameter
- file: parameter-wrong-type.yaml
  line: 8
  field: conditions.m.params.actions
  expect: an integer
  category: references
  defect: a parameter of the wrong type
- file: unknown-map.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a gridworld instance
  category: references
  defect: a built-in map number that does not exist
- file: unknown-map-kind.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a gridworld instance
  category: references
  defect: a map spec of an unknown kind
- file: ascii-map-no-goal.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: one 'G'
  category: references
  defect: an inline map without a goal
- file: ascii-map-ragged.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: one width
  category: references
  defect: an inline map with rows of different widths
- file: ascii-map-unknown-cell.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: may only use
  category: references
  defect: an inline map with an unknown cell character
- file: ascii-map-obstacle-on-goal.yaml
  line: 8
  field: conditions.m.maps[0]
  expect: a gridworld instance
  category: references
  defect: an inline map whose moving obstacle patrols the goal
- file: plugin-relative-path.yaml
  line: 8
  field: conditions.m.solver
  expect: a name of letters, digits, '_', '.', ':', '+', '@' or '-' (no spaces or '/')
  category: references
  defect: a plugin solver given as a relative file path
- file: plugin-absolute-path.yaml
  line: 8
  field: conditions.m.solver
  expect: a name of letters, digits, '_', '.', ':', '+', '@' or '-' (no spaces or '/')
  category: references
  defect: a plugin solver given as an absolute path
- file: plugin-file-name.yaml
  line: 8
  field: conditions.m.solver
  expect: not a file name
  category: references
  defect: a plugin solver given as a file name (evil.py:run)
- file: plugin-missing-module.yaml
  line: 8
  field: conditions.m.solver
  expect: importable module
  category: references
  defect: a plugin solver whose module does not exist
- file: comparison-unknown-baseline.yaml
  line: 11
  field: baseline
  expect: did you mean 'baseline'
  category: references
  defect: a comparison whose baseline names no condition
- file: comparison-unknown-method.yaml
  line: 10
  field: method
  expect: a condition of this claim
  category: references
  defect: a comparison whose method names no condition
- file: significance-a-equals-b.yaml
  line: 12
  field: b
  expect: a condition other than 'a'
  category: references
  defect: a significance test of a condition against itself
- file: significance-unknown-b.yaml
  line: 12
  field: b
  expect: a condition of this claim
  category: references
  defect: a significance test naming no condition
- file: sensitivity-unknown-parameter.yaml
  line: 12
  field: parameter
  expect: a parameter of toy_bernoulli
  category: references
  defect: a sensitivity claim of a parameter the solver lacks
- file: sensitivity-condition-hides-parameter.yaml
  errors:
    - {line: 10, field: condition, expect: "a condition of this claim"}
    - {line: 12, field: parameter, expect: "a parameter of the claim's solvers (did you mean 'p'?)"}
  category: references
  defect: a misspelt condition and a misspelt parameter; both are reported at once (the condition hid the parameter)
- file: sensitivity-setting-wrong-type.yaml
  line: 13
  field: settings[1]
  expect: expected a number, got 'high'
  category: references
  defect: a sensitivity setting of the wrong type
- file: consistency-unknown-item.yaml
  line: 11
  field: item
  expect: one of the item labels
  category: references
  defect: 'check: item naming no item'
- file: consistency-std.yaml
  line: 10
  field: aggregate
  expect: mean, median, min, max or sum
  category: references
  defect: a consistency check of a standard deviation
- file: unknown-figure.yaml
  line: 12
  field: figures[0].kind
  expect: a registered figure
  category: references
  defect: a figure kind that is not registered
- file: binary.yaml
  line: 1
  field: file
  expect: NUL byte
  category: yaml
  defect: a binary file (an ELF header)
- file: latin1.yaml
  line: 12
  field: file
  expect: not UTF-8
  category: yaml
  defect: Latin-1 text, not UTF-8
- file: duplicate-ids
  error_file: duplicate-ids/b.yaml
  line: 2
  field: id
  expect: an id unique across claim files
  category: references
  defect: one id in two files
- file: gamma-nan.yaml
  line: 8
  field: conditions.m.params.gamma
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a NaN discount
- file: gamma-negative.yaml
  line: 8
  field: conditions.m.params.gamma
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a negative discount
- file: gamma-above-one.yaml
  line: 8
  field: conditions.m.params.gamma
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a discount above 1
- file: gamma-inf.yaml
  line: 8
  field: conditions.m.params.gamma
  expect: 'a number in [0, 1]'
  category: bounds
  defect: an infinite discount
- file: theta-zero.yaml
  line: 8
  field: conditions.m.params.theta
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a zero convergence threshold (never converges)
- file: theta-negative.yaml
  line: 8
  field: conditions.m.params.theta
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a negative convergence threshold
- file: theta-nan.yaml
  line: 8
  field: conditions.m.params.theta
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a NaN convergence threshold
- file: slip-negative.yaml
  line: 8
  field: conditions.m.params.slip
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a negative slip probability
- file: slip-above-one.yaml
  line: 8
  field: conditions.m.params.slip
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a slip probability above 1
- file: slip-nan.yaml
  line: 8
  field: conditions.m.params.slip
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a NaN slip probability
- file: learning-rate-zero.yaml
  line: 8
  field: conditions.m.params.alpha
  expect: 'a number in (0, 1]'
  category: bounds
  defect: a zero learning rate (learns nothing)
- file: learning-rate-above-one.yaml
  line: 8
  field: conditions.m.params.alpha
  expect: 'a number in (0, 1]'
  category: bounds
  defect: a learning rate above 1
- file: learning-rate-inf.yaml
  line: 8
  field: conditions.m.params.alpha
  expect: 'a number in (0, 1]'
  category: bounds
  defect: an infinite learning rate
- file: exploration-negative.yaml
  line: 8
  field: conditions.m.params.epsilon_start
  expect: 'a number in [0, 1]'
  category: bounds
  defect: a negative exploration rate
- file: exploration-above-one.yaml
  line: 8
  field: conditions.m.params.epsilon_min
  expect: 'a number in [0, 1]'
  category: bounds
  defect: an exploration floor above 1
- file: exploration-decay-zero.yaml
  line: 8
  field: conditions.m.params.epsilon_decay
  expect: 'a number in (0, 1]'
  category: bounds
  defect: a zero exploration decay
- file: trials-zero.yaml
  line: 8
  field: conditions.m.params.trials
  expect: 'an integer in [1, '
  category: bounds
  defect: zero execution trials
- file: trials-negative.yaml
  line: 8
  field: conditions.m.params.trials
  expect: 'an integer in [1, '
  category: bounds
  defect: a negative number of trials
- file: actions-six.yaml
  line: 8
  field: conditions.m.params.actions
  expect: 'one of 4, 8'
  category: bounds
  defect: an action set of 6
- file: actions-zero-tracking.yaml
  line: 8
  field: conditions.m.params.actions
  expect: 'one of 4, 8'
  category: bounds
  defect: a tracking planner with 0 actions
- file: speed-negative.yaml
  line: 8
  field: conditions.m.params.v_max
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a negative speed limit
- file: speed-zero.yaml
  line: 8
  field: conditions.m.params.omega_max
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a zero turn-rate limit
- file: speed-inf.yaml
  line: 8
  field: conditions.m.params.a_max
  expect: 'a number in (0, inf)'
  category: bounds
  defect: an infinite acceleration limit
- file: speed-nan.yaml
  line: 8
  field: conditions.m.params.alpha_max
  expect: 'a number in (0, inf)'
  category: bounds
  defect: a NaN angular-acceleration limit
- file: offset-outside-cell.yaml
  line: 8
  field: conditions.m.params.start_dx
  expect: 'a number in [-0.5, 0.5]'
  category: bounds
  defect: a start offset five cells away
- file: offset-inf.yaml
  line: 8
  field: conditions.m.params.start_dy
  expect: 'a number in [-0.5, 0.5]'
  category: bounds
  defect: an infinite start offset
- file: offset-heading-nan.yaml
  line: 8
  field: conditions.m.params.start_dtheta
  expect: 'a number in [-3.14159, 3.14159]'
  category: bounds
  defect: a NaN heading offset
- file: corner-typo.yaml
  line: 8
  field: conditions.m.params.corner
  expect: "one of 'strict', 'loose', 'free'"
  category: bounds
  defect: a misspelt corner rule (ran the loose rule)
- file: collision-typo.yaml
  line: 8
  field: conditions.m.params.collision
  expect: "one of 'recoverable', 'terminal'"
  category: bounds
  defect: a misspelt collision outcome
- file: strategy-typo.yaml
  line: 8
  field: conditions.m.params.strategy
  expect: "one of 'plan_once', 'replan'"
  category: bounds
  defect: a misspelt execution strategy
- file: sensor-range-negative.yaml
  line: 8
  field: conditions.m.params.sensor_range
  expect: 'an integer in [0, '
  category: bounds
  defect: a negative sensor range
- file: step-cap-zero.yaml
  line: 8
  field: conditions.m.params.step_cap_factor
  expect: 'an integer in [1, '
  category: bounds
  defect: a zero episode step cap
- file: turn-penalty-negative.yaml
  line: 8
  field: conditions.m.params.turn_penalty
  expect: 'a number in [0, inf)'
  category: bounds
  defect: a negative turn penalty (a reward for turning)
- file: eval-rollouts-zero.yaml
  line: 8
  field: conditions.m.params.eval_rollouts
  expect: 'an integer in [1, '
  category: bounds
  defect: zero evaluation rollouts
- file: sensitivity-setting-out-of-range.yaml
  line: 13
  field: settings[1]
  expect: a number in [0, 1]
  category: bounds
  defect: a sensitivity setting outside the parameter's range
- file: sensitivity-same-settings.yaml
  line: 13
  field: settings
  expect: two different settings
  category: bounds
  defect: the same setting twice (a difference of exactly 0 that no claim can pass)
- file: sensitivity-three-settings.yaml
  line: 13
  field: settings
  expect: at most 2 items, got 3 items
  category: bounds
  defect: three settings for a sensitivity block, which compares two
- file: consistency-part-inherits-std.yaml
  line: 9
  field: parts[0].aggregate
  expect: mean, median, min, max or sum for a consistency check (this part inherits the claim's aggregate), got 'std'
  category: references
  defect: a consistency part inheriting its claim's aggregate std (sd is not monotone in the items)
- file: sensitivity-parameter-pinned.yaml
  line: 12
  field: parameter
  expect: a parameter condition 'm' does not set
  category: references
  defect: a swept parameter that the condition also pins (the settings would replace it silently)
- file: map-listed-twice.yaml
  line: 9
  field: conditions.m.maps[2]
  expect: each instance listed once
  category: references
  defect: the same map twice in a condition (its runs counted twice, as two strata)
- file: two-defects.yaml
  errors:
    - {line: 10, field: metric, expect: "a metric of astar"}
    - {line: 11, field: expect.tolerence, expect: "did you mean 'tolerance'"}
  category: model
  defect: a misspelt field and a wrong metric name; both are reported at once
- file: comparison-baseline-equals-method.yaml
  line: 11
  field: baseline[1]
  expect: a condition other than 'method'
  category: references
  defect: a comparison of a condition against itself (a difference of exactly 0)
- file: consistency-conditions.yaml
  line: 11
  field: conditions
  expect: no 'conditions' on a consistency claim
  category: model
  defect: conditions on a consistency claim, which runs nothing
- file: consistency-metric.yaml
  line: 11
  field: metric
  expect: no 'metric' on a consistency check
  category: model
  defect: a metric on a consistency claim, which reads published numbers only
- file: comparison-maps-disjoint.yaml
  line: 11
  field: baseline
  expect: a condition that shares an instance with the method
  category: references
  defect: a comparison per map whose method and baseline run no map in common
- file: significance-maps-disjoint.yaml
  line: 12
  field: b
  expect: a condition that shares an instance with 'a'
  category: references
  defect: a significance test whose conditions run no map in common (no stratum to permute in)
- file: significance-one-run.yaml
  line: 12
  field: b
  expect: toy_const is deterministic, one run per instance
  category: references
  defect: a significance test against a deterministic solver on one map (a single run)
- file: significance-one-seed.yaml
  line: 10
  field: a
  expect: two or more runs on the instances 'a' and 'b' both run
  category: references
  defect: a significance test of one seed on one map (a single run)
- file: range-outside-rate.yaml
  line: 12
  field: expect.range
  expect: a band that meets [0, 1]
  category: bounds
  defect: a band in percent on a success rate, wholly outside the values a rate takes
- file: sensitivity-beyond-rate.yaml
  line: 14
  field: min_difference
  expect: at most 1, the largest difference of two means in [0, 1]
  category: bounds
  defect: a least difference in percent between two success rates, which can never be reached
- file: significance-margin-beyond-rate.yaml
  line: 15
  field: margin
  expect: below 1, the widest difference of two means in [0, 1]
  category: bounds
  defect: an equivalence margin wider than any difference of two rates, which any data pass
- file: significance-min-difference-beyond-rate.yaml
  line: 15
  field: min_difference
  expect: below 1, the widest difference of two means in [0, 1]
  category: bounds
  defect: a least difference of interest no two rates can have
- file: significance-part-inherits-median.yaml
  line: 14
  field: parts[0].aggregate
  expect: mean for a significance test, which compares means
  category: model
  defect: a significance part inheriting a median, which tested means in its name
- file: significance-same-runs.yaml
  line: 12
  field: b
  expect: "a condition with runs of its own ('b' runs what 'a' runs"
  category: model
  defect: b the same solver, parameters, instances and seeds as a under another name
- file: comparison-beyond-rate.yaml
  line: 15
  field: expect.value
  expect: a band that meets [-1, 1]
  category: bounds
  defect: an absolute difference of two success rates in percentage points
- file: epsilon-min-above-start.yaml
  line: 13
  field: conditions.ql.params.epsilon_min
  expect: a number <= epsilon_start (0.2)
  category: references
  defect: Q-learning's exploration floor above its start (a rule across parameters, SolverInfo.check_params)
