"""Progress events, and the feedback `audit verify` draws from them while it runs.

On a terminal: a rich progress bar with the runs done, an ETA and the claims whose runs are
still running, then a bar of claims evaluated. Off a terminal (CI, pipes): one line per
claim with its verdict and time, like `pytest -v`, and a runs line at the start, at the end
and after every `interval` seconds without output, so a log is never silent for minutes.
The engine never prints: execution and evaluation emit the frozen events defined here
(`RunsProgress`, `ClaimEvaluated`), and this module is the only reader of them.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import IO, Any

__all__ = [
    "BarProgress",
    "ClaimEvaluated",
    "LineProgress",
    "ProgressEvent",
    "ProgressFn",
    "RunsProgress",
    "claim_line",
    "progress_for",
    "running_text",
]

# --------------------------------------------------------------------------- events
# Execution and evaluation report what they are doing through these events and never print:
# the CLI draws a bar on a terminal and writes lines elsewhere, the pytest plugin ignores them.

@dataclass(frozen=True)
class RunsProgress:
    """Runs done so far; `remaining` names the claims whose runs are still running."""

    done: int
    total: int
    finished: tuple[str, ...] = ()  # run keys finished since the previous event
    remaining: tuple[tuple[str, int], ...] = ()  # (claim id, runs left), claims with any left


@dataclass(frozen=True)
class ClaimEvaluated:
    """One claim's verdict decided (`index` of `count`, counting from 1)."""

    claim_id: str
    verdict: str
    expected_verdict: str
    as_expected: bool
    seconds: float  # its evaluation plus the compute time of the runs it needed (not cached)
    index: int
    count: int
    cached: bool = False  # the verdict came from the claim-result cache


ProgressEvent = RunsProgress | ClaimEvaluated
ProgressFn = Callable[[ProgressEvent], None]


# --------------------------------------------------------------------------- feedback

# Off a terminal, a runs line after this many seconds without output (CI kills silent jobs
# after ten minutes; a minute of silence already looks hung).
LINE_INTERVAL = 20.0
_SHOWN_CLAIMS = 3


def running_text(remaining: Sequence[tuple[str, int]], shown: int = _SHOWN_CLAIMS) -> str:
    """Return 'a (3 left), b (1 left) and 2 more': the claims whose runs are running."""
    bits = [f"{_clean(cid)} ({n} left)" for cid, n in remaining[:shown]]
    more = len(remaining) - shown
    return ", ".join(bits) + (f" and {more} more" if more > 0 else "")


def claim_line(event: ClaimEvaluated, width: int) -> str:
    """Return `id ..... verdict (expected)  0.4 s`, the line of a finished claim."""
    if event.verdict == "error":
        note = ""
    elif not event.as_expected:
        note = f" (unexpected; expected {event.expected_verdict})"
    elif event.verdict != "reproduced":
        note = " (expected)"
    else:
        note = ""
    cid = _clean(event.claim_id)
    dots = "." * max(2, width - len(cid) + 2)
    when = "cached" if event.cached else f"{event.seconds:.1f} s"
    return f"{cid} {dots} {event.verdict}{note}  {when}"


def _clean(text: str) -> str:
    """Return text fit for one terminal line: every unprintable character shown as its escape.

    Claim ids are user text; a control, bidi override or lone surrogate in one must neither
    act on the terminal nor hide. (Unicode's "printable" excludes all of them.)
    """
    return "".join(ch if ch.isprintable() else
                   f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}"
                   for ch in " ".join(str(text).split()))


class LineProgress:
    """Plain lines for logs: one per finished claim, runs lines during long stretches."""

    def __init__(self, claim_ids: Sequence[str], stream: IO[str], *,
                 interval: float = LINE_INTERVAL,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._width = max((len(c) for c in claim_ids), default=0)
        self._stream = stream
        self._interval = interval
        self._clock = clock
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._runs: RunsProgress | None = None
        self._started = clock()
        self._last = self._started

    def __enter__(self) -> LineProgress:
        self._thread = threading.Thread(target=self._tick, name="audit-progress", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()

    def _print(self, text: str) -> None:
        with self._lock:
            print(text, file=self._stream, flush=True)
            self._last = self._clock()

    def runs_line(self) -> str | None:
        """Return `runs 1863/1883 · 95 s · running: a (20 left)`, or None before any runs."""
        ev = self._runs
        if ev is None:
            return None
        text = f"runs {ev.done}/{ev.total} · {self._clock() - self._started:.0f} s"
        if ev.remaining and ev.done < ev.total:
            text += " · running: " + running_text(ev.remaining)
        return text

    def _tick(self) -> None:
        while not self._stop.wait(min(self._interval, 1.0)):
            ev = self._runs
            if ev is None or ev.done >= ev.total:
                continue
            if self._clock() - self._last >= self._interval:
                line = self.runs_line()
                if line:
                    self._print(line)

    def __call__(self, event: ProgressEvent) -> None:
        if isinstance(event, RunsProgress):
            first = self._runs is None
            self._runs = event
            if first and event.total:
                self._print(f"runs: {event.total} needed, {event.done} in the cache")
            elif event.done >= event.total and event.finished:
                self._print(self.runs_line() or "")
        elif isinstance(event, ClaimEvaluated):
            self._print(claim_line(event, self._width))


class BarProgress:
    """A transient rich progress bar on stderr: runs with ETA and claims in flight."""

    def __init__(self, console: Any = None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(TextColumn("{task.description}"), BarColumn(),
                             MofNCompleteColumn(), TimeElapsedColumn(),
                             TextColumn("ETA"), TimeRemainingColumn(),
                             TextColumn("{task.fields[running]}", markup=False),
                             console=console or Console(stderr=True), transient=True)
        self._runs = self._bar.add_task("runs", total=None, running="")
        self._claims: Any = None

    def __enter__(self) -> BarProgress:
        self._bar.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._bar.__exit__(*exc)

    def __call__(self, event: ProgressEvent) -> None:
        if isinstance(event, RunsProgress):
            running = ("running: " + running_text(event.remaining, 2)
                       if event.done < event.total and event.remaining else "")
            self._bar.update(self._runs, completed=event.done, total=event.total,
                             running=running)
        elif isinstance(event, ClaimEvaluated):
            if self._claims is None:
                self._claims = self._bar.add_task("claims", total=event.count, running="")
            self._bar.update(self._claims, completed=event.index,
                             running=f"{_clean(event.claim_id)}: {event.verdict}")


def progress_for(claim_ids: Sequence[str], stream: IO[str]) -> BarProgress | LineProgress:
    """Return the bar on a terminal, the lines elsewhere."""
    isatty = getattr(stream, "isatty", None)
    if isatty is not None and isatty():
        return BarProgress()
    return LineProgress(claim_ids, stream)
