"""The runs table: one row per run, typed columns, and its CSV text (runs.csv).

The table used to be a pandas DataFrame, and runs.csv its `to_csv`. Importing pandas alone
took longer than everything else a warm verification does with the table, so the table is
plain columns now, typed exactly as pandas types them (`RunsTable.dtypes`: the dtype pandas
gives a column of these values) and written exactly as `DataFrame.to_csv(index=False,
lineterminator="\\n")` writes them: tests compare both byte for byte. `to_pandas()` gives
the DataFrame for code that wants one (pandas is imported only then).

A leaf module: it imports nothing of audit.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["BOOL", "FLOAT64", "INT64", "NULLABLE_INT", "OBJECT", "STR", "UINT64", "RunsTable",
           "as_table", "column_dtype"]

# The dtypes pandas gives a column built from a list of JSON scalars (None, booleans, numbers,
# text), and the nullable integers a column is cast to (`integer=`).
INT64, UINT64, FLOAT64, BOOL, STR, OBJECT, NULLABLE_INT = (
    "int64", "uint64", "float64", "bool", "str", "object", "Int64")
_PLAIN = (bool, int, float, str, type(None))
_PLAIN_TYPES = frozenset(_PLAIN)


def _missing(value: Any) -> bool:
    """Return True for None and NaN: what pandas counts as missing (an empty CSV cell)."""
    return value is None or (type(value) is float and value != value)


def _plain(value: Any) -> Any:
    """Return a scalar as its plain Python type (NumPy scalars, subclasses of str or int)."""
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    for kind in (bool, int, float, str):  # bool first: a bool is an int too
        if isinstance(value, kind):
            return kind(value)
    return value


def column_dtype(values: Sequence[Any], types: set[type] | None = None) -> str:
    """Return the dtype pandas gives a column of these plain scalars (its inference rules).

    Integers fit int64, else uint64, else the column is object; with floats or with a gap
    they become float64 (if they fit either); booleans with a gap or with anything else,
    and mixed kinds, are object; text with gaps is pandas's str. `types`: the set of the
    values' types, if known.
    """
    if not values:
        return OBJECT
    types = set(map(type, values)) if types is None else set(types)
    gaps = type(None) in types
    types.discard(type(None))
    if float in types and str in types and all(v != v for v in values if type(v) is float):
        types.discard(float)  # text with NaN gaps (NaN is the only float)
        gaps = True
    if not types:
        return OBJECT
    if types == {float}:
        return FLOAT64
    if types == {bool}:
        return OBJECT if gaps else BOOL
    if types == {str}:
        return STR
    if int in types and types <= {int, float}:
        ints = [v for v in values if type(v) is int]
        low, high = min(ints), max(ints)
        signed = low >= -(2 ** 63) and high < 2 ** 63
        unsigned = low >= 0 and high < 2 ** 64
        if float in types or gaps:
            return FLOAT64 if signed or unsigned else OBJECT
        return INT64 if signed else UINT64 if unsigned else OBJECT
    return OBJECT  # booleans with NaN, text with numbers, ...


def _coerced(values: Sequence[Any], dtype: str, types: set[type]) -> tuple[Any, ...]:
    """Return a column's values as pandas holds them: float64 as floats, NaN for each gap."""
    if dtype == FLOAT64:
        if types == {float}:
            return tuple(values)
        if type(None) not in types:
            return tuple(map(float, values))
        return tuple(math.nan if v is None else float(v) for v in values)
    if dtype == NULLABLE_INT:
        return tuple(None if _missing(v) else int(v) for v in values)
    return tuple(values)


def _cells(values: Sequence[Any], dtype: str) -> list[str]:
    """Return a column's CSV cells as `DataFrame.to_csv` writes them (gaps empty)."""
    if dtype == FLOAT64:
        # NumPy's float64-to-text is Python's shortest repr (tested on random bit patterns).
        return ["" if v != v else repr(v) for v in values]
    if dtype in (INT64, UINT64, BOOL):
        return [str(v) for v in values]
    if dtype == STR:  # text, and None or NaN for a gap
        return [v if type(v) is str else "" for v in values]
    return ["" if _missing(v) else str(v) for v in values]


class _Lines:
    """A file-like sink that keeps each `write` (one CSV row) as an item of a list."""

    def __init__(self, lines: list[str]) -> None:
        self.write = lines.append


def _quoted(cell: str) -> str:
    """Return a CSV field as the csv module writes it in a row of several (QUOTE_MINIMAL).

    A field holding the quote character or the delimiter is always quoted (the quote
    doubled); the csv module decides any other (which characters force quotes differs
    between Python versions).
    """
    if '"' in cell:
        return '"' + cell.replace('"', '""') + '"'
    if "," in cell or "\n" in cell:
        return '"' + cell + '"'
    if not cell:
        return cell
    lines: list[str] = []
    csv.writer(_Lines(lines), lineterminator="\n").writerow([cell, ""])
    return lines[0][:-2]  # without the empty last field's "," and the line end


@dataclass(frozen=True, eq=False)
class RunsTable:
    """The tidy runs table: named columns of one value per run, typed as pandas types them.

    `columns` may name a column twice, as a DataFrame may (the engine's runs table names
    each metric once: `audit.results.build_runs_table`). `data[name]` is the column's
    values; `dtypes[name]` its pandas dtype. `json_columns` are the non-scalar outputs
    (JSON text); `content_digest` names the table's content apart from `cache_hit` (None
    when some run's stored outcome is unknown).
    """

    columns: tuple[str, ...]
    data: Mapping[str, tuple[Any, ...]]
    dtypes: Mapping[str, str]
    json_columns: tuple[str, ...] = ()
    content_digest: str | None = None

    @classmethod
    def build(cls, data: Mapping[str, Sequence[Any]], columns: Iterable[str] | None = None, *,
              integer: Iterable[str] = (), json_columns: Iterable[str] = (),
              content_digest: str | None = None) -> RunsTable:
        """Return the table of these columns, typed as `pandas.DataFrame(data, columns)` is.

        `integer` names columns cast to pandas's nullable integers (`astype("Int64")`).
        """
        names = tuple(data if columns is None else columns)
        lengths = {len(data[n]) for n in names}
        if len(lengths) > 1:
            raise ValueError(f"'data' must hold columns of one length (got {sorted(lengths)})")
        typed: dict[str, tuple[Any, ...]] = {}
        dtypes: dict[str, str] = {}
        cast = set(integer)
        for name in dict.fromkeys(names):
            values = data[name]
            types = set(map(type, values))
            if not _PLAIN_TYPES.issuperset(types):
                values = [_plain(v) for v in values]
                types = set(map(type, values))
            dtype = NULLABLE_INT if name in cast else column_dtype(values, types)
            typed[name], dtypes[name] = _coerced(values, dtype, types), dtype
        return cls(names, typed, dtypes, tuple(json_columns), content_digest)

    @classmethod
    def from_pandas(cls, frame: Any, json_columns: Iterable[str] | None = None) -> RunsTable:
        """Return the table of a DataFrame (its dtypes kept; `attrs` give the JSON columns)."""
        names = tuple(str(c) for c in frame.columns)
        data: dict[str, tuple[Any, ...]] = {}
        dtypes: dict[str, str] = {}
        for name in dict.fromkeys(names):
            series = frame[name]
            dtype = str(series.dtype)
            values = series.tolist()
            if dtype == NULLABLE_INT:
                values = [None if _missing(v) or str(v) == "<NA>" else int(v) for v in values]
            elif dtype not in (INT64, UINT64, FLOAT64, BOOL, STR):
                dtype = OBJECT
            data[name], dtypes[name] = tuple(values), dtype
        if json_columns is None:
            json_columns = (getattr(frame, "attrs", None) or {}).get("json_columns") or ()
        return cls(names, data, dtypes, tuple(json_columns),
                   (getattr(frame, "attrs", None) or {}).get("content_digest"))

    def __len__(self) -> int:
        """Return the number of rows (runs)."""
        return len(next(iter(self.data.values()), ()))

    def __getitem__(self, name: str) -> tuple[Any, ...]:
        """Return the values of column `name` (KeyError if the table has no such column)."""
        return self.data[name]

    def to_csv(self) -> str:
        """Return the CSV text `DataFrame.to_csv(index=False, lineterminator="\\n")` writes."""
        cells = {name: _cells(self.data[name], self.dtypes[name]) for name in self.data}
        lines: list[str] = []
        # pandas writes through the csv module with these settings (quote only where needed);
        # the writer calls `write` once per row.
        writer = csv.writer(_Lines(lines), lineterminator="\n", quoting=csv.QUOTE_MINIMAL)
        writer.writerow(self.columns)
        tail = len(self.columns)
        # At least two leading columns: a row of one empty field is written as "" alone.
        while tail > 2 and self.columns[tail - 1] in self.json_columns:
            tail -= 1
        if tail == len(self.columns):
            writer.writerows(zip(*(cells[name] for name in self.columns), strict=True))
            return "".join(lines)
        # The trailing JSON columns hold most of the text (routes, curves): quoted here, which
        # is the csv module's quoting of them exactly (`_quoted`) and several times faster.
        writer.writerows(zip(*(cells[name] for name in self.columns[:tail]), strict=True))
        quoted = [[_quoted(c) for c in cells[name]] for name in self.columns[tail:]]
        for i, row in enumerate(zip(*quoted, strict=True), start=1):
            lines[i] = lines[i][:-1] + "," + ",".join(row) + "\n"
        return "".join(lines)

    def to_pandas(self) -> Any:
        """Return the table as the DataFrame earlier versions built (pandas imported here)."""
        import pandas as pd

        frame = pd.DataFrame({n: list(v) for n, v in self.data.items()},
                             columns=list(self.columns))
        for name, dtype in self.dtypes.items():
            if dtype == NULLABLE_INT:
                frame[name] = frame[name].astype("Int64")
        frame.attrs["json_columns"] = list(self.json_columns)
        frame.attrs["content_digest"] = self.content_digest
        return frame


def as_table(runs: RunsTable | Any) -> RunsTable:
    """Return `runs` as a RunsTable: a table as it is, a pandas DataFrame read with its dtypes."""
    return runs if isinstance(runs, RunsTable) else RunsTable.from_pandas(runs)
