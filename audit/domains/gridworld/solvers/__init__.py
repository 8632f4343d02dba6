"""The grid world's solvers as the plugin API sees them: one module per solver family.

Each module (``astar``, ``dp``, ``tracking``, ``qlearning``, ``execution``, ``dqn``)
declares its solvers' parameters and metrics and holds the functions the engine calls,
importing only the domain modules those functions use; ``declarations`` holds what they
share. A run's cache key names the code of its solver's module and, transitively, of the
package modules it imports (``audit.cache.code_fingerprint``), so an edit to the DQN
invalidates the DQN's runs and not A*'s. This package module therefore imports nothing:
it is part of every solver's code. ``plugin.py`` collects the modules' ``SOLVERS``.
"""

from __future__ import annotations

__all__: list[str] = []
