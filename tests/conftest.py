"""Shared fixtures: the toy solvers, claim-file helpers and an isolated cache."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
TOY_DIR = DATA / "toy_claims"
if str(TOY_DIR) not in sys.path:
    # The toy solvers are a plugin module, importable by name here and in worker processes.
    sys.path.insert(0, str(TOY_DIR))

import toy_solvers  # noqa: E402,F401  (registers the toy domain and solvers)


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Point the default cache at a fresh folder so tests never share runs by accident."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("AUDIT_CACHE_DIR", str(cache))
    return cache


@pytest.fixture
def write_claim(tmp_path: Path):
    """Return a function writing dedented YAML text to a claim file and returning its path."""
    counter = iter(range(10_000))

    def write(text: str, name: str | None = None) -> Path:
        path = tmp_path / "claims" / (name or f"claim{next(counter)}.yaml")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write


HEADER = """\
title: A toy claim
source: {paper: toy-paper, location: Table 1}
statement: The toy method does the toy thing.
"""


@pytest.fixture
def header() -> str:
    """Return the common fields every toy claim needs."""
    return HEADER


@pytest.fixture
def audit_env() -> dict[str, str]:
    """Return the environment for `python -m audit` subprocesses (toy solvers importable)."""
    import os

    env = dict(os.environ)
    root = Path(__file__).resolve().parents[1]
    env["PYTHONPATH"] = os.pathsep.join([str(root), str(TOY_DIR), env.get("PYTHONPATH", "")])
    return env
