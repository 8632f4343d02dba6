"""A warm `audit verify claims/`, before and after a change, alternating in one session.

    python -m benchmarks.warm --before PATH [--cache-dir DIR] [--repeats 7] [--pyc] [--json FILE]

`PATH` is a checkout of the code to compare with (`git worktree add ../before main
--detach`); it runs with this interpreter and `PYTHONPATH=PATH`, so both sides use the same
installed packages. Both verify this checkout's `claims/` into one cache folder (`--cache-dir`,
default a new temporary one), which each side first fills and then reads: every run, claim
result and figure a cache hit. The runs then alternate, before, after, before, ..., each a
subprocess timed by its wall clock and its CPU (user + system, the subprocess's own resource
usage from `os.wait4`), with the 1-minute load average taken before each, so both sides see
the same machine. The figures are the medians and their ratios (before / after).

Each side's last report is compared with the other's: results.json apart from `created`,
`wall_time_s` and the claims' git commit, runs.csv byte for byte, and index.html, report.md and
junit.xml apart from dates, durations and that commit. Where an edit to a solver's code renamed
its runs (a run id starts the run's cache key, which names that code), the other files are
compared under the new ids, and the runs.csv columns that differ are counted (recomputed runs
record new seconds).

`--pyc` times the code as an installed package runs it, from compiled bytecode
(`PYTHONDONTWRITEBYTECODE` unset, bytecode written under a temporary `PYTHONPYCACHEPREFIX`
by the priming runs); without it the environment is left as it is (with
`PYTHONDONTWRITEBYTECODE=1`, every run compiles audit's modules from source).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["Sample", "compare_reports", "main", "verify_warm"]

ROOT = Path(__file__).resolve().parent.parent
CLAIMS = ROOT / "claims"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class Sample:
    """One timed `audit verify`: which side, wall and CPU seconds, the load before it."""

    side: str
    wall_s: float
    cpu_s: float
    load: float
    returncode: int


def verify_warm(code: Path | None, cache_dir: Path, out_dir: Path, env: dict[str, str],
                side: str) -> Sample:
    """Run `audit verify claims/` once from checkout `code` (None: this one); time it."""
    env = dict(env)
    if code is not None:
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(code), env.get("PYTHONPATH")) if p)
    env.pop("AUDIT_CACHE_DIR", None)
    cmd = [sys.executable, "-m", "audit", "verify", str(CLAIMS), "--cache-dir", str(cache_dir),
           "--out", str(out_dir)]
    load = os.getloadavg()[0]
    started = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=code or ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - started
    code_ = os.waitstatus_to_exitcode(status)
    if code_ not in (0, 1):
        raise RuntimeError(f"audit verify ({side}) exited {code_}")
    return Sample(side, wall, usage.ru_utime + usage.ru_stime, load, code_)


_SCRUBS = [
    (re.compile(r"<dt>Wall time</dt><dd>[^<]*</dd>|- Wall time: [^\n]*"), "<WALL>"),
    (re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?([+-]\d\d:\d\d|Z)?"), "<DATE>"),
    (re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d( UTC[+-]?[\d:]*)?"), "<DATE>"),
    (re.compile(r'time="[\d.]+"'), 'time=""'),
    (re.compile(r"\b[0-9a-f]{40}\+?|\b[0-9a-f]{12}\b\+?"), "<COMMIT>"),
]


def _scrub(text: str) -> str:
    for pattern, replacement in _SCRUBS:
        text = pattern.sub(replacement, text)
    return text


_IDENTITY = ("claim_ids", "solver", "instance", "params", "seed", "instance_digest")


def _runs(folder: Path) -> list[dict[str, str]]:
    csv.field_size_limit(sys.maxsize)  # a route or a curve is one long field
    return list(csv.DictReader(io.StringIO((folder / "runs.csv").read_text("utf-8"))))


def compare_reports(a: Path, b: Path) -> tuple[list[str], dict[str, int]]:
    """Return what differs between the reports in `a` and `b` beyond volatile fields.

    The second item counts, per runs.csv column, the runs whose value differs. A run whose
    id differs while it is the same run (solver, instance, parameters, seed) was renamed: a
    run id starts its cache key, which names the solver's code, so an edit to that code
    renames the runs (and, recomputed, they record new seconds). The other files are compared
    with the old ids replaced by the new.
    """
    runs_a, runs_b = _runs(a), _runs(b)
    same_runs = len(runs_a) == len(runs_b) and all(
        [r.get(c) for c in _IDENTITY] == [s.get(c) for c in _IDENTITY]
        for r, s in zip(runs_a, runs_b, strict=True))
    renamed = ({r["run_id"]: s["run_id"] for r, s in zip(runs_a, runs_b, strict=True)
                if r["run_id"] != s["run_id"]} if same_runs else {})
    columns: dict[str, int] = {}
    if (a / "runs.csv").read_bytes() != (b / "runs.csv").read_bytes():
        if not same_runs:
            columns["(rows)"] = abs(len(runs_a) - len(runs_b)) or len(runs_a)
        else:
            for r, s in zip(runs_a, runs_b, strict=True):
                for column in {*r, *s}:
                    if r.get(column) != s.get(column):
                        columns[column] = columns.get(column, 0) + 1

    def text(folder: Path, name: str) -> str:
        content = (folder / name).read_text("utf-8")
        if folder == a and renamed:
            content = re.sub(r"\b[0-9a-f]{16}\b", lambda m: renamed.get(m[0], m[0]), content)
        return content

    differ = [name for name in ("index.html", "report.md", "junit.xml")
              if _scrub(text(a, name)) != _scrub(text(b, name))]
    if columns:
        differ.append("runs.csv")
    docs = [json.loads(text(d, "results.json")) for d in (a, b)]
    for doc in docs:
        doc.pop("created", None)
        doc.pop("wall_time_s", None)
        doc.get("environment", {}).pop("git_commit", None)
    if docs[0] != docs[1]:
        differ.append("results.json")
    return differ, columns


def _median(samples: list[Sample], side: str, field: str) -> float:
    return statistics.median(getattr(s, field) for s in samples if s.side == side)


def main(argv: list[str] | None = None) -> int:
    """Time warm verifications of two checkouts, alternating; print medians and ratios."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.warm", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--before", type=Path, required=True, metavar="PATH",
                        help="a checkout of the code to compare with")
    parser.add_argument("--cache-dir", type=Path, metavar="DIR",
                        help="a cache folder (default: a new temporary one, filled first)")
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per side")
    parser.add_argument("--pyc", action="store_true",
                        help="run from compiled bytecode, as an installed package does")
    parser.add_argument("--json", type=Path, help="write the samples and medians here")
    args = parser.parse_args(argv)
    before = args.before.resolve()
    if not (before / "audit" / "__init__.py").is_file():
        parser.error(f"--before must be a checkout of audit (got {before})")
    scratch = Path(tempfile.mkdtemp(prefix="audit-warm-"))
    try:
        env = dict(os.environ)
        if args.pyc:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = str(scratch / "pycache")
        cache = args.cache_dir or scratch / "cache"
        sides = {"before": before, "after": None}
        outs = {side: scratch / side for side in sides}
        for side, code in sides.items():  # fill the cache, compile the bytecode
            for _ in range(2):
                verify_warm(code, cache, outs[side], env, side)
        samples = []
        for _ in range(args.repeats):
            for side, code in sides.items():
                samples.append(verify_warm(code, cache, outs[side], env, side))
        differ, columns = compare_reports(outs["before"], outs["after"])
        medians = {side: {f: _median(samples, side, f) for f in ("wall_s", "cpu_s")}
                   for side in sides}
        loads = [s.load for s in samples]
        for side in sides:
            print(f"{side:7s} wall {medians[side]['wall_s']:.3f} s   "
                  f"cpu {medians[side]['cpu_s']:.3f} s   (median of {args.repeats})")
        print(f"ratio   wall {medians['before']['wall_s'] / medians['after']['wall_s']:.2f}x  "
              f" cpu {medians['before']['cpu_s'] / medians['after']['cpu_s']:.2f}x   "
              f"load {min(loads):.2f}-{max(loads):.2f}   "
              f"{'bytecode' if args.pyc else 'environment as is'}")
        print("reports: " + ("the same apart from timestamps and durations" if not differ
                             else "DIFFER in " + ", ".join(differ)))
        if columns:
            print("runs.csv columns that differ (runs): "
                  + ", ".join(f"{c} ({n})" for c, n in sorted(columns.items())))
        if args.json:
            args.json.write_text(json.dumps({
                "format": FORMAT_VERSION, "before": str(before), "pyc": args.pyc,
                "medians": medians, "reports_differ": differ, "runs_columns_differ": columns,
                "samples": [asdict(s) for s in samples]}, indent=2), encoding="utf-8")
        return 0 if not differ else 1
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
