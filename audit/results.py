"""Results: the run records, the runs table and results.json's document.

A run's outcome is its metrics (non-scalars held as `EncodedJSON` text); the runs table has
one row per run (`build_runs_table`); the results document records the environment, the
seeds, the unstated choices, a summary and every claim's result (`write_results` writes it
with the runs table, where no report is wanted).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from audit import plugins
from audit.cache import canonical_json, encode_plain, to_jsonable
from audit.errors import AuditError

if TYPE_CHECKING:
    from audit.claims import LoadedClaim
    from audit.plan import Plan

__all__ = [
    "RESULTS_FORMAT",
    "EncodedJSON",
    "build_runs_table",
    "choices",
    "default_seeds",
    "environment",
    "is_scalar",
    "sanitize",
    "seeds_used",
    "summary",
    "write_results",
]

RESULTS_FORMAT = 1


class EncodedJSON(str):
    """A non-scalar metric (a path, a learning curve) held as its compact JSON text.

    The runs table and the run cache store non-scalars as JSON text, so they are encoded
    once, in the worker that made them, and never parsed again by the engine.
    """

    __slots__ = ()


def is_scalar(value: Any) -> bool:
    """Return whether a metric value is a runs-table column of its own."""
    return (isinstance(value, bool | int | float) or value is None) and not isinstance(
        value, EncodedJSON)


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
            content.update(encode_plain([key, claim_ids, req.map_label, res["error"], checksum])
                           .encode("ascii") + b"\n")
        else:
            content = None
        for name, value in (res["metrics"] or {}).items():
            col = metric_cols.get(name)
            if col is None:
                col = metric_cols[name] = [_ABSENT] * n
            if is_scalar(value):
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


def environment(claims: Sequence[LoadedClaim] = ()) -> dict[str, Any]:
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


def choices(plan_obj: Plan) -> list[dict[str, Any]]:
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


def seeds_used(plan_obj: Plan) -> list[int]:
    """Return the distinct seed counts per instance of the stochastic conditions run."""
    return sorted({len(rc.seeds) for cp in plan_obj.claims for per in cp.samples
                   for rc in per.values() if not rc.info.deterministic})


def default_seeds(plan_obj: Plan) -> dict[str, int]:
    """Return, per domain of the verification, the seeds per instance it runs by default."""
    names = sorted({rc.info.domain for cp in plan_obj.claims for per in cp.samples
                    for rc in per.values()})
    return {name: plugins.default_seeds(name) for name in names}


def summary(claims: list[dict[str, Any]]) -> dict[str, Any]:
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
