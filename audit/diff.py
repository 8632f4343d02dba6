"""Compare two verifications: which claims changed verdict, status or observed value.

`audit diff OLD NEW` reads two `results.json` files (or report folders holding one) and
lists each claim whose verdict, as-expected status or observed value changed. A claim that
was as expected and no longer is a *regression*; the command exits 1 on any, as asv's
`compare` does for benchmarks, so a lab's CI can keep a paper's claims from breaking
silently as its code evolves.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from audit.errors import UsageError
from audit.messages import described

__all__ = ["ClaimChange", "compare", "format_changes", "load_results"]

Status = Literal["regressed", "fixed", "changed", "added", "removed"]

# Observed values closer than this (relative) are the same number printed twice.
_REL_TOL = 1e-9


@dataclass(frozen=True)
class ClaimChange:
    """One claim that differs between two verifications."""

    id: str
    status: Status
    old_verdict: str | None
    new_verdict: str | None
    old_as_expected: bool | None
    new_as_expected: bool | None
    old_observed: float | None
    new_observed: float | None

    @property
    def regressed(self) -> bool:
        """Return whether the claim was as expected before and is not now."""
        return self.status == "regressed"


def load_results(path: str | Path) -> dict[str, Any]:
    """Read a results.json, or the one inside a report folder; raise UsageError if unusable."""
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"'{path}' must be a results.json or a report folder holding one "
                         f"(got nothing at {p})") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UsageError(f"'{path}' must be a readable results.json (got "
                         f"{described(exc)})") from None
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
        raise UsageError(f"'{path}' must be an audit results.json with a 'claims' list "
                         f"(got {type(data).__name__})")
    return data


def _number(value: Any) -> float | None:
    """Return a finite float, or None for anything else."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) else None


def _same_number(a: float | None, b: float | None) -> bool:
    """Return whether two observed values are equal (both missing counts as equal)."""
    if a is None or b is None:
        return a is b
    return math.isclose(a, b, rel_tol=_REL_TOL, abs_tol=0.0)


def _by_id(results: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """Index a results document's claims by id."""
    return {str(c.get("id")): c for c in results["claims"] if isinstance(c, Mapping)}


def compare(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[ClaimChange]:
    """Return the claims that differ between `old` and `new`, in `new`'s order, then removed."""
    before, after = _by_id(old), _by_id(new)
    out: list[ClaimChange] = []
    for cid in [*after, *(c for c in before if c not in after)]:
        o, n = before.get(cid), after.get(cid)
        change = ClaimChange(
            id=cid,
            status="changed",
            old_verdict=o.get("verdict") if o else None,
            new_verdict=n.get("verdict") if n else None,
            old_as_expected=bool(o.get("as_expected")) if o else None,
            new_as_expected=bool(n.get("as_expected")) if n else None,
            old_observed=_number(o.get("observed")) if o else None,
            new_observed=_number(n.get("observed")) if n else None,
        )
        if o is None:
            status: Status = "added"
        elif n is None:
            status = "removed"
        elif change.old_as_expected and not change.new_as_expected:
            status = "regressed"
        elif not change.old_as_expected and change.new_as_expected:
            status = "fixed"
        elif (change.old_verdict == change.new_verdict
              and _same_number(change.old_observed, change.new_observed)):
            continue
        else:
            status = "changed"
        out.append(ClaimChange(**{**change.__dict__, "status": status}))
    return out


def _verdict(verdict: str | None, as_expected: bool | None) -> str:
    """Return a verdict with its status, e.g. 'not reproduced · expected'."""
    if verdict is None:
        return "-"
    if not as_expected:
        return f"{verdict} · unexpected"
    return verdict if verdict == "reproduced" else f"{verdict} · expected"


def _observed(value: float | None) -> str:
    """Return an observed value with four significant digits, or '-'."""
    return "-" if value is None else f"{value:.4g}"


def format_changes(changes: Sequence[ClaimChange], *, fmt: Literal["text", "md"] = "text",
                   old_name: str = "old", new_name: str = "new") -> str:
    """Return the changes as a plain-text or GitHub-flavoured Markdown table."""
    regressions = sum(c.regressed for c in changes)
    if not changes:
        return f"no claim changed between {old_name} and {new_name}\n"
    header = ("claim", "change", f"verdict ({old_name})", f"verdict ({new_name})",
              f"observed ({old_name})", f"observed ({new_name})")
    rows = [(c.id, c.status, _verdict(c.old_verdict, c.old_as_expected),
             _verdict(c.new_verdict, c.new_as_expected), _observed(c.old_observed),
             _observed(c.new_observed)) for c in changes]
    tail = (f"{len(changes)} claim{'s' if len(changes) != 1 else ''} changed, "
            f"{regressions} regressed")
    if fmt == "md":
        esc = [[cell.replace("|", "\\|") for cell in row] for row in rows]
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(row) + " |" for row in esc]
        return "\n".join(lines) + f"\n\n{tail}\n"
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    fmt_row = "  ".join(f"{{:<{w}}}" for w in widths)
    lines = [fmt_row.format(*header), fmt_row.format(*("-" * w for w in widths))]
    lines += [fmt_row.format(*row) for row in rows]
    return "\n".join(lines) + f"\n{tail}\n"
