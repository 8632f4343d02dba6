"""Hypothesis strategies shared by the test modules."""

from __future__ import annotations

from hypothesis import strategies as st

__all__ = ["intervals", "p_value_lists", "yaml_scalars", "yaml_values"]

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@st.composite
def intervals(draw: st.DrawFn) -> tuple[float, float]:
    """Draw a closed interval [lo, hi] with lo <= hi."""
    a, b = draw(finite), draw(finite)
    return (min(a, b), max(a, b))


p_value_lists = st.lists(st.floats(min_value=0.0, max_value=1.0, allow_nan=False),
                         min_size=1, max_size=30)

yaml_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), finite,
                         st.text(max_size=20))
yaml_values = st.recursive(
    yaml_scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=10), inner, max_size=4)),
    max_leaves=20,
)
