"""Claim files: the pydantic model, safe YAML loading with line numbers, and the JSON Schema.

A claim file holds one claim (a mapping) or a list of claims. Loading reports every defect
of every file at once, each as one line `FILE:LINE: FIELD: expected ..., got ...`.
Validation covers the YAML itself (safe loader, no tags, bounded aliases, size and depth),
the model (unknown keys with a "did you mean"), and the references a claim makes to the
registry (solver, metric and parameter names, map specs).
"""

from __future__ import annotations

import difflib
import fnmatch
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import (
    AliasChoices,
    BaseModel,
    ConfigDict,
    Field,
    StringConstraints,
    TypeAdapter,
    ValidationError,
    model_validator,
)
from pydantic_core import PydanticCustomError

from audit.errors import SpecError, SpecErrors

__all__ = [
    "INSTANCES_ALIASES",
    "KINDS",
    "MAX_FILE_BYTES",
    "AllClaim",
    "Block",
    "Claim",
    "ComparisonBlock",
    "ComparisonClaim",
    "Condition",
    "ConsistencyBlock",
    "ConsistencyClaim",
    "Expect",
    "Expected",
    "Figure",
    "Item",
    "LoadedClaim",
    "SensitivityBlock",
    "SensitivityClaim",
    "SignificanceBlock",
    "SignificanceClaim",
    "Source",
    "Tolerance",
    "ValueBlock",
    "ValueClaim",
    "blocks",
    "claim_json_schema",
    "collect_paths",
    "load_claims",
    "load_file",
    "parse_yaml",
    "select_claims",
]

KINDS = ("value", "comparison", "significance", "consistency", "sensitivity", "all")
#: A condition's instance list: `instances:`, or `maps:` (the grid world's word for it).
INSTANCES_ALIASES = ("instances", "maps")

# Limits that keep a claim file from exhausting memory or time before anything runs.
MAX_FILE_BYTES = 1_000_000
MAX_DEPTH = 40
MAX_ALIASES = 200
MAX_EXPANDED_NODES = 200_000  # counted with aliases expanded: stops "billion laughs"
MAX_RUNS_PER_CLAIM = 200_000
MAX_SEEDS = 1000
MAX_PERMUTATIONS = 1_000_000
# A solver's parameter bounds and a domain's instance bounds are theirs, declared with the
# solver (audit.params.Param) and the domain (DomainInfo.check_instance), never here.


# --------------------------------------------------------------------------- the model

class _Model(BaseModel):
    # strict: YAML already gives typed scalars, so "15" for an int is a mistake to report.
    model_config = ConfigDict(extra="forbid", strict=True)


Slug = Annotated[str, StringConstraints(pattern=r"^[a-z0-9][a-z0-9._-]*$", max_length=100)]
Name = Annotated[
    str, StringConstraints(pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.:+@-]*$", max_length=200)
]
Text = Annotated[str, StringConstraints(min_length=1, max_length=20_000)]
Short = Annotated[str, StringConstraints(min_length=1, max_length=500)]
Aggregate = Literal["mean", "median", "min", "max", "sum", "std"]
Scalar = Union[bool, int, float, str]  # noqa: UP007 - pydantic needs the runtime union
ParamValue = Union[Scalar, None, Annotated[list[Scalar], Field(max_length=1000)]]  # noqa: UP007
MapSpec = Union[int, str, dict[str, Any]]  # noqa: UP007
Seeds = Annotated[int, Field(ge=1, le=MAX_SEEDS)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


def _spec_error(expected: str, got: Any) -> PydanticCustomError:
    """Return a validation error that keeps the expected/got pair for the one-line message."""
    return PydanticCustomError(
        "audit_spec", "expected {expected}, got {got}", {"expected": expected, "got": _show(got)}
    )


class Source(_Model):
    """Where the claim is published."""

    paper: Short = Field(description="Paper the claim comes from, e.g. 're-2025' or a DOI.")
    location: Short = Field(description="Where in the paper, e.g. 'Table 2' or 'Abstract'.")


class Tolerance(_Model):
    """An absolute or a relative tolerance around a published value."""

    absolute: NonNeg | None = Field(None, description="Band is value +/- absolute.")
    relative: NonNeg | None = Field(None, description="Band is value +/- relative*|value|.")

    @model_validator(mode="after")
    def _one(self) -> Tolerance:
        if (self.absolute is None) == (self.relative is None):
            raise _spec_error("exactly one of 'absolute' or 'relative'", self.model_dump())
        return self


class Expect(_Model):
    """A numeric expectation: a published value with a tolerance, or a published range."""

    value: Finite | None = Field(None, description="Published value.")
    range: Annotated[list[Finite], Field(min_length=2, max_length=2)] | None = Field(
        None, description="Published range [lo, hi]."
    )
    tolerance: Tolerance | None = Field(None, description="Required with 'value'; widens 'range'.")
    reason: Text = Field(description="Why this tolerance: what the published figure allows.")

    @model_validator(mode="after")
    def _shape(self) -> Expect:
        if (self.value is None) == (self.range is None):
            shown = self.model_dump(exclude={"reason"})
            raise _spec_error("exactly one of 'value' or 'range'", shown)
        if self.value is not None and self.tolerance is None:
            raise _spec_error("a 'tolerance' with 'value'", "no tolerance")
        if self.range is not None and self.range[0] > self.range[1]:
            raise _spec_error("a range [lo, hi] with lo <= hi", self.range)
        if self.value == 0 and self.tolerance is not None and self.tolerance.relative:
            # relative * |0| is a zero-width band: no stochastic CI could ever land in it.
            raise _spec_error("an 'absolute' tolerance around a published 0",
                              f"relative: {self.tolerance.relative!r}")
        return self


class Expected(_Model):
    """The outcome a claim is known to have (counted as expected, like pytest's xfail)."""

    verdict: Literal["reproduced", "not reproduced", "inconclusive"]
    reason: Text


class Figure(_Model):
    """A figure the report draws for this claim."""

    kind: Slug
    options: dict[str, Any] = Field(default_factory=dict)


class Condition(_Model):
    """A named set of runs: one solver on some instances with fixed parameters."""

    solver: Name = Field(description="Registered solver name or 'package.module:function'.")
    instances: Annotated[list[MapSpec], Field(min_length=1, max_length=100)] = Field(
        validation_alias=AliasChoices(*INSTANCES_ALIASES),
        description="Instance specs the solver's domain interprets (the grid world's maps, "
        "another paper's tasks or datasets); `maps:` is accepted as the same field.",
    )
    params: Annotated[dict[Name, ParamValue], Field(max_length=100)] = Field(
        default_factory=dict, description="Solver parameters; the rest take their defaults."
    )
    seeds: Seeds | None = Field(None, description="Seeds per instance (stochastic solvers only).")
    label: Short | None = Field(None, description="Human label, e.g. 'A* (8 actions)'.")


class Item(_Model):
    """One published per-item number (consistency claims)."""

    label: Short
    value: Finite


class _BlockBase(_Model):
    metric: Name | None = Field(None, description="Metric the block aggregates.")
    aggregate: Aggregate | None = Field(None, description="How values are aggregated.")
    label: Short | None = Field(None, description="Label of a part of an 'all' claim.")


class ValueBlock(_BlockBase):
    """A condition's aggregated metric against a published value or range."""

    kind: Literal["value"]
    condition: Name
    missing: Literal["error", "drop"] = Field(
        "error",
        description="Runs whose metric is undefined (e.g. a learner with no route): 'error' "
        "when a map has none, or 'drop' such maps and pool the rest (counted in evidence).",
    )
    expect: Expect


class ComparisonBlock(_BlockBase):
    """The difference between a method and one or more baselines."""

    kind: Literal["comparison"]
    method: Name
    baseline: Name | Annotated[list[Name], Field(min_length=1, max_length=10)]
    difference: Literal["relative_reduction", "relative_increase", "absolute", "ratio"] = (
        "relative_reduction"
    )
    # "map" (the grid world's word) and "instance" both mean per instance, then aggregated.
    per: Literal["map", "instance", "pooled"] = "map"
    require: Literal["aggregate", "every"] = "aggregate"
    expect: Expect


class SignificanceBlock(_BlockBase):
    """A permutation test between two conditions' per-run samples."""

    kind: Literal["significance"]
    a: Name
    b: Name
    test: Literal["permutation"] = "permutation"
    alternative: Literal["two-sided", "greater", "less"] = "two-sided"
    permutations: Annotated[int, Field(ge=100, le=MAX_PERMUTATIONS)] = 20_000
    alpha: Annotated[float, Field(gt=0, lt=1)] = 0.05
    expect: Literal["significant", "not significant"]
    direction: Literal["greater", "less"] | None = None
    margin: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        None, description="Equivalence margin (metric units) that 'not significant' must be "
        "shown within by TOST; without it 'not significant' is inconclusive.")


class ConsistencyBlock(_BlockBase):
    """A published aggregate recomputed from published per-item numbers, allowing rounding."""

    kind: Literal["consistency"]
    items: (
        Annotated[list[Item], Field(min_length=1, max_length=1000)]
        | Annotated[dict[Short, Finite], Field(min_length=1, max_length=1000)]
    )
    published: Finite
    decimals: Annotated[int, Field(ge=0, le=12)]
    published_decimals: Annotated[int, Field(ge=0, le=12)] | None = None
    check: Literal["aggregate", "item"] = "aggregate"
    item: Short | None = None
    tolerance: Tolerance | None = None
    reason: Text | None = None

    @model_validator(mode="before")
    @classmethod
    def _labels_as_text(cls, data: Any) -> Any:
        # A mapping `{1: 36.9}` has int keys in YAML; labels are text.
        if isinstance(data, dict) and isinstance(data.get("items"), dict):
            items = data["items"]
            if any(not isinstance(k, str) for k in items):
                data = dict(data)
                data["items"] = {str(k): v for k, v in items.items()}
        return data

    @model_validator(mode="after")
    def _item_given(self) -> ConsistencyBlock:
        if self.check == "item" and self.item is None:
            raise _spec_error("an 'item' label with check: item", None)
        if self.tolerance is not None and self.reason is None:
            raise _spec_error("a 'reason' with 'tolerance'", None)
        if self.aggregate == "std":
            # Interval arithmetic needs an aggregate monotone in every item; sd is not.
            raise _spec_error("mean, median, min, max or sum for a consistency check", "std")
        return self

    def item_list(self) -> list[Item]:
        """Return the items as a list of `Item`."""
        if isinstance(self.items, dict):
            return [Item(label=k, value=v) for k, v in self.items.items()]
        return list(self.items)


class SensitivityBlock(_BlockBase):
    """The same runs under two settings of one parameter differ by at least an amount."""

    kind: Literal["sensitivity"]
    condition: Name
    parameter: Name
    settings: Annotated[list[ParamValue], Field(min_length=2, max_length=2)]
    min_difference: NonNeg
    direction: Literal["greater", "less"] | None = None


Block = Annotated[
    Union[ValueBlock, ComparisonBlock, SignificanceBlock, ConsistencyBlock, SensitivityBlock],  # noqa: UP007
    Field(discriminator="kind"),
]


class _ClaimBase(_Model):
    id: Slug = Field(description="Unique identifier, a lower-case slug.")
    title: Short
    source: Source
    statement: Text = Field(description="The published words, verbatim.")
    conditions: Annotated[dict[Name, Condition], Field(max_length=50)] = Field(
        default_factory=dict
    )
    seeds: Seeds | None = Field(None, description="Default seeds per map for this claim.")
    expected: Expected | None = None
    tags: Annotated[list[Slug], Field(max_length=50)] = Field(default_factory=list)
    figures: Annotated[list[Figure], Field(max_length=20)] = Field(default_factory=list)
    unit: Short | None = None
    notes: Text | None = None
    contrast: Annotated[list[Name], Field(max_length=20)] = Field(
        default_factory=list,
        description="Capabilities the claim compares on purpose (e.g. [model] for a "
        "model-free method against a model-based baseline, [actions] for 4 against 8 actions): "
        "a method and baseline differing in them is the claim's subject, not a baseline "
        "mismatch.")


class ValueClaim(_ClaimBase, ValueBlock):
    """A value claim."""


class ComparisonClaim(_ClaimBase, ComparisonBlock):
    """A comparison claim."""


class SignificanceClaim(_ClaimBase, SignificanceBlock):
    """A significance claim."""


class ConsistencyClaim(_ClaimBase, ConsistencyBlock):
    """A consistency claim."""


class SensitivityClaim(_ClaimBase, SensitivityBlock):
    """A sensitivity claim."""


class AllClaim(_ClaimBase):
    """A conjunction: reproduced when every part is."""

    kind: Literal["all"]
    parts: Annotated[list[Block], Field(min_length=1, max_length=50)]
    metric: Name | None = None
    aggregate: Aggregate | None = None


Claim = Annotated[
    Union[  # noqa: UP007
        ValueClaim, ComparisonClaim, SignificanceClaim, ConsistencyClaim, SensitivityClaim, AllClaim
    ],
    Field(discriminator="kind"),
]
_CLAIM = TypeAdapter(Claim)
_CLAIM_FILE = TypeAdapter(Union[Claim, Annotated[list[Claim], Field(min_length=1)]])  # noqa: UP007

_MODELS: tuple[type[BaseModel], ...] = (
    Source, Tolerance, Expect, Expected, Figure, Condition, Item, ValueClaim, ComparisonClaim,
    SignificanceClaim, ConsistencyClaim, SensitivityClaim, AllClaim,
)
_FIELD_NAMES = sorted({name for m in _MODELS for name in m.model_fields})


def blocks(claim: Any) -> list[tuple[str, Any]]:
    """Return the (label, block) pairs a claim evaluates: its parts, or itself."""
    if claim.kind == "all":
        return [(p.label or f"part {i + 1}", p) for i, p in enumerate(claim.parts)]
    return [(claim.label or claim.id, claim)]


def claim_json_schema() -> dict[str, Any]:
    """Return the JSON Schema of a claim file (one claim or a list of claims)."""
    schema = _CLAIM_FILE.json_schema()
    _alias_instances(schema.get("$defs", {}).get("Condition"))
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "audit claim file"
    schema["description"] = "One claim, or a list of claims, of the audit toolkit."
    return schema


def _alias_instances(cond: dict[str, Any] | None) -> None:
    """Let the schema accept `maps:` as the same field as `instances:` (exactly one of them)."""
    if not cond or "instances" not in cond.get("properties", {}):
        return
    prop = cond["properties"]["instances"]
    for alias in INSTANCES_ALIASES[1:]:
        cond["properties"][alias] = {**prop, "title": alias.title()}
    cond["required"] = [r for r in cond.get("required", []) if r != "instances"]
    cond["oneOf"] = [{"required": [a]} for a in INSTANCES_ALIASES]


# --------------------------------------------------------------------------- YAML

class _LineDict(dict):
    """A mapping that remembers its line and the line of each key."""

    line: int = 0
    key_lines: dict

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.key_lines = {}


class _LineList(list):
    """A sequence that remembers its line and the line of each item."""

    line: int = 0
    item_lines: list


class _Fail(Exception):
    """Carry a YAML-level defect out of the loader."""

    def __init__(self, line: int | None, field: str, expected: str, got: str) -> None:
        super().__init__(field)
        self.args4 = (line, field, expected, got)


_ALLOWED_TAGS = {
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "seq", "map")
}


_SURROGATE = re.compile("[\ud800-\udfff]")


class _Bounds:
    """The loader's limits: bounded aliases and depth, no tags, no lone surrogates.

    Mixed into both loaders below, in front of PyYAML's (pure-Python) composer, so both
    apply exactly the same checks to the same event stream.
    """

    _aliases: int
    _depth: int

    def construct_scalar(self, node: Any) -> Any:
        value = super().construct_scalar(node)
        bad = _SURROGATE.search(value) if isinstance(value, str) else None
        if bad:
            # A "\ud800" escape yields half of a UTF-16 pair: no text, and unprintable.
            raise _Fail(node.start_mark.line + 1, "yaml", "text without lone surrogates",
                        f"the lone surrogate {bad[0]!r}")
        return value

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _Fail(mark.line + 1, "yaml", f"at most {MAX_ALIASES} aliases",
                            f"{self._aliases}")
            return super().compose_node(parent, index)
        event = self.peek_event()
        tag = getattr(event, "tag", None)
        if tag not in (None, "!") and tag not in _ALLOWED_TAGS:
            raise _Fail(event.start_mark.line + 1, "yaml", "plain YAML without tags",
                        f"the tag {tag!r}")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Fail(event.start_mark.line + 1, "yaml",
                            f"nesting at most {MAX_DEPTH} levels deep", "deeper nesting")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


class _Loader(_Bounds, yaml.SafeLoader):
    """A SafeLoader that bounds aliases and depth, refuses tags and duplicate keys, keeps lines."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0


try:
    from yaml._yaml import CParser as _CParser
except ImportError:  # PyYAML built without libyaml: the pure-Python loader does it all
    _CParser = None

if _CParser is not None:
    class _FastLoader(_Bounds, yaml.composer.Composer, _CParser,  # type: ignore[misc,valid-type]
                      yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """`_Loader` with libyaml's C scanner and parser under the same Python composer.

        Scanning and parsing are most of the time a claim file takes to load; the C parser
        emits the same events with the same marks (lines), and composing them here (not
        in C) keeps every check of `_Bounds` and every line number. Anything it refuses is
        parsed again by `_Loader`, so errors read exactly as before.
        """

        def __init__(self, stream: str) -> None:
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._aliases = 0
            self._depth = 0


def _construct_map(loader: _Loader, node: yaml.MappingNode) -> Any:
    data = _LineDict()
    data.line = node.start_mark.line + 1
    yield data
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
            key = loader.construct_object(key_node)
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _Fail(line, str(key), "each key once per mapping",
                            f"a duplicate of line {seen[key]}")
            seen[key] = line
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise _Fail(key_node.start_mark.line + 1, "yaml", "a scalar key",
                        "a mapping or list used as a key") from None
        data[key] = loader.construct_object(value_node, deep=True)
        data.key_lines[key] = key_node.start_mark.line + 1


def _construct_seq(loader: _Loader, node: yaml.SequenceNode) -> Any:
    data = _LineList()
    data.line = node.start_mark.line + 1
    data.item_lines = [n.start_mark.line + 1 for n in node.value]
    yield data
    data.extend(loader.construct_object(n, deep=True) for n in node.value)


def _reject_undefined(loader: _Loader, node: yaml.Node) -> Any:
    raise _Fail(node.start_mark.line + 1, "yaml", "plain YAML without tags",
                f"the tag {node.tag!r}")


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)
_Loader.add_constructor(None, _reject_undefined)
for _tag in ("binary", "timestamp", "set", "omap", "pairs"):
    _Loader.add_constructor(f"tag:yaml.org,2002:{_tag}", _reject_undefined)
if _CParser is not None:
    # The very same constructors and resolvers: the two loaders differ in the parser only.
    _FastLoader.yaml_constructors = _Loader.yaml_constructors
    _FastLoader.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers
    _FastLoader.yaml_path_resolvers = _Loader.yaml_path_resolvers


def _expanded_size(node: yaml.Node) -> int:
    """Return the node count with aliases expanded; refuse cycles and huge expansions."""
    memo: dict[int, int] = {}
    active: set[int] = set()

    def size(n: yaml.Node) -> int:
        key = id(n)
        if key in memo:
            return memo[key]
        if key in active:
            raise _Fail(n.start_mark.line + 1, "yaml", "no recursive aliases", "a cycle")
        active.add(key)
        if isinstance(n, yaml.SequenceNode):
            total = 1 + sum(size(c) for c in n.value)
        elif isinstance(n, yaml.MappingNode):
            total = 1 + sum(size(k) + size(v) for k, v in n.value)
        else:
            total = 1
        active.discard(key)
        if total > MAX_EXPANDED_NODES:
            raise _Fail(n.start_mark.line + 1, "yaml",
                        f"at most {MAX_EXPANDED_NODES} nodes with aliases expanded",
                        f"more than {MAX_EXPANDED_NODES} (an alias bomb?)")
        memo[key] = total
        return total

    return size(node)


def parse_yaml(text: str, file: str = "<string>") -> Any:
    """Parse YAML text safely into plain data that remembers its line numbers."""
    errors = _tab_errors(text, file)
    if errors:
        raise SpecErrors(errors)
    if _CParser is not None and not yaml.reader.Reader.NON_PRINTABLE.search(text):
        loader = _FastLoader(text)
        try:
            return _load_document(loader)
        except (_Fail, yaml.YAMLError, RecursionError):
            pass  # an invalid file: the pure-Python loader says why, as it always has
        finally:
            loader.dispose()
    return _parse_slowly(text, file)


def _load_document(loader: Any) -> Any:
    """Compose the single document, bound its expanded size, then construct it."""
    node = loader.get_single_node()
    if node is None:
        return None
    _expanded_size(node)
    return loader.construct_document(node)


def _parse_slowly(text: str, file: str) -> Any:
    """Parse YAML text with the pure-Python loader, raising SpecError for any defect."""
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise SpecError(file, line, "yaml", "printable text",
                        f"the control character #x{exc.character:04x}") from None
    try:
        return _load_document(loader)
    except _Fail as fail:
        raise SpecError(file, *fail.args4) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        if (mark is not None and exc.context_mark is not None
                and mark.line >= len(text.splitlines())):
            # "got '<stream end>'": point at what was left open, not past the last line.
            mark = exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = " ".join(str(exc.problem or exc.context or "a syntax error").split())
        raise SpecError(file, line, "yaml", "valid YAML", problem) from None
    except yaml.reader.ReaderError as exc:
        line = text[: exc.position].count("\n") + 1
        raise SpecError(file, line, "yaml", "printable text",
                        f"the control character #x{exc.character:04x}") from None
    except yaml.YAMLError as exc:
        raise SpecError(file, None, "yaml", "valid YAML", " ".join(str(exc).split())) from None
    except RecursionError:
        raise SpecError(file, None, "yaml", f"nesting at most {MAX_DEPTH} levels deep",
                        "deeper nesting") from None
    finally:
        loader.dispose()


def _tab_errors(text: str, file: str) -> list[SpecError]:
    """Return an error for each line indented with a tab (YAML indents with spaces only)."""
    out = []
    for number, line in enumerate(text.splitlines(), start=1):
        indent = line[: len(line) - len(line.lstrip(" \t"))]
        if "\t" in indent:
            out.append(SpecError(file, number, "indentation", "spaces", "a tab character"))
            if len(out) >= 20:
                break
    return out


def _read_text(path: Path, file: str) -> str:
    """Read a claim file as UTF-8 text within the size limit; refuse anything but a file."""
    import os
    import stat

    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise SpecError(file, None, "file", "a readable file",
                        exc.strerror or type(exc).__name__) from None
    with os.fdopen(fd, "rb") as fh:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise SpecError(file, None, "file", "a regular file", _file_kind(mode))
        # Read one byte past the limit, never more: the size on disk may grow while we read.
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        size = max(len(data), path.stat().st_size if path.exists() else 0)
        raise SpecError(file, 1, "file", f"at most {MAX_FILE_BYTES} bytes", f"{size} bytes")
    if b"\x00" in data:
        line = data[: data.index(b"\x00")].count(b"\n") + 1
        raise SpecError(file, line, "file", "UTF-8 text", "a NUL byte (a binary file?)")
    try:
        # surrogatepass is not used: a lone surrogate (ED A0 80 ...) is not UTF-8.
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SpecError(file, line, "file", "UTF-8 text",
                        f"the byte 0x{data[exc.start]:02x} (not UTF-8)") from None


# --------------------------------------------------------------------------- errors

def _show(value: Any, limit: int = 60) -> str:
    """Return a short repr of a user value for an error message."""
    if isinstance(value, _LineDict):
        value = dict(value)
    elif isinstance(value, _LineList):
        value = list(value)
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _walk(raw: Any, loc: Sequence[Any], missing: bool) -> tuple[list[Any], int | None]:
    """Follow a pydantic location through the loaded data; return the path and its line."""
    node, line, path = raw, getattr(raw, "line", None), []
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if part == INSTANCES_ALIASES[0] and isinstance(node, dict) and part not in node:
            # the file says `maps:`: name the field as the user wrote it
            part = next((a for a in INSTANCES_ALIASES if a in node), part)
        if isinstance(node, dict) and part in node:
            line = node.key_lines.get(part, line) if isinstance(node, _LineDict) else line
            node = node[part]
            path.append(part)
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            if isinstance(node, _LineList):
                line = node.item_lines[part]
            node = node[part]
            path.append(part)
        elif last and missing:
            path.append(part)
        # Anything else is a union tag or member name pydantic inserts: not a field.
    return path, line


def format_path(path: Sequence[Any]) -> str:
    """Return a dotted field path, `conditions.pi.maps[0]`."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        elif re.fullmatch(r"[\w.:+@-]+", str(part)):
            out += ("." if out else "") + str(part)
        else:  # a key with spaces or control characters would break the one-line format
            out += f"[{str(part)!r}]"
    return out


def _expected_got(err: dict[str, Any]) -> tuple[str, str]:
    """Turn one pydantic error into its (expected, got) phrases."""
    kind, ctx, value = err["type"], err.get("ctx") or {}, err.get("input")
    if kind == "audit_spec":
        return ctx["expected"], ctx["got"]
    if kind == "missing":
        return "a value (required field)", "nothing"
    if kind == "extra_forbidden":
        name = str(err["loc"][-1]) if err["loc"] else "?"
        close = difflib.get_close_matches(name, _FIELD_NAMES, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"a known field{hint}", f"unknown field {name!r}"
    if kind == "union_tag_invalid":
        return f"one of {ctx.get('expected_tags')}", _show(ctx.get("tag"))
    if kind == "union_tag_not_found":
        return "a 'kind': " + ", ".join(repr(k) for k in KINDS), "nothing"
    if kind == "literal_error":
        return f"one of {ctx.get('expected')}", _show(value)
    msg = err.get("msg", "")
    if msg.startswith("Input should be "):
        return msg.removeprefix("Input should be "), _show(value)
    if msg.startswith("Value error, "):
        return msg.removeprefix("Value error, "), _show(value)
    return msg[0].lower() + msg[1:] if msg else "a valid value", _show(value)


def _pydantic_errors(exc: ValidationError, raw: Any, file: str, prefix: str) -> list[SpecError]:
    """Convert a ValidationError into one SpecError per field (union branches merged)."""
    merged: dict[str, tuple[int | None, list[str], str]] = {}
    for err in exc.errors(include_url=False):
        loc = list(err["loc"])
        if err["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc.append("kind")
        path, line = _walk(raw, loc, missing=err["type"] in ("missing", "union_tag_not_found",
                                                              "union_tag_invalid"))
        field = prefix + format_path(path) if path else (prefix.rstrip(".") or "(claim)")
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


# --------------------------------------------------------------------------- loading

@dataclass
class LoadedClaim:
    """A validated claim with where it came from."""

    spec: Any  # one of the *Claim models
    file: str
    line: int
    yaml: str
    raw: Any

    @property
    def id(self) -> str:
        """Return the claim id."""
        return self.spec.id


_CLAIM_SUFFIXES = (".yaml", ".yml")


def _is_claim_name(name: str) -> bool:
    """Return whether a file name is a claim file's: *.yaml or *.yml, any case, not hidden."""
    return not name.startswith(".") and name.lower().endswith(_CLAIM_SUFFIXES)


def _file_kind(mode: int) -> str:
    """Return what a non-regular file is, for an error message."""
    import stat

    kinds = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
             (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
             (stat.S_ISSOCK, "a socket"))
    return next((name for test, name in kinds if test(mode)), "not a regular file")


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
                                        _file_kind(mode)))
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
            errors.append(SpecError(str(p), None, "path", "an existing file or directory",
                                    "nothing there"))
    return out, errors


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

    `keep` (a predicate on claim models) limits the registry checks, which may import plugin
    code, to the claims it keeps; the others are still checked as data.
    """
    path = Path(path)
    file = str(path)
    try:
        text = _read_text(path, file)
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
            line = raw.item_lines[i] if isinstance(raw, _LineList) else None
            errors.append(SpecError(file, line, prefix.rstrip(".") or "(claim)",
                                    "a claim mapping", _show(entry)))
            continue
        try:
            model = _CLAIM.validate_python(entry)
        except ValidationError as exc:
            found = _pydantic_errors(exc, entry, file, prefix)
            errors.extend(found)
            if check_registry:  # every defect at once: a typo never hides a wrong name
                errors.extend(_check_salvaged(entry, found, file, prefix))
            continue
        model = _inherit(model)
        if check_registry and (keep is None or keep(model)):
            errors.extend(_check_claim(model, entry, file, prefix))
        end = starts[i + 1] if i + 1 < len(starts) else None
        start = 1 if len(entries) == 1 else starts[i]
        claims.append(LoadedClaim(model, file, starts[i], _claim_text(text, start, end), entry))
    if errors:
        raise SpecErrors(errors)
    return claims


def load_claims(
    paths: Iterable[str | Path], *, check_registry: bool = True, select: Sequence[str] = ()
) -> list[LoadedClaim]:
    """Load every claim under `paths`; raise SpecErrors with the defects of all files.

    With `select` (the patterns of `select_claims`), return only the claims it selects, and
    resolve only their solvers: a plugin named by a claim left out is never imported.
    """
    keep = _selector(select) if select else None
    claims: list[LoadedClaim] = []
    files, errors = _collect(paths)
    for path in files:
        try:
            claims.extend(load_file(path, check_registry=check_registry, keep=keep))
        except SpecErrors as exc:
            errors.extend(exc.errors)
    seen: dict[str, LoadedClaim] = {}
    for c in claims:
        if c.id in seen:
            first = seen[c.id]
            line = c.raw.key_lines.get("id", c.line) if isinstance(c.raw, _LineDict) else c.line
            errors.append(SpecError(c.file, line, "id", "an id unique across claim files",
                                    f"{c.id!r}, already used at {first.file}:{first.line}"))
        else:
            seen[c.id] = c
    if errors:
        raise SpecErrors(errors)
    return claims if keep is None else [c for c in claims if keep(c.spec)]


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
    """Return whether a glob matches `name`; a bare word (no * ? [) matches as a substring."""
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


def _inherit(model: Any) -> Any:
    """Fill each part's metric and aggregate from its claim, and the default aggregate."""
    agg = model.aggregate or "mean"
    if model.kind != "all":
        return model.model_copy(update={"aggregate": agg})
    parts = [
        p.model_copy(update={"metric": p.metric or model.metric, "aggregate": p.aggregate or agg})
        for p in model.parts
    ]
    return model.model_copy(update={"parts": parts, "aggregate": agg})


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
        metric_checked=False,
    )


def _model_refs(model: Any) -> _ClaimRefs:
    """Return the references of a validated claim."""
    paths = ([("parts", i) for i in range(len(model.parts))] if model.kind == "all" else [()])
    found = (_block_refs(block, path)
             for (_, block), path in zip(blocks(model), paths, strict=True))
    return _ClaimRefs(dict(model.conditions), tuple(model.conditions), model.seeds,
                      tuple(r for r in found if r is not None),
                      tuple((i, f.kind) for i, f in enumerate(model.figures)))


def _salvaged_refs(entry: dict) -> _ClaimRefs:
    """Return the references of a claim pydantic refused: what of it is valid on its own."""
    conditions: dict[str, Condition] = {}
    raw_conds = entry.get("conditions", {})
    names = tuple(map(str, raw_conds)) if isinstance(raw_conds, dict) else None
    for name, cond in (raw_conds.items() if isinstance(raw_conds, dict) else ()):
        try:
            conditions[str(name)] = Condition.model_validate(cond)
        except ValidationError:
            continue  # pydantic has reported it
    seeds = entry.get("seeds")
    seeds = seeds if isinstance(seeds, int) and not isinstance(seeds, bool) else None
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
        _, line = _walk(raw, list(path), missing=False)
        errors.append(SpecError(file, line, prefix + format_path(path), expected, got))

    part_paths = ([["parts", i] for i in range(len(model.parts))] if model.kind == "all"
                  else [[]])
    for (_, block), bpath in zip(blocks(model), part_paths, strict=True):
        if block.kind == "consistency":
            _check_consistency(block, bpath, err)
    if model.contrast:
        _check_contrast(model, err)
    return errors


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
            close = difflib.get_close_matches(name, sorted(declared), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            err(["contrast", i], f"a capability the claim's solvers declare: "
                f"{sorted(declared)}{hint}", repr(name))


def _check_salvaged(entry: dict, exc_errors: list[SpecError], file: str,
                    prefix: str) -> list[SpecError]:
    """Return the registry errors of a claim pydantic refused, less what it reported."""
    reported = {e.field for e in exc_errors}

    def fresh(error: SpecError) -> bool:
        # A field pydantic already refused (or one inside it) is not reported twice.
        return not any(error.field == f or error.field.startswith((f + ".", f + "["))
                       for f in reported)

    return [e for e in _check_refs(_salvaged_refs(entry), entry, file, prefix) if fresh(e)]


def _check_refs(refs: _ClaimRefs, raw: Any, file: str, prefix: str) -> list[SpecError]:
    """Return the errors in a claim's references to solvers, metrics, parameters, instances."""
    from audit import plugins
    from audit.errors import AuditError

    errors: list[SpecError] = []

    def err(path: Sequence[Any], expected: str, got: str) -> None:
        walked, line = _walk(raw, list(path), missing=False)
        # The walked path names fields as the file wrote them (`maps` for `instances`).
        shown = walked if len(walked) == len(path) else path
        errors.append(SpecError(file, line, prefix + format_path(shown), expected, got))

    infos: dict[str, Any] = {}
    total_runs = 0
    for name, cond in refs.conditions.items():
        base = ["conditions", name]
        try:
            info = plugins.get_solver(cond.solver)
        except AuditError as exc:
            err([*base, "solver"], "a registered solver", _reason(exc))
            continue
        infos[name] = info
        for key, value in cond.params.items():
            _check_param(info, key, value, [*base, "params", key], err)
        try:
            domain = plugins.get_domain(info.domain)
        except AuditError as exc:
            err([*base, "solver"], "a solver whose domain is registered", _reason(exc))
            continue
        for i, spec in enumerate(cond.instances):
            _check_instance(domain, spec, [*base, "instances", i], err)
        seeds = 1 if info.deterministic else (cond.seeds or refs.seeds
                                              or plugins.default_seeds(info.domain))
        total_runs += len(cond.instances) * seeds
    if total_runs > MAX_RUNS_PER_CLAIM:
        err(["conditions"], f"at most {MAX_RUNS_PER_CLAIM} runs per claim", f"{total_runs} runs")
    for block in refs.blocks:
        _check_block(block, list(block.path), refs.names, infos, err)
    for i, kind in refs.figures:
        from audit.report.figures import BUILTIN_FIGURES  # the core's generic kinds

        known = {**BUILTIN_FIGURES, **plugins.figures()}
        if known and kind not in known:
            close = difflib.get_close_matches(kind, list(known), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            err(["figures", i, "kind"], f"a registered figure{hint}", repr(kind))
    return errors


def _reason(exc: BaseException) -> str:
    """Return an exception's message on one line."""
    text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
    return " ".join(text.split()) or type(exc).__name__


def _check_instance(domain: Any, spec: Any, path: list[Any], err: Any) -> None:
    """Check one instance spec: the domain's cheap bounds first, then loading it."""
    try:
        problems = domain.check_instance(spec)
    except Exception as exc:  # a plugin's check is plugin code: report, never crash
        err(path, f"an instance spec {domain.name} can check", _reason(exc))
        return
    for expected, got in problems:
        err(path, expected, got)
    if problems:
        return  # never build an out-of-bounds instance, not even to validate it
    try:
        domain.load_map(spec)
    except (ValueError, TypeError, KeyError) as exc:
        err(path, f"a {domain.name} instance", _reason(exc))


def _check_param(info: Any, key: str, value: Any, path: list[Any], err: Any) -> None:
    """Check one solver parameter against the solver's declaration: name, type and range."""
    param = info.param(key)
    if param is None:
        names = [p.name for p in info.params]
        close = difflib.get_close_matches(key, names, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        err(path, f"a parameter of {info.name}: {sorted(names)}{hint}", repr(key))
        return
    problem = param.check(value)
    if problem is not None:
        err(path, problem, _show(value))


def _check_consistency(block: Any, path: list[Any], err: Any) -> None:
    """Check a consistency block's item labels."""
    labels = [it.label for it in block.item_list()]
    if block.check == "item" and block.item not in labels:
        close = difflib.get_close_matches(block.item or "", labels, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        err([*path, "item"], f"one of the item labels{hint}", repr(block.item))
    if len(set(labels)) != len(labels):
        err([*path, "items"], "unique item labels", "a repeated label")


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
    for field, name in refs:
        if conds is not None and name not in conds:
            close = difflib.get_close_matches(name, list(conds), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            err([*path, field], f"a condition of this claim: {sorted(conds)}{hint}", repr(name))
            continue
        info = infos.get(name)
        if info is None:
            continue
        if block.metric is not None and block.metric not in info.metrics and not wrong_metric:
            wrong_metric = True  # one line per field, however many conditions share it
            close = difflib.get_close_matches(block.metric, list(info.metrics), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            err([*path, "metric"], f"a metric of {info.name}: {list(info.metrics)}{hint}",
                repr(block.metric))
        if block.kind == "sensitivity" and block.parameter is not None:
            # (None only in salvage: pydantic has reported the missing or mistyped field.)
            if info.param(block.parameter) is None:
                names = [p.name for p in info.params]
                close = difflib.get_close_matches(block.parameter, names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                err([*path, "parameter"], f"a parameter of {info.name}{hint}",
                    repr(block.parameter))
            else:
                for i, setting in enumerate(block.settings):
                    _check_param(info, block.parameter, setting, [*path, "settings", i], err)
    if block.kind == "significance" and len(refs) == 2 and refs[0][1] == refs[1][1]:
        err([*path, "b"], "a condition other than 'a'", repr(refs[1][1]))
