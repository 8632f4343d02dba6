"""The command line: audit verify, validate, list, new, schema, solve, solvers, diff.

Plugins add subcommands through the `audit_add_commands` hook (a domain may add its own).

Start-up stays fast: NumPy, pandas and the statistics stack are imported inside the
commands that need them. `main` catches every `AuditError` and prints it as one line
(exit 2 for spec and usage errors); SIGINT exits 130 and SIGTERM 143, and a verification
writes its report into a staging folder first, so an interrupted run leaves the previous
report intact.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import json
import math
import os
import re
import shutil
import signal
import sys
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer

from audit.errors import AuditError, ExitCode, Interrupted, SpecErrors, UsageError
from audit.messages import described, did_you_mean, show
from audit.options import cache_folder, check_folder, check_jobs, kind_of_path, probe_writable

if TYPE_CHECKING:
    from audit.results import Comparison, Results

__all__ = ["app", "main", "run", "starter_claim"]

def _argument_name(param: Any) -> str:
    """Return an argument as click spells it: PATH, PATH... or [PATH]."""
    name = param.metavar or param.name.upper()
    if param.nargs != 1:
        name += "..."
    return name if param.required else f"[{name}]"


class _Command(typer.core.TyperCommand):
    """A command whose arguments read as click's: `PATH...`, not `{PATH}...` or `<list[Path]>`.

    Typer 0.29 braces required arguments in the usage line and prints their Python type
    in the Arguments list; the options already read as the tools people know.
    """

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        """Return the usage line's pieces with click's argument names."""
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                pieces.append(_argument_name(param))
            else:
                pieces.extend(param.get_usage_pieces(ctx))
        return pieces

    def format_options(self, ctx: Any, formatter: Any) -> None:
        """Write the Arguments and Options sections, arguments without a Python type."""
        args, opts = [], []
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None:
                continue
            if param.param_type_name == "argument":
                args.append((_argument_name(param).strip("[]"), record[1]))
            else:
                opts.append(record)
        for title, rows in (("Arguments", args), ("Options", opts)):
            if rows:
                with formatter.section(title):
                    formatter.write_dl(rows)


class _App(typer.Typer):
    """Typer whose commands, the plugins' included, are `_Command`s."""

    def command(self, *args: Any, cls: Any = None, **kwargs: Any) -> Any:
        """Register a command (see `typer.Typer.command`), spelt as `_Command` spells it."""
        return super().command(*args, cls=cls or _Command, **kwargs)


app = _App(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    rich_markup_mode=None,
    help="Statistical reproducibility audits: YAML claims in, verdicts and a report out.",
)


def _print_version(value: bool) -> None:
    """Print the version and stop (the eager `--version` option)."""
    if value:
        from audit import __version__

        print(f"audit {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", metavar="", callback=_print_version, is_eager=True,
        help="Print the version and exit.")] = False,
) -> None:
    """Statistical reproducibility audits: YAML claims in, verdicts and a report out."""


PathsArg = Annotated[list[Path], typer.Argument(
    metavar="PATH", help="Claim files or folders of *.yaml files.")]
PluginOpt = Annotated[
    list[str] | None,
    typer.Option("--plugin", metavar="MODULE",
                 help="Load this dotted module as a plugin first (also: $AUDIT_PLUGINS)."),
]


def _count(n: int, noun: str) -> str:
    """Return "1 claim", "2 claims"."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


# Control characters (C0, DEL, C1) and the bidirectional overrides and isolates: what lets
# text printed to a terminal move the cursor, recolour it, hide itself or open a link.
_UNPRINTABLE = re.compile("[\x00-\x1f\x7f-\x9f\u202a-\u202e\u2066-\u2069\ud800-\udfff]")


def _visible(match: re.Match[str]) -> str:
    """Return the visible form of one unprintable character."""
    ch = match[0]
    if "\ud800" <= ch <= "\udfff":
        return "\uFFFD"
    return f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}"


def _lines(text: str) -> str:
    """Return multi-line text fit for the terminal: newlines kept, other controls shown."""
    return "\n".join(_UNPRINTABLE.sub(_visible, line) for line in text.split("\n"))


def _plain(text: object) -> str:
    """Return text fit for the terminal: one line, controls and lone surrogates made visible."""
    return _UNPRINTABLE.sub(_visible, " ".join(str(text).split()))


def _cell(text: object, style: str = "") -> Any:
    """Return a rich table cell showing `text` literally (never parsed as rich markup)."""
    from rich.text import Text

    return Text(_plain(text), style=style)


def _err(text: str) -> None:
    """Print one line to stderr (user text in it made inert)."""
    print(_plain(text), file=sys.stderr, flush=True)


def _load_plugins(plugins: list[str] | None) -> None:
    """Load the plugins: installed ones, $AUDIT_PLUGINS, and the modules named by --plugin."""
    from audit import plugins as api

    # $AUDIT_PLUGINS is read on every command (load() reads it only once per process).
    names = [*(plugins or []), *os.environ.get(api.ENV_VAR, "").split(",")]
    for name in [n.strip() for n in names if n.strip()]:
        api.load_plugin_module(name)
    api.load()


def _load(paths: list[Path], plugins: list[str] | None,
          select: list[str] | None = None) -> list[Any]:
    """Load and validate the claims under `paths` (only those `select` keeps, if given).

    Selecting while loading means a plugin named only by claims left out is never imported.
    """
    from audit.spec import load_selection

    _load_plugins(plugins)
    claims, unmatched, total = load_selection(paths, select or ())
    if not total:
        raise UsageError(f"'PATH' must contain claim files (got none under "
                         f"{', '.join(map(str, paths))})")
    # Every pattern must match some claim, as one alone must: a typo beside a good pattern
    # (`-k astar4 -k nomatch`) or a `!typo` would otherwise pass without a word.
    missed = [p for p in unmatched if not p.startswith("!")]
    if missed:
        raise UsageError(f"'--select' must match a claim id or tag (got {show(missed)})")
    if unmatched:
        raise UsageError(f"'--select' must match a claim id or tag to leave it out (got "
                         f"{show(unmatched)}: no claim matches, so nothing is left out)")
    if not claims:  # each pattern matched a claim, but the exclusions left none
        patterns = select or []
        why = ("every claim matches an exclusion" if all(p.startswith("!") for p in patterns)
               else "every claim it includes matches an exclusion")
        raise UsageError(f"'--select' must leave some claim (got {show(patterns)}: {why})")
    return claims


# --------------------------------------------------------------------------- verify

def _write_outputs(results: Results, runs: Any, out: Path,
                   figures: Mapping[str, Any] | None = None) -> None:
    """Render the report into a staging folder and publish it as `out`, whole, in one step.

    `figures` are the figure stage's rendered figures by claim id.
    """
    from audit.report import REPORT_FILES, STATISTICS_FILE, write_report
    from audit.report.output import publish

    publish(out, lambda staging: write_report(results, runs, staging, figures=figures),
            owned=(*REPORT_FILES, STATISTICS_FILE, "figures"))


_STYLE = {"reproduced": "green", "not reproduced": "red", "inconclusive": "yellow",
          "error": "bold magenta"}


def _summary_table(results: Results, out: Path, damaged: int = 0) -> None:
    """Print the table of verdicts and a one-line summary (with the damaged cache entries)."""
    from rich.console import Console
    from rich.table import Table

    from audit.cache import damaged_text

    console = Console(soft_wrap=False, width=max(120, shutil.get_terminal_size().columns))
    table = Table(title="audit verdicts", show_lines=False)
    # A claim id is what a user copies into --select: never broken across lines.
    table.add_column("claim", no_wrap=True,
                     min_width=max((len(c.id) for c in results.claims), default=5))
    for col in ("kind", "verdict", "expected", "observed", "findings"):
        table.add_column(col, overflow="fold")
    for c in results.claims:
        shown = f"{c.observed:.4g}" if c.observed is not None else "—"
        verdict = _cell(c.verdict, _STYLE.get(c.verdict, ""))
        if not c.as_expected:
            verdict.append(" (unexpected)", style="bold red")
        table.add_row(_cell(c.id), _cell(c.kind), verdict, _cell(c.expected_verdict),
                      shown, _cell(", ".join(sorted({f.kind for f in c.findings})) or "—"))
    console.print(table)
    s = results.summary
    counts = ", ".join(f"{n} {v}" for v, n in s.counts.items() if n)
    console.print(_cell(f"{_count(len(results.claims), 'claim')}: {counts}; "
                        f"{s.as_expected} as expected, {s.unexpected} unexpected; "
                        f"runs: {results.cache.hits} cached, "
                        f"{results.cache.misses} computed"
                        f"{'; ' + damaged_text(damaged) if damaged else ''}; report in {out}/"),
                  highlight=False)
    compared = results.compared_to
    if compared:
        console.print(_cell(f"since {compared.source}: "
                            f"{_count(compared.changed, 'claim')} changed, "
                            f"{compared.regressed} regressed"
                            + (f", {compared.removed} no longer verified"
                               if compared.removed else "")), highlight=False)
    for c in results.claims:
        if c.verdict == "error":
            line = _cell("error", "magenta")
            # The space stays outside `_plain`, which trims the text it is given.
            line.append(" " + _plain(f"{c.id}: {c.error or c.reason}"))
            console.print(line, highlight=False)


def _same_path(a: Path, b: Path) -> bool:
    """Return whether two paths, existing or not, name the same place."""
    return Path(os.path.abspath(a)).resolve() == Path(os.path.abspath(b)).resolve()


def _load_old(path: Path, out: Path) -> Results | None:
    """Read the results of `--compare-to` (a results.json or a report folder).

    Return None, with a note, when `path` is the report `--out` is about to write and there
    is none yet: a lab's first run of `--out reports --compare-to reports` has nothing to
    compare with, which is no mistake. Any other missing path is one (a typo): refused.
    """
    from audit.results import load_results

    first = out / "results.json"
    if (_same_path(path, out) or _same_path(path, first)) and not first.exists():
        _err(f"audit: note: '--compare-to' {str(path)!r} holds no report yet (it is the "
             f"'--out' folder this run writes first): nothing to compare with yet")
        return None
    try:
        return load_results(path)
    except UsageError as exc:
        raise UsageError(f"'--compare-to' {exc}") from None


def _comparison(old: Results, new: Results, source: Path) -> Comparison:
    """Return the `compared_to` entry of results.json: what changed since `old`."""
    from audit.diff import compare
    from audit.results import Comparison

    changes = compare(old, new)
    return Comparison(source=str(source), created=old.created,
                      changed=sum(c.status != "removed" for c in changes),
                      regressed=sum(c.regressed for c in changes),
                      removed=sum(c.status == "removed" for c in changes),
                      changes=tuple(changes))


def _check_out(out: Path, paths: list[Path], cache_root: Path | None) -> None:
    """Check `--out` before anything runs: a writable folder that holds nothing else of ours.

    The report is published by swapping the whole folder, so `--out` must not contain the
    working folder, the claim files or the cache.
    """
    absolute = check_folder(out, "--out").resolve()
    probe_writable(_nearest_existing(absolute.parent), "--out", out)
    inside = [("the working folder", Path.cwd())]
    inside += [("the claim files", Path(p)) for p in paths]
    if cache_root is not None:
        inside.append(("the cache", cache_root))
    for what, other in inside:
        other = Path(os.path.abspath(other)).resolve()
        if other == absolute or absolute in other.parents:
            raise UsageError(f"'--out' must be a folder of its own, replaced whole by each "
                             f"report; it must not contain {what} (got {str(out)!r})")


def _nearest_existing(path: Path) -> Path:
    """Return `path` or its nearest ancestor that exists."""
    while not path.exists():
        path = path.parent
    return path


def _cap_jobs(jobs: int | None, scheduler: str | None) -> int | None:
    """Return `jobs` capped at the usable cores, with a note when it was capped."""
    from audit.execution import usable_cores

    cores = usable_cores()
    if jobs is not None and jobs > cores and scheduler in (None, "local"):
        _err(f"audit: note: '--jobs' {jobs} is more than the {cores} usable cores; "
             f"running {cores} workers (more would only add memory and contention)")
        return cores
    return jobs


class _Outliving:
    """A text stream that goes on, silently, once its reader has gone (`... 2>&1 | head`).

    The report is what a verification is for: a closed pipe on the terminal side ended
    the process before it was written (found from outside). The first broken pipe points
    the stream's descriptor at /dev/null; the rest of the output is dropped.
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)

    def _gone(self) -> None:
        _drop_output(self._stream)

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._gone()
            return len(text)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._gone()


def _readers_may_leave(command: Any) -> Any:
    """Wrap a command so the terminal's reader may go away without taking it with it."""

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        saved = sys.stdout, sys.stderr
        sys.stdout, sys.stderr = _Outliving(sys.stdout), _Outliving(sys.stderr)
        try:
            return command(*args, **kwargs)
        finally:
            sys.stdout, sys.stderr = saved

    return wrapper


@app.command()
@_readers_may_leave
def verify(
    paths: PathsArg,
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR", help="Report folder.")] = Path("reports"),
    jobs: Annotated[int | None, typer.Option(
        "--jobs", "-j", metavar="N", help="Local worker processes (default, 0 or -1: all "
        "cores).")] = None,
    seeds: Annotated[int | None, typer.Option(
        "--seeds", metavar="N", help="Override every stochastic "
        "condition's seeds per map.")] = None,
    select: Annotated[list[str] | None, typer.Option("--select", "-k", metavar="PATTERN",
                      help="Only claims whose id or a tag contains this word or matches this "
                      "glob (case-insensitive); '!PATTERN' leaves them out. Repeatable.")] = None,
    no_cache: Annotated[bool, typer.Option(
        "--no-cache", metavar="", help="Ignore and do not fill the "
        "caches (runs, claim results, figures).")] = False,
    # A string, not a Path: Path('') is '.', and an empty value must be told from '.'.
    cache_dir: Annotated[str | None, typer.Option(
        "--cache-dir", metavar="DIR", help="Cache folder (default: "
        "$AUDIT_CACHE_DIR or .audit-cache).")] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", metavar="ADDRESS", help="Dask scheduler address, "
        "or 'local' to start a local cluster.")] = None,
    ship_plugins: Annotated[bool, typer.Option(
        "--ship-plugins", metavar="", help="With --scheduler: upload the plugins' "
        "source to the Dask workers (for plugins not installed there).")] = False,
    sensitivity: Annotated[bool, typer.Option(
        "--sensitivity", metavar="", help="Re-evaluate claims under "
        "each alternative of the domain's unstated choices.")] = False,
    timeout: Annotated[float | None, typer.Option(
        "--timeout", metavar="SECONDS", help="Stop each run (batched or not) after this "
        "many seconds; a claim whose runs took more in all (their recorded seconds, cached "
        "ones included) is an error.")] = None,
    compare_to: Annotated[Path | None, typer.Option(
        "--compare-to", metavar="OLD", help="A results.json or report folder of an earlier "
        "verification: the report gets a 'changed since' column.")] = None,
    plugin: PluginOpt = None,
) -> int:
    """Run the claims' runs and statistics and write the report; exit 1 if any is unexpected."""
    from audit.cache import Cache, CacheWarning, default_cache_dir
    from audit.engine import verify as run_verify

    check_jobs(jobs, "--jobs")
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise UsageError(f"'--timeout' must be a finite number of seconds above 0 "
                         f"(got {show(timeout)})")
    if no_cache and cache_dir != "":  # nothing is read or written there: need not be usable
        cache_root = default_cache_dir() if cache_dir is None else Path(cache_dir)
    else:
        cache_root = cache_folder(cache_dir, "--cache-dir")
    _check_out(out, paths, None if no_cache else cache_root)
    jobs = _cap_jobs(jobs, scheduler)
    chosen = _load(paths, plugin, select)
    # Read before anything runs: a bad path fails fast, and `--compare-to reports` (the
    # folder about to be replaced) still compares with the previous report.
    old_results = _load_old(compare_to, out) if compare_to is not None else None
    cache = Cache(cache_root, enabled=not no_cache)
    from audit.progress import progress_for

    with warnings.catch_warnings(record=True) as caught, \
            progress_for([c.id for c in chosen], sys.stderr) as progress:
        warnings.simplefilter("always", CacheWarning)
        figures: dict[str, Any] = {}
        results, runs = run_verify(chosen, cache=cache, jobs=jobs, seeds=seeds,
                                   scheduler=scheduler, sensitivity=sensitivity,
                                   timeout=timeout, on_progress=progress,
                                   ship_plugins=ship_plugins, on_figures=figures.update)
    for w in caught:
        if issubclass(w.category, CacheWarning):
            _err(f"audit: warning: {w.message}")
    if old_results is not None:
        results = replace(results, compared_to=_comparison(old_results, results, compare_to))
    _write_outputs(results, runs, out, figures)
    _summary_table(results, out, cache.damaged)  # runs, claim results and figures
    return ExitCode.OK if results.summary.unexpected == 0 else ExitCode.UNEXPECTED


# --------------------------------------------------------------------------- other commands

@app.command()
def validate(paths: PathsArg, plugin: PluginOpt = None) -> int:
    """Check claim files without running anything; list every defect."""
    claims = _load(paths, plugin)
    files = len({c.file for c in claims})
    print(f"{_count(len(claims), 'claim')} in {_count(files, 'file')} "
          f"{'is' if len(claims) == 1 else 'are'} valid")
    return ExitCode.OK


@app.command("list")
def list_claims(paths: PathsArg, plugin: PluginOpt = None) -> int:
    """List the claims under PATH: id, kind, source, expected outcome and tags."""
    from rich.console import Console
    from rich.table import Table

    claims = _load(paths, plugin)
    table = Table(title=_count(len(claims), "claim"))
    # An id is what a user copies into --select: never broken across lines.
    table.add_column("id", no_wrap=True, min_width=max(len(c.id) for c in claims))
    for col in ("kind", "source", "expected", "tags", "title"):
        table.add_column(col, overflow="fold")
    for c in claims:
        s = c.spec
        table.add_row(*map(_cell, (s.id, s.kind, f"{s.source.paper} {s.source.location}",
                                   s.expected.verdict if s.expected else "reproduced",
                                   ", ".join(s.tags), s.title)))
    Console(width=max(120, shutil.get_terminal_size().columns)).print(table)
    return ExitCode.OK


@app.command()
def schema(
    out: Annotated[Path | None, typer.Option(
        "--out", metavar="FILE", help="Write to this file.")] = None,
) -> int:
    """Print the JSON Schema of a claim file (for editors and CI)."""
    from audit.claims import claim_json_schema

    text = json.dumps(claim_json_schema(), indent=2) + "\n"
    if out is None:
        sys.stdout.write(text)
    else:
        try:
            out.write_text(text, encoding="utf-8")
        except OSError as exc:  # a missing folder, a folder, no permission: the user's path
            raise UsageError(f"'--out' must be a file path that can be written (got "
                             f"{str(out)!r}: {exc.strerror or exc})") from None
    return ExitCode.OK


@dataclass(frozen=True)
class _Starter:
    """A solver the starter claim uses, read from its declaration."""

    name: str
    metric: str
    instance: str  # the instance spec, as YAML
    params: tuple[Any, ...]  # its Param declarations
    seeds: int = 10  # its domain's default seeds per instance


def _pick_solvers(domain: str | None = None) -> tuple[_Starter, _Starter]:
    """Return a deterministic and a stochastic registered solver for the starter claim.

    Solvers whose domain gives an example instance come first, then by name; the metric is
    the solver's first declared one. `domain` keeps that domain's solvers only (one that
    has no deterministic solver uses its stochastic one for both). Without any registered
    solver the names are placeholders (the file then tells what to replace).
    """
    from audit import plugins

    try:
        known = plugins.solvers()
        domains = plugins.domains()
    except AuditError:
        known, domains = {}, {}
    if domain is not None:
        if domain not in domains:
            raise UsageError(f"'--domain' must be a registered domain, one of "
                             f"{sorted(domains)} (got {domain!r})")
        known = {n: i for n, i in known.items() if i.domain == domain}

    def example(info: Any) -> Any:
        domain = domains.get(info.domain)
        return None if domain is None else domain.example_instance

    def seeds(info: Any) -> int:
        domain = domains.get(info.domain)
        declared = None if domain is None else domain.default_seeds
        return declared or plugins.FALLBACK_SEEDS

    def first(deterministic: bool) -> _Starter:
        usable = [i for n, i in known.items() if n == i.name and i.metrics]
        infos = [i for i in usable if i.deterministic == deterministic]
        if not infos and domain is not None:
            infos = usable  # a domain of one kind of solver: its own solvers still
        if not infos:
            return _Starter("SOLVER", "METRIC", "INSTANCE", (), plugins.FALLBACK_SEEDS)
        info = sorted(infos, key=lambda i: (example(i) is None, i.name))[0]
        shown = example(info)
        return _Starter(info.name, info.metrics[0],
                        "INSTANCE" if shown is None else json.dumps(shown), info.params,
                        seeds(info))

    return first(True), first(False)


def _params_comment(starter: _Starter, indent: str) -> str:
    """Return comment lines listing a solver's declared parameters (`audit solvers NAME`)."""
    if not starter.params:
        return ""
    lines = [f"{indent}# parameters of {starter.name} (audit solvers {starter.name}):"]
    for param in starter.params[:6]:
        lines.append(f"{indent}#   {param.name}: {json.dumps(param.default)}"
                     f"  ({param.expected()})")
    if len(starter.params) > 6:
        lines.append(f"{indent}#   ... and {len(starter.params) - 6} more")
    return "\n".join(lines) + "\n"


def _other_setting(param: Any) -> Any:
    """Return a valid setting of `param` other than its default, or the default."""
    if param.choices:
        return next((c for c in param.choices if c != param.default), param.default)
    if param.type is bool:
        return not param.default
    if param.type in (int, float) and param.low is not None and param.high is not None:
        mid = (param.low + param.high) / 2
        mid = round(mid) if param.type is int else mid
        if param.check(mid) is None and mid != param.default:
            return mid
    if param.type in (int, float) and isinstance(param.default, int | float) and not \
            isinstance(param.default, bool):
        for step in (1, -1):  # unbounded on a side: one unit further
            other = param.type(param.default + step)
            if param.check(other) is None:
                return other
    return param.default


def _ablation(starter: _Starter) -> str:
    """Return the second condition's params line: the first parameter at another setting.

    Two conditions of one solver with the same parameters would be the same runs, compared
    with themselves; another setting of one parameter makes the starter an ablation.
    """
    param = next((p for p in starter.params if _other_setting(p) != p.default), None)
    if param is None:
        return "    params: {}                # set what differs from the first condition\n"
    return (f"    params: {{{param.name}: {json.dumps(_other_setting(param))}}}"
            f"    # what differs from the first condition\n")


def starter_claim(claim_id: str, kind: str, domain: str | None = None) -> str:
    """Return the text of a commented starter claim file of `kind` that validates."""
    det_s, sto_s = _pick_solvers(domain)
    det, det_metric, sto, sto_metric = det_s.name, det_s.metric, sto_s.name, sto_s.metric
    head = f"""# A claim for `audit verify` (see docs/claims.md for every field).
# Validate with: audit validate {claim_id}.yaml
id: {claim_id}
title: "One line saying what is claimed"
source:
  paper: "paper-id"           # the paper the claim comes from
  location: "Table 1"         # where in the paper
statement: >-
  The published sentence, verbatim.
tags: [starter]
# expected:                   # uncomment if the outcome is known (counted like xfail)
#   verdict: not reproduced
#   reason: "Why it is known not to hold."
"""
    det_cond = f"""conditions:
  method:                     # a name for a set of runs
    solver: {det}             # a registered solver (audit solvers)
    instances: [{det_s.instance}]            # instance specs of the solver's domain
    params: {{}}                # solver parameters; the rest take their defaults
{_params_comment(det_s, "    ")}  baseline:
    solver: {det}
    instances: [{det_s.instance}]
{_ablation(det_s)}"""
    sto_cond = f"""seeds: {sto_s.seeds}                 # seeds per instance (stochastic solvers)
conditions:
  a:
    solver: {sto}
    instances: [{sto_s.instance}]
{_params_comment(sto_s, "    ")}  b:
    solver: {sto}
    instances: [{sto_s.instance}]
{_ablation(sto_s)}"""
    bodies = {
        "value": det_cond + f"""kind: value
condition: method
metric: {det_metric}
aggregate: mean               # mean | median | min | max | sum
expect:
  value: 0.0                  # the published value ...
  tolerance: {{absolute: 0.5}}  # ... and its tolerance (absolute or relative)
  reason: "Why this tolerance, e.g. the table rounds to one decimal."
""",
        "comparison": det_cond + f"""kind: comparison
method: method
baseline: baseline            # a condition name, or a list of them
metric: {det_metric}
difference: relative_reduction  # (b - m) / b * 100 | relative_increase | absolute | ratio
per: map                      # map: per map, then aggregated | pooled
require: aggregate            # aggregate | every (every map inside the band)
expect:
  range: [0.0, 50.0]          # or value + tolerance
  reason: "The published range."
""",
        "significance": sto_cond + f"""kind: significance
a: a
b: b
metric: {sto_metric}
test: permutation
alternative: two-sided        # two-sided | greater | less
permutations: 20000
alpha: 0.05
expect: not significant       # significant | not significant
# direction: greater          # with expect: significant, mean(a) > mean(b)
""",
        "consistency": """kind: consistency
items:                        # the published per-item numbers
  - {label: "map 1", value: 36.9}
  - {label: "map 2", value: 26.1}
aggregate: mean
published: 31.5               # the published aggregate
decimals: 1                   # decimals of the items (and of `published`, unless
                              # published_decimals says otherwise)
""",
    }
    param = next(iter(sto_s.params), None)
    if param is not None:
        settings = [json.dumps(param.default), json.dumps(_other_setting(param))]
        bodies["sensitivity"] = sto_cond + f"""kind: sensitivity
condition: a
metric: {sto_metric}
parameter: {param.name}             # {param.expected()}
settings: [{", ".join(settings)}]   # the two settings compared
min_difference: 0.0           # |agg(first) - agg(second)| must be at least this
"""
    bodies["all"] = """kind: all                     # reproduced when every part is
parts:
  - kind: consistency
    label: "first figure"
    items: {"map 1": 36.9, "map 2": 26.1}
    aggregate: max
    published: 36.9
    decimals: 1
  - kind: consistency
    label: "second figure"
    items: {"map 1": 0.0, "map 2": 4.2}
    aggregate: mean
    published: 2.1
    decimals: 1
"""
    if kind not in bodies:
        raise UsageError(f"'--kind' must be one of {sorted(bodies)} (got {kind!r})")
    return head + bodies[kind]


@app.command()
def new(
    claim_id: Annotated[str, typer.Argument(metavar="ID", help="The new claim's id (a slug).")],
    kind: Annotated[str, typer.Option(
        "--kind", metavar="KIND", help="value | comparison | significance | "
        "consistency | sensitivity | all")] = "value",
    directory: Annotated[Path, typer.Option(
        "--dir", metavar="DIR", help="Folder to write ID.yaml in.")] = (
        Path(".")),
    force: Annotated[bool, typer.Option(
        "--force", metavar="", help="Overwrite an existing file.")] = False,
    parents: Annotated[bool, typer.Option(
        "--parents", metavar="", help="Create a missing --dir outside the working "
        "folder (inside it, missing folders are always created).")] = False,
    domain: Annotated[str | None, typer.Option(
        "--domain", metavar="NAME", help="Use this domain's solvers (audit solvers lists "
        "them); default: the first domain with an example instance.")] = None,
    plugin: PluginOpt = None,
) -> int:
    """Write a commented starter claim file ID.yaml."""
    import re

    _load_plugins(plugin)

    if not re.fullmatch(r"[a-z0-9][a-z0-9._-]*", claim_id):
        raise UsageError(f"'ID' must be a lower-case slug such as 'orig-turns' (got {claim_id!r})")
    path = directory / f"{claim_id}.yaml"
    if path.is_dir() and not path.is_symlink():  # --force replaces a file, never a folder
        raise UsageError(f"'ID' must not name a folder (got {str(path)!r}: a folder)")
    # lexists: a dangling link is still something there, which open() would write through.
    if os.path.lexists(path) and not force:
        raise UsageError(f"'ID' must not name an existing file (got {str(path)!r}; use --force)")
    text = starter_claim(claim_id, kind, domain)
    _check_new_dir(directory, parents)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a file on the way, a read-only or pseudo file system
        raise UsageError(f"'--dir' must be a folder audit can create (got {str(directory)!r}: "
                         f"{exc.strerror or exc})") from None
    _write_new_file(path, text)
    print(_plain(f"wrote {path}"))
    return ExitCode.OK


def _write_new_file(path: Path, text: str) -> None:
    """Write `text` as `path` in one step, replacing (never following) a link found there.

    Written beside it and renamed over it: `--force` on a symlink replaces the link rather
    than writing to its target outside `--dir`, and a failed write leaves no half file.
    """
    from audit.report.output import write_atomic

    try:
        write_atomic(path, text)
    except OSError as exc:
        raise UsageError(f"'--dir' must be a folder audit can write in (got "
                         f"{str(path.parent)!r}: {exc.strerror or exc})") from None


def _check_new_dir(directory: Path, parents: bool) -> None:
    """Refuse to create a missing `--dir` outside the working folder unless `--parents`.

    A typo such as `--dir /claims` or `--dir ../../claims` would otherwise leave a tree of
    folders somewhere the user never looks.
    """
    absolute = Path(os.path.abspath(directory))
    if absolute.exists():
        if not absolute.is_dir():
            raise UsageError(f"'--dir' must be a folder (got {str(directory)!r}: "
                             f"{kind_of_path(absolute)})")
        return
    cwd = Path(os.path.abspath(Path.cwd()))
    if parents or cwd in absolute.parents:
        return
    missing = absolute
    while not missing.parent.exists():
        missing = missing.parent
    raise UsageError(f"'--dir' must be an existing folder or one inside the working folder "
                     f"(got {str(directory)!r}: {str(missing)!r} does not exist; add "
                     f"--parents to create it)")


def _parse_value(text: str, what: str) -> Any:
    """Parse a command-line value as YAML (so 8 is an int, {a: 1} a mapping)."""
    from audit.documents import parse_yaml

    try:
        return parse_yaml(text, what)
    except AuditError as exc:
        raise UsageError(f"'{what}' must be a YAML value (got {show(text)}: {exc})") from None


def _solve_params(info: Any, items: list[str]) -> dict[str, Any]:
    """Parse `--param KEY=VALUE` items by the solver's declaration; refuse a bad one."""
    names = [p.name for p in info.params]
    params: dict[str, Any] = {}
    given: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"'--param' must be KEY=VALUE (got {show(item)})")
        if key in given:
            # The last one silently winning hides a typo or a pasted line; a claim file
            # refuses a duplicate key the same way.
            raise UsageError(f"'--param {key}' must be given once "
                             f"(got {show(given[key])} and {show(item)})")
        given[key] = item
        declared = info.param(key)
        if declared is None:
            raise UsageError(f"'--param' must name a parameter of {info.name}: "
                             f"{sorted(names)}{did_you_mean(key, names)} (got {show(key)})")
        try:
            params[key] = declared.parse(value)
        except ValueError:
            raise UsageError(f"'--param {key}' must be {declared.expected()} "
                             f"(got {show(value)})") from None
    return params


def _check_rules(info: Any, params: dict[str, Any]) -> None:
    """Refuse `--param` values that break the solver's declared rules across parameters.

    As validation refuses them in a claim (found from outside: a plugin solver's rule was
    left to its code, and `audit solve` ran lo=5, hi=2 to a negative width).
    """
    try:
        broken = info.rules_broken(params)
    except Exception as exc:  # plugin code: one line, never a traceback
        raise UsageError(f"'{info.name}' must declare a check_params that returns its "
                         f"problems (got {described(exc)} raised by it: a defect of the "
                         "plugin)") from None
    if broken:
        key, expected, got = broken[0]
        raise UsageError(f"'--param {key}' must be {expected} (got {got})")


@app.command()
def solve(
    solver: Annotated[str, typer.Argument(metavar="SOLVER", help="A registered solver name.")],
    map_spec: Annotated[str, typer.Option(
        "--map", metavar="SPEC", help="A map spec: 1, or a YAML mapping.")],
    param: Annotated[list[str] | None, typer.Option("--param", "-p", metavar="NAME=VALUE",
                     help="KEY=VALUE solver parameter (repeatable, each KEY once).")] = None,
    seed: Annotated[int | None, typer.Option(
        "--seed", metavar="N", help="Seed index of a stochastic solver, as in a claim: "
        "0 to 999 (default 0).")] = None,
    as_json: Annotated[bool, typer.Option(
        "--json", metavar="", help="Print the metrics as JSON.")] = False,
    plugin: PluginOpt = None,
) -> int:
    """Run one registered solver on one map and print its metrics."""
    from audit import plugins
    from audit.results import sanitize

    _load_plugins(plugin)
    info = plugins.get_solver(solver)
    domain = plugins.get_domain(info.domain)
    if seed is not None and info.deterministic:
        raise UsageError(f"'--seed' must be left out for a deterministic solver: {solver} "
                         f"runs once, without a seed (got {show(seed)})")
    if seed is not None and not 0 <= seed < 1000:
        # A claim runs seed indices 0 .. seeds-1, seeds at most 1000.
        raise UsageError(f"'--seed' must be a seed index between 0 and 999 (got {show(seed)})")
    seed = 0 if seed is None else seed
    params = _solve_params(info, param or [])
    _check_rules(info, params)
    spec = _parse_value(map_spec, "--map")
    problems = domain.check_instance(spec)
    if problems:
        expected, got = problems[0]
        raise UsageError(f"'--map' must be {expected} (got {got})")
    try:
        map_obj = domain.load_map(spec)
    except (ValueError, TypeError, KeyError) as exc:
        raise UsageError(f"'--map' must be a {info.domain} map "
                         f"(got {show(map_spec)}: {exc})") from None
    from audit.plan import run_seed

    merged = {**dict(info.defaults), **params}
    # The seed the engine hands this run at seed index `seed` (docs/architecture.md).
    solver_seed = None if info.deterministic else run_seed(
        info.name, str(domain.map_digest(map_obj)), merged, seed)
    try:
        metrics = info.fn(map_obj, seed=solver_seed, **merged)
    except ValueError as exc:
        # A solver refuses a combination of values the declarations allow one by one
        # (epsilon_min above epsilon_start, say) with a ValueError in the message form.
        raise UsageError(f"'--param' must be values {solver} accepts (got "
                         f"{' '.join(str(exc).split())})") from None
    clean = sanitize(metrics)
    if as_json:
        print(json.dumps(clean, indent=2))
        return ExitCode.OK
    from rich.console import Console
    from rich.table import Table

    table = Table(title=_cell(f"{solver} on {domain.map_label(spec)}"))
    table.add_column("metric")
    table.add_column("value", overflow="fold")
    for k, v in clean.items():
        text = json.dumps(v) if not isinstance(v, str) else v
        table.add_row(_cell(k), _cell(text if len(text) <= 200 else text[:197] + "..."))
    Console().print(table)
    return ExitCode.OK


def _solver_record(info: Any) -> dict[str, Any]:
    """Return a solver's declaration as plain data."""
    return {"name": info.name, "domain": info.domain, "deterministic": info.deterministic,
            "description": info.description,
            "params": [p.describe() for p in info.params],
            "metrics": [m.describe() for m in info.metric_info]}


def _table(rows: list[list[str]], indent: str = "    ") -> list[str]:
    """Return rows as left-aligned columns (the last one free), one string per row."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]) - 1)]
    return [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=False)) + "  "
            + r[-1] for r in rows]


def _solver_text(info: Any) -> list[str]:
    """Return the lines `audit solvers` prints for one solver."""
    kind = "deterministic" if info.deterministic else "stochastic (seeded)"
    lines = [f"{info.name}  [{info.domain}, {kind}]"]
    if info.description:
        lines.append(f"  {info.description}")
    if info.params:
        lines.append("  parameters:")
        lines += _table([["name", "type", "default", "allowed", "description"]] + [
                         [p.name, p.type.__name__ + ("[]" if p.sequence else ""),
                          json.dumps(p.default), p.expected().removeprefix("one of "),
                          p.description + (f" ({p.unit})" if p.unit else "")]
                         for p in info.params])
    lines.append("  metrics:")
    lines += _table([["name", "kind", "unit", "description"]]
                    + [[m.name, m.kind if m.scalar else "output", m.unit or "-",
                        m.description + ("" if m.scalar else " (not scalar: shown in the "
                                         "runs table, never a claim's metric)")]
                       for m in info.metric_info])
    return lines


@app.command("solvers")
def list_solvers(
    name: Annotated[str | None, typer.Argument(metavar="[NAME]",
                    help="Show only this solver.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the declarations as JSON.")]
    = False,
    plugin: PluginOpt = None,
) -> int:
    """List the registered solvers: domain, parameters (type, default, range) and metrics."""
    from audit import plugins

    _load_plugins(plugin)
    if name is not None:
        infos = [plugins.get_solver(name)]
    else:
        # A plugin solver is also registered under its `module:function` reference.
        infos = sorted((i for n, i in plugins.solvers().items() if n == i.name),
                       key=lambda i: (i.domain, i.name))
    if as_json:
        print(json.dumps({"solvers": [_solver_record(i) for i in infos]}, indent=2,
                         default=repr))
        return ExitCode.OK
    blocks = ["\n".join(_solver_text(i)) for i in infos]
    print("\n\n".join(blocks))
    return ExitCode.OK


@app.command()
def diff(
    old: Annotated[Path, typer.Argument(
        metavar="OLD", help="The earlier results.json, or its report folder.")],
    new: Annotated[Path, typer.Argument(
        metavar="NEW", help="The later results.json, or its report folder.")],
    fmt: Annotated[str, typer.Option(
        "--format", metavar="text|md", help="Table format: text or md (for a "
        "pull-request comment).")] = "text",
) -> int:
    """Show the claims whose verdict, status or observed value changed; exit 1 on a regression."""
    from audit.diff import compare, format_changes, load_results

    if fmt not in ("text", "md"):
        raise UsageError(f"'--format' must be 'text' or 'md' (got {fmt!r})")
    changes = compare(load_results(old), load_results(new))
    sys.stdout.write(_lines(format_changes(changes, fmt=fmt, old_name=str(old),
                                           new_name=str(new))))
    return ExitCode.UNEXPECTED if any(c.regressed for c in changes) else ExitCode.OK


# --------------------------------------------------------------------------- main

def _on_sigterm(signum: int, frame: Any) -> None:
    """Turn SIGTERM into an exception so clean-up code runs."""
    raise Interrupted(signum)


def _crash_report(exc: BaseException) -> str:
    """Save the traceback of an internal error to a file; return the file's path."""
    import datetime
    import tempfile
    import traceback

    from audit import __version__

    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    fd, name = tempfile.mkstemp(prefix=f"audit-crash-{stamp}-", suffix=".txt")
    with os.fdopen(fd, "w", encoding="utf-8", errors="backslashreplace") as fh:
        fh.write(f"audit {__version__}, Python {sys.version.split()[0]}, "
                 f"argv {sys.argv!r}\n\n")
        fh.write("".join(traceback.format_exception(exc)))
    return name


def _internal_error(exc: BaseException) -> int:
    """Report an unexpected exception in one line, its traceback in a file; return 3."""
    what = _plain(described(exc))
    if isinstance(exc, SystemExit):
        what = f"something called sys.exit({exc.code!r})"
    try:
        where = f"traceback in {_crash_report(exc)}"
    except OSError as io:
        where = f"no traceback saved: {io.strerror or io}"
    _err(f"audit: internal error: {what[:300]} ({where}; this is a bug in audit or a plugin)")
    return ExitCode.INTERNAL


# What click (through Typer's conversion) says a value should be -> the project's words.
_TYPE_WORDS = {"valid integer": "an integer", "valid number": "a number",
               "valid boolean": "true or false"}


def _bad_option_value(exc: Exception, argv: list[str]) -> str | None:
    """Return "'--seeds' must be an integer (got 'abc')" for an option value of the wrong type.

    Click says "Invalid value for '--seeds': Input should be a valid integer, ..." with
    neither the value given nor the project's form; None for any other usage error.
    """
    param = getattr(exc, "param", None)
    opts = list(getattr(param, "opts", None) or ())
    if not opts or type(exc).__name__ != "BadParameter":
        return None
    said = str(getattr(exc, "message", exc))
    kind = next((words for key, words in _TYPE_WORDS.items() if key in said), None)
    if kind is None:
        return None
    got = None
    for i, arg in enumerate(argv):
        for opt in opts:
            if arg == opt and i + 1 < len(argv):
                got = argv[i + 1]
            elif arg.startswith(opt + "="):
                got = arg[len(opt) + 1:]
    shown = "" if got is None else f" (got {got!r})"
    return f"'{opts[0]}' must be {kind}{shown}"


def _pipe_closed(exc: BaseException) -> bool:
    """Return whether `exc` is the reader of standard output having gone (`audit ... | head`).

    Click turns the broken pipe into `sys.exit(1)` with the `BrokenPipeError` as context.
    """
    return any(isinstance(e, BrokenPipeError) for e in (exc, exc.__context__, exc.__cause__))


def _quiet_pipe_exit() -> int:
    """Return the closed-pipe exit code, with standard output pointed at /dev/null.

    Python flushes standard output at exit and would report the broken pipe again; the
    output nobody reads is dropped instead (the recipe of Python's signal documentation).
    """
    _drop_output(sys.stdout)
    return ExitCode.PIPE_CLOSED


def _drop_output(stream: Any) -> None:
    """Point a stream's descriptor at /dev/null: what is written to it from now on is dropped."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, stream.fileno())
        finally:
            os.close(devnull)


def _add_plugin_commands() -> str | None:
    """Add the plugins' subcommands; return the one line of a plugin that fails to load."""
    from audit import plugins

    try:
        plugins.add_cli_commands(app)
    except AuditError as exc:
        # Not fatal here: `audit --help` and `--version` still work (and warn of it), and a
        # command that needs the plugin fails later with the same line as its error.
        return " ".join(str(exc).split())
    return None


def run() -> NoReturn:
    """Run the command line as the process's program and exit with main()'s code."""
    # A verification allocates its containers in bursts and keeps nearly all of them (3 092
    # cache entries parsed, the tables built): the collector's default, a pass per 700 new
    # containers, walked them some 220 times (70 ms of a 1.3 s warm run). A pass per 100 000
    # still collects what little cyclic garbage there is, long before it costs memory.
    gc.set_threshold(100_000, 10, 10)
    code = main()
    # Nothing runs after this but the interpreter's shutdown, whose garbage collections walk
    # every object again (0.1-0.2 s after a verification): freezing them skips that walk.
    # Exit handlers still run and the standard streams are still flushed.
    gc.freeze()
    sys.exit(code)


def main(argv: list[str] | None = None) -> int:
    """Run the command line and return its exit code (0, 1, 2, 3, 130, 141 or 143)."""
    from typer import Abort, Exit

    try:
        from typer._click.exceptions import ClickException
    except ImportError:  # typer releases that use click itself
        from click import ClickException

    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (embedded use): keep the default
        previous = None
    unloaded = _add_plugin_commands()
    try:
        code = app(args=argv, prog_name="audit", standalone_mode=False)
        if code == ExitCode.INTERRUPTED_INT:
            # Typer turns Ctrl-C into a returned 130 (no command returns it): say so, as
            # SIGTERM's 'terminated' is said.
            _err("audit: interrupted")
        return int(code) if isinstance(code, int) else ExitCode.OK
    except SpecErrors as exc:
        for line in exc.lines():
            _err(line)
        n = len(exc.errors)
        _err(f"audit: {n} error{'s' if n != 1 else ''} in claim files; nothing was run")
        return ExitCode.USAGE
    except AuditError as exc:
        if " ".join(str(exc).split()) == unloaded:
            unloaded = None  # said once, as the error (docs/plugins.md): not as a warning too
        _err(f"audit: error: {exc}")
        return int(exc.exit_code)
    except Exit as exc:
        return int(getattr(exc, "exit_code", getattr(exc, "code", 0)) or 0)
    except Abort:
        _err("audit: interrupted")
        return ExitCode.INTERRUPTED_INT
    except ClickException as exc:
        bad = _bad_option_value(exc, sys.argv[1:] if argv is None else argv)
        if bad is not None:  # a value of the wrong type: the project's one-line form
            _err(f"audit: error: {bad}")
            return ExitCode.USAGE
        exc.show()  # click's usage line and message, no traceback
        return ExitCode.USAGE
    except KeyboardInterrupt:
        _err("audit: interrupted")
        return ExitCode.INTERRUPTED_INT
    except Interrupted:
        _err("audit: terminated")
        return ExitCode.INTERRUPTED_TERM
    except (Exception, SystemExit) as exc:
        if _pipe_closed(exc):
            return _quiet_pipe_exit()
        # Not a user mistake: a bug. Exit 3, never 1 (an unexpected verdict), so CI can tell
        # a broken tool from a failing claim; SystemExit here came from plugin code.
        return _internal_error(exc)
    finally:
        if unloaded is not None:
            _err(f"audit: warning: {unloaded}")
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
