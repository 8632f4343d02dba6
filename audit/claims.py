"""The claim model: what a claim file may say, as pydantic models, and its JSON Schema.

A claim file holds one claim (a mapping) or a list of claims; each claim is one of six
kinds (`KINDS`), and an `all` claim is a conjunction of the other kinds' blocks. The model
checks everything a claim says on its own (types, ranges, which fields go together);
`audit.spec` loads files into it and checks what a claim refers to (solvers, metrics,
parameters, instances). The engine, the plan and the checks read `LoadedClaim` and
`blocks` from here, never the loader.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union

from pydantic import (
    AliasChoices,
    BaseModel,
    ConfigDict,
    Field,
    StringConstraints,
    TypeAdapter,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from audit.messages import show

__all__ = [
    "FIELD_NAMES",
    "INSTANCES_ALIASES",
    "KINDS",
    "MAX_PERMUTATIONS",
    "MAX_SEEDS",
    "PATTERNS",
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
    "conditions_read",
    "inherit",
    "validate_claim",
]

KINDS = ("value", "comparison", "significance", "consistency", "sensitivity", "all")
#: A condition's instance list: `instances:`, or `maps:` (the grid world's word for it).
INSTANCES_ALIASES = ("instances", "maps")

# Limits of the model's own fields (the loader's limits are in `audit.documents`).
MAX_SEEDS = 1000
MAX_PERMUTATIONS = 1_000_000
# A solver's parameter bounds and a domain's instance bounds are theirs, declared with the
# solver (audit.params.Param) and the domain (DomainInfo.check_instance), never here.

class _Model(BaseModel):
    # strict: YAML already gives typed scalars, so "15" for an int is a mistake to report.
    model_config = ConfigDict(extra="forbid", strict=True)


_SLUG_PATTERN = r"^[a-z0-9][a-z0-9._-]*$"
_NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9_.:+@-]*$"
#: What each string pattern of the model asks for, in words: the loader says this instead of
#: quoting the regular expression at the user.
PATTERNS = {
    _SLUG_PATTERN: "a lower-case slug (letters a-z, digits, '.', '_' or '-', starting with a "
                   "letter or digit)",
    _NAME_PATTERN: "a name of letters, digits, '_', '.', ':', '+', '@' or '-' (no spaces or "
                   "'/'), starting with a letter, digit or '_'",
}
Slug = Annotated[str, StringConstraints(pattern=_SLUG_PATTERN, max_length=100)]
Name = Annotated[str, StringConstraints(pattern=_NAME_PATTERN, max_length=200)]
Text = Annotated[str, StringConstraints(min_length=1, max_length=20_000)]
Short = Annotated[str, StringConstraints(min_length=1, max_length=500)]
Aggregate = Literal["mean", "median", "min", "max", "sum", "std"]
Scalar = Union[bool, int, float, str]  # noqa: UP007 - pydantic needs the runtime union
ParamValue = Union[Scalar, None, Annotated[list[Scalar], Field(max_length=1000)]]  # noqa: UP007
MapSpec = Union[int, str, dict[str, Any]]  # noqa: UP007
Seeds = Annotated[int, Field(ge=1, le=MAX_SEEDS)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


_NOTHING = object()  # `got` of a field that is absent: said as "nothing", as pydantic's own


def _spec_error(expected: str, got: Any) -> PydanticCustomError:
    """Return a validation error that keeps the expected/got pair for the one-line message."""
    shown = "nothing" if got is _NOTHING else show(got)
    return PydanticCustomError(
        "audit_spec", "expected {expected}, got {got}", {"expected": expected, "got": shown}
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

    def band(self) -> tuple[float, float]:
        """Return the band [lo, hi] the expectation states, its tolerance applied."""
        tol = self.tolerance
        if self.value is not None:
            half = tol.absolute if tol.absolute is not None else tol.relative * abs(self.value)
            return float(self.value) - half, float(self.value) + half
        lo, hi = (float(x) for x in self.range)
        if tol is not None and tol.absolute is not None:
            return lo - tol.absolute, hi + tol.absolute
        if tol is not None:
            return lo - tol.relative * abs(lo), hi + tol.relative * abs(hi)
        return lo, hi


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

    @model_validator(mode="before")
    @classmethod
    def _one_list_of_instances(cls, data: Any) -> Any:
        # Both spellings at once read as "unknown field 'maps'" (found from outside); they
        # are one field, given once.
        if isinstance(data, dict) and sum(k in data for k in INSTANCES_ALIASES) > 1:
            given = [k for k in INSTANCES_ALIASES if k in data]
            raise _spec_error("exactly one of " + " or ".join(f"'{k}'" for k in
                              INSTANCES_ALIASES) + " (one field, two spellings)",
                              f"both {given[0]!r} and {given[1]!r}")
        return data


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
    min_difference: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        None, description="With 'significant': the smallest difference (metric units) the "
        "claim cares about, at which the test's power and the seeds it needs are computed; "
        "without it a difference not found says nothing of the power the test had.")

    # A margin with `expect: significant` was ignored silently: the test of a difference
    # has no margin, only "no difference" is shown within one; a direction is what a found
    # difference must have. Each is refused where it stands (`expect` is validated first).
    @field_validator("margin")
    @classmethod
    def _margin_for_no_difference(cls, value: Any, info: ValidationInfo) -> Any:
        expect = info.data.get("expect")
        if value is not None and expect == "significant":
            raise _spec_error("no 'margin' with expect: significant (an equivalence margin "
                              "is for expect: not significant)", value)
        return value

    # The permutation and Welch tests compare means: a median, sd or max was accepted and
    # then ignored, the means tested in its name (found from outside).
    @field_validator("aggregate")
    @classmethod
    def _means_only(cls, value: Any) -> Any:
        if value not in (None, "mean"):
            raise _spec_error("aggregate: mean (a significance test compares means)", value)
        return value

    @field_validator("min_difference")
    @classmethod
    def _minimum_for_a_difference(cls, value: Any, info: ValidationInfo) -> Any:
        if value is not None and info.data.get("expect") == "not significant":
            raise _spec_error("no 'min_difference' with expect: not significant (its "
                              "'margin' is the difference that matters there)", value)
        return value

    @field_validator("direction")
    @classmethod
    def _direction_for_a_difference(cls, value: Any, info: ValidationInfo) -> Any:
        expect = info.data.get("expect")
        if value is not None and expect == "not significant":
            raise _spec_error("no 'direction' with expect: not significant (a direction is "
                              "what a found difference must have)", value)
        alternative = info.data.get("alternative")
        if value is not None and alternative in ("greater", "less") and value != alternative:
            # A one-sided test finds a difference in its own direction only: the claim could
            # never be reproduced (found from outside).
            raise _spec_error(f"a 'direction' that agrees with alternative: {alternative} "
                              "(a one-sided test finds a difference in its direction only)",
                              value)
        return value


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
    # Validated when absent too, so a missing one is named as the field it is (it was
    # "FILE:1: (claim): ...", found from outside).
    item: Short | None = Field(None, validate_default=True)
    tolerance: Tolerance | None = None
    reason: Text | None = Field(None, validate_default=True)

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

    # A field validator, not the model's: its error is located at `aggregate:` and names
    # it, where the model's pointed at the claim's first line (found from outside).
    @field_validator("aggregate")
    @classmethod
    def _monotone_aggregate(cls, value: Any) -> Any:
        if value == "std":
            # Interval arithmetic needs an aggregate monotone in every item; sd is not.
            raise _spec_error("mean, median, min, max or sum for a consistency check", value)
        return value

    @field_validator("metric")
    @classmethod
    def _no_metric(cls, value: Any) -> Any:
        # Nothing runs for it: a metric was read by nothing and validated silently (found
        # from outside).
        if value is not None:
            raise _spec_error("no 'metric' on a consistency check (it recomputes published "
                              "numbers; nothing runs)", value)
        return value

    @field_validator("item")
    @classmethod
    def _item_given(cls, value: Any, info: ValidationInfo) -> Any:
        if value is None and info.data.get("check") == "item":
            raise _spec_error("an 'item' label with check: item", _NOTHING)
        return value

    @field_validator("reason")
    @classmethod
    def _reason_given(cls, value: Any, info: ValidationInfo) -> Any:
        if value is None and info.data.get("tolerance") is not None:
            raise _spec_error("a 'reason' with 'tolerance'", _NOTHING)
        return value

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

    @field_validator("settings")
    @classmethod
    def _two_settings(cls, value: list[Any]) -> list[Any]:
        # The same setting twice is the same runs twice: a difference of exactly 0, which no
        # claim of a difference could ever pass (found from outside).
        if len(value) == 2 and value[0] == value[1]:
            raise _spec_error("two different settings", value)
        return value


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

    @field_validator("conditions", "seeds")
    @classmethod
    def _nothing_runs(cls, value: Any, info: ValidationInfo) -> Any:
        # Conditions (and their seeds) no block reads validated silently, as if they ran.
        if value:
            raise _spec_error(f"no '{info.field_name}' on a consistency claim (it recomputes "
                              "published numbers; nothing runs)",
                              list(value) if isinstance(value, dict) else value)
        return value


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
#: Every field name of the model (a misspelt key is matched against them).
FIELD_NAMES = sorted({name for m in _MODELS for name in m.model_fields})


def blocks(claim: Any) -> list[tuple[str, Any]]:
    """Return the (label, block) pairs a claim evaluates: its parts, or itself."""
    if claim.kind == "all":
        return [(p.label or f"part {i + 1}", p) for i, p in enumerate(claim.parts)]
    return [(claim.label or claim.id, claim)]


def conditions_read(block: Any) -> list[str]:
    """Return the claim file's conditions a block reads as written, in the order of their roles.

    A value block's condition; a comparison's method, then its baselines; a significance
    block's a, then b. A sensitivity block reads its condition under its two settings only,
    never as written: none.
    """
    if block.kind == "value":
        return [block.condition]
    if block.kind == "comparison":
        base = block.baseline
        return [block.method, *([base] if isinstance(base, str) else base)]
    if block.kind == "significance":
        return [block.a, block.b]
    return []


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


def validate_claim(data: Any) -> Any:
    """Return the model of one claim's plain data (pydantic's ValidationError if invalid)."""
    return _CLAIM.validate_python(data)


def inherit(model: Any) -> Any:
    """Fill each part's metric and aggregate from its claim, and the default aggregate."""
    agg = model.aggregate or "mean"
    if model.kind != "all":
        return model.model_copy(update={"aggregate": agg})
    parts = [
        p.model_copy(update={"metric": p.metric or model.metric, "aggregate": p.aggregate or agg})
        for p in model.parts
    ]
    return model.model_copy(update={"parts": parts, "aggregate": agg})


@dataclass
class LoadedClaim:
    """A validated claim with where it came from."""

    spec: Any  # one of the *Claim models
    file: str
    line: int
    yaml: str
    raw: Any  # the claim's data as loaded (audit.documents.LineDict: it knows its lines)

    @property
    def id(self) -> str:
        """Return the claim id."""
        return self.spec.id
