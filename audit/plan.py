"""Planning: claims -> deduplicated run requests, their variants, and capabilities.

`plan` resolves each claim's conditions (solver, merged parameters, instances, seeds) and
names every run by its identity (`run_identity`, `run_seed`) and its cache address
(`run_key`), sharing identical requests across claims. A claim's comparison whose method
and baseline differ in a declared capability (actions, model, information) gets a *matched
baseline* variant; with `--sensitivity` a claim gets one variant per alternative of each
unstated choice of its domains that can change what it reads (the solvers' declarations
say which: `Choice.solvers`, `Param.affects`, `Param.used_when`, `SolverInfo.rescore`).
Execution runs the requests, evaluation reads the plans,
the checks turn the variants' verdicts into findings; all of them read this module and
none of them is read by it.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from audit import __version__, plugins, registry
from audit.cache import canonical_json, code_fingerprint, digest, encode_plain, module_of
from audit.claims import LoadedClaim, blocks, conditions_read
from audit.errors import PluginError, UsageError
from audit.messages import described, show

__all__ = [
    "RUN_PACKAGES",
    "SEED_STREAM",
    "ClaimPlan",
    "Plan",
    "ResolvedCondition",
    "RunRequest",
    "Variant",
    "capabilities",
    "capability_differences",
    "contrast_of",
    "matched_override",
    "mismatched_capabilities",
    "plan",
    "plan_variants",
    "run_identity",
    "run_key",
    "run_seed",
    "solver_fingerprint",
]


@dataclass(frozen=True)
class RunRequest:
    """One run: a solver on one map with fully resolved parameters and one seed."""

    key: str
    solver: str
    map_spec: Any
    map_label: str
    map_digest: str
    params: dict[str, Any]
    seed: int | None  # the seed index 0..n-1 (None: a deterministic solver's one run)
    solver_seed: int | None = None  # what the solver receives: `run_seed` of the run

    @property
    def run_id(self) -> str:
        """Return the short run id shown in tables."""
        return self.key[:16]


@dataclass
class ResolvedCondition:
    """A claim's condition with its solver, merged parameters, maps and seeds resolved."""

    name: str
    solver: str
    info: registry.SolverInfo
    params: dict[str, Any]
    pinned: frozenset[str]  # parameters the claim file sets explicitly
    maps: list[Any]
    labels: list[str]
    digests: list[str]
    seeds: list[int | None]
    keys: list[list[str]] = field(default_factory=list)  # per map, per seed
    source: str = ""  # the claim file's condition this one derives from
    # Scoring parameters whose values here differ from the runs' (`keys`): the runs'
    # metrics are read through the solver's `rescore` (a --sensitivity alternative).
    rescore: dict[str, Any] = field(default_factory=dict)

    def all_keys(self) -> list[str]:
        """Return every run key of this condition."""
        return [k for per_map in self.keys for k in per_map]


@dataclass
class ClaimPlan:
    """Everything needed to evaluate one claim once its runs are done."""

    claim: LoadedClaim
    samples: list[dict[str, ResolvedCondition]]  # per block: sample name -> condition
    variants: list[Variant] = field(default_factory=list)
    error: str | None = None
    # Every condition of the claim file, resolved, in its order (figures draw those no
    # block reads too, e.g. a condition shown for contrast).
    conditions: dict[str, ResolvedCondition] = field(default_factory=dict)
    # Whether figures may draw `conditions`: only then are those no block reads run.
    drawn: bool = False

    def run_keys(self, *, variants: bool = True) -> list[str]:
        """Return the run keys of the claim's blocks, drawn conditions (and variants)."""
        out: list[str] = []
        for per_block in [*self.samples, self.conditions if self.drawn else {}]:
            for cond in per_block.values():
                out.extend(cond.all_keys())
        if variants:
            for v in self.variants:
                for per_block in v.replace:
                    for cond in per_block.values():
                        out.extend(cond.all_keys())
        return list(dict.fromkeys(out))


@dataclass
class Plan:
    """Run requests deduplicated across claims, and the per-claim plans that use them."""

    claims: list[ClaimPlan]
    requests: dict[str, RunRequest]
    maps: dict[str, Any]  # map digest -> map object
    seeds_override: int | None = None

    def claim_ids_by_key(self) -> dict[str, list[str]]:
        """Return, per run key, the ids of the claims that need it."""
        out: dict[str, list[str]] = {}
        for cp in self.claims:
            for k in cp.run_keys():
                out.setdefault(k, []).append(cp.claim.id)
        return out


def run_identity(info: registry.SolverInfo, map_digest: str, params: dict[str, Any],
                 seed: int | None) -> str:
    """Return what a run is, whatever code runs it: solver name, map content, params, seed.

    No code fingerprint or version: a run's identity (and whatever is derived from it)
    stays the same when its solver's code is edited; only its cache key changes.
    """
    return digest({"solver": info.name, "map": map_digest, "params": params, "seed": seed})


# The solver contract's one source of randomness (docs/architecture.md): a run's `seed` is
# derived from the run's identity alone (solver name, map content digest, parameters, seed
# index), never from code or package versions, so two conditions that differ only in a
# parameter draw independent streams, and one run draws the same stream on every backend.
SEED_STREAM = "int(sha256(canonical JSON of solver, map digest, params, seed index)[:8]) >> 1"


def run_seed(solver: str, map_digest: str, params: dict[str, Any],
             seed: int | None) -> int | None:
    """Return the 63-bit seed a solver receives for seed index `seed` (None stays None).

    The solver's `np.random.default_rng(seed)` (or `SeedSequence(seed)`) then hashes it
    into its stream, so that is a SeedSequence whose entropy is the run identity's hash.
    """
    if seed is None:
        return None
    h = hashlib.sha256(canonical_json({"solver": solver, "map": map_digest, "params": params,
                                       "seed": seed}).encode("utf-8")).digest()
    return int.from_bytes(h[:8], "big") >> 1  # non-negative in a signed 64-bit integer too


def run_key(info: registry.SolverInfo, map_digest: str, params: dict[str, Any],
            seed: int | None) -> str:
    """Return the cache address of a run: its identity and the code that computes it."""
    return digest({"run": run_identity(info, map_digest, params, seed),
                   "solver_version": info.version, "code": solver_fingerprint(info),
                   "packages": package_versions(info), "audit_version": __version__,
                   "seed_stream": SEED_STREAM})


#: The distributions every solver's numbers rest on; a domain adds its own (`packages`).
RUN_PACKAGES = ("numpy",)


def package_versions(info: registry.SolverInfo) -> dict[str, str | None]:
    """Return the installed versions of the distributions a solver's runs depend on.

    The code that computes a run is more than the solver's modules: NumPy's generators
    and ufuncs, and what its domain declares (`DomainInfo.packages`, a compiler or an
    environment library, say). A run cached under other versions of them is not served
    as this environment's (an upgrade recomputes the runs it can change).
    """
    try:
        declared = plugins.get_domain(info.domain).packages
    except Exception:  # a solver of an unregistered domain: the core's packages only
        declared = ()
    return {name: _version(name) for name in sorted({*RUN_PACKAGES, *declared})}


@functools.cache
def _version(distribution: str) -> str | None:
    """Return an installed distribution's version (None if it is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(distribution)
    except PackageNotFoundError:
        return None


def solver_fingerprint(info: registry.SolverInfo) -> str:
    """Return the fingerprint of the code a solver's runs execute (`cache.code_fingerprint`)."""
    return code_fingerprint(*sorted({module_of(f) for f in (info.fn, info.batch,
                                                            *info.rescore.values())
                                     if f is not None}))


class _RunNamer:
    """Name the runs of one condition: `run_key` and `run_seed`, the parameters encoded once.

    Planning names thousands of runs that differ only in map and seed; this writes the
    same canonical JSON as `run_identity`, `run_key` and `run_seed` (a test holds them
    equal), with the condition's part serialised once instead of once per run.
    """

    def __init__(self, info: registry.SolverInfo, params: dict[str, Any], code: str) -> None:
        self.solver = encode_plain(info.name)
        self.params = canonical_json(params)
        self.key_head = (f'{{"audit_version":{encode_plain(__version__)},'
                         f'"code":{encode_plain(code)},'
                         f'"packages":{canonical_json(package_versions(info))},"run":')
        self.key_tail = (f',"seed_stream":{encode_plain(SEED_STREAM)},'
                         f'"solver_version":{encode_plain(info.version)}}}')

    def name(self, map_digest: str, seed: int | None) -> tuple[str, int | None]:
        """Return (run key, solver seed) of the run on `map_digest` with seed index `seed`."""
        identity_text = (f'{{"map":{encode_plain(map_digest)},"params":{self.params},'
                         f'"seed":{encode_plain(seed)},"solver":{self.solver}}}')
        h = hashlib.sha256(identity_text.encode("ascii"))
        identity = h.hexdigest()
        key = hashlib.sha256((self.key_head + encode_plain(identity) + self.key_tail)
                             .encode("ascii")).hexdigest()
        solver_seed = None if seed is None else int.from_bytes(h.digest()[:8], "big") >> 1
        return key, solver_seed


class _Planner:
    """Resolve conditions once each, loading each map once, registering every request."""

    def __init__(self, seeds_override: int | None) -> None:
        self.seeds_override = seeds_override
        self.requests: dict[str, RunRequest] = {}
        self.maps: dict[str, Any] = {}
        self._map_cache: dict[tuple[str, str], tuple[Any, str, str]] = {}
        self._fingerprints: dict[str, str] = {}

    def load_map(self, domain: registry.DomainInfo, spec: Any) -> tuple[Any, str, str]:
        """Return (map object, digest, label) of a map spec, loading it once."""
        ck = (domain.name, canonical_json(spec))
        if ck not in self._map_cache:
            obj = domain.load_map(spec)
            d = domain.map_digest(obj)
            # Cache keys, shared runs and the report's maps all go by the digest: one that is
            # not a text (a constant 42, say) would merge different instances unnoticed.
            if not isinstance(d, str) or not d:
                raise PluginError(f"'map_digest' of domain {domain.name} must return a "
                                  f"non-empty string, a hash of the instance (got {d!r:.40})")
            self._map_cache[ck] = (obj, d, str(domain.map_label(spec)))
            self.maps.setdefault(d, obj)
        return self._map_cache[ck]

    def resolve(self, name: str, cond: Any, claim: Any,
                override: dict[str, Any] | None = None,
                request: bool = True) -> ResolvedCondition:
        """Resolve one condition (with parameter overrides); register its requests if asked."""
        info = plugins.get_solver(cond.solver)
        domain = plugins.get_domain(info.domain)
        params = _normalized(info, {**dict(info.defaults), **cond.params, **(override or {})})
        if info.deterministic:
            seeds: list[int | None] = [None]  # seeds are ignored: one run per map
        else:
            n = (self.seeds_override or cond.seeds or claim.seeds
                 or plugins.default_seeds(info.domain))
            seeds = list(range(n))
        rc = ResolvedCondition(name, cond.solver, info, params, frozenset(cond.params), [], [],
                               [], seeds, source=name)
        namer = _RunNamer(info, params, self._fingerprint(info))
        for spec in cond.instances:
            _, d, label = self.load_map(domain, spec)
            rc.maps.append(spec)
            rc.labels.append(label)
            rc.digests.append(d)
            per_map = []
            for s in seeds:
                key, solver_seed = namer.name(d, s)
                per_map.append(key)
                if request and key not in self.requests:
                    self.requests[key] = RunRequest(key, cond.solver, spec, label, d, params, s,
                                                    solver_seed)
            rc.keys.append(per_map)
        return rc

    def _fingerprint(self, info: registry.SolverInfo) -> str:
        """Return `solver_fingerprint(info)`, worked out once per solver per plan."""
        if info.name not in self._fingerprints:
            self._fingerprints[info.name] = solver_fingerprint(info)
        return self._fingerprints[info.name]

    def with_params(self, rc: ResolvedCondition, claim: Any, name: str,
                    override: dict[str, Any]) -> ResolvedCondition:
        """Return a copy of a resolved condition with some parameters replaced."""
        source = rc.source or rc.name
        cond = claim.conditions[source]
        out = self.resolve(source, cond, claim, {**_overrides(rc, cond), **override})
        out.name = name
        return out


def _normalized(info: registry.SolverInfo, params: dict[str, Any]) -> dict[str, Any]:
    """Return the parameters each in its declared type's form (`2` as `2.0` for a float)."""
    floats = {p.name: p for p in info.params if p.type is float}  # only a float changes form
    if not floats:
        return params
    return {key: floats[key].normalize(value) if key in floats else value
            for key, value in params.items()}


def _overrides(rc: ResolvedCondition, cond: Any) -> dict[str, Any]:
    """Return the parameters of a resolved condition that differ from its claim file's."""
    base = _normalized(rc.info, {**dict(rc.info.defaults), **cond.params})
    return {k: v for k, v in rc.params.items() if base.get(k) != v}


def _block_samples(planner: _Planner, claim: Any, block: Any,
                   base: dict[str, ResolvedCondition]) -> dict[str, ResolvedCondition]:
    """Return the conditions a block reads, by the sample name `evaluate_block` expects."""
    if block.kind == "sensitivity":
        rc = base[block.condition]
        p, (sx, sy) = block.parameter, block.settings
        return {
            "x": planner.with_params(rc, claim, f"{rc.name} ({p}={sx!r})", {p: sx}),
            "y": planner.with_params(rc, claim, f"{rc.name} ({p}={sy!r})", {p: sy}),
        }
    return {n: base[n] for n in conditions_read(block)}


def plan(claims: Sequence[LoadedClaim], *, seeds: int | None = None,
         sensitivity: bool = False) -> Plan:
    """Turn claims into deduplicated run requests and per-claim evaluation plans."""
    if seeds is not None and not 1 <= seeds <= 1000:
        raise UsageError(f"'--seeds' must be between 1 and 1000 (got {show(seeds)})")
    planner = _Planner(seeds)
    # A figure of `scope: all` or `claims:` draws other claims' conditions: then every
    # claim's are drawn. Otherwise a condition no block reads is only its own figures'.
    across = any(f.options.get("scope") == "all" or "claims" in f.options
                 for lc in claims for f in lc.spec.figures)
    out: list[ClaimPlan] = []
    for lc in claims:
        claim = lc.spec
        drawn = across or bool(claim.figures)
        read = {n for _, block in blocks(claim) for n in conditions_read(block)}
        try:
            base = {name: planner.resolve(name, cond, claim, request=drawn or name in read)
                    for name, cond in claim.conditions.items()}
            samples = [_block_samples(planner, claim, block, base) for _, block in blocks(claim)]
            cp = ClaimPlan(lc, samples, conditions=base, drawn=drawn)
            cp.variants = plan_variants(cp, planner, sensitivity=sensitivity)
        except Exception as exc:  # a map or solver that fails at planning: this claim only
            cp = ClaimPlan(lc, [], error=described(exc))
        out.append(cp)
    return Plan(out, planner.requests, planner.maps, seeds)


@dataclass
class Variant:
    """The claim re-evaluated with some conditions replaced (matched baseline, a choice)."""

    kind: str  # "matched_baseline" | "fragile_spec"
    label: str
    replace: list[dict[str, Any]]  # per block: sample name -> ResolvedCondition
    meta: dict[str, Any] = field(default_factory=dict)
    blocks: list[int] | None = None  # block indexes evaluated; None: all


def capabilities(rc: Any) -> dict[str, Any]:
    """Return the declared capabilities of a resolved condition's solver with its params.

    A capabilities function that raises is a defect of its plugin, refused in one line:
    read as "declares nothing" it made up a baseline mismatch against every baseline that
    declares something.
    """
    try:
        return dict(rc.info.capabilities(dict(rc.params)) or {})
    except Exception as exc:
        raise PluginError(f"'capabilities' of solver {rc.solver} must answer for its "
                          f"parameters (got {described(exc)})") from exc


def capability_differences(method: Any, baseline: Any) -> dict[str, tuple[Any, Any]]:
    """Return capability -> (method's, baseline's) for every capability that differs."""
    cm, cb = capabilities(method), capabilities(baseline)
    return {k: (cm.get(k), cb.get(k)) for k in sorted(set(cm) | set(cb))
            if cm.get(k) != cb.get(k)}


def mismatched_capabilities(method: Any, baseline: Any, contrast: Iterable[str] = ()
                            ) -> dict[str, tuple[Any, Any]]:
    """Return the capability differences that make a comparison unfair, as (method's, baseline's).

    Not a difference the claim compares on purpose (its `contrast`, e.g. `[model]` for a
    learner against a planner), and none when method and baseline are one solver under
    different parameters: that comparison is an ablation of those parameters (A*(4)
    against A*(8) is about the action set), so matching them would compare it with itself.
    """
    if method.solver == baseline.solver:
        return {}
    on_purpose = set(contrast)
    return {k: v for k, v in capability_differences(method, baseline).items()
            if k not in on_purpose}


def contrast_of(claim: Any) -> tuple[str, ...]:
    """Return the capabilities a claim compares on purpose (its `contrast`)."""
    return tuple(getattr(claim, "contrast", None) or ())


def matched_override(method: Any, baseline: Any, contrast: Iterable[str] = ()
                     ) -> dict[str, Any] | None:
    """Return the baseline parameters that match the method's capabilities, or None.

    Only the mismatched capabilities are matched: never the claim's contrast, never an
    ablation's parameters, and never with a value the baseline's own declaration refuses
    (a baseline that cannot take the method's setting has no matched form).
    """
    diffs = mismatched_capabilities(method, baseline, contrast)
    override = {k: m for k, (m, _) in diffs.items()
                if k in baseline.info.defaults and m is not None}
    if not override:
        return None
    declared = {k: baseline.info.param(k) for k in override}
    if any(d is not None and d.check(override[k]) is not None for k, d in declared.items()):
        return None
    trial = type(baseline)(**{**baseline.__dict__, "params": {**baseline.params, **override}})
    after = capabilities(trial)
    if any(after.get(k) != v for k, v in override.items()):
        return None  # the parameter exists but does not control that capability
    return override


def plan_variants(cp: Any, planner: Any, *, sensitivity: bool = False) -> list[Any]:
    """Return the variants a claim needs: matched baselines, and choices under --sensitivity."""
    claim = cp.claim.spec
    out: list[Any] = []
    claim_blocks = blocks(claim)
    for i, (label, block) in enumerate(claim_blocks):
        if block.kind != "comparison":
            continue
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        method = cp.samples[i][block.method]
        replace, meta = {}, {}
        for name in names:
            base = cp.samples[i][name]
            override = matched_override(method, base, contrast_of(claim))
            if override is None:
                continue
            replace[name] = planner.with_params(base, claim, f"{name} (matched)", override)
            meta[name] = {"solver": base.solver, "override": override}
        if replace:
            per_block = [replace if j == i else {} for j in range(len(claim_blocks))]
            out.append(Variant("matched_baseline", f"{label}: matched baseline", per_block,
                               {"block": label, "baselines": meta}, blocks=[i]))
    if sensitivity:
        out.extend(_choice_variants(cp, planner))
    return out


def _choice_variants(cp: Any, planner: Any) -> list[Any]:
    """Return one variant per (unstated choice, alternative) that can change the claim.

    A block's condition is re-run under an alternative only when the alternative can
    change the block's metric for that condition's solver (`_takes`) and the block's
    verdict can depend on that condition's runs (`_decidable`); a variant that would re-run
    nothing is not made: its verdict is the claim's own, known unrun.
    """
    claim = cp.claim.spec
    claim_blocks = blocks(claim)
    domains = sorted({rc.info.domain for per in cp.samples for rc in per.values()})
    out = []
    for dname in domains:
        for choice in plugins.choices(dname):
            for alt in choice.alternatives:
                per_block: list[dict[str, Any]] = []
                fresh = False  # some stochastic condition re-run, on seeds of its own
                for (_, block), conds in zip(claim_blocks, cp.samples, strict=True):
                    swapped = {}
                    for sname, rc in conds.items():
                        pinned = choice.name in rc.pinned or (
                            block.kind == "sensitivity" and block.parameter == choice.name)
                        if (pinned or not _takes(rc, choice, alt, block.metric)
                                or not _decidable(block, rc)):
                            continue
                        if choice.name in rc.info.rescore:
                            swapped[sname] = _rescored(rc, {choice.name: alt})
                        else:
                            swapped[sname] = planner.with_params(rc, claim, rc.name,
                                                                 {choice.name: alt})
                            fresh = fresh or not rc.info.deterministic
                    per_block.append(swapped)
                if not any(per_block):
                    continue
                meta = {"choice": choice.name, "value": choice.value, "alternative": alt,
                        "reason": choice.reason, "fresh_seeds": fresh}
                try:
                    unmatched = next((f"not comparable: {why}" for (_, block), conds, swapped
                                      in zip(claim_blocks, cp.samples, per_block, strict=True)
                                      if (why := _unmatched(block, conds, swapped, claim))
                                      is not None), None) or _rule_broken(per_block)
                except PluginError as exc:  # the alternative's fault, not the claim's
                    unmatched = str(exc)
                if unmatched is not None:  # nothing to run: it cannot be evaluated
                    per_block = [{} for _ in claim_blocks]
                    meta["unrunnable"] = unmatched
                out.append(Variant("fragile_spec", f"{choice.name}={alt!r}", per_block, meta))
    return out


def _rule_broken(per_block: list[dict[str, Any]]) -> str | None:
    """Return why an alternative's runs would break their solver's rules, else None.

    A choice's alternative is checked against its parameter's declaration, not against the
    claim's other parameters: `lo: 5` beside a claim's `hi: 2` ran to negative widths and
    read as reproduced (found from outside). Such a variant is not run, and says why.
    """
    for swapped in per_block:
        for name, rc in swapped.items():
            try:
                broken = rc.info.rules_broken(rc.params)
            except Exception as exc:  # plugin code: the plugin's defect, said in one line
                raise PluginError(f"'{rc.info.name}' must declare a check_params that returns "
                                  f"its problems (got {type(exc).__name__}: {exc})") from exc
            if broken:
                key, expected, got = broken[0]
                return (f"not runnable: under it {name} ({rc.info.name}) breaks its rule "
                        f"'{key}' must be {expected} (got {got}) (not run)")
    return None


def _compared(block: Any) -> list[tuple[str, str]]:
    """Return the (method, baseline) or (a, b) sample names a block compares."""
    if block.kind == "comparison":
        names = [block.baseline] if isinstance(block.baseline, str) else list(block.baseline)
        return [(block.method, b) for b in names]
    if block.kind == "significance":
        return [(block.a, block.b)]
    return []


def _named(name: str, conds: dict[str, Any]) -> str:
    """Return a sample's name, with its solver's where the two differ."""
    solver = conds[name].solver
    return name if name == solver else f"{name} ({solver})"


def _unmatched(block: Any, conds: dict[str, Any], swapped: dict[str, Any], claim: Any
               ) -> str | None:
    """Return why an alternative would make `block` compare unlike conditions, else None.

    An alternative applies only to the solvers that have its parameter. Where it changes a
    capability of one side of a comparison that the other side, unable to take it, keeps
    (a rule of the environment one solver has a parameter for and the other lives under
    fixed), the two sides would no longer be alike, and a flip would measure that, not the
    choice: such a variant is not run, and says why.
    """
    contrast = contrast_of(claim)
    for x, y in _compared(block):
        if x not in swapped and y not in swapped:
            continue
        before = mismatched_capabilities(conds[x], conds[y], contrast)
        after = mismatched_capabilities(swapped.get(x, conds[x]), swapped.get(y, conds[y]),
                                        contrast)
        for cap, (vx, vy) in after.items():
            if cap in before:
                continue
            stuck = y if x in swapped else x
            return (f"under it {_named(x, conds)} has {cap} {vx!r} and {_named(y, conds)} "
                    f"{vy!r}: {conds[stuck].solver} cannot take the alternative, so the "
                    f"comparison would measure the difference in {cap}, not the choice "
                    f"(not run)")
    return None


def _rescored(rc: Any, override: dict[str, Any]) -> Any:
    """Return a condition that reads `rc`'s own runs scored under `override` (no new runs).

    For a parameter the solver can re-score a finished run under (`SolverInfo.rescore`):
    the alternative is read on the same runs, with the same seeds, so the variant differs
    from the claim in that choice alone and not in a fresh draw of every run.
    """
    return type(rc)(**{**rc.__dict__, "params": {**rc.params, **override},
                       "rescore": {**rc.rescore, **override}})


#: Block kinds decided by an interval against a band: a stochastic condition with a single
#: run per map gives no interval (`verdict._ci`), so such a block is inconclusive whatever
#: that run returns.
_BY_INTERVAL = frozenset({"value", "comparison", "sensitivity"})


def _decidable(block: Any, rc: Any) -> bool:
    """Return whether `block`'s verdict can depend on the values of condition `rc`'s runs.

    Not when the block is decided by an interval and `rc` is one run per map of a
    stochastic solver: no spread, no interval, inconclusive under every alternative (the
    50×50 Q-learning run of the scaling study), so re-running it would decide nothing.
    """
    return not (block.kind in _BY_INTERVAL and not rc.info.deterministic
                and len(rc.seeds) < 2)


def _takes(rc: Any, choice: Any, alt: Any, metric: str | None) -> bool:
    """Return whether setting `choice` to `alt` can change `metric` of condition `rc`.

    Not when the choice is another solver's (`Choice.solvers`), the solver has no such
    parameter, or its declaration says the metric cannot change (`Param.affects`,
    `Param.used_when`); a run the alternative cannot change would only redraw its seed.
    """
    info = rc.info
    if choice.name not in info.defaults or not choice.applies_to(info.name):
        return False
    param = info.param(choice.name)
    if param is None or metric is None:
        return True
    return param.can_change(metric, rc.params, {**rc.params, choice.name: alt})
