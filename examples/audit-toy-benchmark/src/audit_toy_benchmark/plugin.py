"""The plugin's entry module: declarations only (NumPy is imported inside the solvers,
the figure module inside its hook)."""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any

from audit.plugins import Choice, DomainInfo, Metric, Param, SolverInfo, hookimpl

DOMAIN = "toybench"


def load_dataset(spec: Any) -> dict[str, Any]:
    """Return a dataset spec checked: {blobs: {size: N, separation: d}}."""
    blobs = spec.get("blobs") if isinstance(spec, dict) and len(spec) == 1 else None
    if not isinstance(blobs, dict) or set(blobs) - {"size", "separation"}:
        raise ValueError(f"'dataset' must be {{blobs: {{size: N, separation: d}}}} (got {spec!r})")
    size, sep = blobs.get("size", 1000), blobs.get("separation", 2.0)
    if isinstance(size, bool) or not isinstance(size, int) or not 2 <= size <= 10_000_000:
        raise ValueError(f"'size' must be an integer in [2, 10000000] (got {size!r})")
    if isinstance(sep, bool) or not isinstance(sep, int | float) or not 0 <= sep <= 20:
        raise ValueError(f"'separation' must be a number in [0, 20] (got {sep!r})")
    return {"size": size, "separation": float(sep)}


def check_dataset(spec: Any) -> list[tuple[str, str]]:
    """Return (expected, got) for a dataset too large to draw (checked before building it)."""
    blobs = spec.get("blobs") if isinstance(spec, dict) else None
    size = blobs.get("size") if isinstance(blobs, dict) else None
    if isinstance(size, int) and not isinstance(size, bool) and not 2 <= size <= 10_000_000:
        return [("'size' in [2, 10000000]", repr(size))]
    return []


def dataset_digest(data: dict[str, Any]) -> str:
    """Return the content hash of a dataset spec (the data are drawn from it and the seed)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def dataset_label(spec: Any) -> str:
    """Return a short label: 'blobs n=50000 d=2'."""
    data = load_dataset(spec)
    return f"blobs n={data['size']} d={data['separation']:g}"


def nearest_centroid(data: dict[str, Any], *, seed: int | None, batch_size: int = 10_000,
                     train_share: float = 0.5) -> dict[str, Any]:
    """Draw two unit-variance 1-D classes, fit their centroids, return the test accuracy."""
    import numpy as np  # heavy imports live inside the solver

    rng = np.random.default_rng(seed)
    n, d = data["size"], data["separation"]
    labels = rng.integers(0, 2, n)
    x = rng.normal(loc=np.where(labels == 1, d / 2, -d / 2), scale=1.0)
    n_train = max(2, int(n * train_share))
    xt, yt = x[:n_train], labels[:n_train]
    centroids = [xt[yt == k].mean() if np.any(yt == k) else 0.0 for k in (0, 1)]
    correct = 0
    for start in range(n_train, n, batch_size):  # predict in batches, as a real harness would
        xb, yb = x[start:start + batch_size], labels[start:start + batch_size]
        pred = (np.abs(xb - centroids[1]) < np.abs(xb - centroids[0])).astype(int)
        correct += int((pred == yb).sum())
    return {"accuracy": correct / max(1, n - n_train), "test_size": n - n_train}


def bayes_rate(data: dict[str, Any], *, seed: int | None) -> dict[str, Any]:
    """Return the Bayes accuracy of the two classes: Phi(d / 2)."""
    return {"accuracy": 0.5 * (1 + math.erf(data["separation"] / 2 / math.sqrt(2)))}


@hookimpl
def audit_add_domains() -> list[DomainInfo]:
    """Return the benchmark's domain: its datasets are the instances."""
    return [DomainInfo(
        DOMAIN, load_dataset, dataset_digest, dataset_label,
        choices=lambda: [Choice("train_share", 0.5, "The paper does not say how the data "
                                "are split; half for the centroids is the simplest.",
                                (0.2, 0.8))],
        default_seeds=10,
        packages=("numpy",),
        example_instance={"blobs": {"size": 50_000, "separation": 2.0}},
        # The domain's own bound: a 50 000-point dataset is fine, 10**8 is refused unbuilt.
        check_instance=check_dataset,
    )]


@hookimpl
def audit_add_solvers() -> list[SolverInfo]:
    """Return the benchmark's two solvers."""
    return [
        SolverInfo(
            "nearest_centroid", nearest_centroid, DOMAIN, deterministic=False,
            params=(Param("batch_size", int, 10_000, "Points predicted per batch",
                          low=1, high=10_000_000),
                    Param("train_share", float, 0.5, "Share of the points that fit the "
                          "centroids", low=0.0, high=1.0, low_open=True, high_open=True)),
            metric_info=(Metric("accuracy", "fraction", "share", "Test accuracy"),
                         Metric("test_size", kind="count")),
            description="Nearest-centroid classifier on two Gaussian classes"),
        SolverInfo(
            "bayes_rate", bayes_rate, DOMAIN, deterministic=True,
            metric_info=(Metric("accuracy", "fraction", "share"),),
            description="The Bayes-optimal accuracy, Phi(d / 2)"),
    ]


@hookimpl
def audit_add_figures() -> dict[str, Any]:
    """Return the benchmark's figure (its module, and matplotlib, imported only here)."""
    from audit_toy_benchmark.figures import FIGURES

    return FIGURES


def datasets() -> int:
    """Print the example dataset of the toy benchmark."""
    print(dataset_label({"blobs": {"size": 50_000, "separation": 2.0}}))
    return 0


@hookimpl
def audit_add_commands(app: Any) -> None:
    """Add `audit toybench-datasets`."""
    app.command("toybench-datasets")(datasets)
