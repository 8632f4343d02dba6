"""Claim documents: reading a file safely and parsing its YAML into data that knows its lines.

The loader is PyYAML's safe loader hardened against what a hostile file can do before
anything is validated: no tags, each key once per mapping, bounded aliases (and alias
bombs, counted with aliases expanded), bounded depth and size, no lone surrogates, no tab
indentation. libyaml's C parser does the scanning when it is present, under the same
Python composer and checks; anything it refuses is parsed again by the pure-Python loader,
so every error reads the same. Every defect is a `SpecError` naming file and line.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from audit.errors import SpecError, SpecErrors

__all__ = [
    "MAX_ALIASES",
    "MAX_DEPTH",
    "MAX_EXPANDED_NODES",
    "MAX_FILE_BYTES",
    "LineDict",
    "LineList",
    "file_kind",
    "locate",
    "parse_yaml",
    "read_text",
]

# Limits that keep a claim file from exhausting memory or time before anything runs.
MAX_FILE_BYTES = 1_000_000
MAX_DEPTH = 40
MAX_ALIASES = 200
MAX_EXPANDED_NODES = 200_000  # counted with aliases expanded: stops "billion laughs"

class LineDict(dict):
    """A mapping that remembers its line and the line of each key."""

    line: int = 0
    key_lines: dict

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.key_lines = {}


class LineList(list):
    """A sequence that remembers its line and the line of each item."""

    line: int = 0
    item_lines: list


class _Fail(Exception):
    """Carry a YAML-level defect out of the loader."""

    def __init__(self, line: int | None, field: str, expected: str, got: str) -> None:
        super().__init__(field)
        self.args4 = (line, field, expected, got)


_ALLOWED_TAGS = {
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "seq", "map")
}


_SURROGATE = re.compile("[\ud800-\udfff]")


class _Bounds:
    """The loader's limits: bounded aliases and depth, no tags, no lone surrogates.

    Mixed into both loaders below, in front of PyYAML's (pure-Python) composer, so both
    apply exactly the same checks to the same event stream.
    """

    _aliases: int
    _depth: int

    def construct_scalar(self, node: Any) -> Any:
        value = super().construct_scalar(node)
        bad = _SURROGATE.search(value) if isinstance(value, str) else None
        if bad:
            # A "\ud800" escape yields half of a UTF-16 pair: no text, and unprintable.
            raise _Fail(node.start_mark.line + 1, "yaml", "text without lone surrogates",
                        f"the lone surrogate {bad[0]!r}")
        return value

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _Fail(mark.line + 1, "yaml", f"at most {MAX_ALIASES} aliases",
                            f"{self._aliases}")
            return super().compose_node(parent, index)
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag not in (None, "!") and tag not in _ALLOWED_TAGS:
            raise _Fail(event.start_mark.line + 1, "yaml", "plain YAML without tags",
                        f"the tag {tag!r}")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Fail(event.start_mark.line + 1, "yaml",
                            f"nesting at most {MAX_DEPTH} levels deep", "deeper nesting")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _Loader(_Bounds, yaml.SafeLoader):
    """A SafeLoader that bounds aliases and depth, refuses tags and duplicate keys, keeps lines."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0


try:
    from yaml._yaml import CParser as _CParser
except ImportError:  # PyYAML built without libyaml: the pure-Python loader does it all
    _CParser = None

if _CParser is not None:
    class _FastLoader(_Bounds, yaml.composer.Composer, _CParser,  # type: ignore[misc,valid-type]
                      yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """`_Loader` with libyaml's C scanner and parser under the same Python composer.

        Scanning and parsing are most of the time a claim file takes to load; the C parser
        emits the same events with the same marks (lines), and composing them here (not
        in C) keeps every check of `_Bounds` and every line number. Anything it refuses is
        parsed again by `_Loader`, so errors read exactly as before.
        """

        def __init__(self, stream: str) -> None:
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._aliases = 0
            self._depth = 0


def _construct_map(loader: _Loader, node: yaml.MappingNode) -> Any:
    data = LineDict()
    data.line = node.start_mark.line + 1
    yield data
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
            key = loader.construct_object(key_node)
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _Fail(line, str(key), "each key once per mapping",
                            f"a duplicate of line {seen[key]}")
            seen[key] = line
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise _Fail(key_node.start_mark.line + 1, "yaml", "a scalar key",
                        "a mapping or list used as a key") from None
        data[key] = loader.construct_object(value_node, deep=True)
        data.key_lines[key] = key_node.start_mark.line + 1


def _construct_seq(loader: _Loader, node: yaml.SequenceNode) -> Any:
    data = LineList()
    data.line = node.start_mark.line + 1
    data.item_lines = [n.start_mark.line + 1 for n in node.value]
    yield data
    data.extend(loader.construct_object(n, deep=True) for n in node.value)


def _construct_int(loader: _Loader, node: yaml.ScalarNode) -> Any:
    try:
        return yaml.constructor.SafeConstructor.construct_yaml_int(loader, node)
    except ValueError:  # more digits than Python converts (sys.get_int_max_str_digits)
        digits = sum(ch.isdigit() for ch in str(node.value))
        raise _Fail(node.start_mark.line + 1, "yaml",
                    f"an integer of at most {sys.get_int_max_str_digits()} digits",
                    f"{digits} digits") from None


def _reject_undefined(loader: _Loader, node: yaml.Node) -> Any:
    raise _Fail(node.start_mark.line + 1, "yaml", "plain YAML without tags",
                f"the tag {node.tag!r}")


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor(None, _reject_undefined)
# YAML 1.1 (PyYAML) wants a decimal point and a signed exponent, so `1e-9`, `1E9` and
# `-2e+3` would be strings; YAML 1.2 reads them as floats, as do `--param theta=1e-9` and
# the report's choices table that users copy from. Added on `_Loader` only (PyYAML copies
# the resolver table into the subclass), never on yaml's own classes; quoted stays text.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))
for _tag in ("binary", "timestamp", "set", "omap", "pairs"):
    _Loader.add_constructor(f"tag:yaml.org,2002:{_tag}", _reject_undefined)
if _CParser is not None:
    # The very same constructors and resolvers: the two loaders differ in the parser only.
    _FastLoader.yaml_constructors = _Loader.yaml_constructors
    _FastLoader.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers
    _FastLoader.yaml_path_resolvers = _Loader.yaml_path_resolvers


def _expanded_size(node: yaml.Node) -> int:
    """Return the node count with aliases expanded; refuse cycles and huge expansions."""
    memo: dict[int, int] = {}
    active: set[int] = set()

    def size(n: yaml.Node) -> int:
        key = id(n)
        if key in memo:
            return memo[key]
        if key in active:
            raise _Fail(n.start_mark.line + 1, "yaml", "no recursive aliases", "a cycle")
        active.add(key)
        if isinstance(n, yaml.SequenceNode):
            total = 1 + sum(size(c) for c in n.value)
        elif isinstance(n, yaml.MappingNode):
            total = 1 + sum(size(k) + size(v) for k, v in n.value)
        else:
            total = 1
        active.discard(key)
        if total > MAX_EXPANDED_NODES:
            raise _Fail(n.start_mark.line + 1, "yaml",
                        f"at most {MAX_EXPANDED_NODES} nodes with aliases expanded",
                        f"more than {MAX_EXPANDED_NODES} (an alias bomb?)")
        memo[key] = total
        return total

    return size(node)


def parse_yaml(text: str, file: str = "<string>") -> Any:
    """Parse YAML text safely into plain data that remembers its line numbers."""
    errors = _tab_errors(text, file)
    if errors:
        raise SpecErrors(errors)
    if _CParser is not None and not yaml.reader.Reader.NON_PRINTABLE.search(text):
        loader = _FastLoader(text)
        try:
            return _load_document(loader)
        except (_Fail, yaml.YAMLError, RecursionError):
            pass  # an invalid file: the pure-Python loader says why, as it always has
        finally:
            loader.dispose()
    return _parse_slowly(text, file)


def _load_document(loader: Any) -> Any:
    """Compose the single document, bound its expanded size, then construct it."""
    node = loader.get_single_node()
    if node is None:
        return None
    _expanded_size(node)
    return loader.construct_document(node)


def _parse_slowly(text: str, file: str) -> Any:
    """Parse YAML text with the pure-Python loader, raising SpecError for any defect."""
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise SpecError(file, line, "yaml", "printable text",
                        f"the control character #x{exc.character:04x}") from None
    try:
        return _load_document(loader)
    except _Fail as fail:
        raise SpecError(file, *fail.args4) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        if (mark is not None and exc.context_mark is not None
                and mark.line >= len(text.splitlines())):
            # "got '<stream end>'": point at what was left open, not past the last line.
            mark = exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = " ".join(str(exc.problem or exc.context or "a syntax error").split())
        raise SpecError(file, line, "yaml", "valid YAML", problem) from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise SpecError(file, line, "yaml", "printable text",
                        f"the control character #x{exc.character:04x}") from None
    except yaml.YAMLError as exc:
        raise SpecError(file, None, "yaml", "valid YAML", " ".join(str(exc).split())) from None
    except RecursionError:
        raise SpecError(file, None, "yaml", f"nesting at most {MAX_DEPTH} levels deep",
                        "deeper nesting") from None
    finally:
        loader.dispose()


def _tab_errors(text: str, file: str) -> list[SpecError]:
    """Return an error for each line indented with a tab (YAML indents with spaces only)."""
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            out.append(SpecError(file, number, "indentation", "spaces", "a tab character"))
            if len(out) >= 20:
                break
    return out


def read_text(path: Path, file: str) -> str:
    """Read a claim file as UTF-8 text within the size limit; refuse anything but a file."""
    import os
    import stat

    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise SpecError(file, None, "file", "a readable file",
                        exc.strerror or type(exc).__name__) from None
    with os.fdopen(fd, "rb") as fh:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise SpecError(file, None, "file", "a regular file", file_kind(mode))
        # Read one byte past the limit, never more: the size on disk may grow while we read.
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        size = max(len(data), path.stat().st_size if path.exists() else 0)
        raise SpecError(file, 1, "file", f"at most {MAX_FILE_BYTES} bytes", f"{size} bytes")
    if b"\x00" in data:
        line = data[: data.index(b"\x00")].count(b"\n") + 1
        raise SpecError(file, line, "file", "UTF-8 text", "a NUL byte (a binary file?)")
    try:
        # surrogatepass is not used: a lone surrogate (ED A0 80 ...) is not UTF-8.
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SpecError(file, line, "file", "UTF-8 text",
                        f"the byte 0x{data[exc.start]:02x} (not UTF-8)") from None


def file_kind(mode: int) -> str:
    """Return what a non-regular file is, for an error message."""
    import stat

    kinds = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
             (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
             (stat.S_ISSOCK, "a socket"))
    return next((name for test, name in kinds if test(mode)), "not a regular file")


def locate(raw: Any, loc: Sequence[Any], *, missing: bool = False,
           aliases: Sequence[str] = ()) -> tuple[list[Any], int | None]:
    """Follow a location (keys and indices) through loaded data; return the path and its line.

    Parts that are not in the data are left out (a model's union tags and member names),
    except a last one that is `missing` (a required field: its line is its mapping's).
    `aliases` are names of one field (`instances`, `maps`): the first found in the data
    is the one a path through it names, as the file wrote it.
    """
    node, line, path = raw, getattr(raw, "line", None), []
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if aliases and part == aliases[0] and isinstance(node, dict) and part not in node:
            part = next((a for a in aliases if a in node), part)
        if isinstance(node, dict) and part in node:
            line = node.key_lines.get(part, line) if isinstance(node, LineDict) else line
            node = node[part]
            path.append(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            if isinstance(node, LineList):
                line = node.item_lines[part]
            node = node[part]
            path.append(part)
        elif last and missing:
            path.append(part)
    return path, line
