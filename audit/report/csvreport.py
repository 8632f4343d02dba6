"""Render runs.csv: the tidy runs table, one row per run."""

from __future__ import annotations

from audit.table import RunsTable

__all__ = ["render_csv"]


def render_csv(runs: RunsTable) -> str:
    """Serialise the runs table to CSV text without the index."""
    # "\n" line endings whatever the platform, so the file is byte-identical everywhere.
    return runs.to_csv()
