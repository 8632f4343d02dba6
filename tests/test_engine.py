"""End-to-end tests of the engine with toy solvers: planning, execution, backends, isolation."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from audit import engine, evaluation, execution, plan, plugins, registry, spec
from audit import results as results_mod
from audit.cache import Cache
from audit.claims import KINDS
from audit.results import Results, RunRecord, Seeds

TOY = Path(__file__).parent / "data" / "toy_claims"
VOLATILE = {"created", "wall_time_s", "environment", "cache"}


def _numbers(results: Results) -> str:
    """Return the results without volatile fields, for comparisons across runs."""
    return json.dumps({k: v for k, v in results.to_json().items() if k not in VOLATILE},
                      sort_keys=True)


@pytest.fixture(scope="module")
def toy_claims():
    return spec.load_claims([TOY])


def _claim(write_claim, header, body: str, name: str | None = None):
    return spec.load_claims([write_claim(body.replace("HEADER\n", header), name)])


@pytest.mark.parametrize("module", [engine, plan, execution, results_mod],
                         ids=lambda m: m.__name__)
def test_public_names(module) -> None:
    for name in module.__all__:
        assert hasattr(module, name)


def test_every_kind_end_to_end(toy_claims, tmp_path: Path) -> None:
    results, _ = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    by_id = {c.id: c for c in results.claims}
    assert {c.kind for c in results.claims} == set(KINDS)
    assert all(c.verdict == "reproduced" and c.as_expected for c in by_id.values()), \
        {k: (c.verdict, c.reason) for k, c in by_id.items()}
    sig = by_id["toy-significant"].evidence
    assert sig.p_value < 0.001 and sig.p_mc_se > 0 and sig.permutations == 20_000
    ns = by_id["toy-not-significant"].evidence
    assert ns.p_value > 0.05 and ns.p_adjusted.holm >= ns.p_value and ns.p_adjusted.bh
    det = by_id["toy-value-deterministic"].evidence
    assert det.deterministic and det.seeds_run == 1 and det.ci == (12.5, 12.5)
    sto = by_id["toy-value-stochastic"].evidence
    assert not sto.deterministic and sto.seeds_run == 12 and sto.n == 24
    assert results.to_json()["format"] == 2 and results.summary.unexpected == 0
    assert results.seeds == Seeds(default={"toy": 15}, override=None, used=(10, 12, 20))
    assert {c.name for c in results.choices} == {"mode"}
    json.dumps(results.to_json(), allow_nan=False)  # strict JSON throughout


def test_runs_table_follows_the_contract(toy_claims, tmp_path: Path) -> None:
    _, runs = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    assert list(runs.columns[:7]) == ["run_id", "claim_ids", "solver", "instance", "params", "seed",
                                      "cache_hit"]
    assert runs.columns[-1] == "path" and "score" in runs.columns
    assert len(set(runs["run_id"])) == len(runs)
    frame = runs.to_pandas()
    const = frame[frame["solver"] == "toy_const"]
    assert const["seed"].isna().all()  # deterministic: one run per map, no seed
    shared = frame[frame["claim_ids"].str.contains(";")]
    assert not shared.empty  # the comparison and the 'all' claim share runs


def test_identical_requests_run_once(write_claim, header) -> None:
    body = """\
    - id: one
      HEADER
      kind: value
      conditions: {m: {solver: toy_normal, maps: [1, 2], seeds: 5}}
      condition: m
      metric: score
      expect: {value: 0.5, tolerance: {absolute: 5}, reason: wide}
    - id: two
      HEADER
      kind: value
      conditions: {other: {solver: toy_normal, maps: [2, 1], seeds: 5}}
      condition: other
      metric: score
      expect: {value: 0.5, tolerance: {absolute: 5}, reason: wide}
    """
    hdr = "\n  ".join(header.strip().splitlines())
    claims = spec.load_claims([write_claim(textwrap.dedent(body).replace("HEADER", hdr))])
    p = plan.plan(claims)
    assert len(p.requests) == 10  # 2 maps x 5 seeds, shared by both claims
    assert plan.plan(claims, seeds=3).requests.__len__() == 6


def test_run_key_depends_on_the_run_only() -> None:
    from audit import registry

    info = registry.get_solver("toy_normal")
    k = plan.run_key(info, "d" * 64, {"mean": 0.0}, 1)
    assert k == plan.run_key(info, "d" * 64, {"mean": 0.0}, 1)
    assert k != plan.run_key(info, "d" * 64, {"mean": 0.0}, 2)
    assert k != plan.run_key(info, "e" * 64, {"mean": 0.0}, 1)
    import dataclasses

    bumped = dataclasses.replace(info, version="2")
    assert k != plan.run_key(bumped, "d" * 64, {"mean": 0.0}, 1)


INCONCLUSIVE = """\
HEADER
id: toy-inconclusive
kind: value
seeds: 5
conditions: {m: {solver: toy_normal, maps: [1]}}
condition: m
metric: score
expect: {value: 0.0, tolerance: {absolute: 0.05}, reason: a tight band}
"""

ERRORED = """\
HEADER
id: toy-error
kind: value
conditions: {m: {solver: toy_fail, maps: [1], seeds: 2}}
condition: m
metric: score
expect: {value: 0.0, tolerance: {absolute: 1}, reason: anything}
"""


def test_inconclusive_says_how_many_seeds_would_decide(write_claim, header, tmp_path) -> None:
    results, _ = engine.verify(_claim(write_claim, header, INCONCLUSIVE), cache=Cache(tmp_path),
                               jobs=1)
    (c,) = results.claims
    assert c.verdict == "inconclusive" and not c.as_expected
    assert "straddles" in c.reason
    assert c.evidence.seeds_needed is None or c.evidence.seeds_needed > 5


def test_an_error_in_one_claim_leaves_the_others(write_claim, header, toy_claims,
                                                  tmp_path) -> None:
    bad = _claim(write_claim, header, ERRORED)
    results, runs = engine.verify([*bad, *toy_claims[:2]], cache=Cache(tmp_path), jobs=1)
    by_id = {c.id: c for c in results.claims}
    assert by_id["toy-error"].verdict == "error"
    assert "toy solver failed on purpose" in by_id["toy-error"].error
    assert all(c.verdict == "reproduced" for k, c in by_id.items() if k != "toy-error")
    assert all(e is not None for e, s in zip(runs["error"], runs["solver"], strict=True)
               if s == "toy_fail")
    # Failed runs are not cached: a second verification tries them again.
    again, _ = engine.verify(bad, cache=Cache(tmp_path), jobs=1)
    assert again.cache.misses == 2


def test_timeout_gives_error_for_that_claim(write_claim, header, tmp_path) -> None:
    body = """\
HEADER
id: toy-slow
kind: value
conditions: {m: {solver: toy_slow, maps: [1], params: {seconds: 5.0}}}
condition: m
metric: score
expect: {value: 1.0, tolerance: {absolute: 0.1}, reason: exact}
"""
    results, _ = engine.verify(_claim(write_claim, header, body), cache=Cache(tmp_path), jobs=1,
                               timeout=0.3)
    (c,) = results.claims
    assert c.verdict == "error" and "0.3 s" in c.error


def test_second_run_is_all_cache_hits(toy_claims, tmp_path: Path) -> None:
    first, r1 = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    second, r2 = engine.verify(toy_claims, cache=Cache(tmp_path), jobs=1)
    assert first.cache.hits == 0 and second.cache.misses == 0
    assert all(r2["cache_hit"]) and not any(r1["cache_hit"])
    assert _numbers(first) == _numbers(second)


def test_backends_give_identical_numbers(toy_claims, tmp_path: Path) -> None:
    from distributed import LocalCluster

    serial, _ = engine.verify(toy_claims, cache=Cache(enabled=False), jobs=1)
    local, _ = engine.verify(toy_claims, cache=Cache(enabled=False), jobs=2)
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        dask, _ = engine.verify(toy_claims, cache=Cache(enabled=False),
                                scheduler=cluster.scheduler_address)
    assert _numbers(serial) == _numbers(local) == _numbers(dask)


def test_a_claims_numbers_do_not_depend_on_its_neighbours(toy_claims) -> None:
    alone, _ = engine.verify([c for c in toy_claims if c.id == "toy-significant"],
                             cache=Cache(enabled=False), jobs=1)
    together, _ = engine.verify(list(reversed(toy_claims)), cache=Cache(enabled=False), jobs=1)
    a = alone.claims[0]
    b = next(c for c in together.claims if c.id == "toy-significant")
    for key in ("statistic", "p_value", "p_interval"):
        assert getattr(a.evidence, key) == getattr(b.evidence, key)


def test_a_claim_is_evaluated_as_soon_as_its_runs_are_done(toy_claims, tmp_path,
                                                          monkeypatch) -> None:
    # Each claim is worked out once its last run is in, while the other chunks still run
    # (before: every claim waited for the last run of all), and its result, findings and
    # cache entry are those of evaluating it after the last run.
    timeline: list[str] = []
    real_chunk, real_one = execution._run_chunk, evaluation._evaluate_one

    def chunk(*args, **kwargs):
        timeline.append("chunk")
        return real_chunk(*args, **kwargs)

    def one(cp, *args, **kwargs):
        timeline.append(cp.claim.id)
        return real_one(cp, *args, **kwargs)

    monkeypatch.setattr(execution, "_run_chunk", chunk)
    monkeypatch.setattr(evaluation, "_evaluate_one", one)
    early, _ = engine.verify(toy_claims, cache=Cache(tmp_path / "a"), jobs=1,
                             sensitivity=True)
    assert sorted(c for c in timeline if c != "chunk") == sorted(c.id for c in toy_claims)
    last_chunk = max(i for i, c in enumerate(timeline) if c == "chunk")
    assert any(c != "chunk" for c in timeline[:last_chunk])  # one before the last chunk
    monkeypatch.setattr(engine, "EarlyEvaluation", _NoEarlyEvaluation)
    after, _ = engine.verify(toy_claims, cache=Cache(tmp_path / "b"), jobs=1, sensitivity=True)
    assert _numbers(early) == _numbers(after)
    entries = [sorted(p.read_bytes() for p in (tmp_path / side / "results").rglob("*.json"))
               for side in ("a", "b")]
    assert entries[0] == entries[1] and entries[0]


class _NoEarlyEvaluation(evaluation.EarlyEvaluation):
    """An EarlyEvaluation that waits for the last run: every claim worked out afterwards."""

    def ready(self, records, finished) -> None:
        return None


def test_batch_is_used_and_a_failing_batch_falls_back() -> None:
    calls = []

    def fn(m, *, seed, k=1):
        return {"v": seed * k}

    def batch(maps, seeds, k=1):
        calls.append(len(seeds))
        return [{"v": s * k} for s in seeds]

    def broken(maps, seeds, k=1):
        raise RuntimeError("no batch today")

    items = [(f"{i:064x}", {}, i) for i in range(4)]
    good = execution._run_chunk(fn, batch, {"k": 2}, items, None)
    assert calls == [4] and [r[1]["v"] for r in good] == [0, 2, 4, 6]
    assert [r[1] for r in execution._run_chunk(fn, broken, {"k": 2}, items, None)] == \
        [r[1] for r in good]


def test_chunks_give_each_worker_many_runs() -> None:
    reqs = [plan.RunRequest(f"{i:064x}", "s", 1, "m", "d", {"a": i % 2}, i) for i in range(100)]
    chunks = execution._chunks(reqs, jobs=2)
    assert all(len({c.params["a"] for c in chunk}) == 1 for chunk in chunks)
    assert 8 <= len(chunks) <= 10 and sum(map(len, chunks)) == 100


def _costed(monkeypatch: pytest.MonkeyPatch, name: str, cost: Any, batch: Any = None) -> None:
    """Register a throwaway solver `name` with a scheduling cost, for this test only."""
    info = registry.SolverInfo(name, lambda m, *, seed=None, **p: {"v": 1.0}, "toy", False,
                               metrics=("v",), batch=batch, cost=cost)
    monkeypatch.setitem(registry._solvers, name, info)


def test_chunks_start_the_costliest_runs_first(monkeypatch: pytest.MonkeyPatch) -> None:
    # Issue 19: the DQN's runs (declared costly, no batch call) were one chunk handed out
    # last, so a cold verification waited on them; they must go first, one or few a chunk.
    _costed(monkeypatch, "sched_cheap", lambda p: 0.01, batch=lambda ms, ss, **p: [])
    _costed(monkeypatch, "sched_dear", lambda p: 1.0 * p["episodes"] / 1000)
    cheap = [plan.RunRequest(f"a{i:063x}", "sched_cheap", 1, "m", "d", {}, i)
             for i in range(40)]
    dear = [plan.RunRequest(f"b{i:063x}", "sched_dear", 1, "m", "d", {"episodes": 1000}, i)
            for i in range(20)]
    chunks = execution._chunks(cheap + dear, jobs=2)
    assert sum(map(len, chunks)) == 60
    assert all(r.solver == "sched_dear" for chunk in chunks[:20] for r in chunk)
    assert all(len(chunk) == 1 for chunk in chunks if chunk[0].solver == "sched_dear")
    # A batched group stays in large chunks (its batch call amortises per-run overhead).
    assert [len(c) for c in chunks if c[0].solver == "sched_cheap"] == [40]
    costs = [len(c) * (1.0 if c[0].solver == "sched_dear" else 0.01) for c in chunks]
    assert costs == sorted(costs, reverse=True)


@pytest.mark.parametrize("cost", [lambda p: 1 / 0, lambda p: float("nan"), lambda p: -1.0,
                                  lambda p: "many"])
def test_a_broken_cost_estimate_falls_back(monkeypatch: pytest.MonkeyPatch, cost: Any) -> None:
    _costed(monkeypatch, "sched_broken", cost)
    info = registry.get_solver("sched_broken")
    assert execution._run_cost(info, {}) == execution.DEFAULT_RUN_COST


def test_declared_costs_put_the_dqn_before_q_learning() -> None:
    dqn, ql = plugins.get_solver("dqn"), plugins.get_solver("q_learning")  # loads the domains
    assert execution._run_cost(dqn, dict(dqn.defaults)) > 20 * execution._run_cost(
        ql, dict(ql.defaults))
    assert execution._run_cost(ql, {**ql.defaults, "episodes": 20_000}) > execution._run_cost(
        ql, dict(ql.defaults))


def test_write_results_fallback(toy_claims, tmp_path: Path) -> None:
    results, runs = engine.verify(toy_claims[:1], cache=Cache(tmp_path / "c"), jobs=1)
    paths = results_mod.write_results(results, runs, tmp_path / "out")
    assert [p.name for p in paths] == ["results.json", "runs.csv"]
    assert json.loads(paths[0].read_text())["claims"][0]["id"] == toy_claims[0].id
    assert Results.from_json(json.loads(paths[0].read_text())) == results
    assert paths[1].read_text().startswith(
        "run_id,claim_ids,solver,instance,params,seed,cache_hit")


PART_ERROR = """\
HEADER
id: toy-part-error
kind: all
conditions:
  undefined: {solver: toy_const, maps: [1], params: {value: .nan}}
  fine: {solver: toy_const, maps: [1]}
metric: score
parts:
  - kind: value
    label: undefined
    condition: undefined
    expect: {value: 1, tolerance: {absolute: 1}, reason: x}
  - kind: value
    label: decided
    condition: fine
    expect: {value: BAND, tolerance: {absolute: 0.1}, reason: x}
"""


@pytest.mark.parametrize(("band", "verdict"), [(0.0, "not reproduced"), (12.5, "error")])
def test_a_part_that_cannot_be_evaluated_does_not_hide_a_deciding_part(
        write_claim, header, tmp_path, band, verdict) -> None:
    body = PART_ERROR.replace("BAND", str(band))
    results, _ = engine.verify(_claim(write_claim, header, body), cache=Cache(tmp_path), jobs=1)
    (c,) = results.claims
    assert c.verdict == verdict, c.reason
    parts = {p.label: p for p in c.evidence.parts}
    assert parts["undefined"].verdict == "error"
    assert "must be finite" in parts["undefined"].reason
    if verdict == "error":
        assert "undefined:" in c.error


MISSING = """\
HEADER
id: toy-missing
kind: value
conditions: {m: {solver: toy_const, maps: [1, 2], params: {value: VALUE}}}
condition: m
metric: score
missing: MISSING
expect: {value: 10, tolerance: {absolute: 100}, reason: x}
"""


def test_missing_drop_pools_the_maps_that_have_values(write_claim, header, tmp_path) -> None:
    one_undefined = MISSING.replace("VALUE", "10, undefined_on: 2")
    results, _ = engine.verify(_claim(write_claim, header, one_undefined.replace(
        "MISSING", "drop")), cache=Cache(tmp_path), jobs=1)
    (c,) = results.claims
    # One of its two runs dropped: more than MAX_DROPPED_SHARE, so it rests on too little.
    assert c.verdict == "inconclusive" and c.evidence.dropped_runs == 1
    assert "1 of 2 runs" in c.reason
    results, _ = engine.verify(_claim(write_claim, header, one_undefined.replace(
        "MISSING", "error")), cache=Cache(tmp_path), jobs=1)
    assert results.claims[0].verdict == "error"
    undefined = MISSING.replace("VALUE", ".nan")
    for mode in ("drop", "error"):
        body = undefined.replace("MISSING", mode)
        results, _ = engine.verify(_claim(write_claim, header, body), cache=Cache(tmp_path),
                                   jobs=1)
        (c,) = results.claims
        assert c.verdict == "error" and "must be finite" in c.error


def test_commit_is_the_claims_folders_not_the_packages(tmp_path: Path) -> None:
    import shutil
    import subprocess

    repo = tmp_path / "paper"
    repo.mkdir()
    shutil.copy(TOY / "value.yaml", repo / "value.yaml")

    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True,
                              text=True).stdout.strip()

    git("init", "-q")
    git("-c", "user.email=a@b", "-c", "user.name=a", "commit", "-q", "--allow-empty", "-m", "x")
    git("add", "value.yaml")
    git("-c", "user.email=a@b", "-c", "user.name=a", "commit", "-q", "-m", "claims")
    results, _ = engine.verify(spec.load_claims([repo]), cache=Cache(tmp_path / "c"), jobs=1)
    assert results.environment.git_commit == git("rev-parse", "HEAD")
    (repo / "value.yaml").write_text((repo / "value.yaml").read_text() + "\n")
    results, _ = engine.verify(spec.load_claims([repo]), cache=Cache(tmp_path / "c"), jobs=1)
    assert results.environment.git_commit == git("rev-parse", "HEAD") + "+"


# --------------------------------------------------------------------------- issue 14

TWINS = """\
HEADER
id: ID
kind: comparison
seeds: 6
conditions:
  m: {solver: toy_normal, maps: [1, 2], params: {mean: 5.0}}
  b: {solver: toy_normal, maps: [1, 2], params: {mean: 3.0}}
method: m
baseline: b
difference: absolute
per: pooled
metric: score
aggregate: AGG
expect: {value: 2.5, tolerance: {absolute: 0.6}, reason: x}
"""


def test_the_same_claim_under_other_ids_gets_the_same_numbers(write_claim, header,
                                                               tmp_path) -> None:
    # Before, the statistics' stream was seeded by the claim id: 30 copies got 2 verdicts.
    for agg in ("mean", "median"):  # a t-interval; a bootstrap (resampling)
        loaded = []
        for i in range(6):
            loaded += _claim(write_claim, header,
                             TWINS.replace("ID", f"twin-{agg}-{i}").replace("AGG", agg))
        results, _ = engine.verify(loaded, cache=Cache(enabled=False), jobs=1)
        seen = {json.dumps([c.verdict, c.evidence.ci, c.evidence.aggregate])
                for c in results.claims}
        assert len(seen) == 1, seen


def test_every_run_gets_its_own_stream_from_its_identity() -> None:
    a = plan.run_seed("toy_normal", "d1", {"mean": 0.0}, 0)
    assert a == plan.run_seed("toy_normal", "d1", {"mean": 0.0}, 0)
    others = {plan.run_seed("toy_normal", "d1", {"mean": 0.01}, 0),
              plan.run_seed("toy_normal", "d2", {"mean": 0.0}, 0),
              plan.run_seed("toy_normal", "d1", {"mean": 0.0}, 1),
              plan.run_seed("toy_const", "d1", {"mean": 0.0}, 0)}
    assert a not in others and len(others) == 4
    assert 0 <= a < 2 ** 63 and plan.run_seed("toy_normal", "d1", {}, None) is None


PARAM_ONLY = """\
HEADER
id: param-only
kind: significance
seeds: 10
conditions:
  a: {solver: toy_normal, maps: [1], params: {mean: 0.0}}
  b: {solver: toy_normal, maps: [1], params: {mean: 0.001}}
a: a
b: b
metric: score
expect: significant
"""


def test_conditions_that_differ_in_a_parameter_draw_independent_streams(
        write_claim, header) -> None:
    # A plugin seeding `default_rng(seed)` gave both conditions the same draws (a
    # difference of exactly 0.001 on every seed, p = 0.99) when it received raw seeds.
    claims = _claim(write_claim, header, PARAM_ONLY)
    p = plan.plan(claims)
    ra, rb = (p.claims[0].samples[0][n] for n in ("a", "b"))
    seeds_a = [p.requests[k].solver_seed for k in ra.keys[0]]
    seeds_b = [p.requests[k].solver_seed for k in rb.keys[0]]
    assert not set(seeds_a) & set(seeds_b)
    _, runs = engine.verify(claims, cache=Cache(enabled=False), jobs=1)
    by_solver_params = runs.to_pandas().groupby("params")["score"].apply(list)
    x, y = by_solver_params.iloc[0], by_solver_params.iloc[1]
    assert max(abs(u - v) for u, v in zip(x, y, strict=True)) > 0.1


def test_batched_runs_equal_single_runs_with_derived_seeds(write_claim, header,
                                                          tmp_path) -> None:
    claims = _claim(write_claim, header, PARAM_ONLY)
    p = plan.plan(claims)
    batched = execution.execute(p.requests, p.maps, cache=Cache(enabled=False), jobs=1)
    from audit import registry

    info = registry.get_solver("toy_normal")
    for key, req in p.requests.items():
        single = info.fn(p.maps[req.map_digest], seed=req.solver_seed, **req.params)
        assert batched[key].metrics["score"] == single["score"]


_PARAM_VALUES = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=6)


@settings(max_examples=80, deadline=None)
@given(st.dictionaries(st.text(max_size=8), st.recursive(
           _PARAM_VALUES, lambda kids: st.lists(kids, max_size=3)
           | st.dictionaries(st.text(max_size=4), kids, max_size=3), max_leaves=8),
           max_size=5),
       st.text(max_size=12), st.none() | st.integers(0, 10**6), st.sampled_from(
           ["q_learning", "dqn", "astar"]))
def test_the_run_namer_names_runs_as_run_key_and_run_seed(params, map_digest, seed, solver):
    # Planning names runs with `_RunNamer` (the parameters encoded once per condition);
    # it must give exactly `run_key` and `run_seed`, or every cache entry and seed moves.
    info = registry.get_solver(solver)
    namer = plan._RunNamer(info, params, plan.solver_fingerprint(info))
    assert namer.name(map_digest, seed) == (plan.run_key(info, map_digest, params, seed),
                                            plan.run_seed(info.name, map_digest, params, seed))


def test_the_runs_table_is_the_table_of_its_rows() -> None:
    # The table is built column by column (issue 19), without pandas; it must be exactly
    # the DataFrame of one dict per run, and its CSV that DataFrame's, including a metric
    # named like a base column (given, it wins), one scalar in one run and JSON in another
    # (one column holding both: it was listed twice, each copy filled), and runs without it.
    import pandas as pd

    reqs = {f"{i:064x}": plan.RunRequest(f"{i:064x}", "s", 1, f"m{i}", "d", {"a": i % 2}, i)
            for i in range(4)}
    keys = list(reqs)
    enc = results_mod.EncodedJSON
    records = {
        keys[0]: RunRecord({"x": 1.0, "seconds": 9.0, "p": enc("[1]")}, None, 0.5, True, "c"),
        keys[1]: RunRecord({"x": enc("[2]"), "y": True}, None, 0.25, False, "d"),
        keys[2]: RunRecord(None, "boom", 0.0, False, None),
    }
    table = results_mod.build_runs_table(plan.Plan([], reqs, {}), records)
    rows = []
    for key, req in reqs.items():
        res = records.get(key, RunRecord(None, "not run", 0.0, False))
        rows.append({"run_id": req.run_id, "claim_ids": "", "solver": "s",
                     "instance": req.map_label,
                     "params": json.dumps(req.params, separators=(",", ":")),
                     "seed": req.seed, "cache_hit": res.cache_hit, "instance_digest": "d",
                     "seconds": res.seconds, "error": res.error,
                     **{k: str(v) for k, v in (res.metrics or {}).items()
                        if isinstance(v, results_mod.EncodedJSON)},
                     **{k: v for k, v in (res.metrics or {}).items()
                        if not isinstance(v, results_mod.EncodedJSON)}})
    expected = pd.DataFrame(rows, columns=[*results_mod._BASE_COLUMNS, "x", "y", "p"])
    expected["seed"] = expected["seed"].astype("Int64")
    pd.testing.assert_frame_equal(table.to_pandas(), expected)
    assert table.json_columns == ("p",)
    assert table.to_csv() == expected.to_csv(index=False, lineterminator="\n")


def test_a_metric_is_one_column_whatever_its_values() -> None:
    # Found from outside: a declared number returned as "high" in some runs made runs.csv's
    # header `...,regret,regret`. A number in some run makes it a scalar column holding the
    # others' JSON text; JSON text and nulls only keep it a (hidden) non-scalar output.
    reqs = {f"{i:064x}": plan.RunRequest(f"{i:064x}", "s", 1, f"m{i}", "d", {}, i)
            for i in range(3)}
    keys = list(reqs)
    scalarise = execution._scalarise
    records = {keys[0]: RunRecord(scalarise({"regret": "high", "route": None}), None, 0, False),
               keys[1]: RunRecord(scalarise({"regret": 4.0, "route": [[0, 1]]}), None, 0, False),
               keys[2]: RunRecord(scalarise({"regret": 2, "route": None}), None, 0, False)}
    table = results_mod.build_runs_table(plan.Plan([], reqs, {}), records)
    assert table.columns[-2:] == ("regret", "route")
    assert len(set(table.columns)) == len(table.columns)
    assert table["regret"] == ('"high"', 4.0, 2) and table.json_columns == ("route",)
    assert table["route"] == (None, "[[0,1]]", None)
    assert table.to_csv().splitlines()[1].endswith(',"""high""",')
