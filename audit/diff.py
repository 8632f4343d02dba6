"""Compare two verifications: which claims changed verdict, status or observed value.

`audit diff OLD NEW` reads two `results.json` files (or report folders holding one) and
lists each claim whose verdict, as-expected status or observed value changed. A claim that
was as expected and no longer is a *regression*, and so is a claim added with an unexpected
verdict; the command exits 1 on any, as asv's
`compare` does for benchmarks, so a lab's CI can keep a paper's claims from breaking
silently as its code evolves. Both files are read by `audit.results.load_results`, so one
written by an earlier version (results format 1) compares with a current one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Literal

from audit.cache import finite
from audit.results import ChangeStatus, ClaimChange, ClaimResult, Results, load_results

__all__ = ["ClaimChange", "compare", "format_changes", "load_results"]

# Observed values closer than this (relative) are the same number printed twice.
_REL_TOL = 1e-9


def _same_number(a: float | None, b: float | None) -> bool:
    """Return whether two observed values are equal (both missing counts as equal)."""
    if a is None or b is None:
        return a is b
    return math.isclose(a, b, rel_tol=_REL_TOL, abs_tol=0.0)


def _by_id(results: Results) -> dict[str, ClaimResult]:
    """Index a verification's claims by id."""
    return {c.id: c for c in results.claims}


def compare(old: Results, new: Results) -> list[ClaimChange]:
    """Return the claims that differ between `old` and `new`, in `new`'s order, then removed."""
    before, after = _by_id(old), _by_id(new)
    out: list[ClaimChange] = []
    for cid in [*after, *(c for c in before if c not in after)]:
        o, n = before.get(cid), after.get(cid)
        change = ClaimChange(
            id=cid,
            status="changed",
            old_verdict=o.verdict if o else None,
            new_verdict=n.verdict if n else None,
            old_as_expected=o.as_expected if o else None,
            new_as_expected=n.as_expected if n else None,
            old_observed=finite(o.observed) if o else None,
            new_observed=finite(n.observed) if n else None,
        )
        if o is None:
            status: ChangeStatus = "added"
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
        out.append(replace(change, status=status))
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
        # Name what was compared: a claim's inputs, band or interval may have changed, and
        # "no claim changed" read as nothing did.
        return (f"no claim's verdict, as-expected status or observed value changed "
                f"between {old_name} and {new_name}\n")
    header = ("claim", "change", f"verdict ({old_name})", f"verdict ({new_name})",
              f"observed ({old_name})", f"observed ({new_name})")
    rows = [(c.id, c.status, _verdict(c.old_verdict, c.old_as_expected),
             _verdict(c.new_verdict, c.new_as_expected), _observed(c.old_observed),
             _observed(c.new_observed)) for c in changes]
    # Claims that left or joined the verification are named apart: a removed claim is no
    # longer checked at all, which a gate's reader must not miss in "changed".
    kinds = [f"{n} {what}" for what in ("removed", "added")
             if (n := sum(c.status == what for c in changes))]
    tail = (f"{len(changes)} claim{'s' if len(changes) != 1 else ''} changed"
            f"{' (' + ', '.join(kinds) + ')' if kinds else ''}, {regressions} regressed")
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
