"""Content-addressed on-disk cache of run results, claim results and rendered figures.

One file per key under `.audit-cache/` (or `--cache-dir`, or `AUDIT_CACHE_DIR`); other
kinds of entry live in sub-folders of their own (`child("results")`, `child("figures")`).
An entry is one header line, then the payload's JSON text, byte for byte as written:

    {"checksum": "<SHA-256 of the payload bytes>", "format": 2, "key": "<key>", "size": <bytes>}
    {"metrics": {...}, ...}

Checking an entry hashes the bytes read, so a hit costs one read, one hash and one JSON
parse, never a re-serialisation. Writes go to a temporary file in the same folder and are
moved into place with `os.replace`, so readers never see half a file and several
processes can share one cache. A truncated, corrupted or foreign-version entry is reported
with a warning and treated as a miss, so it is recomputed and rewritten. An entry of the
previous format (1: one JSON object whose checksum is that of the payload's canonical
JSON) is still read, checked the old way, and rewritten in the current format.

An entry whose checksum is right can still have the wrong shape (written by a buggy or
foreign version, or by hand): `get(key, check=...)` validates the payload, and one that
fails is a miss as well, counted in `damaged` with the corrupted ones.

Every key names the code that produced its entry: `code_fingerprint` hashes the source of
the modules that compute it, and of the modules of their own top-level package that they
import (transitively), so an edited solver, evaluator or figure never serves a stale entry.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import itertools
import json
import math
import os
import re
import sys
import tempfile
import types
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from audit.messages import one_line, show

__all__ = [
    "CACHE_ENV",
    "CACHE_FORMAT",
    "DEFAULT_CACHE_DIR",
    "Cache",
    "CacheWarning",
    "canonical_json",
    "code_fingerprint",
    "code_modules",
    "damaged_text",
    "default_cache_dir",
    "digest",
    "encode_plain",
    "finite",
    "module_of",
    "to_jsonable",
]

CACHE_FORMAT = 2
_LEGACY_FORMAT = 1
CACHE_ENV = "AUDIT_CACHE_DIR"
DEFAULT_CACHE_DIR = ".audit-cache"
_CHILD_RE = re.compile(r"^[a-z][a-z0-9_-]*$")
_HEX_RE = re.compile(r"[0-9a-f]+")


class CacheWarning(UserWarning):
    """Warn that a cache entry was unusable and will be recomputed."""


# Validates a payload's shape: raises ValueError or TypeError for one it cannot serve.
Check = Callable[[dict[str, Any]], Any]


def _shape_error(check: Check, payload: dict[str, Any]) -> str | None:
    """Return why `check` refuses `payload` (first line only), or None if it accepts it."""
    try:
        check(payload)
    except (ValueError, TypeError) as exc:
        text = one_line(exc)
        return (text[:200] + "…") if len(text) > 200 else text
    return None


_PLAIN = frozenset({str, int, float, bool, type(None)})


def to_jsonable(value: Any) -> Any:
    """Return `value` with NumPy scalars and arrays, tuples and paths made JSON-friendly."""
    if type(value) in _PLAIN:  # the common case first: no attribute probing
        return value
    if isinstance(value, dict):
        # Text keys and plain values (a run's parameters): copied whole, no walk per item.
        if all(type(k) is str for k in value) and _PLAIN.issuperset(map(type, value.values())):
            return dict(value)
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        # A learning curve is thousands of plain floats: check their types in one C-level
        # pass instead of one call per item.
        if _PLAIN.issuperset(map(type, value)):
            return list(value)
        return [to_jsonable(v) for v in value]
    if hasattr(value, "tolist") and callable(value.tolist):  # NumPy arrays and scalars
        return to_jsonable(value.tolist())
    if isinstance(value, Path):
        return str(value)
    return value


def finite(x: Any) -> float | None:
    """Return x as a finite float, or None (None, NaN, infinities and non-numbers).

    What strict JSON and the typed results hold for a number that is undefined.
    """
    if x is None:
        return None
    try:
        f = float(x)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def canonical_json(value: Any) -> str:
    """Return the canonical JSON text of `value`: sorted keys, no spaces, NaN allowed."""
    return json.dumps(to_jsonable(value), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=True, allow_nan=True)


#: `canonical_json` of data that is already plain JSON (str, numbers, None, lists, dicts),
#: without its generic walk: for hot paths that encode many small known-plain values.
encode_plain = json.JSONEncoder(sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                                allow_nan=True).encode


def digest(value: Any) -> str:
    """Return the SHA-256 hex digest of the canonical JSON of `value`."""
    return hashlib.sha256(canonical_json(value).encode("ascii")).hexdigest()


def damaged_text(n: int) -> str:
    """Return how the report and the terminal say that `n` damaged entries were recomputed."""
    return f"{n} damaged cache {'entry' if n == 1 else 'entries'} recomputed"


def default_cache_dir() -> Path:
    """Return the cache folder: $AUDIT_CACHE_DIR, else .audit-cache in the working directory."""
    return Path(os.environ.get(CACHE_ENV) or DEFAULT_CACHE_DIR)


# The header line `Cache.put` writes (sorted keys, json.dumps's separators); any other
# header is parsed as JSON and judged field by field.
_HEADER_RE = re.compile(rb'\{"checksum": "([0-9a-f]{64})", "format": %d, "key": "([0-9a-f]+)", '
                        rb'"size": (0|[1-9][0-9]*)\}' % CACHE_FORMAT)


def _read(path: str) -> bytes:
    """Return a file's bytes: two system calls for an entry, and no file object."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_BINARY", 0))
    try:
        chunks = []
        while chunk := os.read(fd, 1 << 16):
            chunks.append(chunk)
    finally:
        os.close(fd)
    return b"".join(chunks)


_TEMPORARY_NAMES = itertools.count()


def _temporary(folder: str, key: str) -> tuple[int, str]:
    """Return (fd, path) of a new private file in `folder` for an entry being written.

    Named by the process and a counter, created exclusively with mkstemp's mode (0600), so
    concurrent writers never share one; `tempfile.mkstemp`'s random names cost a third of
    a run entry's write. A name taken (a dead process's leftover) falls back to mkstemp.
    """
    tmp = os.path.join(folder, f".{key[:8]}.{os.getpid()}-{next(_TEMPORARY_NAMES)}.tmp")
    try:
        return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0),
                       0o600), tmp
    except FileExistsError:
        return tempfile.mkstemp(dir=folder, prefix=f".{key[:8]}.", suffix=".tmp")


class Cache:
    """A folder of JSON payloads keyed by hex digest; `enabled=False` makes every lookup a miss."""

    def __init__(self, root: str | Path | None = None, *, enabled: bool = True) -> None:
        self.root = Path(root) if root is not None else default_cache_dir()
        self.enabled = enabled
        self.hits = 0
        self.misses = 0
        self.invalid = 0
        # Unusable entries of this cache and of its children, so the root reports them all.
        self._damaged = [0]
        self._folders: set[str] = set()  # fan-out folders this process made or found
        self._unstorable: set[str] = set()  # why entries could not be stored (warned once)

    @property
    def damaged(self) -> int:
        """Return how many unusable entries this cache and its children met (all recomputed)."""
        return self._damaged[0]

    def child(self, name: str) -> Cache:
        """Return the cache of another kind of entry, in sub-folder `name` (same switch)."""
        if not _CHILD_RE.match(name):
            raise ValueError(f"'name' must be a lower-case word (got {name!r})")
        out = Cache(self.root / name, enabled=self.enabled)
        out._damaged = self._damaged
        out._unstorable = self._unstorable
        return out

    def path(self, key: str) -> Path:
        """Return the file that holds `key` (two-level fan-out keeps folders small)."""
        return Path(self._file(key))

    def _file(self, key: str) -> str:
        """Return the path of `key`'s file as text (cheaper than a Path per lookup)."""
        if len(key) < 8 or not _HEX_RE.fullmatch(key):
            raise ValueError(f"'key' must be a hex digest (got {key!r})")
        return os.path.join(self.root, key[:2], f"{key}.json")

    def get(self, key: str, check: Check | None = None) -> dict[str, Any] | None:
        """Return the cached payload of `key`, or None (a miss) if absent or unusable."""
        found = self.get_entry(key, check)
        return None if found is None else found[0]

    def get_entry(self, key: str, check: Check | None = None
                  ) -> tuple[dict[str, Any], str] | None:
        """Return (payload, checksum of its stored bytes) of `key`, or None (a miss).

        `check(payload)` validates the payload's shape: a ValueError or TypeError it raises
        (a pydantic ValidationError is one) makes the entry damaged, a miss.
        """
        if not self.enabled:
            self.misses += 1
            return None
        path = self._file(key)
        try:
            data = _read(path)
        except FileNotFoundError:
            self.misses += 1
            return None
        except OSError as exc:
            return self._invalid(path, f"unreadable ({exc})")
        head, _, body = data.partition(b"\n")
        written = _HEADER_RE.fullmatch(head)
        if written is not None:  # the header `put` writes, byte for byte: no JSON parse
            header = {"checksum": written[1].decode(), "format": CACHE_FORMAT,
                      "key": written[2].decode(), "size": int(written[3])}
        else:
            try:
                header = json.loads(head)
            except ValueError:
                return self._invalid(path, "not valid JSON (truncated?)")
        fmt = header.get("format") if isinstance(header, dict) else None
        if fmt == _LEGACY_FORMAT and not body:
            return self._legacy(key, path, header, check)
        if fmt != CACHE_FORMAT:
            return self._invalid(path, f"format {fmt!r}, expected {CACHE_FORMAT}")
        if header.get("key") != key:
            return self._invalid(path, "its key does not match its file name")
        if header.get("size") != len(body):
            return self._invalid(path, f"truncated ({len(body)} of {header.get('size')!r} "
                                       "payload bytes)")
        checksum = hashlib.sha256(body).hexdigest()
        if checksum != header.get("checksum"):
            return self._invalid(path, "checksum mismatch (corrupted)")
        try:
            payload = json.loads(body)
        except ValueError:
            return self._invalid(path, "not valid JSON (corrupted)")
        if not isinstance(payload, dict):
            return self._invalid(path, "not a JSON object (corrupted)")
        if check is not None and (why := _shape_error(check, payload)):
            return self._invalid(path, f"not a valid entry ({why})")
        self.hits += 1
        return payload, checksum

    def _legacy(self, key: str, path: str, entry: dict[str, Any], check: Check | None
                ) -> tuple[dict[str, Any], str] | None:
        """Check a format-1 entry the old way; if sound, rewrite it in the current format."""
        if entry.get("key") != key:
            return self._invalid(path, "its key does not match its file name")
        payload = entry.get("payload")
        if not isinstance(payload, dict) or digest(payload) != entry.get("checksum"):
            return self._invalid(path, "checksum mismatch (corrupted)")
        if check is not None and (why := _shape_error(check, payload)):
            return self._invalid(path, f"not a valid entry ({why})")
        try:
            checksum = self.put(key, payload)
        except OSError:  # a read-only cache still serves the entry
            checksum = str(entry["checksum"])
        self.hits += 1
        return payload, checksum

    def _invalid(self, path: str | Path, why: str) -> None:
        """Warn about an unusable entry and count it as a miss."""
        self.invalid += 1
        self.misses += 1
        self._damaged[0] += 1
        warnings.warn(f"cache entry {path} is {why}; recomputing", CacheWarning, stacklevel=4)
        return None

    def put(self, key: str, payload: dict[str, Any]) -> str | None:
        """Store `payload` under `key` atomically; return the checksum of the bytes stored.

        The payload keeps its key order (a result read back lists its fields as written).
        Returns None, storing nothing, when the cache is disabled.
        """
        if not self.enabled:
            return None
        body = json.dumps(to_jsonable(payload), separators=(",", ":"), ensure_ascii=True,
                          allow_nan=True).encode("ascii")
        checksum = hashlib.sha256(body).hexdigest()
        # The header `get` matches byte for byte (`_HEADER_RE`): json.dumps's own text.
        header = b'{"checksum": "%s", "format": %d, "key": "%s", "size": %d}' % (
            checksum.encode("ascii"), CACHE_FORMAT, key.encode("ascii"), len(body))
        path = self._file(key)
        try:
            self._write(path, key, header + b"\n" + body)
        except OSError as exc:
            # The cache only saves work: a full disk, or a folder where the entry goes,
            # loses this entry, never the verification (found from outside: exit 3, no
            # report). The checksum names the payload whether stored or not.
            self._unstored(path, exc)
        return checksum

    def _write(self, path: str, key: str, data: bytes) -> None:
        """Write one entry's bytes to `path` atomically (a temporary file, then a rename)."""
        folder = os.path.dirname(path)
        if folder not in self._folders:  # one mkdir per folder and process, not per entry
            os.makedirs(folder, exist_ok=True)
            self._folders.add(folder)
        try:
            fd, tmp = _temporary(folder, key)
        except FileNotFoundError:  # the folder was removed since: make it again
            os.makedirs(folder, exist_ok=True)
            fd, tmp = _temporary(folder, key)
        try:
            try:
                view = memoryview(data)
                while view:
                    view = view[os.write(fd, view):]
            finally:
                os.close(fd)
            # No fsync: os.replace already makes the entry all-or-nothing for readers, and
            # an fsync per run made the parent process the bottleneck (~10 ms per entry).
            os.replace(tmp, path)
        except BaseException:
            # Never leave a stray temporary file, even when interrupted mid-write.
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise

    def _unstored(self, path: str, exc: OSError) -> None:
        """Warn, once per kind of failure and cache, that an entry could not be stored."""
        why = exc.strerror or type(exc).__name__
        if why in self._unstorable:
            return
        self._unstorable.add(why)
        warnings.warn(f"cache entry {path} could not be stored ({why}); this verification "
                      "goes on without it", CacheWarning, stacklevel=3)

    def stats(self) -> dict[str, int]:
        """Return the hit and miss counts of this session."""
        return {"hits": self.hits, "misses": self.misses, "invalid": self.invalid}


# --------------------------------------------------------------------------- code fingerprints

def module_of(fn: Any) -> str:
    """Return the name of the module that defines a function (through partials, wrappers)."""
    import inspect

    while isinstance(fn, functools.partial):
        fn = fn.func
    with contextlib.suppress(ValueError):  # a wrapper cycle: keep the outermost
        fn = inspect.unwrap(fn)
    return str(getattr(fn, "__module__", None) or type(fn).__module__)


@functools.cache
def code_fingerprint(*modules: str) -> str:
    """Return the SHA-256 of the code `modules` run, with audit's version.

    The code is each module's source file and, transitively, those of the modules of its
    own top-level package that it imports anywhere (lazy imports inside functions, and
    `importlib.import_module` of a literal name, too) and
    the `__init__` of every package on the way (`code_modules`); other packages are named by
    their versions elsewhere. Imports are read from the source (nothing is imported), once
    per process: a process runs the code it imported at its start, so a later edit is for
    the next one.
    """
    from audit import __version__

    return digest({"audit_version": __version__, "modules": _code_digests(modules)})


def code_modules(*modules: str | types.ModuleType) -> tuple[str, ...]:
    """Return the modules whose source files `code_fingerprint(*modules)` hashes, sorted.

    Each of `modules` is a module or its dotted name. Like the fingerprint, it reads source
    and imports nothing, so a name must be of an imported module or of a module in an
    imported package; one that names no source file is a ValueError (the fingerprint would
    silently cover nothing of it).
    """
    names = []
    for module in modules:
        if isinstance(module, types.ModuleType):
            module = module.__name__
        if not isinstance(module, str):
            raise ValueError(f"'modules' must be modules or their dotted names (got "
                             f"{show(module)})")
        if _module_file(module) is None:
            top = module.partition(".")[0]
            why = ("it has no source file" if module in sys.modules
                   else f"no such module in {top!r}" if top in sys.modules
                   else f"{top!r} is not imported, and nothing is imported to find it")
            raise ValueError(f"'modules' must name modules with a source file (got "
                             f"{module!r}: {why})")
        names.append(module)
    return tuple(_code_digests(tuple(names)))


def _code_digests(modules: tuple[str, ...]) -> dict[str, str]:
    """Return {module: SHA-256 of its file} over the code `modules` run, sorted by name."""
    seen: dict[str, str] = {}
    for module in modules:
        top = module.partition(".")[0]
        todo = [module, *_ancestors(module)]
        while todo:
            name = todo.pop()
            if name in seen:
                continue
            source_digest, imports = _module_code(name)
            seen[name] = source_digest
            for imported in imports:
                if imported.partition(".")[0] == top and imported not in seen:
                    todo.extend([imported, *_ancestors(imported)])
    # A name that is not a module (`from pkg import function`) has no file: left out.
    return {n: d for n, d in sorted(seen.items()) if d}


def _ancestors(name: str) -> list[str]:
    """Return the packages a module's import runs first: `a`, `a.b` for `a.b.c`."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


@functools.cache
def _module_code(name: str) -> tuple[str, frozenset[str]]:
    """Return (SHA-256 of a module's file, the modules it imports), ('', none) if no file."""
    path = _module_file(name)
    if path is None:
        return "", frozenset()
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError:
        return "", frozenset()
    found: set[str] = set()
    if path.endswith(".py"):
        package = name if os.path.basename(path) == "__init__.py" else name.rpartition(".")[0]
        for match in _IMPORT_RE.finditer(data):
            source, names, plain = (g.decode("utf-8", "replace") if g else ""
                                    for g in match.groups())
            if not source:  # import a.b, c as d
                found.update(_names(plain))
                continue
            base = source.lstrip(".")
            level = len(source) - len(base)
            if level:  # relative: resolved against this module's package
                parts = package.split(".")
                base = ".".join([*parts[: len(parts) - level + 1], *([base] if base else [])])
            found.add(base)
            # `from pkg import name`: name may be a submodule (it is, if it has a file).
            found.update(f"{base}.{n}" for n in _names(names) if n != "*")
        for match in _DYNAMIC_RE.finditer(data):
            # importlib.import_module("pkg.helper") names its module as a literal too (a
            # helper loaded so kept old numbers cached after an edit; found from outside).
            # A name computed at run time cannot be read here (docs/plugins.md).
            source = match.group(1).decode("utf-8", "replace")
            base = source.lstrip(".")
            level = len(source) - len(base)
            if level:
                parts = package.split(".")
                base = ".".join([*parts[: len(parts) - level + 1], *([base] if base else [])])
            found.add(base)
    return hashlib.sha256(data).hexdigest(), frozenset(found)


# Import statements, found by a regular expression rather than `ast` (40 times faster, and
# this runs on every verification). It errs towards finding too much, never too little:
# an import-like line in a docstring adds a module, which only makes a key more specific.
_IMPORT_RE = re.compile(
    rb"(?:^|;)[ \t]*(?:from[ \t]+([.\w]+)[ \t]+import[ \t]+(\([^)]*\)|[^\n#;]*(?:\\\n[^\n#;]*)*)"
    rb"|import[ \t]+([^\n#;]*(?:\\\n[^\n#;]*)*))", re.M)


# `importlib.import_module("a.b")`, `import_module(".b", __package__)`, `__import__("a.b")`.
_DYNAMIC_RE = re.compile(rb"(?:import_module|__import__)\(\s*[rbu]?['\"]([.\w]+)['\"]")


def _names(text: str) -> list[str]:
    """Return the names of an import list: `(a as b, c.d)` -> ['a', 'c.d']."""
    text = re.sub(r"#[^\n]*", "", text).replace("\\", " ")
    parts = text.strip().strip("()").split(",")
    return [p.split()[0] for p in parts if p.split()]


def _module_file(name: str) -> str | None:
    """Return the file of module `name` without importing it (None if it has none)."""
    loaded = sys.modules.get(name)
    if loaded is not None:
        file = getattr(loaded, "__file__", None)
        return file if isinstance(file, str) and os.path.isfile(file) else None
    top, _, rest = name.partition(".")
    package = sys.modules.get(top)
    roots = getattr(package, "__path__", None) if package is not None else None
    if not rest or roots is None:
        return None
    for root in roots:
        base = os.path.join(root, *rest.split("."))
        for candidate in (os.path.join(base, "__init__.py"), base + ".py"):
            if os.path.isfile(candidate):
                return candidate
    return None
