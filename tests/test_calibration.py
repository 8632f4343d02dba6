"""A fast subset of the calibration suite (benchmarks/calibration.py) as tests."""

from __future__ import annotations

import pytest

from audit import registry
from benchmarks import calibration


@pytest.fixture(scope="module")
def rows():
    try:
        yield {r["label"]: r for r in calibration.run(reps=300, quick=True)}
    finally:
        for name in ("calib_continuous", "calib_binary"):
            registry.unregister(name)


def test_the_synthetic_solvers_come_through_the_plugin_api(rows) -> None:
    info = registry.get_solver("calib_binary")
    assert info.metric("score").kind == "binary" and not info.deterministic


def test_false_positives_are_near_alpha(rows) -> None:
    # 300 replicates: a Monte-Carlo se of about 1.3 %; the full table has 2000.
    for label in ("normal, 5 seeds x 4 maps", "normal, 5 seeds x 4 maps, map effects"):
        assert 0.01 <= rows[label]["rate"] <= 0.095, rows[label]


def test_intervals_cover_at_five_seeds(rows) -> None:
    for label, row in rows.items():
        if label.startswith(("mean", "success rate")):
            assert row["rate"] >= 0.91, row


def test_band_decisions_err_rarely(rows) -> None:
    for label, row in rows.items():
        if label.startswith("truth"):
            assert row["rate"] <= 0.05 + 3 * max(row["mc_se"], 0.01), row


def test_table_has_the_monte_carlo_error(rows) -> None:
    text = calibration.table(list(rows.values()))
    assert "MC s.e." in text and "false positives" in text


def test_a_cell_near_its_target_edge_is_unsettled() -> None:
    cell = calibration.Cell("s", "l", "4-6 %", (0.04, 0.06), lambda rep: False)
    assert not cell.settled(0.061, 2000)  # 1 replicate in 1000 from the edge: noise
    assert cell.settled(0.05, 8000) and cell.settled(0.09, 2000)
    assert not cell.settled(0.05, 2000)  # the 4-6 % band is narrower than its 99 % range
    assert not cell.settled(0.0, 10)  # no replicate counted is no certainty either
    assert calibration.Cell("s", "l", "reported", None, lambda rep: False).settled(0.5, 1)


def test_unsettled_cells_get_more_replicates_that_extend_the_sequence(monkeypatch) -> None:
    seen: list[int] = []

    def replicate(rep: int) -> bool:
        seen.append(rep)
        return rep % 20 == 0  # exactly 5 %: on the edge of "<= 5 %" however many

    edge = calibration.Cell("s", "edge", "<= 5 %", (None, 0.05), replicate)
    monkeypatch.setattr(calibration, "cells", lambda quick=False: iter([edge]))
    monkeypatch.setattr(calibration, "register", lambda: None)
    row = calibration._run_cell(0, 100, False, max_reps=400)
    assert row["reps"] == 400 and seen == list(range(400)) and not row["settled"]
    assert row["rate"] == pytest.approx(0.05) and row["met"]


def test_cells_run_again_replace_or_join_the_recorded_rows_in_table_order() -> None:
    order = [(c.section, c.label) for c in calibration.cells()]
    row = lambda k, rate: {"section": k[0], "label": k[1], "rate": rate}  # noqa: E731
    recorded = [row(order[3], 0.1), row(order[0], 0.2)]
    out = calibration.merged(recorded, [row(order[3], 0.5), row(order[1], 0.3)])
    assert [(r["section"], r["label"]) for r in out] == [order[0], order[1], order[3]]
    assert [r["rate"] for r in out] == [0.2, 0.3, 0.5]
