"""Checks of the options `audit verify` and `pytest --audit` share: folders and workers.

Both front ends refuse an unusable cache folder or worker count once, before anything runs,
in the same words. Importing it costs only the standard library and the error types (the
cache module loads when a cache folder is checked), so the pytest plugin stays light.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from audit.errors import UsageError
from audit.messages import show

__all__ = ["cache_folder", "check_folder", "check_jobs", "kind_of_path", "probe_writable"]


def kind_of_path(path: Path) -> str:
    """Return what a path is, for an error message: 'a file', 'a FIFO', ..."""
    try:
        mode = path.stat().st_mode
    except OSError as exc:
        return exc.strerror or "unreadable"
    kinds = ((stat.S_ISREG, "a file"), (stat.S_ISCHR, "a character device"),
             (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
             (stat.S_ISSOCK, "a socket"))
    return next((name for test, name in kinds if test(mode)), "not a folder")


def probe_writable(folder: Path, option: str, shown: Path | str) -> None:
    """Fail with a usage error unless a file can be created in `folder` (root included)."""
    # A real probe, not os.access: it also sees read-only mounts, ACLs and full disks.
    try:
        fd, name = tempfile.mkstemp(prefix=".audit-probe-", dir=folder)
    except OSError as exc:
        raise UsageError(f"'{option}' must be a folder audit can write in (got "
                         f"{str(shown)!r}: {exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(name)


def check_folder(path: Path, option: str) -> Path:
    """Check that `path` is, or can be created as, a writable folder; return it absolute."""
    absolute = Path(os.path.abspath(path))
    if absolute.parent == absolute:
        raise UsageError(f"'{option}' must be a folder below the file-system root "
                         f"(got {str(path)!r})")
    if absolute.exists() or absolute.is_symlink():
        if not absolute.is_dir():
            raise UsageError(f"'{option}' must be a folder (got {str(path)!r}: "
                             f"{kind_of_path(absolute)})")
        probe_writable(absolute, option, path)
        return absolute
    ancestor = absolute.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():  # `a_file/reports`
        raise UsageError(f"'{option}' must be a folder (got {str(path)!r}: {str(ancestor)!r} "
                         f"is {kind_of_path(ancestor)})")
    probe_writable(ancestor, option, path)
    return absolute


def cache_folder(given: str | None, option: str) -> Path:
    """Return the cache folder `option` names (else $AUDIT_CACHE_DIR's), checked as usable.

    An empty `option` is refused: Path('') is the working folder, which would silently fill
    with cache entries. An empty $AUDIT_CACHE_DIR counts as unset, as empty variables
    commonly do, and leaves the default `.audit-cache`.
    """
    from audit.cache import CACHE_ENV, default_cache_dir

    if given == "":
        raise UsageError(f"'{option}' must be a folder path (got '')")
    if given is not None:
        root, named = Path(given), option
    else:
        root = default_cache_dir()
        named = CACHE_ENV if os.environ.get(CACHE_ENV) else "the default cache"
    check_folder(root, named)
    return root


def check_jobs(jobs: int | None, option: str) -> None:
    """Refuse a worker count other than a positive number, 0 or -1 (all cores)."""
    if jobs is not None and jobs < -1:
        raise UsageError(f"'{option}' must be a positive number, 0 or -1 for all "
                         f"(got {show(jobs)})")
