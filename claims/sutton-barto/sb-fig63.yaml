# Figure 6.3 (p. 133): interim performance (the mean sum of rewards over the first 100
# episodes) against the step size alpha, 50 seeds per alpha (the book: 50 000 runs; the
# figure_6_3.runs choice), and asymptotic performance (over 100 000 episodes, 3 seeds; the
# book: 10 runs) at alpha = 1.
- id: sb-fig63-interim-expected-sarsa
  title: Expected Sarsa's interim performance is at least Sarsa's at every alpha shown
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "§6.6, Figure 6.3, p. 133"}
  statement: >-
    Expected Sarsa shows a significant improvement over Sarsa over a wide range of values
    for the step-size parameter alpha. (Figure 6.3: interim performance, an average over
    the first 100 episodes, alpha from 0.1 to 1.)
  kind: all
  seeds: 50
  metric: mean_return
  conditions:
    es01: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.1}, label: "Expected Sarsa, alpha 0.1"}
    sa01: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.1}, label: "Sarsa, alpha 0.1"}
    es02: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.2}, label: "Expected Sarsa, alpha 0.2"}
    sa02: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.2}, label: "Sarsa, alpha 0.2"}
    es03: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.3}, label: "Expected Sarsa, alpha 0.3"}
    sa03: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.3}, label: "Sarsa, alpha 0.3"}
    es04: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.4}, label: "Expected Sarsa, alpha 0.4"}
    sa04: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.4}, label: "Sarsa, alpha 0.4"}
    es05: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.5}, label: "Expected Sarsa, alpha 0.5"}
    sa05: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.5}, label: "Sarsa, alpha 0.5"}
    es06: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.6}, label: "Expected Sarsa, alpha 0.6"}
    sa06: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.6}, label: "Sarsa, alpha 0.6"}
    es07: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.7}, label: "Expected Sarsa, alpha 0.7"}
    sa07: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.7}, label: "Sarsa, alpha 0.7"}
    es08: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.8}, label: "Expected Sarsa, alpha 0.8"}
    sa08: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.8}, label: "Sarsa, alpha 0.8"}
    es09: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.9}, label: "Expected Sarsa, alpha 0.9"}
    sa09: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 0.9}, label: "Sarsa, alpha 0.9"}
    es10: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100, alpha: 1.0}, label: "Expected Sarsa, alpha 1.0"}
    sa10: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100, alpha: 1.0}, label: "Sarsa, alpha 1.0"}
  parts:
    - {kind: comparison, label: "alpha 0.1", method: es01, baseline: sa01, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.2", method: es02, baseline: sa02, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.3", method: es03, baseline: sa03, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.4", method: es04, baseline: sa04, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.5", method: es05, baseline: sa05, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.6", method: es06, baseline: sa06, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.7", method: es07, baseline: sa07, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.8", method: es08, baseline: sa08, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 0.9", method: es09, baseline: sa09, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
    - {kind: comparison, label: "alpha 1.0", method: es10, baseline: sa10, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 10000], reason: "At least Sarsa's: any non-negative difference of mean sums of rewards."}}
  tags: [sutton-barto, figure-6-3]

- id: sb-fig63-asymptotic-qlearning-below
  title: "Near alpha = 1, Q-learning's asymptotic performance is below Sarsa's and Expected Sarsa's"
  source: {paper: "Sutton & Barto, Reinforcement Learning: An Introduction, 2nd edition (2018)", location: "§6.6, Figure 6.3, p. 133"}
  statement: >-
    Expected Sarsa retains the significant advantage of Sarsa over Q-learning on this
    problem. (Figure 6.3: asymptotic performance, an average over 100,000 episodes, at
    alpha = 1.)
  kind: all
  seeds: 3
  metric: mean_return
  conditions:
    ql: {solver: cliff_q_learning, maps: [cliff], params: {episodes: 100000, alpha: 1.0}, label: "Q-learning, alpha 1"}
    sarsa: {solver: cliff_sarsa, maps: [cliff], params: {episodes: 100000, alpha: 1.0}, label: "Sarsa, alpha 1"}
    es: {solver: cliff_expected_sarsa, maps: [cliff], params: {episodes: 100000, alpha: 1.0}, label: "Expected Sarsa, alpha 1"}
  parts:
    - {kind: comparison, label: "Expected Sarsa above Q-learning", method: es, baseline: ql, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 100000], reason: "Above: any positive difference of mean sums of rewards."}}
    - {kind: comparison, label: "Sarsa above Q-learning", method: sarsa, baseline: ql, difference: absolute, per: pooled, require: aggregate,
       expect: {range: [0, 100000], reason: "Above: any positive difference of mean sums of rewards."}}
  expected:
    verdict: not reproduced
    reason: >-
      Measured: at alpha = 1 over 100 000 episodes Expected Sarsa averages about -21 and
      Q-learning about -51, but Sarsa about -1 000 (3 seeds): with alpha = 1 its values are the last
      sampled return, episodes run for hundreds of steps, and the book's own text says
      Sarsa "can only perform well in the long run at a small value of alpha". The issue's
      wording of the claim (Q-learning below Sarsa near alpha = 1) does not hold for Sarsa.
  tags: [sutton-barto, figure-6-3]
