"""Declarations of a solver's parameters and metrics: the one source validation reads.

A solver declares each parameter once, as data (`Param`): its type, default, range or
allowed values and a one-line description. Claim validation, `audit solve`, `audit
solvers`, the starter claim and the report all read that declaration, so a bound is
written in one place. A metric is declared with its unit and its kind (`Metric`); the
statistics choose an interval by kind (a proportion interval for a 0/1 metric).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from audit.messages import show

__all__ = [
    "METRIC_KINDS",
    "Metric",
    "Param",
    "aggregate_space",
    "check_params",
    "difference_space",
    "kind_space",
    "params_from_defaults",
]

MetricKind = Literal["continuous", "count", "binary", "fraction"]
#: continuous: a real number; count: a non-negative integer; binary: 0/1 (a success);
#: fraction: a share in [0, 1] of a run's trials (rollouts reaching the goal).
METRIC_KINDS: tuple[str, ...] = ("continuous", "count", "binary", "fraction")

_TYPES: dict[type, str] = {bool: "a boolean", int: "an integer", float: "a number",
                           str: "a string"}
_BOOLS = {"true": True, "false": False, "yes": True, "no": False, "on": True, "off": False}
_NULLS = ("null", "none", "~")


def _number(value: float) -> str:
    """Return a bound as written: 1000000 rather than 1e+06, 0.5, 3.14159."""
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return f"{value:g}"


def _is_float(value: int | float) -> bool:
    """Return whether a number converts to a float (an int such as 10**400 does not)."""
    try:
        float(value)
    except OverflowError:
        return False
    return True


@dataclass(frozen=True)
class Param:
    """Declare one solver parameter: type, default, allowed values or range, meaning.

    `low`/`high` bound a number (inclusive unless `low_open`/`high_open`); `choices`
    lists a string's (or number's) allowed values; `nullable` admits `None` (YAML
    `null`); `sequence` makes the value a list of items of `type`. A float is finite
    unless `finite` is False (only declarations derived from bare defaults say so).

    Two declarations say what a run does *not* depend on, so that `--sensitivity` makes no
    run whose outcome it knows already. `affects` names the metrics the parameter can
    change (None: every metric): a parameter that only changes how a finished run is
    scored (how turns are counted, which episodes an average covers) names those metrics,
    and a claim on other metrics is not re-run under its alternatives. `used_when(params)`
    says whether a run with these parameters reads the parameter at all (None: always): a
    setting that only matters in some mode (a decay schedule with decay off) declares it.
    Both must be exact: with the same seed, a run the declarations call unaffected returns
    the same metrics whatever the parameter's value.
    """

    name: str
    type: type
    default: Any
    description: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[Any, ...] | None = None
    nullable: bool = False
    sequence: bool = False
    unit: str | None = None
    finite: bool = True
    affects: tuple[str, ...] | None = None
    used_when: Callable[[Mapping[str, Any]], bool] | None = None

    def __post_init__(self) -> None:
        if self.affects is not None and not isinstance(self.affects, tuple):
            object.__setattr__(self, "affects", tuple(self.affects))
        if self.type not in _TYPES:
            raise TypeError(f"'type' must be one of bool, int, float, str (got {self.type!r})")
        if self.choices is not None and not isinstance(self.choices, tuple):
            object.__setattr__(self, "choices", tuple(self.choices))
        problem = self.check(self.default)
        if problem is not None:
            raise ValueError(
                f"'{self.name}' default must be {problem} (got {show(self.default)})"
            )
        object.__setattr__(self, "default", self.normalize(self.default))

    def normalize(self, value: Any) -> Any:
        """Return a valid value in the declared type's own form: `2` is `2.0` for a float.

        A run's identity and random stream are derived from its parameters' canonical
        JSON, where `2` and `2.0` differ: without this, `c: 2` and `c: 2.0` were two runs
        with different seeds and numbers (found from outside).
        """
        if self.type is not float:
            return value
        if self.sequence and isinstance(value, list | tuple):
            return [self._normalize_one(v) for v in value]
        return self._normalize_one(value)

    def _normalize_one(self, value: Any) -> Any:
        """Return one item as a float where it is an int of a float parameter."""
        if (self.type is float and isinstance(value, int) and not isinstance(value, bool)
                and _is_float(value)):
            return float(value)
        return value

    # ------------------------------------------------------------------ checking

    def expected(self) -> str:
        """Return what a valid value is, in words ("a number in (0, 1]")."""
        kind = _TYPES[self.type]
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        elif self.low is not None or self.high is not None:
            text = f"{kind} in {self.range_text()}"
        else:
            text = kind
        if self.sequence:
            text = f"a list of {text.removeprefix('a ').removeprefix('an ')}"
        return text + (" or null" if self.nullable else "")

    def range_text(self) -> str:
        """Return the interval, e.g. "[0, 1)" or "[1, inf)"."""
        lo = "-inf" if self.low is None else _number(self.low)
        hi = "inf" if self.high is None else _number(self.high)
        left = "(" if self.low is None or self.low_open else "["
        right = ")" if self.high is None or self.high_open else "]"
        return f"{left}{lo}, {hi}{right}"

    def check(self, value: Any) -> str | None:
        """Return None for a valid value, else what a valid value is."""
        if value is None:
            return None if self.nullable else self.expected()
        if self.sequence:
            if not isinstance(value, list | tuple):
                return self.expected()
            return self.expected() if any(self._check_one(v) for v in value) else None
        return self.expected() if self._check_one(value) else None

    def _check_one(self, value: Any) -> bool:
        """Return True when one scalar item is invalid."""
        if self.type is bool:
            ok = isinstance(value, bool)
        elif self.type is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif self.type is float:
            ok = (isinstance(value, int | float) and not isinstance(value, bool)
                  and _is_float(value) and (math.isfinite(value) or not self.finite))
        else:
            ok = isinstance(value, str)
        if not ok:
            return True
        if self.choices is not None:
            return value not in self.choices
        if self.type in (int, float):
            # Only a float can be NaN; math.isnan(10**400) would overflow.
            if (isinstance(value, float) and math.isnan(value)
                    and (self.low is not None or self.high is not None)):
                return True  # NaN is in no range
            if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
                return True
            if self.high is not None and (value > self.high
                                          or (self.high_open and value == self.high)):
                return True
        return False

    def parse(self, text: str) -> Any:
        """Return a command-line value parsed by the declared type; raise ValueError if invalid.

        `8` is an int for an int parameter and a float for a float one; a string parameter
        takes the text as it is; `null` is None when nullable; a sequence is comma-separated.
        """
        raw = text.strip()
        if self.nullable and raw.lower() in _NULLS:
            value: Any = None
        elif self.sequence:
            body = raw.removeprefix("[").removesuffix("]")
            value = [self._parse_one(t.strip()) for t in body.split(",") if t.strip()]
        else:
            value = self._parse_one(raw if self.type is not str else text)
        problem = self.check(value)
        if problem is not None:
            raise ValueError(f"'{self.name}' must be {problem} (got {show(text)})")
        return value

    def _parse_one(self, text: str) -> Any:
        """Parse one scalar item; a text that is not of the type is returned as it is."""
        try:
            if self.type is bool:
                return _BOOLS.get(text.lower(), text)
            if self.type is int:
                return int(text)
            if self.type is float:
                return float(text)
        except ValueError:
            return text  # check() then says what a valid value is
        return text

    def describe(self) -> dict[str, Any]:
        """Return the declaration as plain data (for `audit solvers --json` and the report)."""
        return {"name": self.name, "type": self.type.__name__, "default": self.default,
                "expected": self.expected(), "description": self.description,
                "unit": self.unit, "choices": list(self.choices) if self.choices else None,
                "low": self.low, "high": self.high, "low_open": self.low_open,
                "high_open": self.high_open, "nullable": self.nullable,
                "sequence": self.sequence, "finite": self.finite,
                "affects": list(self.affects) if self.affects is not None else None,
                "conditional": self.used_when is not None}

    def can_change(self, metric: str, params: Mapping[str, Any],
                   other: Mapping[str, Any]) -> bool:
        """Return whether runs under `params` and `other` (this one changed) can differ in `metric`.

        False only when the declarations say so: `metric` is not among `affects`, or
        neither run reads the parameter (`used_when`). A `used_when` that raises counts
        as reading it.
        """
        if self.affects is not None and metric not in self.affects:
            return False
        if self.used_when is None:
            return True
        try:
            return bool(self.used_when(params)) or bool(self.used_when(other))
        except Exception:  # a broken predicate must not drop runs: assume it is read
            return True


@dataclass(frozen=True)
class Metric:
    """Declare one metric a solver returns: its name, unit, kind and meaning.

    `scalar=False` declares a non-scalar output (a route, a learning curve): stored as
    JSON text, drawn by figures, never a claim's metric, hidden from the report's tables.
    """

    name: str
    kind: MetricKind = "continuous"
    unit: str | None = None
    description: str = ""
    scalar: bool = True

    def __post_init__(self) -> None:
        if self.kind not in METRIC_KINDS:
            raise ValueError(f"'kind' must be one of {list(METRIC_KINDS)} (got {self.kind!r})")

    def describe(self) -> dict[str, Any]:
        """Return the declaration as plain data (for `audit solvers --json`)."""
        return {"name": self.name, "kind": self.kind, "unit": self.unit,
                "description": self.description, "scalar": self.scalar}


def params_from_defaults(defaults: Mapping[str, Any]) -> tuple[Param, ...]:
    """Derive undeclared-bound parameters from a defaults mapping (type from the default).

    A derived declaration checks the type only, as validation did before solvers declared
    their parameters: no range, and a float may be NaN or infinite (a solver that means
    otherwise says so with its own `Param`s).
    """
    out = []
    for name, value in defaults.items():
        if isinstance(value, bool):
            kind: type = bool
        elif isinstance(value, int):
            kind = int
        elif isinstance(value, float):
            kind = float
        elif isinstance(value, list | tuple):
            first = value[0] if value else 0.0
            kind = type(first) if type(first) in _TYPES else float
            out.append(Param(name, kind, list(value), sequence=True, finite=False))
            continue
        else:
            kind = str
        out.append(Param(name, kind, value, nullable=value is None, finite=False))
    return tuple(out)


def check_params(declared: Iterable[Param],
                 values: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """Return (name, expected, got) for every value that breaks its declaration.

    Unknown names are reported too, as ("name", "a parameter: [...]", name).
    """
    by_name = {p.name: p for p in declared}
    out: list[tuple[str, str, str]] = []
    for name, value in values.items():
        param = by_name.get(name)
        if param is None:
            out.append((name, f"a parameter: {sorted(by_name)}", repr(name)))
            continue
        problem = param.check(value)
        if problem is not None:
            out.append((name, problem, show(value)))
    return out


# --------------------------------------------------------------------------- value spaces

Space = tuple[float, float]
_ANYWHERE: Space = (-math.inf, math.inf)


def kind_space(kind: str) -> Space:
    """Return the values one run's metric of this kind can take: [0, 1] for rates, >= 0 counts."""
    if kind in ("binary", "fraction"):
        return 0.0, 1.0
    return (0.0, math.inf) if kind == "count" else _ANYWHERE


def aggregate_space(space: Space, how: str) -> Space:
    """Return the values an aggregate of runs in `space` can take (a sum or sd: unbounded above)."""
    if how in ("sum", "std"):
        return (0.0 if space[0] >= 0 or how == "std" else -math.inf), math.inf
    return space


def difference_space(spaces: Sequence[Space], how: str, diff: str) -> Space:
    """Return the values a difference of aggregates can take, given each metric's space.

    Rates (0/1 runs, fractions) lie in [0, 1], so their absolute difference in [-1, 1]; any
    non-negative metric (those and counts) has a ratio >= 0, a relative reduction <= 100 %
    and a relative increase >= -100 %. A sum grows with the runs: no bound for it; an sd
    across units is >= 0.
    """
    if how == "std":
        # The sd across units of per-unit differences: any spread >= 0, whatever bounds
        # each difference (relative reductions of 100 and -80 have an sd of 127; the cut to
        # 100 held a band [0, 100] that the interval left, found from outside).
        return 0.0, math.inf
    if how == "sum" or not all(lo >= 0 for lo, _ in spaces):
        return _ANYWHERE
    rates = all(hi <= 1 for _, hi in spaces)
    return {"absolute": (-1.0, 1.0) if rates else _ANYWHERE,
            "ratio": (0.0, math.inf), "relative_reduction": (-math.inf, 100.0),
            "relative_increase": (-100.0, math.inf)}.get(diff, _ANYWHERE)
