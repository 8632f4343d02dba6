"""Benchmark cases for the whole audit: `audit verify claims/` cold, warm, and its peak memory.

Each call runs ``python -m audit verify claims/ --jobs 2`` as a subprocess, with its report
written into a temporary folder, exactly as a user would. "Cold" gives every call a new,
empty cache folder; "warm" reuses one filled during setup, so every run is a cache hit.
Memory is read from ``os.wait4``'s resource usage of that one subprocess (``ru_maxrss``:
the largest resident set of the verify process and of the worker processes it waited for,
i.e. ``getrusage(RUSAGE_CHILDREN)`` scoped to this child), and, because the workers run at
the same time, also as the peak of the summed RSS of the process tree sampled every 50 ms.

``--quick`` verifies one deterministic A* claim (start-up and the whole pipeline, a few
seconds): it exercises the path and gives no verdict; the targets apply to the full run.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.harness import case, skip

__all__ = ["VerifyRun", "verify_once"]

ROOT = Path(__file__).resolve().parent.parent
CLAIMS = ROOT / "claims"
JOBS = 2  # CI's two cores
QUICK_SELECT = "re-t1-astar4-longer"
MIB = 1024 * 1024


@dataclass(frozen=True)
class VerifyRun:
    """One `audit verify` subprocess: exit code, wall time, memory, cache traffic."""

    returncode: int
    wall_s: float
    cpu_s: float  # user + system of the verify process and the workers it waited for
    maxrss_bytes: int  # largest single process (verify or a waited-for worker)
    tree_peak_bytes: int  # sampled peak of the summed RSS of the whole process tree
    hits: int
    misses: int
    claims: int
    subset: bool  # only some claims were selected (quick mode)


def _children(pid: int) -> list[int]:
    """Return the direct children of ``pid`` (empty if /proc cannot tell)."""
    found = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children", encoding="ascii") as fh:
                found += [int(x) for x in fh.read().split()]
    except OSError:
        pass
    return found


def _rss(pid: int) -> int:
    """Return the resident set of ``pid`` in bytes (0 once it has gone)."""
    try:
        with open(f"/proc/{pid}/statm", encoding="ascii") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, IndexError, ValueError):
        return 0


def _tree_rss(root: int) -> int:
    """Return the summed RSS of ``root`` and all its descendants."""
    total, stack, seen = 0, [root], set()
    while stack:
        pid = stack.pop()
        if pid in seen:
            continue
        seen.add(pid)
        total += _rss(pid)
        stack.extend(_children(pid))
    return total


def verify_once(cache_dir: Path, out_dir: Path, select: str | None = None,
                jobs: int = JOBS) -> VerifyRun:
    """Run ``audit verify claims/`` once in a subprocess and return what it cost."""
    cmd = [sys.executable, "-m", "audit", "verify", str(CLAIMS), "--jobs", str(jobs),
           "--cache-dir", str(cache_dir), "--out", str(out_dir)]
    if select:
        cmd += ["--select", select]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)}
    env.pop("AUDIT_CACHE_DIR", None)
    peak = [0]
    started = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            peak[0] = max(peak[0], _tree_rss(proc.pid))
            done.wait(0.05)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    stderr = proc.stderr.read() if proc.stderr else b""
    # wait4, not proc.wait(): it returns this child's own resource usage, so earlier
    # children of the harness (other cases) do not leak into the figure.
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - started
    done.set()
    sampler.join()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode not in (0, 1):  # 1 = some verdict unexpected, still a full run
        raise RuntimeError(f"audit verify exited {proc.returncode}: "
                           f"{stderr.decode(errors='replace')[-2000:]}")
    report = json.loads((out_dir / "results.json").read_text(encoding="utf-8"))
    return VerifyRun(proc.returncode, wall, usage.ru_utime + usage.ru_stime,
                     int(usage.ru_maxrss) * 1024, peak[0],
                     int(report["cache"]["hits"]), int(report["cache"]["misses"]),
                     len(report["claims"]), select is not None)


@dataclass
class _Ctx:
    """A temporary folder for caches and reports, and the claim selection."""

    root: Path
    select: str | None
    warm_cache: Path | None = None
    calls: int = 0

    def fresh(self, name: str) -> Path:
        """Return a new, empty folder under the root."""
        self.calls += 1
        path = self.root / f"{name}-{self.calls}"
        path.mkdir()
        return path


def _setup(quick: bool, warm: bool) -> _Ctx:
    if not CLAIMS.is_dir():
        skip(f"no claims folder at {CLAIMS}")
    root = Path(tempfile.mkdtemp(prefix="audit-bench-"))
    import atexit

    atexit.register(shutil.rmtree, root, True)
    ctx = _Ctx(root, QUICK_SELECT if quick else None)
    if warm:
        ctx.warm_cache = ctx.fresh("cache")
        verify_once(ctx.warm_cache, ctx.fresh("out"), ctx.select)  # fill it
    return ctx


def _cold(ctx: _Ctx) -> VerifyRun:
    return verify_once(ctx.fresh("cache"), ctx.fresh("out"), ctx.select)


def _warm(ctx: _Ctx) -> VerifyRun:
    assert ctx.warm_cache is not None
    run = verify_once(ctx.warm_cache, ctx.fresh("out"), ctx.select)
    if run.misses:
        raise AssertionError(f"warm verify computed {run.misses} runs; expected all hits")
    return run


def _figures(run: VerifyRun) -> dict[str, float]:
    return {"claims": run.claims, "subset": float(run.subset), "hits": run.hits,
            "misses": run.misses, "cpu_s": round(run.cpu_s, 3),
            "maxrss_MiB": round(run.maxrss_bytes / MIB, 1),
            "tree_peak_MiB": round(run.tree_peak_bytes / MIB, 1)}


def _met(limit_s: float) -> Any:
    """Return a ``met`` judging the wall time, or None (no verdict) on a quick subset."""

    def met(m: Any) -> bool | None:
        return None if m.figures.get("subset") else m.product_s <= limit_s

    return met


def _memory_met(m: Any) -> bool | None:
    if m.figures.get("subset"):
        return None
    return max(m.figures["maxrss_MiB"], m.figures["tree_peak_MiB"]) <= 1024


@case(name="verify_cold",
      description="audit verify claims/ with an empty cache, --jobs 2, subprocess wall time "
                  "(quick: one A* claim)",
      product=_cold, work=lambda run: run.misses, unit="runs", target="<= 20 s",
      met=_met(20.0), figures=_figures, warmup=False, repeats=3)
def _cold_setup(quick: bool) -> _Ctx:
    return _setup(quick, warm=False)


@case(name="verify_warm",
      description="audit verify claims/ again, every run a cache hit, --jobs 2 "
                  "(quick: one A* claim)",
      product=_warm, work=lambda run: run.hits, unit="runs", target="<= 1 s",
      met=_met(1.0), figures=_figures, warmup=False, repeats=5)
def _warm_setup(quick: bool) -> _Ctx:
    return _setup(quick, warm=True)


@case(name="verify_peak_memory",
      description="Peak memory of one cold audit verify claims/ (--jobs 2): ru_maxrss of the "
                  "subprocess (wait4) and the sampled peak of its process tree's summed RSS",
      product=_cold, unit="runs", target="<= 1 GiB",
      met=_memory_met,
      figures=_figures, warmup=False, repeats=1, slow=True)
def _memory_setup(quick: bool) -> _Ctx:
    return _setup(quick, warm=False)
