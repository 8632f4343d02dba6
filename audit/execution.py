"""Execution: run the requests the cache does not hold, in-process, on joblib or on Dask.

`execute` looks each request up in the run cache, groups the misses by (solver, params) into
chunks of many runs each (their size and order from the solvers' declared costs, the
costliest first), and runs the chunks in-process, on local processes (joblib loky) or on a
Dask cluster, each run under its time limit. A run's random stream depends on its own
(solver, map, params, seed) only, so every backend gives the same numbers. On a cluster the
workers are first checked to import every plugin the runs need (`check_workers`).
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import json
import math
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

from audit import plugins, registry
from audit.cache import Cache, canonical_json, code_modules, module_of, to_jsonable
from audit.errors import AuditError, ClaimTimeout, UsageError
from audit.messages import described
from audit.plan import RunRequest
from audit.progress import ProgressFn, RunsProgress
from audit.results import EncodedJSON, RunRecord, is_scalar

__all__ = [
    "DEFAULT_RUN_COST",
    "check_workers",
    "execute",
    "resolve_jobs",
    "usable_cores",
]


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


def _scalarise(metrics: Any) -> dict[str, Any]:
    """Return a solver's metrics dict as JSON-friendly values, or raise if it is not a dict.

    Scalars stay as they are; every other value becomes its `EncodedJSON` text.
    """
    if not isinstance(metrics, dict):
        raise TypeError(f"'metrics' must be a dict (got {type(metrics).__name__})")
    if not metrics:  # cached, it would be refused as damaged on every read
        raise TypeError("'metrics' must be a non-empty dict (got {})")
    return {k: v if is_scalar(v) or isinstance(v, EncodedJSON)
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


@functools.cache
def _import_code_of(module: str) -> None:
    """Import, once per process, every module a solver's code imports (lazily too).

    Outside any run's time limit: an alarm that fires inside an import (a solver that
    imports Numba on its first call) leaves the modules half-initialised, and every later
    run in the worker failed with "partially initialized module 'numba.core.types'". A
    module that does not import is left for the run to fail on, with its own error.
    """
    try:
        names = code_modules(module)
    except ValueError:  # no source file (a solver defined under `python -c`): nothing to read
        return
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # reported by the run that needs it
            continue


def _run_chunk(fn: Callable[..., dict], batch: Callable[..., list[dict]] | None,
               params: dict[str, Any], items: list[tuple[str, Any, int | None]],
               timeout: float | None) -> list[tuple[str, dict | None, str | None, float]]:
    """Run many runs of one (solver, params) in a worker; return (key, metrics, error, s)."""
    out: list[tuple[str, dict | None, str | None, float]] = []
    if timeout is not None:
        for f in (fn, batch):
            if f is not None:
                _import_code_of(module_of(f))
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
            out.append((key, None, described(exc), time.perf_counter() - start))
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
    """Return the registered solver `name`, or None (its runs then fail in `_run_chunk`).

    The plugins are loaded first, as for running (`plugins.get_solver`): a cost estimate
    must not depend on whether something else looked a solver up before.
    """
    try:
        return plugins.get_solver(name)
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
    on_records: Callable[[Mapping[str, RunRecord], Sequence[str]], None] | None = None,
) -> dict[str, RunRecord]:
    """Run every request not in the cache; return run key -> its RunRecord.

    On a Dask cluster the workers must import every plugin module the runs need; that is
    checked first (`ship_plugins` uploads the plugins' source to the workers instead).
    `on_records(records, finished)` is called after the cache look-up and after each
    chunk collected, with the records so far (read-only) and the keys just finished, in
    this process while the workers go on (`evaluation.EarlyEvaluation.ready`).
    """
    results: dict[str, RunRecord] = {}
    misses: list[RunRequest] = []
    for key, req in requests.items():
        found = cache.get_entry(key, _check_run_record)
        payload, checksum = found if found is not None else (None, None)
        metrics = _from_record(payload) if payload is not None else None
        if metrics is not None and any(not is_scalar(v) for v in payload["metrics"].values()):
            # An entry written before non-scalars were kept as JSON text: rewrite it once.
            metrics = _scalarise(metrics)
            checksum = cache.put(key, {**payload, **_run_record(metrics)})
        if metrics is not None:
            # `checksum` names this run's outcome exactly (figures drawn from it are cached).
            results[key] = RunRecord(metrics, None, float(payload.get("seconds", 0.0)), True,
                                     checksum)
        else:
            misses.append(req)
    total, done = len(requests), len(results)
    if on_progress:
        on_progress(RunsProgress(done, total, tuple(results)))
    view = MappingProxyType(results)
    if on_records:
        on_records(view, tuple(results))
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
            checksum = None
            if metrics is not None:
                req = requests[key]
                checksum = cache.put(key, {
                    **_run_record(metrics), "seconds": seconds, "solver": req.solver,
                    "map": req.map_label, "map_digest": req.map_digest, "params": req.params,
                    "seed": req.seed, "solver_seed": req.solver_seed})
            results[key] = RunRecord(metrics, error, seconds, False, checksum)
        done += len(chunk_result)
        finished = tuple(k for k, *_ in chunk_result)
        if on_progress:
            on_progress(RunsProgress(done, total, finished))
        if on_records:
            on_records(view, finished)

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
            except (ValueError, TypeError) as exc:  # not an address at all ('bogus')
                raise UsageError(f"'--scheduler' must be 'local' or a scheduler address "
                                 f"such as tcp://host:8786 (got {scheduler!r}: {exc})") from exc
        check_workers(client, list(modules), ship=ship)
        futures = {client.submit(_run_chunk, *t, pure=False): t for t in tasks}
        for fut in as_completed(futures):
            try:
                chunk_result = fut.result()
            except Exception as exc:  # e.g. KilledWorker: this chunk's runs fail, not all
                chunk_result = [(key, None, described(exc), 0.0) for key, _, _ in futures[fut][3]]
            collect(chunk_result)

