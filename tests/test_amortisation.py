"""Tests for audit.domains.gridworld.amortisation: the learn-once vs replan-always cost model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from audit.domains.gridworld import amortisation
from audit.domains.gridworld.amortisation import break_even, cumulative_costs


def test_public_names() -> None:
    assert set(amortisation.__all__) == {"break_even", "cumulative_costs"}


def test_break_even_on_the_re_papers_figures_is_about_80() -> None:
    value = break_even(34_612, 434)
    assert value == pytest.approx(79.75, abs=0.01)
    assert round(value) == 80


def test_cumulative_costs_cross_at_the_break_even() -> None:
    learned, replanning = cumulative_costs(34_612, 434, 200)
    assert learned.shape == replanning.shape == (201,)
    assert learned[0] == 34_612 and replanning[0] == 0
    cheaper = np.flatnonzero(learned <= replanning)
    assert cheaper[0] == math.ceil(break_even(34_612, 434)) == 80


def test_policy_cost_and_explicit_counts() -> None:
    learned, replanning = cumulative_costs(100.0, 10.0, [0, 5, 20], policy_cost=5.0)
    assert learned.tolist() == [100.0, 125.0, 200.0]
    assert replanning.tolist() == [0.0, 50.0, 200.0]
    assert break_even(100.0, 10.0, 5.0) == 20.0
    assert break_even(100.0, 10.0, 10.0) == math.inf  # learning never pays off
    assert break_even(0.0, 10.0) == 0.0


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((-1, 434), "train_cost"),
        ((math.nan, 434), "train_cost"),
        ((34_612, math.inf), "per_traversal_cost"),
        ((34_612, "434"), "per_traversal_cost"),
        ((True, 434), "train_cost"),
    ],
)
def test_bad_costs_raise(args: tuple, field: str) -> None:
    with pytest.raises(ValueError, match=rf"'{field}' must .* \(got "):
        break_even(*args)
    with pytest.raises(ValueError, match=rf"'{field}' must .* \(got "):
        cumulative_costs(*args, 10)


@pytest.mark.parametrize("traversals", [-1, [[1, 2]], [1, -2], [1.0, math.nan]])
def test_bad_traversals_raise(traversals: object) -> None:
    with pytest.raises(ValueError, match=r"'traversals' must .* \(got "):
        cumulative_costs(1.0, 1.0, traversals)


def test_bad_policy_cost_raises() -> None:
    with pytest.raises(ValueError, match=r"'policy_cost' must .* \(got -1"):
        break_even(1.0, 1.0, -1)
