"""The audit engine: plan runs from claims, execute them (cached, in parallel), decide verdicts.

`plan` turns claims into `RunRequest`s, sharing identical requests across claims.
`execute` looks each request up in the cache, groups the misses by (solver, params) into
chunks of many runs each, and runs the chunks in-process, on local processes (joblib loky)
or on a Dask cluster. A run's random stream depends on its own (solver, map, params, seed)
only, so every backend gives the same numbers. `verify` does both, evaluates each claim in
isolation (an exception gives that claim `error`), runs the checks and returns the
results dict of docs/architecture.md with the tidy runs table.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import math
import os
import platform
import re
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from audit import __version__, plugins, registry
from audit.cache import Cache, canonical_json, code_fingerprint, digest, to_jsonable
from audit.claims import LoadedClaim, blocks
from audit.errors import AuditError, ClaimTimeout, EvaluationError, RunFailed, UsageError
from audit.plan import Variant, capabilities, plan_variants

__all__ = [
    "DEFAULT_RUN_COST",
    "RESULTS_FORMAT",
    "SEED_STREAM",
    "ClaimEvaluated",
    "ClaimPlan",
    "Plan",
    "ProgressEvent",
    "ResolvedCondition",
    "RunRequest",
    "RunsProgress",
    "Variant",
    "build_runs_table",
    "check_workers",
    "claim_result_key",
    "evaluate_claim",
    "execute",
    "plan",
    "resolve_jobs",
    "run_identity",
    "run_key",
    "run_seed",
    "sanitize",
    "solver_fingerprint",
    "usable_cores",
    "verify",
    "write_results",
]

RESULTS_FORMAT = 1


# --------------------------------------------------------------------------- progress events
# The engine reports what it is doing through these events and never prints: the CLI draws a
# bar on a terminal and writes lines elsewhere, the pytest plugin ignores them.

@dataclass(frozen=True)
class RunsProgress:
    """Runs done so far; `remaining` names the claims whose runs are still running."""

    done: int
    total: int
    finished: tuple[str, ...] = ()  # run keys finished since the previous event
    remaining: tuple[tuple[str, int], ...] = ()  # (claim id, runs left), claims with any left


@dataclass(frozen=True)
class ClaimEvaluated:
    """One claim's verdict decided (`index` of `count`, counting from 1)."""

    claim_id: str
    verdict: str
    expected_verdict: str
    as_expected: bool
    seconds: float  # its evaluation plus the compute time of the runs it needed (not cached)
    index: int
    count: int
    cached: bool = False  # the verdict came from the claim-result cache


ProgressEvent = RunsProgress | ClaimEvaluated
ProgressFn = Callable[[ProgressEvent], None]


# --------------------------------------------------------------------------- planning

@dataclass(frozen=True)
class RunRequest:
    """One run: a solver on one map with fully resolved parameters and one seed."""

    key: str
    solver: str
    map_spec: Any
    map_label: str
    map_digest: str
    params: dict[str, Any]
    seed: int | None  # the seed index 0..n-1 (None: a deterministic solver's one run)
    solver_seed: int | None = None  # what the solver receives: `run_seed` of the run

    @property
    def run_id(self) -> str:
        """Return the short run id shown in tables."""
        return self.key[:16]


@dataclass
class ResolvedCondition:
    """A claim's condition with its solver, merged parameters, maps and seeds resolved."""

    name: str
    solver: str
    info: registry.SolverInfo
    params: dict[str, Any]
    pinned: frozenset[str]  # parameters the claim file sets explicitly
    maps: list[Any]
    labels: list[str]
    digests: list[str]
    seeds: list[int | None]
    keys: list[list[str]] = field(default_factory=list)  # per map, per seed
    source: str = ""  # the claim file's condition this one derives from

    def all_keys(self) -> list[str]:
        """Return every run key of this condition."""
        return [k for per_map in self.keys for k in per_map]


@dataclass
class ClaimPlan:
    """Everything needed to evaluate one claim once its runs are done."""

    claim: LoadedClaim
    samples: list[dict[str, ResolvedCondition]]  # per block: sample name -> condition
    variants: list[Variant] = field(default_factory=list)
    error: str | None = None
    # Every condition of the claim file, resolved, in its order (figures draw those no
    # block reads too, e.g. a condition shown for contrast).
    conditions: dict[str, ResolvedCondition] = field(default_factory=dict)

    def run_keys(self, *, variants: bool = True) -> list[str]:
        """Return the run keys of the claim's blocks (and of its variants)."""
        out: list[str] = []
        for per_block in self.samples:
            for cond in per_block.values():
                out.extend(cond.all_keys())
        if variants:
            for v in self.variants:
                for per_block in v.replace:
                    for cond in per_block.values():
                        out.extend(cond.all_keys())
        return list(dict.fromkeys(out))


@dataclass
class Plan:
    """Run requests deduplicated across claims, and the per-claim plans that use them."""

    claims: list[ClaimPlan]
    requests: dict[str, RunRequest]
    maps: dict[str, Any]  # map digest -> map object
    seeds_override: int | None = None

    def claim_ids_by_key(self) -> dict[str, list[str]]:
        """Return, per run key, the ids of the claims that need it."""
        out: dict[str, list[str]] = {}
        for cp in self.claims:
            for k in cp.run_keys():
                out.setdefault(k, []).append(cp.claim.id)
        return out


def run_identity(info: registry.SolverInfo, map_digest: str, params: dict[str, Any],
                 seed: int | None) -> str:
    """Return what a run is, whatever code runs it: solver name, map content, params, seed.

    No code fingerprint or version: a run's identity (and whatever is derived from it)
    stays the same when its solver's code is edited; only its cache key changes.
    """
    return digest({"solver": info.name, "map": map_digest, "params": params, "seed": seed})


# The solver contract's one source of randomness (docs/architecture.md): a run's `seed` is
# derived from the run's identity alone (solver name, map content digest, parameters, seed
# index), never from code or package versions, so two conditions that differ only in a
# parameter draw independent streams, and one run draws the same stream on every backend.
SEED_STREAM = "int(sha256(canonical JSON of solver, map digest, params, seed index)[:8]) >> 1"


def run_seed(solver: str, map_digest: str, params: dict[str, Any],
             seed: int | None) -> int | None:
    """Return the 63-bit seed a solver receives for seed index `seed` (None stays None).

    The solver's `np.random.default_rng(seed)` (or `SeedSequence(seed)`) then hashes it
    into its stream, so that is a SeedSequence whose entropy is the run identity's hash.
    """
    if seed is None:
        return None
    h = hashlib.sha256(canonical_json({"solver": solver, "map": map_digest, "params": params,
                                       "seed": seed}).encode("utf-8")).digest()
    return int.from_bytes(h[:8], "big") >> 1  # non-negative in a signed 64-bit integer too


def run_key(info: registry.SolverInfo, map_digest: str, params: dict[str, Any],
            seed: int | None) -> str:
    """Return the cache address of a run: its identity and the code that computes it."""
    return digest({"run": run_identity(info, map_digest, params, seed),
                   "solver_version": info.version, "code": solver_fingerprint(info),
                   "audit_version": __version__, "seed_stream": SEED_STREAM})


def solver_fingerprint(info: registry.SolverInfo) -> str:
    """Return the fingerprint of the code a solver's runs execute (`cache.code_fingerprint`)."""
    return code_fingerprint(*sorted({_module_of(f) for f in (info.fn, info.batch)
                                     if f is not None}))


def _module_of(fn: Any) -> str:
    """Return the name of the module that defines a function (through partials, wrappers)."""
    import inspect

    while isinstance(fn, functools.partial):
        fn = fn.func
    with contextlib.suppress(ValueError):  # a wrapper cycle: keep the outermost
        fn = inspect.unwrap(fn)
    return str(getattr(fn, "__module__", None) or type(fn).__module__)


_ENCODE = json.JSONEncoder(sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                           allow_nan=True).encode  # canonical_json of data already plain


class _RunNamer:
    """Name the runs of one condition: `run_key` and `run_seed`, the parameters encoded once.

    Planning names thousands of runs that differ only in map and seed; this writes the
    same canonical JSON as `run_identity`, `run_key` and `run_seed` (a test holds them
    equal), with the condition's part serialised once instead of once per run.
    """

    def __init__(self, info: registry.SolverInfo, params: dict[str, Any], code: str) -> None:
        self.solver = _ENCODE(info.name)
        self.params = canonical_json(params)
        self.key_head = (f'{{"audit_version":{_ENCODE(__version__)},"code":{_ENCODE(code)},'
                         f'"run":')
        self.key_tail = (f',"seed_stream":{_ENCODE(SEED_STREAM)},'
                         f'"solver_version":{_ENCODE(info.version)}}}')

    def name(self, map_digest: str, seed: int | None) -> tuple[str, int | None]:
        """Return (run key, solver seed) of the run on `map_digest` with seed index `seed`."""
        identity_text = (f'{{"map":{_ENCODE(map_digest)},"params":{self.params},'
                         f'"seed":{_ENCODE(seed)},"solver":{self.solver}}}')
        h = hashlib.sha256(identity_text.encode("ascii"))
        identity = h.hexdigest()
        key = hashlib.sha256((self.key_head + _ENCODE(identity) + self.key_tail)
                             .encode("ascii")).hexdigest()
        solver_seed = None if seed is None else int.from_bytes(h.digest()[:8], "big") >> 1
        return key, solver_seed


class _Planner:
    """Resolve conditions once each, loading each map once, registering every request."""

    def __init__(self, seeds_override: int | None) -> None:
        self.seeds_override = seeds_override
        self.requests: dict[str, RunRequest] = {}
        self.maps: dict[str, Any] = {}
        self._map_cache: dict[tuple[str, str], tuple[Any, str, str]] = {}
        self._fingerprints: dict[str, str] = {}

    def load_map(self, domain: registry.DomainInfo, spec: Any) -> tuple[Any, str, str]:
        """Return (map object, digest, label) of a map spec, loading it once."""
        ck = (domain.name, canonical_json(spec))
        if ck not in self._map_cache:
            obj = domain.load_map(spec)
            d = str(domain.map_digest(obj))
            self._map_cache[ck] = (obj, d, str(domain.map_label(spec)))
            self.maps.setdefault(d, obj)
        return self._map_cache[ck]

    def resolve(self, name: str, cond: Any, claim: Any,
                override: dict[str, Any] | None = None) -> ResolvedCondition:
        """Resolve one condition (with parameter overrides) and register its requests."""
        info = plugins.get_solver(cond.solver)
        domain = plugins.get_domain(info.domain)
        params = {**dict(info.defaults), **cond.params, **(override or {})}
        if info.deterministic:
            seeds: list[int | None] = [None]  # seeds are ignored: one run per map
        else:
            n = (self.seeds_override or cond.seeds or claim.seeds
                 or plugins.default_seeds(info.domain))
            seeds = list(range(n))
        rc = ResolvedCondition(name, cond.solver, info, params, frozenset(cond.params), [], [],
                               [], seeds, source=name)
        namer = _RunNamer(info, params, self._fingerprint(info))
        for spec in cond.instances:
            _, d, label = self.load_map(domain, spec)
            rc.maps.append(spec)
            rc.labels.append(label)
            rc.digests.append(d)
            per_map = []
            for s in seeds:
                key, solver_seed = namer.name(d, s)
                per_map.append(key)
                if key not in self.requests:
                    self.requests[key] = RunRequest(key, cond.solver, spec, label, d, params, s,
                                                    solver_seed)
            rc.keys.append(per_map)
        return rc

    def _fingerprint(self, info: registry.SolverInfo) -> str:
        """Return `solver_fingerprint(info)`, worked out once per solver per plan."""
        if info.name not in self._fingerprints:
            self._fingerprints[info.name] = solver_fingerprint(info)
        return self._fingerprints[info.name]

    def with_params(self, rc: ResolvedCondition, claim: Any, name: str,
                    override: dict[str, Any]) -> ResolvedCondition:
        """Return a copy of a resolved condition with some parameters replaced."""
        source = rc.source or rc.name
        cond = claim.conditions[source]
        out = self.resolve(source, cond, claim, {**_overrides(rc, cond), **override})
        out.name = name
        return out


def _overrides(rc: ResolvedCondition, cond: Any) -> dict[str, Any]:
    """Return the parameters of a resolved condition that differ from its claim file's."""
    base = {**dict(rc.info.defaults), **cond.params}
    return {k: v for k, v in rc.params.items() if base.get(k) != v}


def _block_samples(planner: _Planner, claim: Any, block: Any,
                   base: dict[str, ResolvedCondition]) -> dict[str, ResolvedCondition]:
    """Return the conditions a block reads, by the sample name `evaluate_block` expects."""
    if block.kind == "consistency":
        return {}
    if block.kind == "sensitivity":
        rc = base[block.condition]
        p, (sx, sy) = block.parameter, block.settings
        return {
            "x": planner.with_params(rc, claim, f"{rc.name} ({p}={sx!r})", {p: sx}),
            "y": planner.with_params(rc, claim, f"{rc.name} ({p}={sy!r})", {p: sy}),
        }
    if block.kind == "value":
        names = [block.condition]
    elif block.kind == "comparison":
        names = [block.method, *([block.baseline] if isinstance(block.baseline, str)
                                 else block.baseline)]
    else:
        names = [block.a, block.b]
    return {n: base[n] for n in names}


def plan(claims: Sequence[LoadedClaim], *, seeds: int | None = None,
         sensitivity: bool = False) -> Plan:
    """Turn claims into deduplicated run requests and per-claim evaluation plans."""
    if seeds is not None and not 1 <= seeds <= 1000:
        raise UsageError(f"'--seeds' must be between 1 and 1000 (got {seeds!r})")
    planner = _Planner(seeds)
    out: list[ClaimPlan] = []
    for lc in claims:
        claim = lc.spec
        try:
            base = {name: planner.resolve(name, cond, claim)
                    for name, cond in claim.conditions.items()}
            samples = [_block_samples(planner, claim, block, base) for _, block in blocks(claim)]
            cp = ClaimPlan(lc, samples, conditions=base)
            cp.variants = plan_variants(cp, planner, sensitivity=sensitivity)
        except Exception as exc:  # a map or solver that fails at planning: this claim only
            cp = ClaimPlan(lc, [], error=_describe(exc))
        out.append(cp)
    return Plan(out, planner.requests, planner.maps, seeds)


def _describe(exc: BaseException) -> str:
    """Return an exception as one line `Type: message`."""
    msg = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__


# --------------------------------------------------------------------------- execution

@contextlib.contextmanager
def _deadline(seconds: float | None) -> Iterator[None]:
    """Raise ClaimTimeout inside the block after `seconds` (main thread, POSIX only)."""
    usable = (seconds is not None and seconds > 0 and hasattr(signal, "SIGALRM")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield
        return

    def on_alarm(signum: int, frame: Any) -> None:
        raise ClaimTimeout(f"'run' must finish within {seconds:g} s (got longer)")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


class EncodedJSON(str):
    """A non-scalar metric (a path, a learning curve) held as its compact JSON text.

    The runs table and the run cache store non-scalars as JSON text, so they are encoded
    once, in the worker that made them, and never parsed again by the engine.
    """

    __slots__ = ()


def _is_scalar(value: Any) -> bool:
    """Return whether a metric value is a runs-table column of its own."""
    return (isinstance(value, bool | int | float) or value is None) and not isinstance(
        value, EncodedJSON)


def _scalarise(metrics: Any) -> dict[str, Any]:
    """Return a solver's metrics dict as JSON-friendly values, or raise if it is not a dict.

    Scalars stay as they are; every other value becomes its `EncodedJSON` text.
    """
    if not isinstance(metrics, dict):
        raise TypeError(f"'metrics' must be a dict (got {type(metrics).__name__})")
    if not metrics:  # cached, it would be refused as damaged on every read
        raise TypeError("'metrics' must be a non-empty dict (got {})")
    return {k: v if _is_scalar(v) or isinstance(v, EncodedJSON)
            else EncodedJSON(json.dumps(v, separators=(",", ":")))
            for k, v in to_jsonable(metrics).items()}


def _run_record(metrics: dict[str, Any]) -> dict[str, Any]:
    """Return the cache's form of a run's metrics: scalars, and non-scalars as JSON text."""
    return {"metrics": {k: v for k, v in metrics.items() if not isinstance(v, EncodedJSON)},
            "metrics_json": {k: str(v) for k, v in metrics.items()
                             if isinstance(v, EncodedJSON)}}


def _check_run_record(payload: dict[str, Any]) -> None:
    """Raise ValueError unless a cached payload is a run record `execute` can serve.

    Scalars are numbers, booleans or null; non-scalars are JSON text in `metrics_json`
    (or, in records written before that, JSON data in `metrics`), never a bare string.
    """
    scalars, encoded = payload.get("metrics"), payload.get("metrics_json", {})
    if not isinstance(scalars, dict):
        raise ValueError(f"'metrics' must be an object (got {type(scalars).__name__})")
    if not isinstance(encoded, dict):
        raise ValueError(f"'metrics_json' must be an object (got {type(encoded).__name__})")
    if not scalars and not encoded:
        raise ValueError("'metrics' must name some metric (got none)")
    for name, value in scalars.items():
        if isinstance(value, str):
            raise ValueError(f"'metrics.{name}' must be a number or null (got {value!r:.40})")
    for name, value in encoded.items():
        if not isinstance(value, str):
            raise ValueError(f"'metrics_json.{name}' must be JSON text (got {value!r:.40})")
    seconds = payload.get("seconds", 0.0)
    if (isinstance(seconds, bool) or not isinstance(seconds, int | float)
            or not math.isfinite(seconds) or seconds < 0):
        raise ValueError(f"'seconds' must be a non-negative number (got {seconds!r:.40})")


def _from_record(payload: dict[str, Any]) -> dict[str, Any]:
    """Return the metrics of a cached run record (checked by `_check_run_record`)."""
    encoded = payload.get("metrics_json", {})
    return {**payload["metrics"], **{k: EncodedJSON(v) for k, v in encoded.items()}}


def _run_chunk(fn: Callable[..., dict], batch: Callable[..., list[dict]] | None,
               params: dict[str, Any], items: list[tuple[str, Any, int | None]],
               timeout: float | None) -> list[tuple[str, dict | None, str | None, float]]:
    """Run many runs of one (solver, params) in a worker; return (key, metrics, error, s)."""
    out: list[tuple[str, dict | None, str | None, float]] = []
    if batch is not None and len(items) > 1:
        start = time.perf_counter()
        try:
            # The limit is per run: a batch that overruns one run's limit is abandoned and its
            # runs are redone one at a time, each under its own limit, so no run gets more.
            with _deadline(timeout):
                results = batch([m for _, m, _ in items], [s for _, _, s in items], **params)
            if len(results) != len(items):
                raise ValueError(f"'batch' must return {len(items)} results (got {len(results)})")
            each = (time.perf_counter() - start) / len(items)
            return [(k, _scalarise(r), None, each) for (k, _, _), r in
                    zip(items, results, strict=True)]
        except (Exception, SystemExit):
            pass  # isolate the failure: fall back to one run at a time
    for key, map_obj, seed in items:
        start = time.perf_counter()
        try:
            with _deadline(timeout):
                metrics = _scalarise(fn(map_obj, seed=seed, **params))
            out.append((key, metrics, None, time.perf_counter() - start))
        except (Exception, SystemExit) as exc:
            # A solver's sys.exit() fails its run, not the verification; KeyboardInterrupt
            # and Interrupted (SIGTERM) still stop everything.
            out.append((key, None, _describe(exc), time.perf_counter() - start))
    return out


# Seconds a run of a solver that declares no `cost` is taken to take: most solvers are cheap.
DEFAULT_RUN_COST = 0.01
# A chunk of a solver without a batch call gains nothing from being long, so it is kept
# short: a long run never waits behind others of its kind while a worker idles.
_UNBATCHED_CHUNK_SECONDS = 1.0


def _run_cost(info: registry.SolverInfo, params: dict[str, Any]) -> float:
    """Return the estimated seconds of one run (the solver's `cost`, else the default)."""
    if info.cost is None:
        return DEFAULT_RUN_COST
    try:
        cost = float(info.cost(params))
    except Exception:  # an estimate only: a broken one must not stop the verification
        return DEFAULT_RUN_COST
    return cost if math.isfinite(cost) and cost > 0 else DEFAULT_RUN_COST


def _solver_or_none(name: str) -> registry.SolverInfo | None:
    """Return the registered solver `name`, or None (its runs then fail in `_run_chunk`)."""
    try:
        return registry.get_solver(name)
    except AuditError:
        return None


def _chunks(misses: list[RunRequest], jobs: int) -> list[list[RunRequest]]:
    """Group misses by (solver, params) and cut them into chunks, the costliest first.

    Each chunk costs at most 1/(4 x workers) of the estimated total (about four chunks per
    worker balance load without paying per-run overhead), and the chunks are handed out
    longest first (LPT scheduling), so the long runs (the DQN, large Q-learning batches)
    start at once and the cheap ones fill in at the end instead of a long run being the
    tail that the whole verification waits for.
    """
    groups: dict[tuple[str, str], list[RunRequest]] = {}
    for r in misses:
        groups.setdefault((r.solver, canonical_json(r.params)), []).append(r)
    infos = {gk: _solver_or_none(group[0].solver) for gk, group in groups.items()}
    costs = {gk: DEFAULT_RUN_COST if infos[gk] is None else
             _run_cost(infos[gk], group[0].params) for gk, group in groups.items()}
    total = sum(costs[gk] * len(g) for gk, g in groups.items())
    target = total / (max(jobs, 1) * 4)
    out: list[tuple[float, list[RunRequest]]] = []
    for gk, group in groups.items():
        each = costs[gk]
        batched = infos[gk] is not None and infos[gk].batch is not None
        limit = target if batched else min(target, _UNBATCHED_CHUNK_SECONDS)
        size = max(1, min(len(group), math.floor(limit / each)))
        for i in range(0, len(group), size):
            piece = group[i : i + size]
            out.append((each * len(piece), piece))
    out.sort(key=lambda cost_chunk: -cost_chunk[0])  # stable: ties keep the plan's order
    return [chunk for _, chunk in out]


def usable_cores() -> int:
    """Return the cores this process may run on (its CPU affinity, else the machine's)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not Linux
        return os.cpu_count() or 1


def resolve_jobs(jobs: int | None) -> int:
    """Return the worker count: `jobs`, or every core when None or 0; never more than the cores.

    More worker processes than cores only add memory (each pays the imports again) and
    contention, never speed, so `--jobs 24` on 2 cores runs 2 workers.
    """
    cores = usable_cores()
    if jobs is None or jobs == 0:
        return cores
    if jobs < 0:
        return max(1, cores + 1 + jobs)  # joblib's convention: -1 = all
    return min(jobs, cores)


def execute(
    requests: dict[str, RunRequest],
    maps: dict[str, Any],
    *,
    cache: Cache,
    jobs: int | None = None,
    scheduler: str | None = None,
    timeout: float | None = None,
    on_progress: ProgressFn | None = None,
    ship_plugins: bool = False,
) -> dict[str, dict[str, Any]]:
    """Run every request not in the cache; return key -> {metrics, error, seconds, cache_hit}.

    On a Dask cluster the workers must import every plugin module the runs need; that is
    checked first (`ship_plugins` uploads the plugins' source to the workers instead).
    """
    results: dict[str, dict[str, Any]] = {}
    misses: list[RunRequest] = []
    for key, req in requests.items():
        found = cache.get_entry(key, _check_run_record)
        payload, checksum = found if found is not None else (None, None)
        metrics = _from_record(payload) if payload is not None else None
        if metrics is not None and any(not _is_scalar(v) for v in payload["metrics"].values()):
            # An entry written before non-scalars were kept as JSON text: rewrite it once.
            metrics = _scalarise(metrics)
            checksum = cache.put(key, {**payload, **_run_record(metrics)})
        if metrics is not None:
            # `checksum` names this run's outcome exactly (figures drawn from it are cached).
            results[key] = {"metrics": metrics, "error": None,
                            "seconds": float(payload.get("seconds", 0.0)), "cache_hit": True,
                            "checksum": checksum}
        else:
            misses.append(req)
    total, done = len(requests), len(results)
    if on_progress:
        on_progress(RunsProgress(done, total, tuple(results)))
    if not misses:
        return results
    n_jobs = resolve_jobs(jobs)
    chunks = _chunks(misses, 1 if scheduler is None and n_jobs == 1 else n_jobs)
    tasks = []
    infos = []
    for chunk in chunks:
        info = plugins.get_solver(chunk[0].solver)
        infos.append(info)
        items = [(r.key, maps[r.map_digest], r.solver_seed) for r in chunk]
        tasks.append((info.fn, info.batch, dict(chunk[0].params), items, timeout))

    def collect(chunk_result: list[tuple[str, dict | None, str | None, float]]) -> None:
        nonlocal done
        for key, metrics, error, seconds in chunk_result:
            results[key] = {"metrics": metrics, "error": error, "seconds": seconds,
                            "cache_hit": False, "checksum": None}
            if metrics is not None:
                req = requests[key]
                results[key]["checksum"] = cache.put(key, {
                    **_run_record(metrics), "seconds": seconds, "solver": req.solver,
                    "map": req.map_label, "map_digest": req.map_digest, "params": req.params,
                    "seed": req.seed, "solver_seed": req.solver_seed})
        done += len(chunk_result)
        if on_progress:
            on_progress(RunsProgress(done, total, tuple(k for k, *_ in chunk_result)))

    if scheduler:
        _execute_dask(tasks, scheduler, n_jobs, collect,
                      modules=plugins.plugin_modules(infos), ship=ship_plugins)
    elif n_jobs == 1 or len(tasks) == 1:
        for t in tasks:
            collect(_run_chunk(*t))
    else:
        from joblib import Parallel, delayed
        from joblib.externals.loky.process_executor import TerminatedWorkerError

        parallel = Parallel(n_jobs=min(n_jobs, len(tasks)), backend="loky",
                            return_as="generator_unordered")
        try:
            for chunk_result in parallel(delayed(_run_chunk)(*t) for t in tasks):
                collect(chunk_result)
        except TerminatedWorkerError:
            # A solver killed its worker (os._exit, a segfault, the OOM killer): run what is
            # left one run per task, so only the runs that kill a worker fail.
            left = [(fn, batch, params, [item], timeout)
                    for fn, batch, params, items, timeout in tasks
                    for item in items if item[0] not in results]
            _run_isolated(left, collect)
    return results


def _run_isolated(tasks: list[tuple], collect: Callable[[list], None]) -> None:
    """Run single-run tasks in a worker process; a dead worker fails only its run."""
    from joblib.externals.loky import get_reusable_executor
    from joblib.externals.loky.process_executor import TerminatedWorkerError

    for task in tasks:
        try:
            collect(get_reusable_executor(max_workers=1).submit(_run_chunk, *task).result())
        except TerminatedWorkerError as exc:
            codes = re.search(r"exit codes of the workers are (\{.*?\})", str(exc))
            why = f"WorkerDied: the worker process running it died{' ' + codes[1] if codes else ''}"
            collect([(key, None, why, 0.0) for key, _, _ in task[3]])


def _import_errors(modules: list[str]) -> dict[str, str]:
    """Return module -> one-line import error, for the modules this process cannot import.

    Run on every Dask worker (`Client.run`) before any task is sent: a task whose solver
    lives in a module a worker lacks fails only as "Error during deserialization".
    """
    import importlib

    out = {}
    for module in modules:
        try:
            importlib.import_module(module)
        except Exception as exc:
            out[module] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    return out


def _ship(client: Any, modules: list[str]) -> None:
    """Upload the source of each plugin's top-level package (or module) to every worker."""
    import importlib
    import tempfile
    import zipfile

    tops = dict.fromkeys(m.split(".")[0] for m in modules)
    tops.pop("audit", None)  # audit itself must be installed on the workers
    with tempfile.TemporaryDirectory(prefix="audit-ship-") as tmp:
        for top in tops:
            mod = importlib.import_module(top)
            origin = Path(getattr(mod, "__file__", "") or "")
            if origin.name == "__init__.py":  # a package: ship it as a zip on sys.path
                archive = Path(tmp) / f"{top}.zip"
                with zipfile.ZipFile(archive, "w") as zf:
                    for f in sorted(origin.parent.rglob("*.py")):
                        zf.write(f, Path(top) / f.relative_to(origin.parent))
                client.upload_file(str(archive))  # load: puts the zip on sys.path
            elif origin.suffix == ".py":
                client.upload_file(str(origin))


def check_workers(client: Any, modules: list[str], *, ship: bool = False) -> None:
    """Fail in one line unless every worker imports `modules` (after shipping, if asked)."""
    if ship:
        _ship(client, modules)
    missing = {w: errs for w, errs in client.run(_import_errors, modules).items() if errs}
    if not missing:
        return
    bad = sorted({m for errs in missing.values() for m in errs})
    first = next(errs[bad[0]] for errs in missing.values() if bad[0] in errs)
    raise UsageError(
        f"'--scheduler' workers must import the plugin module{'s' if len(bad) > 1 else ''} "
        f"{', '.join(bad)} (got {first} on {len(missing)} of "
        f"{len(client.scheduler_info()['workers'])} workers); install the plugin on the "
        f"workers, or pass --ship-plugins to upload its source")


def _execute_dask(tasks: list[tuple], scheduler: str, n_jobs: int,
                  collect: Callable[[list], None], *, modules: Sequence[str] = (),
                  ship: bool = False) -> None:
    """Run chunk tasks on a Dask cluster: `local` starts one, anything else is an address."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as exc:
        raise UsageError(f"'--scheduler' needs dask.distributed installed (got {exc})") from exc
    with contextlib.ExitStack() as stack:
        if scheduler == "local":
            cluster = stack.enter_context(LocalCluster(
                n_workers=n_jobs, threads_per_worker=1, processes=True,
                dashboard_address=None, silence_logs=40))
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(scheduler, timeout="10s"))
            except OSError as exc:
                raise UsageError(f"'--scheduler' must be a reachable Dask scheduler "
                                 f"(got {scheduler!r}: {exc})") from exc
        check_workers(client, list(modules), ship=ship)
        futures = {client.submit(_run_chunk, *t, pure=False): t for t in tasks}
        for fut in as_completed(futures):
            try:
                chunk_result = fut.result()
            except Exception as exc:  # e.g. KilledWorker: this chunk's runs fail, not all
                chunk_result = [(key, None, _describe(exc), 0.0) for key, _, _ in futures[fut][3]]
            collect(chunk_result)


# --------------------------------------------------------------------------- evaluation

def _sample(rc: ResolvedCondition, metric: str, results: dict[str, dict[str, Any]],
            missing: str = "error") -> Any:
    """Return a condition's metric values as a CellSample (runs must have succeeded).

    With ``missing="drop"`` a map whose runs all lack a finite value is left out (its runs
    counted as dropped) instead of making the claim an error.
    """
    import numpy as np

    from audit.verdict import CellSample

    values, ids, labels, dropped, seen_metric = [], [], [], 0, False
    for label, keys in zip(rc.labels, rc.keys, strict=True):
        vals, map_ids = [], []
        for k in keys:
            res = results[k]
            if res["error"] is not None:
                raise RunFailed(f"run {k[:16]} ({rc.solver} on {label}, seed "
                                f"{_seed_text(rc, keys, k)}) failed: {res['error']}")
            v = res["metrics"].get(metric)
            seen_metric = seen_metric or metric in res["metrics"]
            if isinstance(v, bool):
                v = float(v)
            if isinstance(v, int | float) and math.isfinite(v):
                vals.append(float(v))
                map_ids.append(k[:16])
            else:
                dropped += 1
        if not vals:
            if not seen_metric:
                raise EvaluationError(f"'metric' must be returned by {rc.solver} "
                                      f"(got no {metric!r} in its runs)")
            if missing == "drop":
                continue
            raise EvaluationError(f"'{metric}' must be finite in some run on {label} "
                                  f"(got none of {len(keys)})")
        values.append(np.asarray(vals))
        ids.append(map_ids)
        labels.append(label)
    if not values:
        raise EvaluationError(f"'{metric}' must be finite in some run of {rc.name} "
                              f"(got none on any map)")
    declared = rc.info.metric(metric)
    return CellSample(rc.name, rc.info.deterministic, labels, values, ids,
                      [list(rc.seeds) for _ in labels], dropped,
                      declared.kind if declared is not None else "continuous")


def _seed_text(rc: ResolvedCondition, keys: list[str], key: str) -> str:
    """Return the seed of a run key in a condition, as text."""
    return str(rc.seeds[keys.index(key)])


def _outcome_dict(label: str, block: Any, outcome: Any) -> dict[str, Any]:
    """Return the ClaimResult fields an Outcome fills."""
    return {"label": label, "kind": block.kind, "verdict": outcome.verdict,
            "observed": outcome.observed, "published": outcome.published, "band": outcome.band,
            "tolerance": outcome.tolerance, "evidence": outcome.evidence,
            "items": outcome.items, "reason": outcome.reason, "metric": block.metric}


def evaluate_claim(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                   replace: list[dict[str, ResolvedCondition]] | None = None,
                   only: list[int] | None = None) -> list[dict[str, Any]]:
    """Evaluate a claim's blocks from run results; return one outcome dict per block."""
    from audit.verdict import evaluate_block

    claim = cp.claim.spec
    parts = blocks(claim)
    out = []
    for i, (label, block) in enumerate(parts):
        if only is not None and i not in only:
            continue
        conds = {**cp.samples[i], **(replace[i] if replace else {})}
        try:
            missing = getattr(block, "missing", "error")
            samples = {name: _sample(rc, block.metric, results, missing)
                       for name, rc in conds.items()}
            # The statistics' stream comes from the evidence (the samples and the block's
            # expectation), never from the claim's id: `verdict.evidence_rng`.
            outcome = evaluate_block(block, samples)
        except EvaluationError as exc:
            if len(parts) == 1:
                raise
            # One part of an all-of claim that cannot be evaluated must not hide a part
            # that decides the claim; `combine` weighs the error against the others.
            out.append(_error_part(label, block, str(exc)))
            continue
        out.append(_outcome_dict(label, block, outcome))
    if len(parts) > 1 and only is None:
        from audit.verdict import adjust_parts

        adjust_parts(out)
    return out


def _error_part(label: str, block: Any, message: str) -> dict[str, Any]:
    """Return the outcome dict of a part that could not be evaluated."""
    return {"label": label, "kind": block.kind, "verdict": "error", "observed": None,
            "published": None, "band": None, "tolerance": None, "evidence": {}, "items": [],
            "reason": message, "metric": block.metric}


def _claim_result(cp: ClaimPlan, *, plan_obj: Plan) -> dict[str, Any]:
    """Return the ClaimResult skeleton of a claim (before its verdict)."""
    from audit.verdict import expected_of

    lc, claim = cp.claim, cp.claim.spec
    expected, reason = expected_of(claim)
    run_ids = [k[:16] for k in cp.run_keys()]
    return {
        "id": claim.id, "title": claim.title, "kind": claim.kind, "file": lc.file,
        "line": lc.line, "yaml": lc.yaml,
        "source": {"paper": claim.source.paper, "location": claim.source.location},
        "statement": claim.statement, "tags": list(claim.tags),
        "verdict": None, "expected_verdict": expected, "expected_reason": reason,
        "as_expected": False, "observed": None, "published": None, "band": None,
        "tolerance": None, "metric": claim.metric,
        "unit": claim.unit, "evidence": {}, "items": [], "findings": [], "runs": run_ids,
        "figures": [f.model_dump() for f in claim.figures], "error": None, "reason": "",
        "conditions": {
            name: {"solver": c.solver, "label": c.label, "params": c.params,
                   "instances": [to_jsonable(m) for m in c.instances]}
            for name, c in claim.conditions.items()
        },
    }


def _fill(result: dict[str, Any], parts: list[dict[str, Any]], kind: str) -> None:
    """Fill a ClaimResult from its block outcomes (one for simple claims, many for `all`)."""
    from audit.verdict import combine

    if kind != "all":
        p = parts[0]
        for k in ("verdict", "observed", "published", "band", "tolerance", "evidence", "items",
                  "reason"):
            result[k] = p[k]
        result["metric"] = p["metric"] or result["metric"]
        return
    result["verdict"] = combine([p["verdict"] for p in parts])
    result["evidence"] = {
        "parts": parts,
        "deterministic": all(p["evidence"].get("deterministic", True) for p in parts),
        "seeds_run": min((p["evidence"]["seeds_run"] for p in parts
                          if p["evidence"].get("seeds_run") is not None), default=None),
        "n": sum(p["evidence"].get("n") or 0 for p in parts),
    }
    result["items"] = [{**it, "part": p["label"]} for p in parts for it in p["items"]]
    result["reason"] = "; ".join(f"{p['label']}: {p['verdict']}" for p in parts)
    if result["verdict"] == "error":
        result["error"] = "; ".join(f"{p['label']}: {p['reason']}" for p in parts
                                    if p["verdict"] == "error")


def _timeout_error(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                   timeout: float | None) -> str | None:
    """Return why a claim exceeded its time limit, or None."""
    if not timeout:
        return None
    total = sum(results[k]["seconds"] for k in cp.run_keys(variants=False) if k in results)
    if total > timeout:
        return (f"ClaimTimeout: 'runs' must finish within {timeout:g} s per claim "
                f"(got {total:.3g} s)")
    return None


def _evaluate_all(plan_obj: Plan, results: dict[str, dict[str, Any]],
                  timeout: float | None) -> list[dict[str, Any]]:
    """Evaluate every claim in isolation; return its ClaimResult."""
    return [_evaluate_one(cp, plan_obj, results, timeout)[0] for cp in plan_obj.claims]


def _evaluate_one(cp: ClaimPlan, plan_obj: Plan, results: dict[str, dict[str, Any]],
                  timeout: float | None) -> tuple[dict[str, Any], bool]:
    """Evaluate one claim in isolation; return (its ClaimResult, whether it may be cached).

    A result is not cached when an unexpected exception (not an AuditError) made it an
    error: that may not happen again.
    """
    res = _claim_result(cp, plan_obj=plan_obj)
    cacheable = True
    try:
        if cp.error:
            raise RunFailed(cp.error)
        err = _timeout_error(cp, results, timeout)
        if err:
            raise ClaimTimeout(err)
        parts = evaluate_claim(cp, results)
        _fill(res, parts, cp.claim.spec.kind)
        _evaluate_variants(cp, results, res)
    except Exception as exc:  # isolation: this claim errs, the others go on
        msg = str(exc) if isinstance(exc, AuditError) else _describe(exc)
        cacheable = isinstance(exc, AuditError)
        res.update({"verdict": "error", "error": msg, "reason": msg})
    res["as_expected"] = res["verdict"] == res["expected_verdict"]
    return res, cacheable


def _evaluate_variants(cp: ClaimPlan, results: dict[str, dict[str, Any]],
                       res: dict[str, Any]) -> None:
    """Evaluate a claim's variants and store them in its evidence."""
    from audit.verdict import combine

    for v in cp.variants:
        entry: dict[str, Any] = {"label": v.label, **v.meta}
        try:
            parts = evaluate_claim(cp, results, v.replace, v.blocks)
            entry["verdict"] = combine([p["verdict"] for p in parts])
            entry["parts"] = [{k: p[k] for k in ("label", "verdict", "observed", "band",
                                                 "reason", "items")}
                              | {"ci": p["evidence"].get("ci")} for p in parts]
            if len(parts) == 1:
                entry.update({k: parts[0][k] for k in ("observed", "band", "reason", "items")})
                entry["ci"] = parts[0]["evidence"].get("ci")
        except Exception as exc:
            entry.update({"verdict": "error", "error": str(exc) if isinstance(exc, AuditError)
                          else _describe(exc)})
        if v.kind == "matched_baseline":
            res["evidence"].setdefault("matched_baseline", []).append(entry)
        else:
            res["evidence"].setdefault("sensitivity", []).append(entry)


# --------------------------------------------------------------------------- claim-result cache

# A claim's result is a pure function of its spec, its runs' outcomes (named by their run
# keys: the run cache rests on the same premise), the random streams of the statistics and
# the code that evaluates it; the key below names all of them, so a warm verification with
# unchanged claims and runs skips the statistics (and their imports) entirely. The one
# cross-claim step, multiple-testing adjustment, is not cached: `checks.run_checks` redoes
# it from the cached per-claim parts on every verification.
RESULT_CACHE_FORMAT = 1
# How the statistics draw random numbers (`verdict.evidence_rng`): SHA-256 of the block's
# expectation and test settings and of its samples' values seeds a SeedSequence for NumPy's
# default generator. Change it with `evidence_rng`.
STATS_STREAM = "sha256(block expectation, sample values) -> SeedSequence -> PCG64"
# The ClaimResult fields evaluation fills; the others come from the claim file, every time.
_EVALUATED = ("verdict", "observed", "published", "band", "tolerance", "metric", "evidence",
              "items", "reason", "error")
# The modules whose code decides a claim's result (a result cached by other code is stale);
# `code_fingerprint` adds the core modules they import. The solvers' code is named by the
# run keys, the per-claim checks' by their modules.
_EVALUATOR_MODULES = ("audit.engine", "audit.verdict", "audit.stats", "audit.checks")
_STATS_PACKAGES = ("numpy", "scipy", "statsmodels", "pingouin")


def _evaluator_fingerprint() -> dict[str, Any]:
    """Return the fingerprint of the evaluating code and the statistics stack's versions."""
    from importlib.metadata import PackageNotFoundError, version

    from audit import checks

    global _PACKAGES
    if _PACKAGES is None:
        _PACKAGES = {}
        for name in _STATS_PACKAGES:
            try:
                _PACKAGES[name] = version(name)
            except PackageNotFoundError:
                _PACKAGES[name] = None
    # A plugin may register checks after the first verification: name their modules anew.
    fns, family = checks.all_checks()  # the plugins' checks too
    modules = {*_EVALUATOR_MODULES, *(_module_of(fn) for kind, fn in fns.items()
                                      if kind not in family)}
    return {"code": code_fingerprint(*sorted(modules)), "packages": _PACKAGES}


_PACKAGES: dict[str, str | None] | None = None


@functools.cache
def _claim_entry_model() -> Any:
    """Return the pydantic model of a cached claim result (built on first use)."""
    from typing import Annotated, Literal

    from pydantic import BaseModel, ConfigDict, Field

    from audit.verdict import VERDICTS

    Verdict = Literal[VERDICTS]  # type: ignore[valid-type]
    Number = float | None
    Pair = Annotated[list[Number], Field(min_length=2, max_length=2)]
    strict = ConfigDict(strict=True, extra="allow")

    class Evidence(BaseModel):
        # Only what the checks and the report read; the rest is passed through as it is.
        model_config = strict
        ci: Pair | None = None
        p_value: Number = None
        p_adjusted: dict[str, Any] | None = None
        n: int | None = None
        seeds_run: int | None = None
        seeds_needed: int | None = None
        deterministic: bool | None = None
        parts: list[Part] | None = None

    class Part(BaseModel):
        model_config = strict
        label: str
        verdict: Verdict
        evidence: Evidence = Field(default_factory=Evidence)

    class Evaluated(BaseModel):
        model_config = ConfigDict(strict=True, extra="forbid")
        verdict: Verdict
        observed: Number
        published: Number | list[Number]
        band: Pair | None
        tolerance: dict[str, Any] | None
        metric: str | None
        evidence: Evidence
        items: list[dict[str, Any]]
        reason: str
        error: str | None

    class Finding(BaseModel):
        model_config = strict
        kind: str
        message: str

    class Entry(BaseModel):
        model_config = ConfigDict(strict=True, extra="forbid")
        result: Evaluated
        findings: dict[str, list[Finding]]

    Evidence.model_rebuild(_types_namespace={"Part": Part})
    assert set(Evaluated.model_fields) == set(_EVALUATED)
    return Entry


def _check_claim_entry(payload: dict[str, Any]) -> None:
    """Raise ValueError unless a cached payload is a claim result `verify` can serve."""
    _claim_entry_model().model_validate(payload)


def _layout(rc: ResolvedCondition) -> list[Any]:
    """Return what evaluation reads of a resolved condition besides its runs' outcomes."""
    return [rc.name, rc.solver, rc.info.deterministic, rc.labels, rc.seeds, rc.keys,
            capabilities(rc)]


def claim_result_key(cp: ClaimPlan, results: dict[str, dict[str, Any]], *,
                     sensitivity: bool, timeout: float | None) -> str:
    """Return the content address of a claim's evaluated result (see RESULT_CACHE_FORMAT)."""
    from audit import checks

    fns, family = checks.all_checks()
    keys = cp.run_keys()
    return digest({
        "kind": "claim-result", "format": RESULT_CACHE_FORMAT, "audit_version": __version__,
        "claim": cp.claim.spec.model_dump(mode="json"),
        "runs": sorted(keys),
        "blocks": [{n: _layout(rc) for n, rc in per.items()} for per in cp.samples],
        "variants": [[v.kind, v.label, v.meta, v.blocks,
                      [{n: _layout(rc) for n, rc in per.items()} for per in v.replace]]
                     for v in cp.variants],
        "stream": STATS_STREAM, "evaluator": _evaluator_fingerprint(),
        "checks": [k for k in fns if k not in family],
        "sensitivity": sensitivity, "timeout": timeout,
        # A time limit compares the runs' recorded seconds, so they count too.
        "seconds": sum(results[k]["seconds"] for k in keys) if timeout else None,
    })


def _evaluate_cached(plan_obj: Plan, results: dict[str, dict[str, Any]], timeout: float | None,
                     ctx: Any, memo: Cache, *, sensitivity: bool,
                     on_progress: ProgressFn | None = None,
                     ) -> tuple[list[dict[str, Any]], list[dict[str, list[Any]]]]:
    """Return every ClaimResult and its per-claim findings, from `memo` where it has them."""
    from audit import checks

    out, own = [], []
    for index, cp in enumerate(plan_obj.claims, 1):
        started = time.perf_counter()
        key = None
        if memo.enabled and cp.error is None and all(
                k in results and results[k]["error"] is None for k in cp.run_keys()):
            key = claim_result_key(cp, results, sensitivity=sensitivity, timeout=timeout)
        hit = memo.get(key, _check_claim_entry) if key else None
        if hit is not None:
            res = _claim_result(cp, plan_obj=plan_obj)
            res.update(hit["result"])
            res["as_expected"] = res["verdict"] == res["expected_verdict"]
            findings = hit["findings"]
        else:
            res, cacheable = _evaluate_one(cp, plan_obj, results, timeout)
            findings = checks.claim_findings(res, ctx)
            if key and cacheable:
                memo.put(key, {"result": {k: res[k] for k in _EVALUATED},
                               "findings": findings})
        out.append(res)
        own.append(findings)
        if on_progress:
            computed = sum(results[k]["seconds"] for k in cp.run_keys()
                           if k in results and not results[k]["cache_hit"])
            on_progress(ClaimEvaluated(
                cp.claim.id, res["verdict"], res["expected_verdict"], res["as_expected"],
                time.perf_counter() - started + computed, index, len(plan_obj.claims),
                cached=hit is not None))
    return out, own


@contextlib.contextmanager
def _quiet_libraries() -> Iterator[None]:
    """Silence the numerical libraries' warnings while claims are evaluated.

    NumPy's empty-slice and degrees-of-freedom RuntimeWarnings and statsmodels' power-solver
    warnings describe inputs the statistics already handle (a constant sample, a root the
    solver cannot bracket) and say so in the evidence; printed, they only alarm the user.
    Scoped to the evaluation, so a library user's own filters are left as they were.
    """
    with warnings.catch_warnings(), _np_errstate():
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.filterwarnings("ignore", module=r"(numpy|scipy|statsmodels|pingouin)(\.|$)")
        yield


def _np_errstate() -> Any:
    """Return NumPy's errstate ignoring floating-point notes (a nan is handled downstream)."""
    import numpy as np

    return np.errstate(all="ignore")


def _claims_progress(plan_obj: Plan, on_progress: ProgressFn) -> ProgressFn:
    """Return a callback that adds to each RunsProgress the claims whose runs are running."""
    left = {cp.claim.id: set(cp.run_keys()) for cp in plan_obj.claims}
    order = list(left)

    def forward(event: ProgressEvent) -> None:
        if isinstance(event, RunsProgress):
            for keys in left.values():
                keys.difference_update(event.finished)
            event = RunsProgress(event.done, event.total, event.finished,
                                 tuple((c, len(left[c])) for c in order if left[c]))
        on_progress(event)

    return forward


# --------------------------------------------------------------------------- outputs

def build_runs_table(plan_obj: Plan, results: dict[str, dict[str, Any]]) -> Any:
    """Return the tidy runs table: one row per run, one column per scalar metric."""
    import pandas as pd

    by_key = plan_obj.claim_ids_by_key()
    n = len(plan_obj.requests)
    # Built once, column by column (a list per column, never a dict per row): pandas then
    # converts each list in one go.
    cols: dict[str, list[Any]] = {c: [] for c in _BASE_COLUMNS}
    metric_cols: dict[str, list[Any]] = {}
    scalar_cols: dict[str, None] = {}
    json_cols: dict[str, None] = {}
    # The table's content apart from `cache_hit`: each row's run key, labels and the checksum
    # of its stored outcome. Figures drawn from the table are cached under it (None: unknown).
    content: Any = hashlib.sha256()
    params_json: dict[int, str] = {}  # the requests of one condition share one params dict
    missing = {"metrics": None, "error": "not run", "seconds": 0.0, "cache_hit": False}
    for i, (key, req) in enumerate(plan_obj.requests.items()):
        res = results.get(key, missing)
        if id(req.params) not in params_json:
            params_json[id(req.params)] = canonical_json(req.params)
        claim_ids = ";".join(sorted(set(by_key.get(key, ()))))
        cols["run_id"].append(req.run_id)
        cols["claim_ids"].append(claim_ids)
        cols["solver"].append(req.solver)
        cols["instance"].append(req.map_label)
        cols["params"].append(params_json[id(req.params)])
        cols["seed"].append(req.seed)
        cols["cache_hit"].append(bool(res["cache_hit"]))
        cols["instance_digest"].append(req.map_digest)
        cols["seconds"].append(float(res["seconds"]))
        cols["error"].append(res["error"])
        checksum = res.get("checksum")
        if content is not None and (checksum is not None or res["metrics"] is None):
            # canonical_json of these plain strings (and None), without its generic walk
            content.update(_ENCODE([key, claim_ids, req.map_label, res["error"], checksum])
                           .encode("ascii") + b"\n")
        else:
            content = None
        for name, value in (res["metrics"] or {}).items():
            col = metric_cols.get(name)
            if col is None:
                col = metric_cols[name] = [_ABSENT] * n
            if _is_scalar(value):
                scalar_cols.setdefault(name, None)
                col[i] = value
            else:
                json_cols.setdefault(name, None)
                col[i] = (str(value) if isinstance(value, EncodedJSON)
                          else json.dumps(value, separators=(",", ":")))
    data: dict[str, Any] = dict(cols)
    for name, values in metric_cols.items():
        if name in cols:  # a metric named like a base column overrides it where it is given
            data[name] = [b if v is _ABSENT else v for b, v in zip(cols[name], values,
                                                                      strict=True)]
        else:
            data[name] = [math.nan if v is _ABSENT else v for v in values]
    # `instance`: the label of the instance the run used (a map, a task, a dataset).
    # Non-scalar outputs (JSON text) last, in the order solvers first returned them.
    columns = [*_BASE_COLUMNS, *sorted(c for c in scalar_cols if c not in cols), *json_cols]
    df = pd.DataFrame(data, columns=columns)
    df["seed"] = df["seed"].astype("Int64")
    df.attrs["json_columns"] = list(json_cols)
    df.attrs["content_digest"] = None if content is None else content.hexdigest()
    return df


_BASE_COLUMNS = ("run_id", "claim_ids", "solver", "instance", "params", "seed", "cache_hit",
                 "instance_digest", "seconds", "error")
_ABSENT = object()  # a run without this metric (NaN in the table, as pandas fills a gap)


def sanitize(value: Any) -> Any:
    """Return `value` as strict JSON data: NumPy made plain, NaN and infinities as None."""
    return _finite_only(to_jsonable(value))


def _finite_only(value: Any) -> Any:
    """Return JSON data with NaN and infinities replaced by None (one pass, no copying twice)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_only(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_only(v) for v in value]
    return value


def _environment(claims: Sequence[LoadedClaim] = ()) -> dict[str, Any]:
    """Return the versions and machine facts a result depends on."""
    from importlib.metadata import PackageNotFoundError, version

    packages = {}
    core = ("audit", "numpy", "scipy", "pandas", "statsmodels", "pingouin", "pydantic",
            "pyyaml", "joblib", "dask", "distributed", "pluggy")
    # The plugins say which packages their results depend on (DomainInfo.packages).
    for name in dict.fromkeys([*core, *plugins.packages()]):
        try:
            packages[name] = version(name)
        except PackageNotFoundError:
            packages[name] = None
    return {"python": sys.version.split()[0], "platform": platform.platform(),
            "machine": platform.machine(), "cpu_count": os.cpu_count(),
            "git_commit": _git_commit(_claims_folder(claims)), "packages": packages}


def _claims_folder(claims: Sequence[LoadedClaim]) -> Path:
    """Return the folder holding every claim file (the current folder if none)."""
    folders = {str(Path(c.file).resolve().parent) for c in claims}
    return Path(os.path.commonpath(sorted(folders))) if folders else Path.cwd()


def _git_commit(folder: Path) -> str | None:
    """Return the commit the claims were verified at, '+' marking uncommitted claim edits.

    It is the claims' repository that a reader needs (the package may be installed from
    site-packages, where there is no repository to ask).
    """
    import subprocess

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(["git", *args], capture_output=True, text=True, timeout=5,
                                 cwd=folder, check=False)
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if not commit:
        return None
    return commit + ("+" if git("status", "--porcelain", "--", ".") else "")


def _choices(plan_obj: Plan) -> list[dict[str, Any]]:
    """Return the unstated choices of every domain the verification used."""
    names = {rc.info.domain for cp in plan_obj.claims for per in cp.samples
             for rc in per.values()}
    out = []
    for name in sorted(names):
        try:
            domain = plugins.get_domain(name)
        except AuditError:
            continue
        for c in domain.choices():
            out.append({"domain": name, "name": c.name, "value": c.value, "reason": c.reason,
                        "alternatives": list(c.alternatives)})
    return out


def _seeds_used(plan_obj: Plan) -> list[int]:
    """Return the distinct seed counts per instance of the stochastic conditions run."""
    return sorted({len(rc.seeds) for cp in plan_obj.claims for per in cp.samples
                   for rc in per.values() if not rc.info.deterministic})


def _default_seeds(plan_obj: Plan) -> dict[str, int]:
    """Return, per domain of the verification, the seeds per instance it runs by default."""
    names = sorted({rc.info.domain for cp in plan_obj.claims for per in cp.samples
                    for rc in per.values()})
    return {name: plugins.default_seeds(name) for name in names}


def _summary(claims: list[dict[str, Any]]) -> dict[str, Any]:
    """Return verdict counts, expected/unexpected counts and finding counts."""
    counts = {v: 0 for v in ("reproduced", "not reproduced", "inconclusive", "error")}
    findings: dict[str, int] = {}
    for c in claims:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
        for f in c["findings"]:
            findings[f["kind"]] = findings.get(f["kind"], 0) + 1
    expected = sum(1 for c in claims if c["as_expected"])
    return {"counts": counts, "as_expected": expected, "unexpected": len(claims) - expected,
            "findings": findings}


def verify(
    claims: Sequence[LoadedClaim],
    *,
    cache: Cache | None = None,
    jobs: int | None = None,
    seeds: int | None = None,
    scheduler: str | None = None,
    sensitivity: bool = False,
    timeout: float | None = None,
    on_progress: ProgressFn | None = None,
    ship_plugins: bool = False,
    on_figures: Callable[[dict[str, Any]], None] | None = None,
) -> tuple[dict[str, Any], Any]:
    """Plan, execute and evaluate claims; return (results dict, runs DataFrame).

    With `on_figures`, the figure stage runs after the evaluation (`audit.figures.draw`,
    its SVG kept in the cache's `figures` folder) and `on_figures` receives its claim id ->
    rendered figures, which the report takes apart from the results.
    """
    from audit import checks

    start = time.perf_counter()
    cache = cache if cache is not None else Cache()
    damaged = cache.damaged  # the cache may have served earlier verifications
    plan_obj = plan(claims, seeds=seeds, sensitivity=sensitivity)
    if on_progress:
        on_progress = _claims_progress(plan_obj, on_progress)
    results = execute(plan_obj.requests, plan_obj.maps, cache=cache, jobs=jobs,
                      scheduler=scheduler, timeout=timeout, on_progress=on_progress,
                      ship_plugins=ship_plugins)
    runs = build_runs_table(plan_obj, results)
    ctx = checks.CheckContext(runs=runs, plan=plan_obj)
    with _quiet_libraries():
        claim_results, own = _evaluate_cached(plan_obj, results, timeout, ctx,
                                              cache.child("results"), sensitivity=sensitivity,
                                              on_progress=on_progress)
        checks.run_checks(claim_results, ctx, own)
    if on_figures is not None:  # before `out`, whose damaged count includes figure entries
        from audit.figures import draw

        on_figures(draw(plan_obj, results, sanitize(claim_results),
                        cache=cache.child("figures")))
    out = {
        "format": RESULTS_FORMAT,
        "audit_version": __version__,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "wall_time_s": time.perf_counter() - start,
        "environment": _environment(claims),
        "papers": sorted({c["source"]["paper"] for c in claim_results}),
        "seeds": {"default": _default_seeds(plan_obj), "override": seeds,
                  "used": _seeds_used(plan_obj)},
        "choices": _choices(plan_obj),
        "summary": _summary(claim_results),
        "claims": claim_results,
        "cache": {"hits": sum(1 for r in results.values() if r["cache_hit"]),
                  "misses": sum(1 for r in results.values() if not r["cache_hit"]),
                  # Unusable run and claim-result entries met, recomputed and replaced.
                  "damaged": cache.damaged - damaged},
        "sensitivity": sensitivity,
        "calibration": _calibration(),
    }
    return sanitize(out), runs


def _calibration() -> dict[str, Any] | None:
    """Return the statistics' measured calibration (docs/statistics.md), if recorded."""
    from audit.verdict import calibration_summary

    return calibration_summary()


def write_results(results: dict[str, Any], runs: Any, out_dir: str | Path) -> list[Path]:
    """Write results.json and runs.csv into `out_dir` (the fallback without the report)."""
    import json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "results.json", out / "runs.csv"]
    paths[0].write_text(json.dumps(sanitize(results), indent=2, sort_keys=False,
                                   allow_nan=False) + "\n", encoding="utf-8")
    runs.to_csv(paths[1], index=False)
    return paths
