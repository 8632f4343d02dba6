"""Run the command line: `python -m audit`."""

from __future__ import annotations

from audit.cli import run

__all__: list[str] = []

if __name__ == "__main__":
    run()
