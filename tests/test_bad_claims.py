"""Malformed claim files are refused with one located line each; fuzzed files, likewise.

The corpus in tests/data/bad_claims/ holds one defect per file (and one file with two, both
of which must be reported); MANIFEST.yaml says which line and field each one-line error
`FILE:LINE: FIELD: expected ..., got ...` must name. A few inputs are generated here
instead of committed (a file over the size limit, an over-long statement, a 990x990 map).
Every case runs through `audit validate` and `audit verify` in-process (exit code and
stderr asserted), and in real subprocesses: all files in one process per command, and a
representative subset one process per file.

Then Hypothesis mutates every shipped claim file (claims/ and the toy claims) and the
loader must raise nothing but `SpecErrors`, whose lines keep the one-line format.
"""

from __future__ import annotations

import os
import random
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import VALUE_CLAIM, mutated_claim_file, yaml_values

from audit import cli, documents, spec
from audit.claims import FIELD_NAMES
from audit.errors import ExitCode, SpecErrors

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"
BAD = DATA / "bad_claims"
TOY = DATA / "toy_claims"
MANIFEST: list[dict[str, Any]] = yaml.safe_load((BAD / "MANIFEST.yaml").read_text("utf-8"))
# The field may be `conditions['a key']`; the file may not hold ': ' (ours never do). A
# defect of no line (a path that does not exist) is `FILE: FIELD: ...`, never a made-up line.
LINE = re.compile(r"^(?P<file>.+?)(?::(?P<line>\d+))?: (?P<field>.+?): expected .+, got .+$")
SUMMARY = "audit: {n} error{s} in claim files; nothing was run"
MARKER = "audit-pwned-marker"  # what the !!python tags in the corpus would create
PREVIOUS = '{"previous": "report"}\n'
# Imported if a claim's `solver: evil.py:run` were ever treated as a module reference.
EVIL = f"from pathlib import Path\nPath({MARKER!r}).write_text('imported')\n"



def _summary(n: int) -> str:
    """Return the last line `audit validate` prints for n errors."""
    return SUMMARY.format(n=n, s="" if n == 1 else "s")


@dataclass(frozen=True)
class Expected:
    """One error line a bad input must produce."""

    line: int | None
    field: str
    expect: str


@dataclass(frozen=True)
class Case:
    """One bad input: the path given to the command and the errors it must produce."""

    name: str
    path: str  # relative to BAD, or to the test's tmp_path when generated
    error_file: str
    errors: tuple[Expected, ...]
    generated: bool = False


def _generate(name: str, where: Path) -> Path:
    """Write a generated bad input into `where` and return its path."""
    path = where / f"{name}.yaml"
    if name == "large-file":
        # Over MAX_FILE_BYTES: refused from its size alone, before it is read or parsed.
        with path.open("w", encoding="utf-8") as fh:
            fh.write(VALUE_CLAIM.replace("id: v\n", "id: bad-large-file\n"))
            fh.write("notes: >-\n")
            line = "  " + "lorem ipsum " * 8 + "\n"
            while fh.tell() <= documents.MAX_FILE_BYTES + 10_000:
                fh.write(line)
    elif name == "inline-map-huge":
        # 990x990 cells, under the file-size limit: policy iteration on it would climb past
        # 4 GB. The domain refuses it from its size, without building it.
        rows = ["S" + "." * 989] + ["." * 990] * 988 + ["." * 989 + "G"]
        text = (VALUE_CLAIM.replace("id: v\n", "id: bad-inline-map-huge\n")
                .replace("metric: score", "metric: distance")
                .replace("  m: {solver: toy_const, maps: [1]}\n",
                         "  m:\n    solver: policy_iteration\n    maps:\n    - ascii: |-\n"
                         + "".join(f"        {r}\n" for r in rows)))
        path.write_text(text)
    elif name == "long-statement":
        text = VALUE_CLAIM.replace("id: v\n", "id: bad-long-statement\n")
        path.write_text(text.replace("The toy method does the toy thing.", "x" * 25_000))
    else:  # pragma: no cover - a typo in GENERATED
        raise AssertionError(name)
    return path


GENERATED = [
    Case("large-file", "large-file.yaml", "large-file.yaml",
         (Expected(1, "file", f"at most {documents.MAX_FILE_BYTES} bytes"),), generated=True),
    Case("long-statement", "long-statement.yaml", "long-statement.yaml",
         (Expected(4, "statement", "at most 20000 characters"),), generated=True),
    Case("inline-map-huge", "inline-map-huge.yaml", "inline-map-huge.yaml",
         (Expected(10, "conditions.m.maps[0]", "at most 200x200 cells, got 990x990"),),
         generated=True),
]


def _expected(entry: dict[str, Any]) -> tuple[Expected, ...]:
    """Return the errors a MANIFEST entry names: its one, or its `errors:` list."""
    listed = entry.get("errors") or [entry]
    return tuple(Expected(e["line"], e["field"], e["expect"]) for e in listed)


CASES = [
    Case(e["file"].removesuffix(".yaml"), e["file"], e.get("error_file", e["file"]),
         _expected(e))
    for e in MANIFEST
] + GENERATED
N_ERRORS = sum(len(c.errors) for c in CASES)
# One process per file for these: the defects most likely to crash or execute something.
SUBPROCESS_SUBSET = ["tag-python-object-apply", "tag-python-name", "alias-bomb", "binary",
                     "latin1", "syntax-unclosed-flow", "plugin-file-name", "random-map-huge",
                     "duplicate-ids", "large-file", "inline-map-huge", "corner-typo",
                     "two-defects"]


def _arrange(tmp_path: Path) -> Path:
    """Prepare a working folder: a previous report, and the bait of the plugin case."""
    (tmp_path / "evil.py").write_text(EVIL)
    out = tmp_path / "reports"
    out.mkdir()
    (out / "results.json").write_text(PREVIOUS)
    (tmp_path / "generated").mkdir()
    return out


def _resolve(case: Case, tmp_path: Path) -> tuple[Path, Path]:
    """Return (path given to the command, file the error must name)."""
    if case.generated:
        path = _generate(case.name, tmp_path / "generated")
        return path, path
    return BAD / case.path, BAD / case.error_file


def _argv(command: str, paths: list[Path], out: Path) -> list[str]:
    argv = [command, *map(str, paths), "--plugin", "toy_solvers"]
    if command == "verify":
        argv += ["--out", str(out), "--jobs", "1", "--cache-dir", str(out.parent / "cache")]
    return argv


def _check_line(text: str, expected: Expected, error_file: Path) -> None:
    """Assert one stderr line is the expected located one-line error."""
    m = LINE.match(text)
    assert m, text
    assert m["file"] == str(error_file), text
    assert m["field"] == expected.field, text
    if expected.line is not None:
        assert m["line"] == str(expected.line), text
    assert expected.expect in text, text


def _check_lines(lines: list[str], case: Case, error_file: Path) -> None:
    """Assert `lines` are exactly the case's errors, one line each, in any order."""
    assert len(lines) == len(case.errors), lines
    by_field = {LINE.match(t)["field"]: t for t in lines if LINE.match(t)}
    assert len(by_field) == len(lines), lines
    for expected in case.errors:
        assert expected.field in by_field, (expected, lines)
        _check_line(by_field[expected.field], expected, error_file)


def _check_untouched(tmp_path: Path, out: Path) -> None:
    """Assert nothing was written or executed: previous report, no cache, no marker."""
    assert sorted(os.listdir(out)) == ["results.json"]
    assert (out / "results.json").read_text() == PREVIOUS
    assert not list(tmp_path.glob(".reports.partial-*"))
    assert not (tmp_path / "cache").exists()
    assert not (tmp_path / MARKER).exists(), "something in a claim file was executed"


def test_manifest_covers_every_file_of_the_corpus() -> None:
    listed = {e["file"] for e in MANIFEST}
    on_disk = {p.name for p in BAD.iterdir() if p.name != "MANIFEST.yaml"}
    assert listed == on_disk
    assert len(CASES) >= 80
    assert sum(e["category"] == "bounds" for e in MANIFEST) >= 45
    assert any(len(c.errors) > 1 for c in CASES)
    assert len({c.name for c in CASES}) == len(CASES)
    categories = {e["category"] for e in MANIFEST}
    assert categories == {"yaml", "model", "bounds", "references"}


@pytest.mark.parametrize("command", ["validate", "verify"])
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_claim_in_process(case: Case, command: str, tmp_path: Path,
                              monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    out = _arrange(tmp_path)
    monkeypatch.chdir(tmp_path)  # where a !!python tag would drop its marker
    monkeypatch.syspath_prepend(str(tmp_path))  # where `evil.py:run` would be imported from
    monkeypatch.setenv("AUDIT_CACHE_DIR", str(tmp_path / "cache"))
    path, error_file = _resolve(case, tmp_path)
    code = cli.main(_argv(command, [path], out))
    captured = capsys.readouterr()
    assert code == ExitCode.USAGE, captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    lines = captured.err.splitlines()
    assert lines[-1] == _summary(len(case.errors)), lines
    _check_lines(lines[:-1], case, error_file)
    _check_untouched(tmp_path, out)
    assert "evil" not in sys.modules


@pytest.mark.parametrize("command", ["validate", "verify"])
def test_every_bad_file_in_one_subprocess(command: str, tmp_path: Path, audit_env) -> None:
    out = _arrange(tmp_path)
    resolved = [(case, *_resolve(case, tmp_path)) for case in CASES]
    argv = _argv(command, [p for _, p, _ in resolved], out)
    res = subprocess.run([sys.executable, "-m", "audit", *argv], capture_output=True, text=True,
                         env=audit_env, cwd=tmp_path, timeout=120)
    assert res.returncode == ExitCode.USAGE, res.stderr[-2000:]
    assert "Traceback" not in res.stderr and res.stdout == ""
    lines = res.stderr.splitlines()
    assert lines[-1] == _summary(N_ERRORS)
    by_file: dict[str, list[str]] = {}
    for line in lines[:-1]:
        m = LINE.match(line)
        assert m, line
        by_file.setdefault(m["file"], []).append(line)
    assert len(lines) - 1 == N_ERRORS
    for case, _, error_file in resolved:
        _check_lines(by_file[str(error_file)], case, error_file)  # one line per defect
    _check_untouched(tmp_path, out)


@pytest.mark.parametrize("command", ["validate", "verify"])
@pytest.mark.parametrize("name", SUBPROCESS_SUBSET)
def test_bad_file_in_its_own_subprocess(name: str, command: str, tmp_path: Path,
                                        audit_env) -> None:
    (case,) = [c for c in CASES if c.name == name]
    out = _arrange(tmp_path)
    path, error_file = _resolve(case, tmp_path)
    res = subprocess.run([sys.executable, "-m", "audit", *_argv(command, [path], out)],
                         capture_output=True, text=True, env=audit_env, cwd=tmp_path, timeout=60)
    assert res.returncode == ExitCode.USAGE, res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""
    lines = res.stderr.splitlines()
    assert lines[-1] == _summary(len(case.errors)), lines
    _check_lines(lines[:-1], case, error_file)
    _check_untouched(tmp_path, out)


def test_unsafe_tags_would_have_run_under_an_unsafe_loader(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    # The corpus is real bait: PyYAML's unsafe loader does create the marker. (The test
    # above proves the audit loader never does.)
    monkeypatch.chdir(tmp_path)
    text = (BAD / "tag-python-object-apply.yaml").read_text()
    yaml.unsafe_load(text)
    assert (tmp_path / MARKER).exists()


# --------------------------------------------------------------------------- fuzzing

SHIPPED = sorted((ROOT / "claims").rglob("*.yaml")) + sorted(TOY.glob("*.yaml"))
#: Hypothesis examples per shipped claim file and mutation test (quoted in docs/reliability.md).
FUZZ_PER_FILE = 15
#: Examples of the nested-structure mutation test.
FUZZ_NESTED = 200


def _check_loader(path: Path, raw: bytes) -> None:
    """Assert loading `raw` succeeds or raises SpecErrors of well-formed lines only."""
    path.write_bytes(raw)
    n_lines = max(1, raw.count(b"\n") + 1)
    try:
        spec.load_claims([path])
    except SpecErrors as exc:
        for text in exc.lines():
            m = LINE.match(text)
            assert m and m["file"] == str(path) and "\n" not in text, text
            if m["line"] is not None:
                assert 1 <= int(m["line"]) <= n_lines, (text, n_lines)


def test_every_shipped_claim_file_is_fuzzed() -> None:
    assert len(SHIPPED) >= 20
    assert all(p.read_text("utf-8").strip() for p in SHIPPED)


@pytest.mark.parametrize("claim_file", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_mutations_of_shipped_claim_files_raise_only_spec_errors(claim_file: Path,
                                                                  tmp_path_factory) -> None:
    text = claim_file.read_text("utf-8")
    target = tmp_path_factory.mktemp("mutant") / claim_file.name

    @settings(max_examples=FUZZ_PER_FILE, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(mutated_claim_file(text))
    def check(mutation: tuple[str, bytes]) -> None:
        _check_loader(target, mutation[1])

    check()


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Return every path into nested dicts and lists."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out.extend(_paths(v, (*prefix, k)))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.extend(_paths(v, (*prefix, i)))
    return out


@settings(max_examples=FUZZ_NESTED, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.sampled_from(SHIPPED), st.data())
def test_nested_value_mutations_raise_only_spec_errors(tmp_path_factory, claim_file: Path,
                                                       data: st.DataObject) -> None:
    # Structural mutations deep inside a parsed claim (replace, delete or add at any path),
    # written back as YAML: reaches validators that line-level mutations rarely do.
    doc = yaml.safe_load(claim_file.read_text("utf-8"))
    paths = [p for p in _paths(doc) if p]
    path = data.draw(st.sampled_from(paths))
    parent = doc
    for part in path[:-1]:
        parent = parent[part]
    action = data.draw(st.sampled_from(["replace", "delete", "add"]))
    if action == "replace":
        parent[path[-1]] = data.draw(yaml_values)
    elif action == "delete":
        del parent[path[-1]]
    elif isinstance(parent, dict):
        parent[data.draw(st.sampled_from(sorted(FIELD_NAMES)))] = data.draw(yaml_values)
    else:
        parent.append(data.draw(yaml_values))
    target = tmp_path_factory.mktemp("nested") / "c.yaml"
    _check_loader(target, yaml.safe_dump(doc, allow_unicode=True).encode("utf-8"))


def test_random_bytes_raise_only_spec_errors(tmp_path: Path) -> None:
    # Seeded, not Hypothesis: random bytes around YAML punctuation, 200 files.
    rng = random.Random(9)
    alphabet = list(b"{}[]:,-&*!|>'\"#%@`? \n\t\x00\xff\xfe") + list(range(32, 127))
    for i in range(200):
        raw = bytes(rng.choice(alphabet) for _ in range(rng.randint(0, 300)))
        _check_loader(tmp_path / f"r{i}.yaml", raw)
