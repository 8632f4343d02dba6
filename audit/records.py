"""Frozen records that read and write themselves as JSON data, through one codec.

Every record of `audit.results` subclasses `Record`: `to_json` writes its fields in
declaration order (a sparse record leaves out the fields at their default), `from_json`
reads them back driven by the type hints, and refuses an unknown field, a missing one or a
value of the wrong type with one line naming it (`'claims[3].evidence.ci' must be ...`).
NaN is never JSON data here: a number that is undefined is None.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, ClassVar, Literal, Self

from audit.messages import show

__all__ = ["Record", "as_json", "decode", "record_fields"]


class Record:
    """A frozen record that reads and writes itself as JSON data through the one codec."""

    __slots__ = ()
    #: Sparse records leave out the fields at their default (evidence differs by claim kind).
    _sparse: ClassVar[bool] = False

    def to_json(self) -> dict[str, Any]:
        """Return the record as JSON data (dicts, lists, str, numbers, bool, None)."""
        return _encode(self)

    @classmethod
    def from_json(cls, data: Any, *, lenient: bool = False) -> Self:
        """Return the record read from JSON data; raise ValueError naming a wrong field.

        `lenient`: an unknown field is left out (kept in `extra` where the record has one)
        instead of refused; for data another program wrote (the calibration file).
        """
        return _decode_record(cls, data, "", lenient=lenient)


_REQUIRED = object()


@functools.cache
def _fields(cls: type) -> tuple[tuple[str, Any, Any], ...]:
    """Return (name, type, default or _REQUIRED) of each field of a record class, in order."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = _REQUIRED
        out.append((f.name, hints[f.name], default))
    return tuple(out)


def _encode(value: Any) -> Any:
    """Return a record, or data holding records, as JSON data."""
    if isinstance(value, Record):
        sparse = type(value)._sparse
        out = {}
        for name, _tp, default in _fields(type(value)):
            v = getattr(value, name)
            if sparse and default is not _REQUIRED and (
                    v is None if default is None else v == default):
                continue
            out[name] = _encode(v)
        return out
    if isinstance(value, list | tuple):
        return [_encode(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _encode(v) for k, v in value.items()}
    if type(value) not in _PLAIN and callable(getattr(value, "item", None)):
        value = value.item()  # a NumPy scalar in a record built by hand
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


_PLAIN = frozenset({str, int, float, bool, type(None)})


def as_json(value: Any) -> Any:
    """Return a record, or data holding records (tuples, mappings), as plain JSON data."""
    return _encode(value)


def _at(path: str, name: str | int) -> str:
    """Return the path of a field or an element below `path`."""
    if isinstance(name, int):
        return f"{path}[{name}]"
    return f"{path}.{name}" if path else name


def _type_text(tp: Any) -> str:
    """Return what a type asks for, in words."""
    if tp is type(None):
        return "null"
    if tp in (float, int):
        return "a number" if tp is float else "an integer"
    if tp is str:
        return "text"
    if tp is bool:
        return "true or false"
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_text(a) for a in args)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_type_text(args[0])}"
        return f"a list of {len(args)}"
    if origin in (Mapping, dict):
        return "an object"
    if isinstance(tp, type) and issubclass(tp, Record):
        return f"a {tp.__name__} object"
    return "JSON data"


def _json_data(data: Any, path: str) -> Any:
    """Return a copy of plain JSON data; raise ValueError for anything else (NaN included)."""
    if data is None or isinstance(data, bool | str):
        return data
    if isinstance(data, int | float):
        if isinstance(data, float) and not math.isfinite(data):
            raise ValueError(f"'{path}' must be JSON data (got {data!r})")
        return data
    if isinstance(data, list | tuple):
        return [_json_data(v, _at(path, i)) for i, v in enumerate(data)]
    if isinstance(data, Mapping) and all(isinstance(k, str) for k in data):
        return {k: _json_data(v, _at(path, k)) for k, v in data.items()}
    raise ValueError(f"'{path}' must be JSON data (got {show(data, 40)})")


@functools.cache
def _origin_args(tp: Any) -> tuple[Any, tuple[Any, ...]]:
    """Return `typing.get_origin(tp), typing.get_args(tp)`, worked out once per field type."""
    return typing.get_origin(tp), typing.get_args(tp)


def _decode(tp: Any, data: Any, path: str, lenient: bool) -> Any:
    """Return `data` read as type `tp`; raise ValueError naming `path` if it is not one."""
    if tp is Any:
        return _json_data(data, path)
    origin, args = _origin_args(tp)
    if origin in (typing.Union, types.UnionType):
        for alt in args:
            try:
                return _decode(alt, data, path, lenient)
            except ValueError:
                continue
        raise ValueError(f"'{path}' must be {_type_text(tp)} (got {show(data, 40)})")
    ok = True
    if tp is type(None):
        ok = data is None
    elif origin is Literal:
        ok = isinstance(data, str) and data in args
    elif tp is bool:
        ok = isinstance(data, bool)
    elif tp is int:
        ok = isinstance(data, int) and not isinstance(data, bool)
    elif tp is float:
        ok = (isinstance(data, int | float) and not isinstance(data, bool)
              and math.isfinite(data))
        if ok:
            return float(data)
    elif tp is str:
        ok = isinstance(data, str)
    elif origin is tuple:
        ok = isinstance(data, list | tuple)
        if ok and len(args) == 2 and args[1] is Ellipsis:
            return tuple(_decode(args[0], v, _at(path, i), lenient) for i, v in enumerate(data))
        if ok and len(data) == len(args):
            return tuple(_decode(a, v, _at(path, i), lenient)
                         for i, (a, v) in enumerate(zip(args, data, strict=True)))
        ok = False
    elif origin in (Mapping, dict):
        ok = isinstance(data, Mapping) and all(isinstance(k, str) for k in data)
        if ok:
            return {k: _decode(args[1], v, _at(path, k), lenient) for k, v in data.items()}
    elif isinstance(tp, type) and issubclass(tp, Record):
        return _decode_record(tp, data, path, lenient)
    else:  # a field type the codec does not know: the records are wrong, not the data
        raise TypeError(f"'{path}' has a type the results codec cannot read: {tp!r}")
    if not ok:
        raise ValueError(f"'{path}' must be {_type_text(tp)} (got {show(data, 40)})")
    return data


def _decode_record(cls: type, data: Any, path: str, lenient: bool) -> Any:
    """Return a record of class `cls` read from a JSON object.

    Strict: an unknown field is refused. Lenient (results of an earlier format, the
    calibration file): an unknown field is kept in `extra` where the record has one, else
    left out.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"'{path or cls.__name__}' must be {_type_text(cls)} "
                         f"(got {show(data, 40)})")
    fields = _fields(cls)
    names = {name for name, _, _ in fields}
    kwargs: dict[str, Any] = {}
    unknown = [k for k in data if k not in names]
    if unknown and not lenient:
        raise ValueError(f"'{_at(path, str(unknown[0]))}' must be a field of {cls.__name__} "
                         f"(got an unknown field)")
    for name, tp, default in fields:
        if name in data:
            kwargs[name] = _decode(tp, data[name], _at(path, name), lenient)
        elif default is _REQUIRED:
            raise ValueError(f"'{_at(path, name)}' must be given (got nothing)")
    if unknown and "extra" in names:
        kwargs["extra"] = {**kwargs.get("extra", {}),
                           **{str(k): _json_data(data[k], _at(path, str(k))) for k in unknown}}
    return cls(**kwargs)


def decode(tp: Any, data: Any, path: str = "", *, lenient: bool = False) -> Any:
    """Return JSON `data` read as type `tp` (a record class, or any type a field may have)."""
    return _decode(tp, data, path, lenient)


def record_fields(cls: type) -> dict[str, Any]:
    """Return {field name: type} of a record class, in declaration order."""
    return {name: tp for name, tp, _ in _fields(cls)}
