"""The one helper that writes report files: atomically, or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

__all__ = ["write_atomic"]

# Report files are meant to be read by others (CI artefact servers, web servers), so they get the
# usual world-readable mode rather than mkstemp's private 0600.
_FILE_MODE = 0o644


def write_atomic(path: Path, content: str | bytes | Iterable[str | bytes], *,
                 encoding: str = "utf-8") -> Path:
    """Write content to path through a temporary file in the same directory, then rename it.

    `content` may be text, bytes or an iterable of chunks (e.g. a streamed template). If
    anything fails, or the process is interrupted, before the rename, the temporary file is
    deleted and whatever was at `path` before is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Same directory as the target so os.replace is a rename within one file system (atomic).
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as fh:
            chunks = [content] if isinstance(content, str | bytes) else content
            for chunk in chunks:
                fh.write(chunk.encode(encoding) if isinstance(chunk, str) else chunk)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        # BaseException, not Exception: a KeyboardInterrupt or SystemExit (SIGTERM handler)
        # mid-write must not leave a half-written temporary behind either.
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    return path
