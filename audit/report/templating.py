"""The Jinja2 setup both template formats share: the package's templates, compiled once.

Compiling index.html.j2 and report.md.j2 took 40 ms of every verification. Jinja's bytecode
cache keeps the compiled code between runs in a folder of the user's own under the temporary
directory (Jinja creates it private, mode 0700, and refuses one that is not), checked against
each template's source and Jinja's and Python's versions. The compiled code also depends on the
environment's settings, which Jinja does not check, so each environment's entries are named by
the source of the module that sets it up: an edited setting compiles anew. Reading or writing
the cache can cost a compile, never a render.
"""

from __future__ import annotations

import contextlib
import hashlib
from pathlib import Path
from typing import Any

from jinja2 import (
    BytecodeCache,
    Environment,
    FileSystemBytecodeCache,
    PackageLoader,
    StrictUndefined,
)
from jinja2.bccache import Bucket

__all__ = ["environment"]


class _Compiled(FileSystemBytecodeCache):
    """Jinja's file-system bytecode cache, whose failures only mean compiling again."""

    def load_bytecode(self, bucket: Bucket) -> None:
        """Read a template's compiled code; an unreadable entry is compiled again."""
        try:
            super().load_bytecode(bucket)
        except Exception:  # a damaged entry: whatever unpickling or unmarshalling raised
            bucket.reset()

    def dump_bytecode(self, bucket: Bucket) -> None:
        """Keep a template's compiled code; a folder that cannot take it is left as it is."""
        with contextlib.suppress(OSError):
            super().dump_bytecode(bucket)


def _bytecode_cache(*setup_files: str) -> BytecodeCache | None:
    """Return the bytecode cache for an environment set up by these files, or None."""
    code = hashlib.sha256()
    for name in (__file__, *setup_files):
        code.update(Path(name).read_bytes())
    try:
        return _Compiled(pattern=f"__audit_{code.hexdigest()[:16]}_%s.cache")
    except (OSError, RuntimeError):  # no private folder to be had: compile every time
        return None


def environment(setup_file: str, **options: Any) -> Environment:
    """Return an environment for the package's templates, with `options` (escaping, finalize).

    `setup_file` is the module that sets the environment up (its `__file__`): its source
    names the compiled templates kept between runs.
    """
    return Environment(
        loader=PackageLoader("audit.report", "templates"),
        bytecode_cache=_bytecode_cache(setup_file),
        undefined=StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        **options,
    )
