"""Content-addressed on-disk cache of run results.

One JSON file per run key under `.audit-cache/` (or `--cache-dir`, or `AUDIT_CACHE_DIR`):
`{"format", "key", "checksum", "payload"}` where the checksum is the SHA-256 of the
payload's canonical JSON. Writes go to a temporary file in the same folder and are moved
into place with `os.replace`, so readers never see half a file and several processes can
share one cache. A truncated, corrupted or foreign-version entry is reported with a
warning and treated as a miss, so the run is recomputed and the entry rewritten.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import warnings
from pathlib import Path
from typing import Any

__all__ = [
    "CACHE_ENV",
    "CACHE_FORMAT",
    "DEFAULT_CACHE_DIR",
    "Cache",
    "CacheWarning",
    "canonical_json",
    "default_cache_dir",
    "digest",
    "to_jsonable",
]

CACHE_FORMAT = 1
CACHE_ENV = "AUDIT_CACHE_DIR"
DEFAULT_CACHE_DIR = ".audit-cache"


class CacheWarning(UserWarning):
    """Warn that a cache entry was unusable and will be recomputed."""


def to_jsonable(value: Any) -> Any:
    """Return `value` with NumPy scalars and arrays, tuples and paths made JSON-friendly."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if hasattr(value, "tolist") and callable(value.tolist):  # NumPy arrays and scalars
        return to_jsonable(value.tolist())
    if isinstance(value, Path):
        return str(value)
    return value


def canonical_json(value: Any) -> str:
    """Return the canonical JSON text of `value`: sorted keys, no spaces, NaN allowed."""
    return json.dumps(to_jsonable(value), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=True, allow_nan=True)


def digest(value: Any) -> str:
    """Return the SHA-256 hex digest of the canonical JSON of `value`."""
    return hashlib.sha256(canonical_json(value).encode("ascii")).hexdigest()


def default_cache_dir() -> Path:
    """Return the cache folder: $AUDIT_CACHE_DIR, else .audit-cache in the working directory."""
    return Path(os.environ.get(CACHE_ENV) or DEFAULT_CACHE_DIR)


class Cache:
    """A folder of run results keyed by run key; `enabled=False` makes every lookup a miss."""

    def __init__(self, root: str | Path | None = None, *, enabled: bool = True) -> None:
        self.root = Path(root) if root is not None else default_cache_dir()
        self.enabled = enabled
        self.hits = 0
        self.misses = 0
        self.invalid = 0

    def path(self, key: str) -> Path:
        """Return the file that holds `key` (two-level fan-out keeps folders small)."""
        if len(key) < 8 or not all(c in "0123456789abcdef" for c in key):
            raise ValueError(f"'key' must be a hex digest (got {key!r})")
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        """Return the cached payload of `key`, or None (a miss) if absent or unusable."""
        if not self.enabled:
            self.misses += 1
            return None
        path = self.path(key)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            self.misses += 1
            return None
        except OSError as exc:
            return self._invalid(path, f"unreadable ({exc})")
        try:
            entry = json.loads(text)
        except ValueError:
            return self._invalid(path, "not valid JSON (truncated?)")
        if not isinstance(entry, dict) or entry.get("format") != CACHE_FORMAT:
            fmt = entry.get("format") if isinstance(entry, dict) else None
            return self._invalid(path, f"format {fmt!r}, expected {CACHE_FORMAT}")
        if entry.get("key") != key:
            return self._invalid(path, "its key does not match its file name")
        payload = entry.get("payload")
        if not isinstance(payload, dict) or digest(payload) != entry.get("checksum"):
            return self._invalid(path, "checksum mismatch (corrupted)")
        self.hits += 1
        return payload

    def _invalid(self, path: Path, why: str) -> None:
        """Warn about an unusable entry and count it as a miss."""
        self.invalid += 1
        self.misses += 1
        warnings.warn(f"cache entry {path} is {why}; recomputing", CacheWarning, stacklevel=3)
        return None

    def put(self, key: str, payload: dict[str, Any]) -> None:
        """Store `payload` under `key` atomically (temporary file, then os.replace)."""
        if not self.enabled:
            return
        payload = to_jsonable(payload)
        entry = {"format": CACHE_FORMAT, "key": key, "checksum": digest(payload),
                 "payload": payload}
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{key[:8]}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(entry, sort_keys=True, allow_nan=True))
            # No fsync: os.replace already makes the entry all-or-nothing for readers, and
            # an fsync per run made the parent process the bottleneck (~10 ms per entry).
            os.replace(tmp, path)
        except BaseException:
            # Never leave a stray temporary file, even when interrupted mid-write.
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise

    def stats(self) -> dict[str, int]:
        """Return the hit and miss counts of this session."""
        return {"hits": self.hits, "misses": self.misses, "invalid": self.invalid}

