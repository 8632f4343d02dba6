"""Tests of the content-addressed run cache: round trip, integrity, atomicity, sharing."""

from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import given, settings
from strategies import jsonable_values

from audit.cache import (
    CACHE_FORMAT,
    Cache,
    CacheWarning,
    _module_code,
    canonical_json,
    code_fingerprint,
    damaged_text,
    default_cache_dir,
    digest,
    to_jsonable,
)

KEY = digest({"run": 1})


def test_round_trip_and_counts(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    assert cache.get(KEY) is None
    cache.put(KEY, {"metrics": {"x": 1.5, "nan": float("nan")}, "seed": 3})
    got = Cache(tmp_path).get(KEY)
    assert got["metrics"]["x"] == 1.5 and got["seed"] == 3
    assert cache.stats() == {"hits": 0, "misses": 1, "invalid": 0}
    head, body = cache.path(KEY).read_bytes().split(b"\n", 1)
    entry = json.loads(head)
    assert entry["format"] == CACHE_FORMAT and entry["key"] == KEY
    assert entry["checksum"] == hashlib.sha256(body).hexdigest()
    assert entry["size"] == len(body) and json.loads(body)["seed"] == 3


def test_no_temporary_files_are_left(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    for i in range(5):
        cache.put(digest(i), {"metrics": {"i": i}})
    leftovers = [p for p in tmp_path.rglob("*") if p.is_file() and p.suffix != ".json"]
    assert leftovers == []


def test_an_entry_is_written_as_it_always_was(tmp_path: Path) -> None:
    # `put` formats its header and names its temporary file itself (mkstemp's random
    # names and a mkdir per entry were a third of the parent's cost of caching a run):
    # the bytes, the private mode and the read path must not change for it.
    import os
    import stat
    import tempfile

    cache = Cache(tmp_path)
    payload = {"metrics": {"x": 1.5}, "metrics_json": {"curve": "[1.0,2.0]"}, "seed": 3}
    checksum = cache.put(KEY, payload)
    body = json.dumps(payload, separators=(",", ":"), ensure_ascii=True).encode("ascii")
    header = json.dumps({"checksum": hashlib.sha256(body).hexdigest(), "format": CACHE_FORMAT,
                         "key": KEY, "size": len(body)}, sort_keys=True).encode("ascii")
    path = cache.path(KEY)
    assert path.read_bytes() == header + b"\n" + body and checksum == json.loads(header)[
        "checksum"]
    fd, probe = tempfile.mkstemp(dir=tmp_path)
    os.close(fd)
    assert stat.S_IMODE(path.stat().st_mode) == stat.S_IMODE(os.stat(probe).st_mode)
    # A folder removed behind the cache's back is made again, and overwriting is atomic.
    for child in path.parent.iterdir():
        child.unlink()
    path.parent.rmdir()
    cache.put(KEY, payload)
    cache.put(KEY, payload)
    assert Cache(tmp_path).get(KEY) == payload
    assert [p.name for p in path.parent.iterdir()] == [path.name]


@pytest.mark.parametrize(("damage", "why"), [
    (lambda t: t[: len(t) // 2], "not valid JSON"),
    (lambda t: t[:-3], "truncated"),
    (lambda t: t.replace('"x":1.5', '"x":2.5'), "checksum mismatch"),
    (lambda t: t.replace('"x":1.5', '"x":1.5 '), "truncated"),
    (lambda t: t.replace(f'"format": {CACHE_FORMAT}', '"format": 99'), "format 99"),
    (lambda t: t.replace(KEY, "0" * 64), "key does not match"),
])
def test_damaged_entries_warn_and_miss(tmp_path: Path, damage, why) -> None:
    cache = Cache(tmp_path)
    cache.put(KEY, {"metrics": {"x": 1.5}})
    path = cache.path(KEY)
    path.write_text(damage(path.read_text()))
    with pytest.warns(CacheWarning, match=why):
        assert cache.get(KEY) is None
    assert cache.invalid == 1
    cache.put(KEY, {"metrics": {"x": 1.5}})  # recomputed and rewritten
    assert Cache(tmp_path).get(KEY) == {"metrics": {"x": 1.5}}


def test_a_header_written_another_way_is_read_as_json(tmp_path: Path) -> None:
    # `get` reads the header `put` writes without parsing it (issue 19); any other spelling
    # of the same fields is parsed, and read as before.
    cache = Cache(tmp_path)
    checksum = cache.put(KEY, {"metrics": {"x": 1.5}})
    path = cache.path(KEY)
    head, body = path.read_bytes().split(b"\n", 1)
    fields = json.loads(head)
    path.write_bytes(json.dumps(dict(reversed(fields.items())), indent=1).replace("\n", " ")
                     .encode() + b"\n" + body)
    assert Cache(tmp_path).get_entry(KEY) == ({"metrics": {"x": 1.5}}, checksum)
    path.write_bytes(head.replace(b'"size": ', b'"size": 1') + b"\n" + body)
    with pytest.warns(CacheWarning, match="truncated"):
        assert Cache(tmp_path).get(KEY) is None


def test_disabled_cache_neither_reads_nor_writes(tmp_path: Path) -> None:
    Cache(tmp_path).put(KEY, {"metrics": {}})
    off = Cache(tmp_path / "other", enabled=False)
    off.put(KEY, {"metrics": {}})
    assert off.get(KEY) is None and not (tmp_path / "other").exists()


def test_default_dir_honours_the_environment(monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setenv("AUDIT_CACHE_DIR", str(tmp_path / "c"))
    assert default_cache_dir() == tmp_path / "c"
    monkeypatch.delenv("AUDIT_CACHE_DIR")
    assert default_cache_dir() == Path(".audit-cache")


def test_keys_must_be_hex(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="'key' must be a hex digest"):
        Cache(tmp_path).path("../../etc/passwd")


@settings(max_examples=500, deadline=None)
@given(jsonable_values)
def test_canonical_json_is_the_walk_it_always_was(value) -> None:
    # Run keys and seeds are SHA-256 of this text: one character moved and every cache
    # entry is stale and every random stream moves.
    assert canonical_json(value) == json.dumps(_to_jsonable_per_item(value), sort_keys=True,
                                               separators=(",", ":"), ensure_ascii=True,
                                               allow_nan=True)


def test_canonical_json_is_order_independent() -> None:
    assert canonical_json({"b": 1, "a": [1, 2]}) == canonical_json({"a": [1, 2], "b": 1})
    assert digest({"a": 1.0}) != digest({"a": 2.0})


def _writer(root: str, n: int, tag: int) -> None:
    cache = Cache(root)
    for i in range(n):
        cache.put(digest(i), {"metrics": {"i": i, "payload": "x" * 2000}, "tag": tag})


def test_two_processes_sharing_a_cache_do_not_corrupt_it(tmp_path: Path) -> None:
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), 40, t)) for t in (1, 2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
        assert p.exitcode == 0
    cache = Cache(tmp_path)
    for i in range(40):
        got = cache.get(digest(i))
        assert got is not None and got["metrics"]["i"] == i
    assert cache.invalid == 0


def test_payload_is_stored_verbatim_in_insertion_order(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    checksum = cache.put(KEY, {"b": 1, "a": [1.0, float("inf")]})
    _, body = cache.path(KEY).read_bytes().split(b"\n", 1)
    assert body == b'{"b":1,"a":[1.0,Infinity]}'
    assert cache.get_entry(KEY) == ({"b": 1, "a": [1.0, float("inf")]}, checksum)
    assert list(Cache(tmp_path).get(KEY)) == ["b", "a"]


def test_a_format_1_entry_is_read_and_rewritten(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    payload = {"metrics": {"x": 1.5}, "seed": 3}
    path = cache.path(KEY)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"format": 1, "key": KEY, "checksum": digest(payload),
                                "payload": payload}))
    assert cache.get(KEY) == payload and cache.invalid == 0
    head = json.loads(path.read_bytes().split(b"\n", 1)[0])
    assert head["format"] == CACHE_FORMAT
    assert Cache(tmp_path).get(KEY) == payload
    damaged = {"format": 1, "key": KEY, "checksum": digest({"x": 0}), "payload": payload}
    path.write_text(json.dumps(damaged))
    with pytest.warns(CacheWarning, match="checksum mismatch"):
        assert Cache(tmp_path).get(KEY) is None


def test_children_share_the_switch_and_live_apart(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    child = cache.child("figures")
    child.put(KEY, {"svg": "<svg/>"})
    assert cache.get(KEY) is None and child.get(KEY) == {"svg": "<svg/>"}
    assert child.path(KEY).is_relative_to(tmp_path / "figures")
    assert not Cache(tmp_path, enabled=False).child("figures").enabled
    with pytest.raises(ValueError, match="'name' must be"):
        cache.child("../x")


# --------------------------------------------------------------------------- entry shapes

def _needs_x(payload: dict) -> None:
    if not isinstance(payload.get("x"), int):
        raise ValueError(f"'x' must be an int (got {payload.get('x')!r})")


def test_an_entry_of_the_wrong_shape_is_a_counted_miss(tmp_path: Path) -> None:
    cache = Cache(tmp_path)
    child = cache.child("results")
    child.put(KEY, {"x": "not an int"})  # a valid checksum, the wrong shape
    with pytest.warns(CacheWarning, match=r"not a valid entry \('x' must be an int"):
        assert child.get(KEY, _needs_x) is None
    assert child.stats() == {"hits": 0, "misses": 1, "invalid": 1}
    assert cache.damaged == child.damaged == 1  # the root counts its children's too
    assert child.get(KEY) == {"x": "not an int"}  # without a check, served as it is
    child.put(KEY, {"x": 3})
    assert child.get(KEY, _needs_x) == {"x": 3} and cache.damaged == 1


@pytest.mark.parametrize(("n", "text"), [(1, "1 damaged cache entry recomputed"),
                                         (3, "3 damaged cache entries recomputed")])
def test_damaged_text(n: int, text: str) -> None:
    assert damaged_text(n) == text


# --------------------------------------------------------------------------- code fingerprints

def _package(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text, encoding="utf-8")


def _fresh_fingerprint(module: str) -> str:
    """Return the fingerprint as a new process would compute it (the memo cleared)."""
    code_fingerprint.cache_clear()
    _module_code.cache_clear()
    return code_fingerprint(module)


FP_PACKAGE = {
    "fppkg/__init__.py": "",
    "fppkg/sub/__init__.py": "",
    "fppkg/sub/solver.py": (
        "from . import near\n"
        "from ..far import thing  # noqa\n"
        "from fppkg import (\n    absolute,  # a comment\n)\n"
        "def run():\n    import fppkg.lazy as lz\n    return lz\n"
        # Found from outside: a helper loaded by name kept old numbers cached.
        "def helpers():\n    import importlib\n"
        "    return importlib.import_module('fppkg.dynamic'), importlib.import_module(\n"
        "        '.relative', __package__)\n"),
    "fppkg/sub/near.py": "A = 1\n",
    "fppkg/far.py": "thing = 1\n",
    "fppkg/absolute.py": "B = 1\n",
    "fppkg/lazy.py": "from fppkg.deeper import C\n",
    "fppkg/deeper.py": "C = 1\n",
    "fppkg/unused.py": "D = 1\n",
    "fppkg/dynamic.py": "E = 1\n",
    "fppkg/sub/relative.py": "F = 1\n",
}


@pytest.fixture
def fppkg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    _package(tmp_path, FP_PACKAGE)
    monkeypatch.syspath_prepend(str(tmp_path))
    import importlib

    importlib.import_module("fppkg.sub.solver")
    yield tmp_path
    for name in [m for m in sys.modules if m == "fppkg" or m.startswith("fppkg.")]:
        del sys.modules[name]
    code_fingerprint.cache_clear()
    _module_code.cache_clear()


@pytest.mark.parametrize("used", [
    "fppkg/sub/solver.py", "fppkg/sub/near.py", "fppkg/far.py", "fppkg/absolute.py",
    "fppkg/lazy.py", "fppkg/deeper.py", "fppkg/__init__.py", "fppkg/sub/__init__.py",
    "fppkg/dynamic.py", "fppkg/sub/relative.py",
])
def test_the_fingerprint_names_every_module_of_the_package_the_code_uses(
        fppkg: Path, used: str) -> None:
    before = _fresh_fingerprint("fppkg.sub.solver")
    assert before == code_fingerprint("fppkg.sub.solver")  # memoised, and deterministic
    (fppkg / used).write_text((fppkg / used).read_text() + "# edited\n")
    assert _fresh_fingerprint("fppkg.sub.solver") != before


def test_the_fingerprint_ignores_modules_the_code_does_not_use(fppkg: Path) -> None:
    before = _fresh_fingerprint("fppkg.sub.solver")
    (fppkg / "fppkg/unused.py").write_text("D = 2\n")
    assert _fresh_fingerprint("fppkg.sub.solver") == before
    assert _fresh_fingerprint("fppkg.far") != before  # other code, other fingerprint


def test_the_fingerprint_is_computed_once_per_process(fppkg: Path) -> None:
    before = _fresh_fingerprint("fppkg.sub.solver")
    (fppkg / "fppkg/far.py").write_text("thing = 2\n")
    # The process still runs the code it imported: its fingerprint stays that code's.
    assert code_fingerprint("fppkg.sub.solver") == before


# --------------------------------------------------------------------------- a solver's own code
# The built-in domains as a third party's package would be: each solver's runs are keyed by
# the code its function runs and by nothing else of the domain (issue 15: "an edit to a
# solver's code invalidates exactly the runs it produced").

DOMAINS = Path(__file__).parents[1] / "audit" / "domains"


@pytest.fixture
def copied_domain(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest
                  ) -> Iterator[tuple[Path, dict]]:
    """Copy a built-in domain to a top-level package of its own; yield its folder and solvers."""
    import importlib
    import shutil

    domain, package = request.param
    root = tmp_path / package
    shutil.copytree(DOMAINS / domain, root, ignore=shutil.ignore_patterns("__pycache__"))
    for path in root.rglob("*.py"):
        path.write_text(path.read_text("utf-8").replace(f"audit.domains.{domain}", package),
                        encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    plugin = importlib.import_module(f"{package}.plugin")
    yield root, {info.name: info for info in plugin.audit_add_solvers()}
    for name in [m for m in sys.modules if m == package or m.startswith(package + ".")]:
        del sys.modules[name]
    code_fingerprint.cache_clear()
    _module_code.cache_clear()


def _solver_fingerprint(info: object) -> str:
    """Return the fingerprint of a solver's runs as a new process would compute it."""
    from audit.plan import solver_fingerprint

    code_fingerprint.cache_clear()
    _module_code.cache_clear()
    return solver_fingerprint(info)


@pytest.mark.parametrize("copied_domain", [("gridworld", "gwcopy")], indirect=True)
@pytest.mark.parametrize(("solver", "edited", "changes"), [
    ("astar", "dqn.py", False),
    ("astar", "qlearning.py", False),
    ("astar", "dp.py", False),
    ("astar", "tracking.py", False),
    ("astar", "figures/common.py", False),
    ("astar", "figures/routes.py", False),
    ("astar", "domain.py", False),
    ("astar", "solvers/dqn.py", False),
    ("astar", "astar.py", True),
    ("astar", "solvers/astar.py", True),
    ("astar", "solvers/declarations.py", True),
    ("astar", "model.py", True),
    ("astar", "maps.py", True),
    ("policy_iteration", "dqn.py", False),
    ("policy_iteration", "astar.py", False),
    ("policy_iteration", "dp.py", True),
    ("q_learning", "dqn.py", False),
    ("q_learning", "qlconfig.py", True),
    ("q_learning", "qlearning.py", True),
    ("dqn", "astar.py", False),
    ("dqn", "qlearning.py", False),
    ("dqn", "dqn.py", True),
    ("dqn", "dqnconfig.py", True),
    ("astar_under_slip", "dqn.py", False),
    ("astar_under_slip", "astar.py", True),  # it plans with A*
    ("tracking", "qlearning.py", False),
    ("tracking", "astar.py", True),  # A* is one of its planners
    ("tracking", "trackingconfig.py", True),
    ("tracking", "figures/tracking.py", False),  # the figure simulates; the run does not draw
])
def test_an_edit_to_the_grid_world_invalidates_exactly_the_runs_of_the_code_it_changes(
        copied_domain: tuple[Path, dict], solver: str, edited: str, changes: bool) -> None:
    root, infos = copied_domain
    before = _solver_fingerprint(infos[solver])
    (root / edited).write_text((root / edited).read_text("utf-8") + "# edited\n", "utf-8")
    assert (_solver_fingerprint(infos[solver]) != before) is changes


@pytest.mark.parametrize("copied_domain", [("cliffwalking", "cwcopy")], indirect=True)
@pytest.mark.parametrize(("edited", "changes"), [
    ("figures.py", False),
    ("plugin.py", False),
    ("td.py", True),
    ("config.py", True),
    ("model.py", True),
    ("solvers.py", True),
])
def test_an_edit_to_the_cliff_walking_invalidates_exactly_the_runs_of_the_code_it_changes(
        copied_domain: tuple[Path, dict], edited: str, changes: bool) -> None:
    root, infos = copied_domain
    before = {name: _solver_fingerprint(info) for name, info in infos.items()}
    (root / edited).write_text((root / edited).read_text("utf-8") + "# edited\n", "utf-8")
    after = {name: _solver_fingerprint(info) for name, info in infos.items()}
    assert [after[n] != before[n] for n in infos] == [changes] * 3


@pytest.mark.parametrize(("module", "not_used"), [
    ("audit.domains.gridworld.solvers.astar", "dqn"),
    ("audit.domains.gridworld.solvers.astar", "qlearning"),
    ("audit.domains.gridworld.solvers.dp", "astar"),
    ("audit.domains.gridworld.solvers.qlearning", "dqn"),
    # GridMap.random checks solvability by its own breadth-first search, not A*.
    ("audit.domains.gridworld.maps", "astar"),
    ("audit.domains.gridworld.maps", "model"),
])
def test_a_module_s_code_leaves_out_what_it_does_not_import(module: str, not_used: str) -> None:
    from audit.cache import code_modules

    modules = code_modules(module)
    assert module in modules and "audit.domains.gridworld.maps" in modules
    assert f"audit.domains.gridworld.{not_used}" not in modules


def test_code_modules_takes_a_module_and_refuses_a_name_it_cannot_read() -> None:
    # Found from outside: docs/plugins.md showed `code_modules(module)`, and a module object
    # raised AttributeError, while a name never imported gave () silently.
    from audit import execution, plugins
    from audit.cache import code_modules

    assert code_modules(plugins) == code_modules("audit.plugins") != ()
    for name, why in [("audit.nope", "no such module in 'audit'"), ("sys", "no source file"),
                      ("never_imported_pkg", "'never_imported_pkg' is not imported")]:
        with pytest.raises(ValueError, match=f"^'modules' must name modules with a source "
                                             f"file \\(got '{name}': .*{why}"):
            code_modules(name)
    with pytest.raises(ValueError, match=r"^'modules' must be modules or their dotted names"):
        code_modules(3)  # type: ignore[arg-type]
    # The engine imports a solver's code ahead of its runs: a module with no source is fine.
    assert execution._import_code_of.__wrapped__("sys") is None



def _to_jsonable_per_item(value):
    """Return to_jsonable's result as it was before its list fast path: one call per item."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): _to_jsonable_per_item(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_to_jsonable_per_item(v) for v in value]
    if isinstance(value, np.ndarray | np.generic):
        return _to_jsonable_per_item(value.tolist())
    if isinstance(value, Path):
        return str(value)
    return value


@pytest.mark.parametrize("value", [
    [0.5, 1, None, True, "a", float("inf")],
    (1, 2.5),
    {"curve": [float(x) for x in range(1000)], "path": [[0, 1], (2, 3)]},
    [1.0, "x", [2, [3.0]], {"k": (4,)}],
    [],
])
def test_to_jsonable_of_plain_lists_is_unchanged(value) -> None:
    import numpy as np

    for v in (value, [value, np.float64(2.5), np.arange(3), Path("p")]):
        out = to_jsonable(v)
        assert json.dumps(out) == json.dumps(_to_jsonable_per_item(v))
        assert type(out) is type(_to_jsonable_per_item(v))


def test_an_entry_that_is_a_folder_is_recomputed_and_not_stored(tmp_path: Path) -> None:
    # Found from outside: a folder where an entry goes ended the verification (exit 3, no
    # report) when the recomputed entry was stored over it.
    cache = Cache(tmp_path)
    key = "ab" * 32
    cache.path(key).mkdir(parents=True)
    with pytest.warns(CacheWarning, match="unreadable"):
        assert cache.get(key) is None
    with pytest.warns(CacheWarning, match="could not be stored"):
        checksum = cache.put(key, {"x": 1})
    assert checksum == hashlib.sha256(b'{"x":1}').hexdigest()
    assert cache.path(key).is_dir()  # left as it was: not ours to delete


def test_a_full_disk_loses_entries_not_the_verification(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    import errno
    import os
    import warnings

    def full(fd: int, data: object) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    cache = Cache(tmp_path)
    monkeypatch.setattr(os, "write", full)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        for i in range(5):
            cache.put(f"{i:064x}", {"i": i})
            cache.child("results").put(f"{i:064x}", {"i": i})
    said = [w for w in seen if issubclass(w.category, CacheWarning)]
    assert len(said) == 1 and "No space left on device" in str(said[0].message)
    assert not list(tmp_path.rglob("*.json")) and not list(tmp_path.rglob("*.tmp*"))
