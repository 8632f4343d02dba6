"""Exception hierarchy and exit codes of `audit`.

Every error the user can cause derives from `AuditError`; `audit.cli.main` catches it and
prints it as one line, never as a traceback. Exit codes follow pytest: 0 every verdict as
expected, 1 an unexpected verdict, 2 invalid claims or usage, 3 an internal error, and
130 / 143 when interrupted by SIGINT / SIGTERM.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import IntEnum

__all__ = [
    "AuditError",
    "ClaimTimeout",
    "EvaluationError",
    "ExitCode",
    "Interrupted",
    "PluginError",
    "RunFailed",
    "SpecError",
    "SpecErrors",
    "UnknownNameError",
    "UsageError",
]


class ExitCode(IntEnum):
    """Process exit codes of the command line."""

    OK = 0  # every verdict as expected
    UNEXPECTED = 1  # some verdict not as expected
    USAGE = 2  # invalid claim files or command-line usage
    INTERNAL = 3  # an internal error: a bug in audit or a plugin (traceback saved to a file)
    INTERRUPTED_INT = 130  # 128 + SIGINT, the shell convention
    INTERRUPTED_TERM = 143  # 128 + SIGTERM
    PIPE_CLOSED = 141  # 128 + SIGPIPE: the reader of the output went away (`| head`)


class AuditError(Exception):
    """Root of every error `audit` reports to its user."""

    exit_code: int = ExitCode.USAGE


class UsageError(AuditError, ValueError):
    """Report a command-line misuse (bad option value, no claim files found)."""


class SpecError(AuditError, ValueError):
    """Report one defect of a claim file, located by file, line and field."""

    def __init__(
        self,
        file: str,
        line: int | None,
        field: str,
        expected: str,
        got: str,
    ) -> None:
        self.file = str(file)
        self.line = line
        self.field = field or "(document)"
        self.expected = expected
        self.got = got
        super().__init__(self.format())

    def format(self) -> str:
        """Return the one-line form `FILE:LINE: FIELD: expected ..., got ...`.

        A defect of no line (a path that does not exist, a file that cannot be read) is
        `FILE: FIELD: expected ..., got ...`.
        """
        # No line number rather than a made-up one: `:?` read as a line to editors and CI
        # annotations, and the user looked for line "?" (found from outside).
        where = f"{self.file}:{self.line}" if self.line is not None else self.file
        # One line, always: a newline in user text would break grep-ability and CI logs.
        text = f"{where}: {self.field}: expected {self.expected}, got {self.got}"
        return " ".join(text.splitlines())

    def sort_key(self) -> tuple[str, int, str]:
        """Return a key ordering errors by file, then line, then field."""
        return (self.file, self.line or 0, self.field)


class SpecErrors(AuditError, ValueError):
    """Aggregate every `SpecError` found, so a user sees all defects at once."""

    def __init__(self, errors: Iterable[SpecError]) -> None:
        self.errors: list[SpecError] = sorted(errors, key=SpecError.sort_key)
        if not self.errors:
            raise ValueError("'errors' must be a non-empty collection (got [])")
        super().__init__("\n".join(e.format() for e in self.errors))

    def lines(self) -> list[str]:
        """Return one formatted line per error."""
        return [e.format() for e in self.errors]


class UnknownNameError(AuditError, KeyError):
    """Report a solver, domain or figure name that is not registered."""

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0]) if self.args else ""


class PluginError(AuditError, ImportError):
    """Report a plugin reference that is malformed or cannot be imported."""


class EvaluationError(AuditError, ArithmeticError):
    """Report that a claim's statistic cannot be computed from its runs."""


class RunFailed(AuditError, RuntimeError):
    """Report that a run a claim needs raised or did not finish."""


class ClaimTimeout(AuditError, TimeoutError):
    """Report that a run or claim exceeded its time limit."""


class Interrupted(BaseException):
    """Signal that the process received SIGTERM and must stop cleanly."""

    # A BaseException, like KeyboardInterrupt, so per-claim `except Exception` isolation
    # never swallows a request to stop.

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"interrupted by signal {signum}")
