"""Loading claims: find the claim files, parse them, validate each claim, check its references.

A claim file holds one claim (a mapping) or a list of claims. Loading reports every defect
of every file at once, each as one line `FILE:LINE: FIELD: expected ..., got ...`: the
file itself (`audit.documents`: size, encoding, safe YAML), the model (`audit.claims`:
unknown keys with a "did you mean", types, ranges), and the references a claim makes to
what the plugins declare (solver, metric and parameter names, instance specs, figures),
read from the solvers' and domains' declarations only.
"""

from __future__ import annotations

import contextvars
import fnmatch
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

from pydantic import ValidationError

from audit.cache import canonical_json
from audit.claims import (
    FIELD_NAMES,
    INSTANCES_ALIASES,
    KINDS,
    MAX_SEEDS,
    PATTERNS,
    Condition,
    LoadedClaim,
    blocks,
    conditions_read,
    inherit,
    validate_claim,
)
from audit.documents import LineDict, LineList, file_kind, locate, parse_yaml, read_text
from audit.errors import AuditError, SpecError, SpecErrors
from audit.messages import described, did_you_mean, format_path, must_be, one_line, show
from audit.params import aggregate_space, difference_space, kind_space

__all__ = [
    "MAX_RUNS_PER_CLAIM",
    "Selection",
    "collect_paths",
    "load_claims",
    "load_file",
    "load_selection",
    "select_claims",
]

#: Runs one claim may ask for (instances × seeds over its conditions), refused at validation.
MAX_RUNS_PER_CLAIM = 200_000


# --------------------------------------------------------------------------- model errors

def _expected_got(err: dict[str, Any]) -> tuple[str, str]:
    """Turn one pydantic error into its (expected, got) phrases."""
    kind, ctx, value = err["type"], err.get("ctx") or {}, err.get("input")
    if kind == "audit_spec":
        return ctx["expected"], ctx["got"]
    if kind == "missing":
        return "a value (required field)", "nothing"
    if kind == "extra_forbidden":
        name = str(err["loc"][-1]) if err["loc"] else "?"
        if name in FIELD_NAMES:  # "did you mean" the very same name would not help
            return (f"a field of this kind of claim ({name!r} is another kind's; an 'all' "
                    "claim takes it in each of its parts)"), f"unknown field {name!r}"
        return f"a known field{did_you_mean(name, FIELD_NAMES)}", f"unknown field {name!r}"
    if kind == "union_tag_invalid":
        return f"one of {ctx.get('expected_tags')}", show(ctx.get("tag"))
    if kind == "union_tag_not_found":
        return "a 'kind': " + ", ".join(repr(k) for k in KINDS), "nothing"
    if kind == "literal_error":
        return f"one of {ctx.get('expected')}", show(value)
    if kind in ("too_short", "too_long", "string_too_short", "string_too_long"):
        return _length_expected_got(kind, ctx, value)
    if kind in _BOUNDS:  # "greater than or equal to 1" read as "expected greater than ..."
        bound = next(ctx[k] for k in ("ge", "gt", "le", "lt") if k in ctx)
        shown = f"{bound:g}" if isinstance(bound, float) else str(bound)
        return f"a number {_BOUNDS[kind]} {shown}", show(value)
    if kind in ("model_type", "model_attributes_type"):
        return "a mapping of fields (key: value)", show(value)
    if kind == "dict_type":
        return "a mapping (key: value)", show(value)
    if kind == "string_pattern_mismatch":
        pattern = str(ctx.get("pattern", ""))
        return PATTERNS.get(pattern, f"text matching the pattern {pattern!r}"), show(value)
    msg = err.get("msg", "")
    if msg.startswith("Input should be "):
        return msg.removeprefix("Input should be "), show(value)
    if msg.startswith("Value error, "):
        return msg.removeprefix("Value error, "), show(value)
    return msg[0].lower() + msg[1:] if msg else "a valid value", show(value)


_BOUNDS = {"greater_than_equal": ">=", "greater_than": ">", "less_than_equal": "<=",
           "less_than": "<"}


def _count(n: int, noun: str) -> str:
    """Return `1 item`, `3 items`."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _length_expected_got(kind: str, ctx: dict[str, Any], value: Any) -> tuple[str, str]:
    """Word a list's, mapping's or string's length error in items or characters."""
    # pydantic's own text ("List should have at most 2 items after validation, not 3") read
    # as "expected list should have ..." (found from outside).
    noun = "character" if kind.startswith("string_") else "item"
    bound = (f"at least {_count(ctx.get('min_length', 1), noun)}" if kind.endswith("short")
             else f"at most {_count(ctx.get('max_length', 0), noun)}")
    n = ctx.get("actual_length")
    if n is None:  # pydantic stops counting a long mapping at its limit ("not more")
        n = len(value) if hasattr(value, "__len__") else None
    if n == 0:
        what = "string" if isinstance(value, str) else "mapping" if isinstance(value, dict) \
            else "list"
        return bound, f"an empty {what}"
    return bound, _count(n, noun) if n is not None else show(value)


def _within(field: str, outer: str) -> bool:
    """Return whether `field` is `outer` or a field inside it (`outer.x`, `outer[0]`)."""
    return field == outer or field.startswith((outer + ".", outer + "["))


def _pydantic_errors(exc: ValidationError, raw: Any, file: str, prefix: str) -> list[SpecError]:
    """Convert a ValidationError into one SpecError per field (union branches merged)."""
    found = []
    for err in exc.errors(include_url=False):
        loc = list(err["loc"])
        if err["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc.append("kind")
        # A field our own validator requires (an 'item' with check: item) names itself too.
        missing = (err["type"] in ("missing", "union_tag_not_found", "union_tag_invalid")
                   or (err["type"] == "audit_spec" and err.get("input") is None))
        path, line = locate(raw, loc, missing=missing, aliases=INSTANCES_ALIASES)
        field = prefix + format_path(path) if path else (prefix.rstrip(".") or "(claim)")
        found.append((field, line, err))
    merged: dict[str, tuple[int | None, list[str], str]] = {}
    for field, line, err in found:
        if err["type"].endswith("_type") and any(
                _within(f, field) and (f != field or not e["type"].endswith("_type"))
                for f, _, e in found):
            # A union branch of another type ('items' as a list) is noise when a branch of
            # this value's type ('items' as a mapping) got inside it, or refused the value
            # itself ('items: []', too short), and says what is wrong.
            continue
        expected, got = _expected_got(err)
        if field in merged:
            _, exps, _ = merged[field]
            if expected not in exps:
                exps.append(expected)
        else:
            merged[field] = (line, [expected], got)
    return [
        SpecError(file, line, field, " or ".join(exps), got)
        for field, (line, exps, got) in merged.items()
    ]


# --------------------------------------------------------------------------- finding files

_CLAIM_SUFFIXES = (".yaml", ".yml")


def _is_claim_name(name: str) -> bool:
    """Return whether a file name is a claim file's: *.yaml or *.yml, any case, not hidden."""
    return not name.startswith(".") and name.lower().endswith(_CLAIM_SUFFIXES)


def _collect_dir(root: Path, errors: list[SpecError]) -> list[Path]:
    """Return the claim files under the folder `root`, recording refused entries in `errors`.

    Hidden files and folders (`.git/`, `._x.yaml`) are skipped; symbolic links to folders are
    not descended, and a link to a file is followed only if it stays inside `root`.
    """
    import os
    import stat

    real_root = root.resolve()
    out: list[Path] = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for name in sorted(files):
            if not _is_claim_name(name):
                continue
            path = Path(folder) / name
            if path.is_symlink():
                target = path.resolve()
                if target != real_root and real_root not in target.parents:
                    errors.append(SpecError(str(path), None, "file",
                                            f"a file inside {str(root)!r}",
                                            "a symbolic link to a file outside it"))
                    continue
            try:
                mode = path.stat().st_mode
            except OSError as exc:
                errors.append(SpecError(str(path), None, "file", "a readable file",
                                        exc.strerror or type(exc).__name__))
                continue
            if not stat.S_ISREG(mode):
                errors.append(SpecError(str(path), None, "file", "a regular file",
                                        file_kind(mode)))
                continue
            out.append(path)
    return out


def collect_paths(paths: Iterable[str | Path]) -> list[Path]:
    """Return the claim files named by `paths` (folders searched for *.yaml and *.yml).

    Raise SpecErrors for a path that does not exist, and for every entry of a folder that is
    refused (a link out of it, a FIFO or device named like a claim file).
    """
    out, errors = _collect(paths)
    if errors:
        raise SpecErrors(errors)
    return out


def _collect(paths: Iterable[str | Path]) -> tuple[list[Path], list[SpecError]]:
    """Return the claim files named by `paths` and the errors of the entries refused."""
    out: list[Path] = []
    errors: list[SpecError] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(_collect_dir(p, errors))
        elif p.exists():
            out.append(p)  # named explicitly: read_text still refuses what is not a file
        else:
            errors.append(SpecError(str(p), None, "path", "an existing file or folder",
                                    "nothing there"))
    # A file named twice (`claims claims/x.yaml`, `x.yaml ./x.yaml`) is one file: read twice,
    # its claims were duplicates of themselves. The first spelling is kept.
    seen: set[Path] = set()
    unique = []
    for path in out:
        real = path.resolve()
        if real not in seen:
            seen.add(real)
            unique.append(path)
    return unique, errors


# --------------------------------------------------------------------------- loading

def _document_kind(raw: Any) -> str:
    """Return what a document that is not a claim is, without quoting it."""
    if isinstance(raw, list):
        return "an empty list"
    return f"a plain {type(raw).__name__} value"


def _claim_text(text: str, start: int, end: int | None) -> str:
    """Return the lines [start, end) of a file (1-based) holding one claim."""
    lines = text.splitlines(keepends=True)
    return "".join(lines[start - 1 : (end - 1) if end else None]).rstrip() + "\n"


def load_file(path: str | Path, *, check_registry: bool = True,
              keep: Any = None) -> list[LoadedClaim]:
    """Load and validate one claim file; raise SpecErrors listing every defect.

    A domain its claims use whose unstated choices or `Fitted` declarations disagree with
    its solvers' declarations raises PluginError instead: the plugin's defect, not the file's.

    `keep` (a predicate on claim models) limits the registry checks, which may import plugin
    code, to the claims it keeps; the others are still checked as data.
    """
    path = Path(path)
    file = str(path)
    try:
        text = read_text(path, file)
        raw = parse_yaml(text, file)
    except SpecError as err:
        raise SpecErrors([err]) from None
    if raw is None:
        raise SpecErrors([SpecError(file, 1, "(document)", "a claim mapping or a list of claims",
                                    "an empty file")])
    if isinstance(raw, dict):
        entries, prefixes = [raw], [""]
    elif isinstance(raw, list) and raw:
        entries, prefixes = list(raw), [f"[{i}]." for i in range(len(raw))]
    else:
        # The type only, not the text: a file that is not a claim may be anything (a key file).
        raise SpecErrors([SpecError(file, getattr(raw, "line", 1), "(document)",
                                    "a claim mapping or a list of claims",
                                    _document_kind(raw))])
    errors: list[SpecError] = []
    claims: list[LoadedClaim] = []
    starts = [getattr(e, "line", 1) or 1 for e in entries]
    for i, (entry, prefix) in enumerate(zip(entries, prefixes, strict=True)):
        if not isinstance(entry, dict):
            line = raw.item_lines[i] if isinstance(raw, LineList) else None
            errors.append(SpecError(file, line, prefix.rstrip(".") or "(claim)",
                                    "a claim mapping", show(entry)))
            continue
        try:
            model = validate_claim(entry)
        except ValidationError as exc:
            found = _pydantic_errors(exc, entry, file, prefix)
            # Every defect at once: a typo never hides a wrong name.
            errors.extend(_check_salvaged(entry, found, file, prefix) if check_registry
                          else found)
            continue
        model = inherit(model)
        if check_registry and (keep is None or keep(model)):
            errors.extend(_check_claim(model, entry, file, prefix))
        end = starts[i + 1] if i + 1 < len(starts) else None
        start = 1 if len(entries) == 1 else starts[i]
        claims.append(LoadedClaim(model, file, starts[i], _claim_text(text, start, end), entry))
    if errors:
        raise SpecErrors(errors)
    if check_registry:
        _check_declarations([c for c in claims if keep is None or keep(c.spec)])
    return claims


def _check_declarations(claims: Sequence[LoadedClaim]) -> None:
    """Check the choices and fits of the domains the claims use; raise a one-line PluginError.

    A choice that disagrees with its solvers' declarations, or a `Fitted` its domain cannot
    honour, is no claim file's defect but its plugin's (`audit.plugins.choices`,
    `audit.plugins.fitted`), found here so that it stops a verification before anything
    runs, as it stops `audit validate`.
    """
    from audit import plugins

    domains = {plugins.get_solver(cond.solver).domain: None
               for c in claims for cond in c.spec.conditions.values()}
    for name in domains:
        plugins.choices(name)
        plugins.fitted(name)


def load_claims(
    paths: Iterable[str | Path], *, check_registry: bool = True, select: Sequence[str] = ()
) -> list[LoadedClaim]:
    """Load every claim under `paths`; raise SpecErrors with the defects of all files.

    With `select` (the patterns of `select_claims`), return only the claims it selects, and
    resolve only their solvers: a plugin named by a claim left out is never imported.
    """
    return load_selection(paths, select, check_registry=check_registry).claims


class Selection(NamedTuple):
    """The claims a selection keeps, and the patterns of it that match no claim at all."""

    claims: list[LoadedClaim]
    unmatched: list[str]  # a pattern no claim's id or tag matches; a `!pattern` likewise
    total: int  # the claims under the paths, selected or not


def load_selection(
    paths: Iterable[str | Path], select: Sequence[str] = (), *, check_registry: bool = True
) -> Selection:
    """Load the claims under `paths` as `load_claims` does; also say what `select` missed.

    Each pattern is judged against every claim under the paths, not against what the other
    patterns leave: `--select 're-*' --select '!slow'` is no mistake when no `re-` claim is
    slow, while `--select '!slwo'` (a typo) matches nothing and is reported.
    """
    keep = _selector(select) if select else None
    claims: list[LoadedClaim] = []
    files, errors = _collect(paths)
    token = _sound_instances.set({})
    try:
        for path in files:
            try:
                claims.extend(load_file(path, check_registry=check_registry, keep=keep))
            except SpecErrors as exc:
                errors.extend(exc.errors)
    finally:
        _sound_instances.reset(token)
    seen: dict[str, LoadedClaim] = {}
    for c in claims:
        if c.id in seen:
            first = seen[c.id]
            line = c.raw.key_lines.get("id", c.line) if isinstance(c.raw, LineDict) else c.line
            errors.append(SpecError(c.file, line, "id", "an id unique across claim files",
                                    f"{c.id!r}, already used at {first.file}:{first.line}"))
        else:
            seen[c.id] = c
    if errors:
        raise SpecErrors(errors)
    if keep is None:
        return Selection(claims, [], len(claims))
    unmatched = [p for p in select
                 if not any(_selector([p.removeprefix("!")])(c.spec) for c in claims)]
    return Selection([c for c in claims if keep(c.spec)], unmatched, len(claims))


def _selector(patterns: Sequence[str]) -> Any:
    """Return a predicate on claim models: id or a tag matches a glob, and no `!glob`."""
    include = [p for p in patterns if not p.startswith("!")]
    exclude = [p[1:] for p in patterns if p.startswith("!")]

    def matches(model: Any, pats: Sequence[str]) -> bool:
        names = (model.id, *model.tags)
        return any(_matches(name, pat) for pat in pats for name in names)

    def keep(model: Any) -> bool:
        return (not include or matches(model, include)) and not (
            exclude and matches(model, exclude))

    return keep


def _matches(name: str, pattern: str) -> bool:
    """Return whether a glob matches `name`; a bare word (no * ? [) matches as a substring.

    Case-insensitive, as `pytest -k` is (`--select DQN` finds the claims tagged `dqn`).
    """
    name, pattern = name.casefold(), pattern.casefold()
    if any(ch in pattern for ch in "*?["):
        return fnmatch.fnmatchcase(name, pattern)
    return pattern in name


def select_claims(claims: Sequence[LoadedClaim], patterns: Sequence[str]) -> list[LoadedClaim]:
    """Return the claims whose id or a tag matches a pattern of `patterns`, less any `!pattern`.

    A glob (`re-t7-*`) matches whole names; a bare word matches every id and tag that
    contains it, as `pytest -k` does (`--select track` keeps the claims tagged `tracking`).
    `--select '!slow'` keeps every claim not matching; both kinds combine
    (`--select 're-*' --select '!slow'`).
    """
    keep = _selector(patterns)
    return [c for c in claims if keep(c.spec)]


# --------------------------------------------------------------------------- registry checks

@dataclass(frozen=True)
class _Refs:
    """What one block refers to: the registry checks read only this.

    Built from a validated block, or salvaged from the raw entry of a claim pydantic
    refused, so that a misspelt field never hides a wrong metric name.
    """

    kind: str
    path: tuple[Any, ...]  # where the block is in the claim: () or ("parts", i)
    metric: str | None  # None: none given, a defect itself unless metric_checked is False
    conditions: tuple[tuple[str, str], ...]  # (field, condition name)
    parameter: str | None = None
    settings: tuple[Any, ...] = ()
    metric_checked: bool = True  # False in salvage: a missing metric is not reported there
    listed: bool = False  # a comparison's baselines given as a list (`baseline[i]`)
    per: str | None = None  # a comparison's pairing: "map" or "instance" pair by instance


@dataclass(frozen=True)
class _ClaimRefs:
    """What a claim refers to: its valid conditions, default seeds, blocks and figures."""

    conditions: dict[str, Condition]  # the valid ones, checked against the registry
    names: tuple[str, ...] | None  # every condition name; None: 'conditions' is invalid
    seeds: int | None
    blocks: tuple[_Refs, ...]
    figures: tuple[tuple[int, str], ...]


def _block_refs(block: Any, path: tuple[Any, ...]) -> _Refs | None:
    """Return the references of a validated block (None for a consistency block)."""
    if block.kind in ("value", "sensitivity"):
        conds: tuple[tuple[str, str], ...] = (("condition", block.condition),)
    elif block.kind == "comparison":
        base = [block.baseline] if isinstance(block.baseline, str) else block.baseline
        conds = (("method", block.method), *(("baseline", b) for b in base))
        return _Refs(block.kind, path, block.metric, conds,
                     listed=not isinstance(block.baseline, str), per=block.per)
    elif block.kind == "significance":
        conds = (("a", block.a), ("b", block.b))
    else:
        return None
    if block.kind == "sensitivity":
        return _Refs(block.kind, path, block.metric, conds, block.parameter,
                     tuple(block.settings))
    return _Refs(block.kind, path, block.metric, conds)


_REF_FIELDS = {"value": ("condition",), "sensitivity": ("condition",),
               "comparison": ("method", "baseline"), "significance": ("a", "b")}


def _raw_block_refs(raw: Any, path: tuple[Any, ...], metric: Any) -> _Refs | None:
    """Salvage a block's references from raw data: only the fields of the right type."""
    kind = raw.get("kind") if isinstance(raw, dict) else None
    if not isinstance(kind, str) or kind not in _REF_FIELDS:
        return None
    conds: list[tuple[str, str]] = []
    for name in _REF_FIELDS[kind]:
        value = raw.get(name)
        values = value if isinstance(value, list) else [value]
        conds += [(name, v) for v in values if isinstance(v, str)]
    metric = raw.get("metric", metric)
    parameter, settings = raw.get("parameter"), raw.get("settings")
    return _Refs(
        kind, path, metric if isinstance(metric, str) else None, tuple(conds),
        parameter if isinstance(parameter, str) else None,
        tuple(settings) if isinstance(settings, list) else (),
        # An absent metric is not reported from salvage: it is most often a misspelt key
        # (`metrc`) that pydantic has reported with a "did you mean".
        metric_checked=False, listed=isinstance(raw.get("baseline"), list),
        per=raw.get("per", "map") if kind == "comparison" else None,
    )


def _model_refs(model: Any) -> _ClaimRefs:
    """Return the references of a validated claim."""
    paths = ([("parts", i) for i in range(len(model.parts))] if model.kind == "all" else [()])
    found = (_block_refs(block, path)
             for (_, block), path in zip(blocks(model), paths, strict=True))
    return _ClaimRefs(dict(model.conditions), tuple(model.conditions), model.seeds,
                      tuple(r for r in found if r is not None),
                      tuple((i, f.kind) for i, f in enumerate(model.figures)))


def _salvaged_condition(raw: Any) -> Condition | None:
    """Return a condition, its parameters as given when only they are refused, or None.

    A parameter's value is then checked by its solver's declaration, which says what it
    takes ("an integer in [10, 200000]"), not every type the model admits.
    """
    try:
        return Condition.model_validate(raw)
    except ValidationError:
        pass
    params = raw.get("params") if isinstance(raw, dict) else None
    if not isinstance(params, dict):
        return None
    try:
        cond = Condition.model_validate({**raw, "params": {}})
    except ValidationError:
        return None
    return cond.model_copy(update={"params": {k: v for k, v in params.items()
                                              if isinstance(k, str)}})


def _salvaged_refs(entry: dict) -> _ClaimRefs:
    """Return the references of a claim pydantic refused: what of it is valid on its own."""
    conditions: dict[str, Condition] = {}
    raw_conds = entry.get("conditions", {})
    names = tuple(map(str, raw_conds)) if isinstance(raw_conds, dict) else None
    for name, cond in (raw_conds.items() if isinstance(raw_conds, dict) else ()):
        salvaged = _salvaged_condition(cond)
        if salvaged is not None:  # else pydantic has reported it
            conditions[str(name)] = salvaged
    seeds = entry.get("seeds")
    # Only a count pydantic accepts: runs counted from a refused 10**400 seeds would add a
    # second error, about 'conditions', to the one on 'seeds'.
    seeds = (seeds if isinstance(seeds, int) and not isinstance(seeds, bool)
             and 1 <= seeds <= MAX_SEEDS else None)
    metric = entry.get("metric")
    if entry.get("kind") == "all" and isinstance(entry.get("parts"), list):
        found = [_raw_block_refs(part, ("parts", i), metric)
                 for i, part in enumerate(entry["parts"])]
    else:
        found = [_raw_block_refs(entry, (), None)]
    return _ClaimRefs(conditions, names, seeds, tuple(r for r in found if r is not None), ())


def _check_claim(model: Any, raw: Any, file: str, prefix: str) -> list[SpecError]:
    """Return the errors in a valid claim's references and its consistency blocks."""
    errors = _check_refs(_model_refs(model), raw, file, prefix)

    def err(path: Sequence[Any], expected: str, got: str) -> None:
        _, line = locate(raw, list(path), aliases=INSTANCES_ALIASES)
        errors.append(SpecError(file, line, prefix + format_path(path), expected, got))

    part_paths = ([["parts", i] for i in range(len(model.parts))] if model.kind == "all"
                  else [[]])
    for (_, block), bpath in zip(blocks(model), part_paths, strict=True):
        if block.kind == "consistency":
            _check_consistency(block, bpath, err)
        else:
            _check_reachable(model, block, bpath, err)
        if block.kind == "significance" and block.aggregate not in (None, "mean") and bpath:
            # The model refuses it on the block itself; a part inherits it from its claim
            # (found from outside: the part then tested means in the median's name).
            err([*bpath, "aggregate"], "mean for a significance test, which compares means "
                "(this part inherits the claim's aggregate)", show(block.aggregate))
    if model.contrast:
        _check_contrast(model, err)
    return errors


def _declared_space(model: Any, condition: str, metric: str | None) -> tuple[str, Any] | None:
    """Return (solver, the values its declared metric takes) of a condition, or None."""
    from audit import registry

    cond = model.conditions.get(condition)
    try:
        info = registry.get_solver(cond.solver) if cond is not None else None
    except Exception:  # an unknown solver is reported by the reference checks
        return None
    declared = info.metric(metric) if info is not None and metric is not None else None
    if declared is None:
        return None
    return f"{info.name} declares {metric!r} {declared.kind}", kind_space(declared.kind)


def _interval(space: tuple[float, float]) -> str:
    """Return `[0, 1]`, `[0, inf)`, `(-inf, 100]`."""
    lo, hi = space
    return (f"{'(' if math.isinf(lo) else '['}{lo:g}, {hi:g}{')' if math.isinf(hi) else ']'}")


def _check_reachable(model: Any, block: Any, path: list[Any], err: Any) -> None:
    """Check that a block's band or least difference meets the values its statistic can take.

    A band in percent on a success rate (`range: [50, 100]`) can never be reached: its
    interval lies in [0, 1] (found from outside). Only a band wholly outside is refused, one
    that extends past an end ([0.9, 1.1]) is not; the space is the metrics' declared kinds'.
    """
    how = block.aggregate or "mean"
    if block.kind == "value":
        found = _declared_space(model, block.condition, block.metric)
        if found is None:
            return
        why, space = found[0], aggregate_space(found[1], how)
    elif block.kind == "comparison":
        names = conditions_read(block)
        found_all = [_declared_space(model, n, block.metric) for n in names]
        if any(f is None for f in found_all):
            return
        space = difference_space([f[1] for f in found_all], how, block.difference)
        why = (f"the {block.difference.replace('_', ' ')} difference of {how}s, as "
               + "; ".join(dict.fromkeys(f[0] for f in found_all)))
    elif block.kind == "significance":
        found_all = [_declared_space(model, n, block.metric) for n in (block.a, block.b)]
        if any(f is None for f in found_all):
            return
        lo = max(f[1][0] for f in found_all)
        hi = min(f[1][1] for f in found_all)
        width = hi - lo
        for field in ("margin", "min_difference"):
            value = getattr(block, field, None)
            # A margin of 1.5 on two rates made "no difference" an equivalence any data
            # pass, and a least difference of 2 one no test could find (found from outside).
            if value is not None and value >= width:
                err([*path, field], f"below {width:g}, the widest difference of two means in "
                    f"{_interval((lo, hi))} ({'; '.join(dict.fromkeys(f[0] for f in found_all))})",
                    show(value))
        return
    elif block.kind == "sensitivity":
        found = _declared_space(model, block.condition, block.metric)
        if found is None:
            return
        lo, hi = aggregate_space(found[1], how)
        width = hi - lo
        if block.min_difference > width:
            err([*path, "min_difference"], f"at most {width:g}, the largest difference of "
                f"two {how}s in {_interval((lo, hi))} ({found[0]})",
                show(block.min_difference))
        return
    else:
        return
    lo, hi = block.expect.band()
    if hi < space[0] or lo > space[1]:
        field = "range" if block.expect.range is not None else "value"
        err([*path, "expect", field], f"a band that meets {_interval(space)}, the values the "
            f"{how if block.kind == 'value' else 'difference'} can take ({why})",
            f"the band {_interval((lo, hi))}")


def _check_contrast(model: Any, err: Any) -> None:
    """Check that each capability a claim's `contrast` names is one of its solvers declares."""
    from audit import registry

    declared: set[str] = set()
    for cond in model.conditions.values():
        try:
            info = registry.get_solver(cond.solver)
            declared |= set(info.capabilities({**info.defaults, **cond.params}) or {})
        except Exception:  # an unknown solver is reported by the reference checks
            continue
    for i, name in enumerate(model.contrast):
        if name not in declared:
            err(["contrast", i], f"a capability the claim's solvers declare: "
                f"{sorted(declared)}{did_you_mean(name, sorted(declared))}", show(name))


def _check_salvaged(entry: dict, exc_errors: list[SpecError], file: str,
                    prefix: str) -> list[SpecError]:
    """Return the errors of a claim pydantic refused: its own and the registry's, once each.

    Where a solver's declaration refuses a field pydantic refused too, its line replaces
    pydantic's (for a parameter's value, those inside it too: the declaration says what the
    value takes, pydantic every type its model admits); any other field pydantic refused
    (or one inside it) is not reported twice.
    """
    refs = _salvaged_refs(entry)
    values = {prefix + format_path(["conditions", name, "params", key])
              for name, cond in refs.conditions.items() for key in cond.params}
    values |= {prefix + format_path([*b.path, "settings", i])
               for b in refs.blocks for i in range(len(b.settings))}
    declared = _check_refs(refs, entry, file, prefix)
    kept = [e for e in exc_errors if not any(
        e.field == d.field or (d.field in values and _within(e.field, d.field))
        for d in declared)]
    return kept + [d for d in declared if not any(_within(d.field, e.field) for e in kept)]


def _check_refs(refs: _ClaimRefs, raw: Any, file: str, prefix: str) -> list[SpecError]:
    """Return the errors in a claim's references to solvers, metrics, parameters, instances."""
    from audit import plugins

    errors: list[SpecError] = []

    def err(path: Sequence[Any], expected: str, got: str) -> None:
        walked, line = locate(raw, list(path), aliases=INSTANCES_ALIASES)
        # The walked path names fields as the file wrote them (`maps` for `instances`).
        shown = walked if len(walked) == len(path) else path
        errors.append(SpecError(file, line, prefix + format_path(shown), expected, got))

    infos: dict[str, Any] = {}
    # Per valid condition: the instance labels its samples are paired by, runs per instance.
    runs: dict[str, tuple[list[str], int]] = {}
    total_runs = 0
    for name, cond in refs.conditions.items():
        base = ["conditions", name]
        try:
            info = plugins.get_solver(cond.solver)
        except AuditError as exc:
            err([*base, "solver"], *_expected_from(exc, "a registered solver"))
            continue
        infos[name] = info
        before = len(errors)
        for key, value in cond.params.items():
            _check_param(info, key, value, [*base, "params", key], err)
        if len(errors) == before:  # the rules judge values their declarations accept
            for key, expected, got in _rules_broken(info, cond.params, [*base, "solver"], err):
                err([*base, "params", key], expected, got)
        try:
            domain = plugins.get_domain(info.domain)
        except AuditError as exc:
            err([*base, "solver"], "a solver whose domain is registered", one_line(exc))
            continue
        listed: dict[str, int] = {}
        repeated = False
        sound = True
        for i, spec in enumerate(cond.instances):
            d = _check_instance(domain, spec, [*base, "instances", i], err)
            sound = sound and d is not None
            if d is not None and d in listed and not repeated:
                # The same instance twice would count its runs twice: as two strata of the
                # permutation test, twice the runs of an interval (found from outside: a
                # 3-against-3 test at p = 0.05 read p = 0.0025, reproduced). Said once per
                # condition, at the first repeat.
                repeated = True
                err([*base, "instances", i], f"each instance listed once (it is "
                    f"the same instance as entry {listed[d]})", show(spec))
            elif d is not None:
                listed.setdefault(d, i)
        seeds = 1 if info.deterministic else (cond.seeds or refs.seeds
                                              or plugins.default_seeds(info.domain))
        total_runs += len(cond.instances) * seeds
        labels = _labels(domain, cond.instances) if sound else None
        if labels is not None:
            runs[name] = (labels, seeds)
    if total_runs > MAX_RUNS_PER_CLAIM:
        err(["conditions"], f"at most {MAX_RUNS_PER_CLAIM} runs per claim",
            f"{show(total_runs)} runs")
    for block in refs.blocks:
        _check_block(block, list(block.path), refs.names, infos, err)
        _check_pairing(block, list(block.path), runs, infos, err)
        _check_same_runs(block, list(block.path), refs.conditions, runs, infos, err)
        cond = refs.conditions.get(block.conditions[0][1]) if block.conditions else None
        info = infos.get(block.conditions[0][1]) if block.conditions else None
        if block.kind == "sensitivity" and cond is not None and info is not None:
            _check_settings_rules(block, cond, info, err)
        if block.kind == "sensitivity" and cond is not None and block.parameter in cond.params:
            # The settings replace the condition's own value: a pinned value the claim
            # states and never runs (found from outside).
            err([*block.path, "parameter"], f"a parameter condition "
                f"{block.conditions[0][1]!r} does not set (its params give "
                f"{block.parameter}: {show(cond.params[block.parameter])}, which the settings "
                "would replace)", show(block.parameter))
    for i, kind in refs.figures:
        from audit.charts import CHARTS  # the core's generic kinds

        known = {**CHARTS, **plugins.figures()}
        if known and kind not in known:
            err(["figures", i, "kind"], f"a registered figure{did_you_mean(kind, known)}",
                show(kind))
    return errors


# The instance specs found sound while loading the claims (domain, canonical JSON) and
# their digests: a map that 40 claims name is built once to validate it, not 40 times. One
# per load, so an instance a domain reads from a file is read again by the next load.
_sound_instances: contextvars.ContextVar[dict[tuple[str, str], str] | None] = (
    contextvars.ContextVar("audit_sound_instances", default=None))


def _problem_pairs(problems: Any) -> bool:
    """Return whether a domain's `check_instance` answer is a list of (expected, got) texts."""
    return isinstance(problems, list | tuple) and all(
        isinstance(p, list | tuple) and len(p) == 2 and all(isinstance(t, str) for t in p)
        for p in problems)


def _check_instance(domain: Any, spec: Any, path: list[Any], err: Any) -> str | None:
    """Check one instance spec: the domain's cheap bounds first, then loading it.

    Return the instance's digest where it loads (None where it does not, or where the
    domain's digest fails: the plan reports that).
    """
    sound = _sound_instances.get()
    try:
        seen = (domain.name, canonical_json(spec))
    except (TypeError, ValueError):  # not JSON data: checked every time
        seen = None
    if sound is not None and seen in sound:
        return sound[seen]
    try:
        problems = domain.check_instance(spec)
    except Exception as exc:  # a plugin's check is plugin code: report, never crash
        err(path, f"an instance spec {domain.name} can check",
            f"{described(exc)} (raised by the domain's check_instance, which must return its "
            "problems: a defect of the plugin)")
        return
    if not _problem_pairs(problems):  # it was exit 3, "not enough values to unpack"
        err(path, f"an instance spec {domain.name} can check",
            f"{show(problems)} from the domain's check_instance, which must return a list of "
            "(expected, got) text pairs: a defect of the plugin")
        return
    for expected, got in problems:
        err(path, expected, got)
    if problems:
        return None  # never build an out-of-bounds instance, not even to validate it
    try:
        instance = domain.load_map(spec)
    except ValueError as exc:  # the documented answer to a bad spec
        err(path, *_expected_from(exc, f"a {domain.name} instance", within=True))
        return None
    except (TypeError, KeyError) as exc:  # a spec of the wrong shape, or the plugin's bug
        err(path, f"a {domain.name} instance", f"{described(exc)} (raised by the domain's "
            "load_map, which should raise ValueError naming what is wrong)")
        return None
    try:
        digest_ = domain.map_digest(instance)
    except Exception:  # a plugin's defect, which the plan reports as one
        return None
    if not isinstance(digest_, str) or not digest_:
        return None  # not a hash of the instance: the plan refuses the domain for it
    if sound is not None and seen is not None:
        sound[seen] = digest_
    return digest_


def _rules_broken(info: Any, params: dict[str, Any], where: list[Any],
                  err: Any = None) -> list[tuple[str, str, str]]:
    """Return the rules across parameters (`SolverInfo.check_params`) `params` break.

    A check that raises is reported at `where` through `err` (None: not again, it was).
    """
    try:
        return info.rules_broken(params)
    except Exception as exc:  # a plugin's check is plugin code: report, never crash
        if err is None:
            return []
        err(where, f"parameters {info.name}'s check_params can check", f"{described(exc)} "
            "(raised by the solver's check_params, which must return its problems: a defect "
            "of the plugin)")
        return []


def _check_settings_rules(block: _Refs, cond: Condition, info: Any, err: Any) -> None:
    """Check each setting of a sensitivity block against the solver's rules across parameters.

    A setting its declaration accepts may still break a rule with the condition's other
    parameters (epsilon_start: 0.0 under the default epsilon_min 0.01): both runs must run.
    """
    for i, setting in enumerate(block.settings):
        param = info.param(block.parameter or "")
        if param is None or param.check(setting) is not None:
            continue  # reported as the setting's own defect
        params = {**cond.params, block.parameter: setting}
        # (A check that raises is reported once, at the condition's solver.)
        for key, expected, got in _rules_broken(info, params, [*block.path, "settings", i]):
            err([*block.path, "settings", i], f"a setting under which {key} is {expected} "
                f"(it is {got})", show(setting))
            break


def _labels(domain: Any, instances: Sequence[Any]) -> list[str] | None:
    """Return the labels a condition's samples are paired by (None: the domain fails)."""
    try:
        return [str(domain.map_label(spec)) for spec in instances]
    except Exception:  # a plugin's defect: the plan reports it when it loads the instance
        return None


def _pairing_text(name: str, labels: list[str]) -> str:
    """Return `'b' on ['map 3', 'map 4']`, a condition and the instances it runs."""
    return f"{name!r} on {show(labels)}"


def _check_same_runs(block: _Refs, path: list[Any], conditions: Any,
                     runs: dict[str, tuple[list[str], int]], infos: dict[str, Any],
                     err: Any) -> None:
    """Refuse two sides of a comparison or test that are the same runs under two names.

    A baseline that is its method by name is refused by the model; by content (the same
    solver, parameters with its defaults, instances and seeds) it compared the runs with
    themselves: exactly 0, or a test of a sample against itself, p = 0.9988 (found from
    outside).
    """
    if block.kind not in ("comparison", "significance") or len(block.conditions) < 2:
        return

    def identity(name: str) -> tuple[Any, ...] | None:
        info, cond = infos.get(name), conditions.get(name)
        if info is None or cond is None or name not in runs:
            return None
        merged = {**dict(info.defaults), **cond.params}
        labels, seeds = runs[name]
        return (info.name, canonical_json(merged),
                tuple(sorted(labels)), 1 if info.deterministic else seeds)

    (_, first), *others = block.conditions
    first_id = identity(first)
    if first_id is None:
        return
    listed = block.kind == "comparison" and block.listed
    for i, (field, name) in enumerate(others):
        if name != first and identity(name) == first_id:
            where = [*path, field, i] if listed else [*path, field]
            err(where, f"a condition with runs of its own ({name!r} runs what {first!r} "
                "runs: the same solver, parameters, instances and seeds)", show(name))


def _check_pairing(block: _Refs, path: list[Any], runs: dict[str, tuple[list[str], int]],
                   infos: dict[str, Any], err: Any) -> None:
    """Check that the conditions a block pairs by instance share one, with runs enough.

    The evaluation pairs a comparison per instance, and a significance test's strata, by
    the instances both conditions ran: none in common failed after every run ("'baseline'
    must share maps with the method"), and a test with fewer than two runs a side on them
    ("'a' and 'b' must each have two or more runs"), with no file or line (found from
    outside). Exactly what the evaluation refuses is refused here: it pairs by label.
    """
    refs = block.conditions
    if block.kind == "comparison" and block.per in ("map", "instance"):
        first, role = (refs[0][1] if refs and refs[0][0] == "method" else None), "the method"
        others = [([i] if block.listed else [], name) for i, (f, name) in
                  enumerate(r for r in refs if r[0] == "baseline")]
        field = "baseline"
    elif block.kind == "significance" and len(refs) == 2:
        first, role, others, field = refs[0][1], "'a'", [([], refs[1][1])], "b"
    else:
        return
    if first not in runs:
        return
    first_labels, first_seeds = runs[first]
    for index, name in others:
        if name == first or name not in runs:
            continue  # itself, or not a valid condition: reported by _check_block
        labels, seeds = runs[name]
        shared = [m for m in first_labels if m in set(labels)]
        if not shared:
            err([*path, field, *index], f"a condition that shares an instance with {role} "
                f"({_pairing_text(first, first_labels)}): they are paired by instance",
                _pairing_text(name, labels))
            continue
        if block.kind != "significance":
            continue
        for role_field, cond, per in (("a", first, first_seeds), ("b", name, seeds)):
            n = len(shared) * per
            if n < 2:
                # Seeds cannot add runs to a deterministic solver (found from outside).
                why = (f"{infos[cond].name} is deterministic, one run per instance: give "
                       "more instances" if infos[cond].deterministic
                       else f"{per} seed per instance: give more seeds or instances")
                err([*path, role_field], "two or more runs on the instances 'a' and 'b' both "
                    f"run, to permute ({why})", f"{n} run of {cond!r} on {show(shared)}")


def _expected_from(exc: BaseException, what: str, *, within: bool = False) -> tuple[str, str]:
    """Return (expected, got) of a located line from an error `'x' must be X (got Y)`.

    `within`: the error's field is a part of the value (a map spec's 'map'), named in the
    expected phrase; else it is the value itself. Any other message is quoted as it is.
    """
    text = one_line(exc)
    parts = must_be(text)
    if parts is None:
        return what, text
    field, expected, got = parts
    return (f"{what} with {field!r} {expected}" if within else expected), got


def _check_param(info: Any, key: str, value: Any, path: list[Any], err: Any) -> None:
    """Check one solver parameter against the solver's declaration: name, type and range."""
    param = info.param(key)
    if param is None:
        names = [p.name for p in info.params]
        err(path, f"a parameter of {info.name}: {sorted(names)}{did_you_mean(key, names)}",
            show(key))
        return
    problem = param.check(value)
    if problem is not None:
        err(path, problem, show(value))


def _check_consistency(block: Any, path: list[Any], err: Any) -> None:
    """Check a consistency block's aggregate and item labels."""
    if block.aggregate == "std":
        # The model refuses `aggregate: std` on the block itself; a part inherits it from its
        # claim after validation, and sd is not monotone in the items.
        err([*path, "aggregate"], "mean, median, min, max or sum for a consistency check "
            "(this part inherits the claim's aggregate)", show(block.aggregate))
    labels = [it.label for it in block.item_list()]
    if block.check == "item" and block.item not in labels:
        err([*path, "item"], f"one of the item labels{did_you_mean(block.item or '', labels)}",
            show(block.item))
    if len(set(labels)) != len(labels):
        err([*path, "items"], "unique item labels", "a repeated label")


def _check_against_all(block: _Refs, path: list[Any], infos: list[Any], err: Any) -> None:
    """Check a block's metric and parameter against every solver of the claim's conditions."""
    if not infos:
        return
    metrics = sorted({m for info in infos for m in info.metrics})
    if block.metric is not None and block.metric not in metrics:
        err([*path, "metric"], f"a metric of the claim's solvers: {metrics}"
            f"{did_you_mean(block.metric, metrics)}", show(block.metric))
    if block.kind == "sensitivity" and block.parameter is not None:
        names = sorted({p.name for info in infos for p in info.params})
        if block.parameter not in names:
            err([*path, "parameter"], f"a parameter of the claim's solvers"
                f"{did_you_mean(block.parameter, names)}", show(block.parameter))


def _check_block(block: _Refs, path: list[Any], conds: tuple[str, ...] | None,
                 infos: dict[str, Any], err: Any) -> None:
    """Check a block's condition references, metric and parameter against the registry.

    `conds` names the claim's conditions (None: unknown, references are not judged);
    `infos` holds the solvers of the valid ones.
    """
    refs = block.conditions
    wrong_metric = False
    if block.metric is None and block.metric_checked:
        err([*path, "metric"], "a metric name (on the block or the claim)", "nothing")
    unknown = [name for _, name in refs if conds is not None and name not in conds]
    if unknown and refs and len(unknown) == len(refs):
        # No condition to read the solver from: a misspelt parameter (or metric) must still
        # not hide behind the misspelt condition (docs/claims.md, Limits). Judge them against
        # every solver of the claim.
        _check_against_all(block, path, list(infos.values()), err)
    for field, name in refs:
        if conds is not None and name not in conds:
            err([*path, field], f"a condition of this claim: {sorted(conds)}"
                f"{did_you_mean(name, conds)}", show(name))
            continue
        info = infos.get(name)
        if info is None:
            continue
        if block.metric is not None and block.metric not in info.metrics and not wrong_metric:
            wrong_metric = True  # one line per field, however many conditions share it
            err([*path, "metric"], f"a metric of {info.name}: {list(info.metrics)}"
                f"{did_you_mean(block.metric, info.metrics)}", show(block.metric))
        if block.kind == "sensitivity" and block.parameter is not None:
            # (None only in salvage: pydantic has reported the missing or mistyped field.)
            if info.param(block.parameter) is None:
                names = [p.name for p in info.params]
                err([*path, "parameter"],
                    f"a parameter of {info.name}{did_you_mean(block.parameter, names)}",
                    show(block.parameter))
            else:
                for i, setting in enumerate(block.settings):
                    _check_param(info, block.parameter, setting, [*path, "settings", i], err)
    if block.kind == "significance" and len(refs) == 2 and refs[0][1] == refs[1][1]:
        err([*path, "b"], "a condition other than 'a'", show(refs[1][1]))
    if block.kind == "comparison" and refs and refs[0][0] == "method":
        # A baseline that is the method compares its runs with themselves: a difference of
        # exactly 0 (relative: 0 %), whatever the runs (found from outside).
        for i, (_, name) in enumerate(refs[1:]):
            if name == refs[0][1]:
                err([*path, "baseline", *([i] if block.listed else [])],
                    "a condition other than 'method'", show(name))
