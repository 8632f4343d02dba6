"""The runs table without pandas: typed as pandas types it, written as pandas writes it."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import table_columns

from audit.table import RunsTable, as_table, column_dtype

# Base columns as the engine gives them, a metric with gaps (ints become floats), one that is
# a boolean in some runs only, text with commas, quotes and a line break, and JSON outputs.
FIXTURE = {
    "run_id": ["a1", "b2", "c3", "d4"],
    "solver": ["astar", "q_learning", 'say "hi", then', "multi\nline"],
    "seed": [None, 0, 1, 2],
    "cache_hit": [True, False, True, True],
    "seconds": [0.001881144, 1.0, 2.5e-07, 1e16],
    "error": [None, None, "ValueError: bad, very bad", None],
    "expanded": [55, math.nan, 12, 3],
    "reached": [True, math.nan, False, True],
    "score": [1, 2, 3, 4],
    "mixed": [1, 2.5, math.nan, -0.0],
    "gap": [None, None, None, None],
    "path": ['[[0,0],[1,1]]', math.nan, "[]", '{"a":"b, c"}'],
    "curve": ["[0.5,0.25]", "[1]", math.nan, '"text"'],
}
JSON = ("path", "curve")


def _frame(data: dict, columns: list[str] | None = None) -> pd.DataFrame:
    """Return the DataFrame the engine used to build: the columns as lists, seed Int64."""
    frame = pd.DataFrame(data, columns=columns)
    if "seed" in frame.columns:
        frame["seed"] = frame["seed"].astype("Int64")
    return frame


def _pandas_csv(frame: pd.DataFrame) -> str:
    return frame.to_csv(index=False, lineterminator="\n")


def test_the_fixture_is_written_byte_for_byte_as_pandas_writes_it() -> None:
    table = RunsTable.build(FIXTURE, integer=("seed",), json_columns=JSON)
    assert table.to_csv() == _pandas_csv(_frame(FIXTURE))
    pd.testing.assert_frame_equal(table.to_pandas(), _frame(FIXTURE))
    assert table.to_pandas().attrs["json_columns"] == list(JSON)
    assert len(table) == 4 and table["expanded"][1] != table["expanded"][1]  # a NaN gap
    assert table["expanded"][0] == 55.0 and isinstance(table["expanded"][0], float)


def test_a_column_named_twice_is_written_twice_as_a_dataframe_does() -> None:
    data = {"run_id": ["a", "b"], "x": [1.0, "[2]"], "y": [True, math.nan]}
    columns = ["run_id", "x", "y", "x"]
    table = RunsTable.build(data, columns, json_columns=("x",))
    assert table.to_csv() == _pandas_csv(pd.DataFrame(data, columns=columns))


@pytest.mark.parametrize("values, dtype", [
    ([1, 2], "int64"), ([1, None], "float64"), ([1, math.nan], "float64"),
    ([True, False], "bool"), ([True, None], "object"), ([True, 1], "object"),
    (["a", None], "str"), (["a", 1], "object"), ([None, None], "object"),
    ([math.nan, None], "float64"), ([2**63, 1], "uint64"), ([2**63, None], "float64"),
    ([-1, 2**63], "object"), ([2**64, None], "object"), ([2**64, 1.5], "object"),
])
def test_column_dtypes_follow_pandas(values: list, dtype: str) -> None:
    assert column_dtype(values) == dtype
    given_by_pandas = str(pd.DataFrame({"c": values})["c"].dtype)
    assert given_by_pandas == dtype or (dtype, given_by_pandas) == ("str", "object")  # pandas 2


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 6).flatmap(lambda rows: st.lists(table_columns(rows), min_size=1,
                                                         max_size=6)),
       st.integers(0, 3))
def test_any_table_is_typed_and_written_as_pandas_does(columns: list[list], n_json: int) -> None:
    names = [f"c{i}" for i in range(len(columns))]
    data = dict(zip(names, columns, strict=True))
    # The last columns as JSON outputs: the writer quotes those itself.
    table = RunsTable.build(data, json_columns=names[len(names) - n_json:] if n_json else ())
    frame = pd.DataFrame(data)
    for name in names:
        assert table.dtypes[name] == str(frame[name].dtype) or (
            table.dtypes[name], str(frame[name].dtype)) == ("str", "object")
    assert table.to_csv() == _pandas_csv(frame)
    pd.testing.assert_frame_equal(table.to_pandas(), frame)


def test_numpy_scalars_are_read_as_the_plain_values_they_hold() -> None:
    import numpy as np

    data = {"i": [np.int64(3), np.int64(-1)], "f": [np.float64(0.1), math.nan],
            "b": [np.bool_(True), np.bool_(False)], "s": [np.str_("x"), None]}
    table = RunsTable.build(data)
    assert table.dtypes == {"i": "int64", "f": "float64", "b": "bool", "s": "str"}
    assert table.to_csv() == "i,f,b,s\n3,0.1,True,x\n-1,,False,\n"
    assert type(table["i"][0]) is int and type(table["b"][0]) is bool


def test_a_dataframe_is_read_with_its_dtypes() -> None:
    frame = _frame(FIXTURE)
    frame.attrs["json_columns"] = list(JSON)
    table = as_table(frame)
    assert table.json_columns == JSON and table.dtypes["seed"] == "Int64"
    assert table["seed"] == (None, 0, 1, 2)
    assert table.to_csv() == _pandas_csv(frame)
    assert as_table(table) is table


def test_a_table_of_no_runs_is_its_header() -> None:
    data = {"run_id": [], "seed": [], "x": []}
    table = RunsTable.build(data, integer=("seed",))
    assert len(table) == 0 and table.to_csv() == "run_id,seed,x\n" == _pandas_csv(_frame(data))


def test_columns_of_different_lengths_are_refused() -> None:
    with pytest.raises(ValueError, match="'data' must hold columns of one length"):
        RunsTable.build({"a": [1], "b": [1, 2]})
