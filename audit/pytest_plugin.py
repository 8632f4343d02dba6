"""Claims as pytest items: `pytest --audit claims/`.

Registered through the `pytest11` entry point and inert unless `--audit` is given (like
pytest-mypy's `--mypy`). Each claim of each claim file becomes one test item:

* reproduced, as expected            -> passed
* an expected non-reproduction       -> xfailed, with the claim's stated reason
* an unexpected verdict              -> failed, the evidence summary as the failure text
* error                              -> error (raised in the item's setup)

Items share `audit`'s run cache (`--audit-cache-dir`, else `$AUDIT_CACHE_DIR`, else
`.audit-cache`), so runs two claims need are computed once, across pytest-xdist workers
too; `-k` matches claim ids and tags, and `--lf`, `-x` and `--junitxml` work as for any item.
This module imports nothing heavy at pytest start-up: the engine loads on the first claim.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from audit.results import ClaimResult

__all__ = ["AuditFile", "ClaimFailed", "ClaimItem"]

_SUFFIXES = (".yaml", ".yml")


def pytest_addoption(parser: pytest.Parser) -> None:
    """Add `--audit` and its options."""
    group = parser.getgroup("audit", "reproducibility audit of claim files")
    group.addoption("--audit", action="store_true", default=False,
                    help="Collect claim files (*.yaml, *.yml) as test items, one per claim.")
    group.addoption("--audit-seeds", type=int, default=None, metavar="N",
                    help="Override every stochastic condition's seeds per instance.")
    group.addoption("--audit-cache-dir", default=None, metavar="DIR",
                    help="Run cache folder (default: $AUDIT_CACHE_DIR or .audit-cache).")
    group.addoption("--audit-jobs", type=int, default=1, metavar="N",
                    help="Worker processes per claim (default 1; use pytest -n to spread "
                         "claims over processes).")


def pytest_configure(config: pytest.Config) -> None:
    """Refuse unusable `--audit-*` options once, at start-up (pytest exits 4)."""
    if not config.getoption("audit", default=False):
        return
    from audit.errors import UsageError
    from audit.messages import show
    from audit.options import cache_folder, check_jobs

    seeds = config.getoption("audit_seeds")
    if seeds is not None and not 1 <= seeds <= 1000:
        # Found from outside: 0 errored every claim, deterministic ones too, with 3 442
        # lines of traceback naming '--seeds'.
        raise pytest.UsageError(f"'--audit-seeds' must be between 1 and 1000 (got {show(seeds)})")
    try:
        # `audit verify`'s own checks, in its words: a cache folder that is a file errored
        # every claim with ~700 lines of traceback, and `--audit-jobs -5` passed unremarked.
        cache_folder(config.getoption("audit_cache_dir"), "--audit-cache-dir")
        check_jobs(config.getoption("audit_jobs"), "--audit-jobs")
    except UsageError as exc:
        raise pytest.UsageError(str(exc)) from None
    config.stash[_SEEN_IDS] = {}


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Say why `--audit` ran nothing: pytest's bare "no tests ran" named no claim files."""
    if not session.config.getoption("audit", default=False) or session.testscollected:
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:  # (found from outside: exit 5 and not a word more)
        paths = " ".join(str(a) for a in session.config.args) or "."
        reporter.write_line(f"audit: no claim files (*.yaml, *.yml) under {paths}")


# Claim id -> where it was first collected: ids are unique across files, as `audit verify`
# requires (the plugin ran two files of one id as two passing items).
_SEEN_IDS = pytest.StashKey[dict[str, str]]()


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> AuditFile | None:
    """Collect a claim file when `--audit` is on."""
    if not parent.config.getoption("audit"):
        return None
    if file_path.suffix.lower() not in _SUFFIXES or file_path.name.startswith("."):
        return None
    return AuditFile.from_parent(parent, path=file_path)


class ClaimFailed(Exception):
    """A claim's verdict was not the one expected."""


class ClaimError(Exception):
    """A claim could not be evaluated."""


class _SpecFailure(Exception):
    """A claim file is invalid; carries its one-line messages."""


class AuditFile(pytest.File):
    """A claim file: one item per claim."""

    def collect(self) -> list[ClaimItem]:
        """Load and validate the file; yield its claims."""
        from audit.errors import AuditError, SpecErrors
        from audit.messages import one_line
        from audit.spec import load_file

        try:
            claims = load_file(self.path)
        except SpecErrors as exc:
            raise _SpecFailure("\n".join(exc.lines())) from None
        except AuditError as exc:
            raise _SpecFailure(one_line(exc)) from None
        seen = self.config.stash.get(_SEEN_IDS, None)
        if seen is not None:
            here = self.path.resolve()
            dupes = [f"{c.file}:{c.line}: id: expected an id unique across claim files, got "
                     f"{c.id!r}, already used at {seen[c.id]}" for c in claims
                     if c.id in seen and not seen[c.id].startswith(f"{here}:")]
            if dupes:
                raise _SpecFailure("\n".join(dupes))
            for c in claims:
                seen.setdefault(c.id, f"{here}:{c.line}")
        return [ClaimItem.from_parent(self, name=c.id, claim=c) for c in claims]

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException]) -> str:  # type: ignore[override]
        """Show an invalid file as its one-line messages, without a traceback."""
        if isinstance(excinfo.value, _SpecFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)


class ClaimItem(pytest.Item):
    """One claim, verified when its setup runs."""

    def __init__(self, *, claim: Any, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.claim = claim
        self.result: ClaimResult | None = None
        # `-k dqn` selects by tag as well as by id.
        self.extra_keyword_matches.update(claim.spec.tags)

    def setup(self) -> None:
        """Verify the claim (sharing the run cache); raise for an error verdict."""
        from audit.cache import Cache
        from audit.engine import verify

        opt = self.config.getoption
        cache_dir = opt("audit_cache_dir")  # checked at start-up: never '' here
        cache = Cache(Path(cache_dir) if cache_dir is not None else None)
        with warnings.catch_warnings():
            # Library warnings (NumPy's empty-slice notes, statsmodels' power solver) are
            # the engine's business, not the test run's.
            warnings.simplefilter("ignore")
            results, _runs = verify([self.claim], cache=cache, jobs=opt("audit_jobs"),
                                    seeds=opt("audit_seeds"))
        (self.result,) = results.claims
        if self.result.verdict == "error":
            raise ClaimError(self.result.error or "the claim could not be evaluated")

    def runtest(self) -> None:
        """Pass, xfail or fail by the claim's verdict and expected outcome."""
        r = self.result
        assert r is not None
        if not r.as_expected:
            raise ClaimFailed(summary(r))
        if r.verdict != "reproduced":
            pytest.xfail(f"{r.verdict} (expected): {r.expected_reason or ''}".strip())

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException], style: Any = None) -> str:  # type: ignore[override]
        """Show a claim failure or error as its evidence, without a traceback."""
        if isinstance(excinfo.value, ClaimFailed | ClaimError):
            return f"{self.claim.file}:{self.claim.line}: {self.name}: {excinfo.value}"
        return super().repr_failure(excinfo, style=style)

    def _repr_failure_py(self, excinfo: pytest.ExceptionInfo[BaseException],
                         style: Any = None) -> Any:
        # A setup error is reported through this, not `repr_failure`: a claim that could
        # not be evaluated printed ~530 lines of pytest's own frames (found from outside).
        if isinstance(excinfo.value, ClaimFailed | ClaimError):
            return self.repr_failure(excinfo)
        return super()._repr_failure_py(excinfo, style=style)

    def reportinfo(self) -> tuple[Path, int, str]:
        """Name the claim's file and line in reports."""
        return self.path, max(self.claim.line - 1, 0), f"claim {self.name}"


def _num(value: Any) -> str:
    """Return a number with four significant digits, a pair as [a, b], or '-'."""
    if isinstance(value, list | tuple) and len(value) == 2:
        return f"[{_num(value[0])}, {_num(value[1])}]"
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        return "-"
    return f"{value:.4g}"


def summary(result: ClaimResult) -> str:
    """Return the one-line evidence summary of a claim result: verdict, observed, band, CI, p."""
    ev = result.evidence
    head = f"{result.verdict} (expected {result.expected_verdict})"
    if ev.parts:
        # An all-of claim has no value of its own: its evidence is its parts', in the
        # report's words (junit.xml's and report.md's `why`), not "observed -; band -".
        from audit.report.viewmodels import claim_why

        return f"{head}; {claim_why(result)}"
    parts = [head,
             f"observed {_num(result.observed)}",
             f"band {_num(result.band)}"]
    if ev.ci is not None:
        parts.append(f"interval {_num(ev.ci)}")
    if ev.p_value is not None:
        parts.append(f"p = {_num(ev.p_value)}")
    if result.reason:  # why: what did not decide it, the seeds that would (found from outside)
        parts.append(f"because {result.reason}")
    return "; ".join(parts)
