"""Figures of the grid-world domain, one module each, with what they share in `common`.

* `routes`: the [Re] paper's Figure 1, each condition's route over each map;
* `tracking`: tracked trajectories over each map, speed and heading against time;
* `scaling`: cost against grid size on log-log axes, with fitted growth exponents.

Each is `fn(figure: audit.figures.FigureInput) -> matplotlib Figure`, registered by
`plugin.py`. This package's `__init__` imports none of them, so each figure's cache key
names only the code that figure runs.
"""

from __future__ import annotations

__all__: list[str] = []  # the figures are its modules, imported by name
