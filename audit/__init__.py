"""audit: statistical reproducibility audits of published claims."""

from __future__ import annotations

from audit.errors import AuditError, SpecError, SpecErrors

__all__ = ["AuditError", "SpecError", "SpecErrors", "__version__"]

# Part of every run's cache key: bump it when a change alters any run's numbers.
__version__ = "0.1.0"
