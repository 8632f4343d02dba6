"""Sutton & Barto's cliff walking (Example 6.6, Figure 6.3): a domain plugged in by entry point.

``model`` (the grid as arrays, equal to Gymnasium's ``CliffWalking-v1``), ``config`` (the
stated settings and the unstated choices), ``td`` (Sarsa, Q-learning and Expected Sarsa,
compiled), ``figures`` and ``plugin`` (the only module that registers anything). Nothing
is imported here, so loading the entry point costs no Numba.
"""

from __future__ import annotations

__all__: list[str] = []
