"""The helpers that write report files: each atomically, and the report as one unit."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from audit.errors import UsageError

__all__ = ["clean_stale", "lock_path", "publish", "write_atomic"]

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


# --------------------------------------------------------------------------- publishing
#
# A report is published as one unit. The writer renders every file into a fresh sibling
# folder `.NAME.tmp-XXXX/`, then swaps it with `NAME/` in one step: on Linux with
# renameat2(RENAME_EXCHANGE), which exchanges two directory entries atomically, so at every
# instant `NAME/` is either the old report or the new one, whole, and never missing. The old
# report, now under the temporary name, is then deleted. Where the exchange is not available
# (another OS or a file system without it) two renames do the same with a moment in between
# when `NAME/` is absent (a reader sees no report rather than a mixed one); a writer killed in
# that moment leaves `.NAME.old-XXXX/`, which the next writer renames back. Writers of one
# folder are serialised by the lock file `.NAME.lock` beside it (held for the whole publish),
# so any `.NAME.tmp-*`, `.NAME.old-*` or `.NAME.partial-*` folder found while holding the lock
# was left by a writer that died, and is removed.

_LOCK_SUFFIX = ".lock"
_STALE_KINDS = ("tmp", "old", "partial")  # "partial": the staging folders of earlier releases
_RENAME_EXCHANGE = 2  # <linux/fs.h>
_AT_FDCWD = -100


def lock_path(out: Path) -> Path:
    """Return the lock file that serialises writers of the report folder `out`."""
    out = Path(out)
    return out.parent / f".{out.name}{_LOCK_SUFFIX}"


def _exchange(a: Path, b: Path) -> bool:
    """Swap two existing paths atomically; return False if this system cannot."""
    import ctypes
    import errno
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):  # glibc older than 2.28, or another libc
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):  # not supported here
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync_dir(path: Path) -> None:
    """Make a rename in `path` durable (best effort: not every system can open a folder)."""
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _remove(path: Path) -> None:
    """Delete a file or folder tree, whatever it is; tolerate its absence."""
    import shutil

    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def clean_stale(out: Path) -> list[Path]:
    """Remove what killed writers of `out` left beside it; call only while holding its lock.

    A `.NAME.old-*` folder with no `NAME/` is a previous report caught between the two renames
    of the fallback swap: it is put back rather than deleted.
    """
    out = Path(out)
    removed: list[Path] = []
    if not out.parent.is_dir():
        return removed
    leftovers = sorted(p for p in out.parent.iterdir()
                       if any(p.name.startswith(f".{out.name}.{kind}-") for kind in _STALE_KINDS))
    if not out.exists():
        olds = [p for p in leftovers if p.name.startswith(f".{out.name}.old-") and p.is_dir()]
        if olds:
            newest = max(olds, key=lambda p: p.stat().st_mtime)
            os.rename(newest, out)
            leftovers.remove(newest)
    for p in leftovers:
        _remove(p)
        removed.append(p)
    return removed


def _carry_over(old: Path, new: Path, owned: frozenset[str]) -> None:
    """Copy into `new` every entry of `old` that is not part of the report (e.g. `.gitkeep`)."""
    import shutil

    for entry in old.iterdir():
        if entry.name in owned or os.path.lexists(new / entry.name):
            continue
        target = new / entry.name
        if entry.is_symlink():
            os.symlink(os.readlink(entry), target)
        elif entry.is_dir():
            shutil.copytree(entry, target, symlinks=True)
        else:
            try:  # a hard link costs nothing and leaves the old folder untouched
                os.link(entry, target)
            except OSError:
                shutil.copy2(entry, target)


@contextlib.contextmanager
def _deferred_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM while a report is swapped into place, then deliver them."""
    import signal

    pending: list[int] = []

    def hold(signum: int, frame: object) -> None:
        pending.append(signum)

    try:
        old = {s: signal.signal(s, hold) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread: nothing can be deferred
        yield
        return
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if pending:
            os.kill(os.getpid(), pending[0])


def publish(out: Path, write: Callable[[Path], object], *, owned: Iterable[str] = (),
            lock_timeout: float = -1) -> Path:
    """Write a report folder with `write(staging)` and swap it in as `out`, whole, at once.

    `owned` names the entries the report consists of; any other entry of an existing `out`
    (a `.gitkeep`, a README) is carried over into the new folder. Concurrent publishers of
    one `out` wait for each other (`lock_timeout` seconds, -1 for ever). If `write` raises or
    the process is interrupted, `out` is left exactly as it was; an OSError (a full disk)
    is a UsageError naming `out`.
    """
    # The real path: a link `out -> somewhere/` publishes into `somewhere/`, link kept.
    out = Path(os.path.realpath(out))
    try:
        return _publish(out, write, frozenset(owned), lock_timeout)
    except OSError as exc:
        # A full disk or a folder that turned read-only is the machine's, not a bug: one
        # line and exit 2 (found from outside: exit 3, "a bug in audit").
        why = exc.strerror or type(exc).__name__
        raise UsageError(f"the report could not be written to {out} ({why}); the previous "
                         "report there is as it was") from None


def _publish(out: Path, write: Callable[[Path], object], owned_names: frozenset[str],
             lock_timeout: float) -> Path:
    """Write and swap in the report folder `out` (the real path); see `publish`."""
    import shutil

    from filelock import FileLock

    out.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(lock_path(out), timeout=lock_timeout):
        clean_stale(out)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
        try:
            write(staging)
            if out.is_dir():
                _carry_over(out, staging, owned_names)
                os.chmod(staging, out.stat().st_mode & 0o7777)
            else:
                os.chmod(staging, 0o755)  # mkdtemp's 0700 would hide the report from others
            _fsync_dir(staging)
            with _deferred_signals():
                if not out.is_dir():
                    os.rename(staging, out)  # `out` absent: one rename publishes it
                elif not _exchange(staging, out):
                    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
                    os.rename(out, old)  # replaces the empty placeholder folder `old`
                    os.rename(staging, out)
                    staging = old
            _fsync_dir(out.parent)
        finally:
            # After a swap `staging` holds the old report; before one, the unfinished new one.
            shutil.rmtree(staging, ignore_errors=True)
    return out
