"""Property tests of the exact evaluator (``exact.rms``), with candidates from three sources:

1. the positive-real families of degree 1-4 (``physics.positive_real.PositiveRealFamily``): the strut
   level with the car's k_r as static spring (``configs/bound.yaml``'s strut rows) and without, the
   network level in both layouts, each coordinate drawn from its search box (``bounds()``: the zero
   floor, the floor ``upper 10^-decades``, the upper bound, log-uniform between) and also log-uniform
   down to 1e-17 of the upper bound; the ``coefficients`` parametrisation (network level) gives non-PR,
   even unstable, candidates;
2. the 65 enumerated networks of the structure search (``structures.enumerate_structures
   ("L=1,C=1,R=0..3")``, SEARCH.md) in both layouts, b = 308 or 30 kg, c_r fixed or tuned in
   [0.1, 10] kN s/m, element values as the search draws them (Eq. 16 per kind, log with 4 decades and
   an exact-zero floor), some exactly 0 and some at their bounds;
3. the paper's networks (``library.NETWORKS``) in both layouts on the paper's car, at Table 2's values
   or drawn within Eq. 16.

Roads: the paper's (ISO class C, filtered, wheelbase delay): 20 km/h (the optimisation road), 20 m/s,
and the calibration road (20 m/s, scale 2.30622, coherence 0.99619).

* A (batch independence): a candidate's RMS alone equals its RMS inside a batch of 1-64 others of the
  same car to 1e-9 relative (1e-7 where the evaluator says it re-solved it by its robust route:
  :func:`batch_rtol`), or both are non-finite.
* B (second method): where the independent solve of ``tests/exact_reference.py`` is well conditioned
  (its module docstring defines it), the RMS agrees with it to 1e-8 relative.
* C: an unstable or marginal candidate has a non-finite RMS on every output its unstable part drives;
  no RMS is exactly 0 where the passive car's is > 0.

Examples per property: ``SUSPBENCH_FUZZ_EXAMPLES`` (``make fuzz``: 1000, random); unset (``make
test``): :data:`SMALL_EXAMPLES`, derandomized, no example database (reproducible in CI). Each failure
prints the candidate (source, netlist or family, layout, values, road) through ``hypothesis.note``.

Known answers (not fuzzed): the exactly shorted port is the passive strut; a Q ~ 1800 strut mode; a
defective strut mode (two identical parallel branches), a car mode exactly on the road pole, and a
cancelled strut mode exactly on a car mode.
"""

from __future__ import annotations

import functools
import math
import os
import warnings
from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, given, note, settings
from hypothesis import strategies as st

from suspbench.paper import PAPER_VALUES
from suspbench.physics import exact, library, structures
from suspbench.physics.metrics import METRICS
from suspbench.physics.netlist import parse_netlist
from suspbench.physics.positive_real import PositiveRealFamily
from suspbench.physics.road import ISO_CLASSES, RoadSpec, resolve_delay
from suspbench.physics.vehicle import PAPER_VEHICLE, build_car, passive_car
from tests import exact_reference as ref

V = PAPER_VEHICLE
SMALL_EXAMPLES = 60
_ENV = os.environ.get("SUSPBENCH_FUZZ_EXAMPLES")
FUZZ = settings(
    max_examples=int(_ENV) if _ENV else SMALL_EXAMPLES,
    deadline=None,
    derandomize=_ENV is None,
    database=None if _ENV is None else settings.default.database,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    print_blob=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink],  # no slow "explain"
)

#: property A's tolerance where neither run re-solved the member, and where one of them did
BATCH_RTOL = 1e-9
BATCH_RTOL_RESOLVED = 1e-7
#: property B's tolerance (a well-conditioned reference solve)
REFERENCE_RTOL = 1e-8
#: known-answer (iii): repeated / defective modes
DEFECTIVE_RTOL = 1e-7
#: a hidden mode exactly on a visible one: the modal route's accuracy there (see the test)
MIXED_PAIR_RTOL = 1e-6


# ------------------------------------------------------------------------------------- roads
def _road(speed, coherence=0.0, scale=1.0) -> RoadSpec:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return RoadSpec(
            model="filtered",
            gd0=ISO_CLASSES["C"],
            speed=speed,
            coherence=coherence,
            scale=scale,
            delay=resolve_delay("wheelbase", V, speed),
        )


ROADS = {
    "class C, 20 km/h (optimisation)": _road(20 / 3.6),
    "class C, 20 m/s": _road(20.0),
    "class C, 20 m/s, calibration (scale 2.30622, coherence 0.99619)": _road(20.0, 0.99619, 2.30622),
}
PAPER_ROAD = ROADS["class C, 20 km/h (optimisation)"]


# ------------------------------------------------------------------------------- candidates
@dataclass(frozen=True)
class Coord:
    """One tuned value: exact zero allowed (``zero``), floor, upper; ``deep``: also log-uniform down to
    1e-17 of the upper bound."""

    name: str
    lower: float
    floor: float
    upper: float
    zero: bool = True
    deep: bool = False

    def value(self, choice: int, u: float) -> float:
        """The value for a (choice in 0..19, u in [0, 1]) draw: mostly log-uniform in [floor, upper];
        1/20 each exactly 0, the floor, the upper bound (and, ``deep``, 1/20 log-uniform down to 1e-17
        of it). Shrinks towards the upper bound (u = 0)."""
        lo, hi = math.log10(self.floor), math.log10(self.upper)
        if choice == 19 and self.zero:
            return 0.0
        if choice == 18:
            return self.upper
        if choice == 17:
            return self.floor
        if choice == 16 and self.deep:
            lo = hi - 17.0
        return 10.0 ** (hi + (lo - hi) * u)


@dataclass(frozen=True, repr=False)
class Kind:
    """A car whose tuned values are the candidates (one batch = one kind)."""

    source: str  # "positive_real", "structure", "paper"
    label: str  # the family or netlist, the layout, the vehicle
    key: tuple
    coords: tuple[Coord, ...]
    fixed: tuple[tuple[str, float], ...] = ()  # a value set always used (Table 2), drawn with choice

    def __repr__(self) -> str:
        return f"Kind({self.label!r})"

    def car(self):
        return _car(self.key)

    def draw_member(self, choices, us) -> dict[str, float]:
        return {c.name: c.value(int(k), float(u)) for c, k, u in zip(self.coords, choices, us, strict=True)}

    def describe(self, member: dict[str, float], road_name: str) -> str:
        vals = ", ".join(f"{k}={v!r}" for k, v in member.items())
        return f"[{self.source}] {self.label} | values: {vals} | road: {road_name}"


@functools.cache
def _car(key):
    kind = key[0]
    if kind == "pr_strut":
        _, degree, static = key
        fam = PositiveRealFamily(degree, level="strut", static_stiffness=V.kr if static else 0.0)
        return build_car(V, fam, None, {})
    if kind == "pr_network":
        _, degree, layout, parametrisation = key
        fam = PositiveRealFamily(degree, level="network", parametrisation=parametrisation)
        return build_car(V, layout, fam, {})
    if kind == "netlist":
        _, netlist, layout, b = key
        return build_car(replace(V, b=b), layout, parse_netlist(netlist, port=("a", "b")), {})
    raise ValueError(key)


def _family_coords(fam: PositiveRealFamily) -> tuple[Coord, ...]:
    out = []
    for name, (lo, hi, dec) in fam.bounds().items():
        out.append(Coord(name, lo, hi * 10.0**-dec, hi, zero=lo == 0.0, deep=True))
    return tuple(out)


#: Eq. 16 per kind (config.schema.KIND_BOUNDS) and the search space's default 4 decades
KIND_BOUNDS = {"R": 5000.0, "L": 100e-3, "C": 10e-3}
DECADES = 4.0
C_BOUNDS = (100.0, 10_000.0)


def _element_coords(names, tune_c: bool) -> tuple[Coord, ...]:
    out = [Coord(n, 0.0, KIND_BOUNDS[n[0]] * 10**-DECADES, KIND_BOUNDS[n[0]]) for n in names]
    if tune_c:
        out.append(Coord("c", C_BOUNDS[0], C_BOUNDS[0], C_BOUNDS[1], zero=False))
    return tuple(out)


def _kinds() -> list[Kind]:
    kinds = []
    for degree in (1, 2, 3, 4):
        for static in (True, False):
            fam = PositiveRealFamily(degree, level="strut", static_stiffness=V.kr if static else 0.0)
            label = f"{fam.label} strut level ({'k_r static spring' if static else 'free strut'})"
            kinds.append(Kind("positive_real", label, ("pr_strut", degree, static), _family_coords(fam)))
        for layout in ("series", "parallel"):
            for par in ("factors", "coefficients"):
                if par == "coefficients" and layout == "parallel":
                    continue
                fam = PositiveRealFamily(degree, level="network", parametrisation=par)
                kinds.append(
                    Kind(
                        "positive_real",
                        f"{fam.label} network level ({par}), {layout} layout",
                        ("pr_network", degree, layout, par),
                        _family_coords(fam),
                    )
                )
    for s in structures.enumerate_structures("L=1,C=1,R=0..3"):
        names = tuple(e.name for e in s.to_netlist().elements)
        for layout in ("series", "parallel"):
            for b in (308.0, 30.0):
                for tune_c in (False, True):
                    label = (
                        f"structure {s.id} ({s.netlist.strip().replace(chr(10), '; ')}), {layout} layout, "
                        f"b = {b:g} kg, c_r {'tuned' if tune_c else 'fixed'}"
                    )
                    kinds.append(
                        Kind(
                            "structure",
                            label,
                            ("netlist", s.netlist, layout, b),
                            _element_coords(names, tune_c),
                        )
                    )
    for name, nd in library.NETWORKS.items():
        names = tuple(e.name for e in parse_netlist(nd.netlist, port=nd.port).elements)
        for layout in ("series", "parallel"):
            kinds.append(
                Kind(
                    "paper",
                    f"{name} ({nd.netlist.strip().replace(chr(10), '; ')}), {layout} layout, the paper's car",
                    ("netlist", nd.netlist, layout, V.b),
                    _element_coords(names, False),
                    fixed=tuple(sorted(PAPER_VALUES[name].items())),
                )
            )
    return kinds


KINDS = _kinds()
SOURCES = {src: [k for k in KINDS if k.source == src] for src in ("positive_real", "structure", "paper")}


@st.composite
def members(draw, kind: Kind):
    """One member's values: Table 2's (paper kinds, 1 in 4) or a draw of every coordinate."""
    if kind.fixed and draw(st.integers(0, 3)) == 0:
        return dict(kind.fixed)
    n = len(kind.coords)
    choices = draw(st.lists(st.integers(0, 19), min_size=n, max_size=n))
    us = draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
    return kind.draw_member(choices, us)


def random_members(kind: Kind, rng: np.random.Generator, count: int) -> list[dict[str, float]]:
    """``count`` members drawn like :func:`members`, from a numpy generator (the batch's others)."""
    out = []
    for _ in range(count):
        if kind.fixed and rng.integers(4) == 0:
            out.append(dict(kind.fixed))
        else:
            n = len(kind.coords)
            out.append(kind.draw_member(rng.integers(0, 20, n), rng.random(n)))
    return out


kinds = st.sampled_from(list(SOURCES)).flatmap(lambda src: st.sampled_from(SOURCES[src]))
road_names = st.sampled_from(list(ROADS))


def _params(batch: list[dict[str, float]]) -> dict[str, np.ndarray]:
    return {k: np.array([m[k] for m in batch], dtype=float) for k in batch[0]}


def evaluate(kind: Kind, road: RoadSpec, batch: list[dict[str, float]]) -> dict[str, np.ndarray]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            return exact.rms(kind.car(), road, _params(batch))


# ------------------------------------------------------------------------- the tolerance of A
def resolved_members(car, road, params) -> np.ndarray | None:
    """(B,) bool: the members the evaluator says it re-solved by its robust route; None if the evaluator
    does not say. Today: ``exact._variances_flagged``'s second value (``part_variance``'s ``fell_back``);
    the rewrite's public flag, once it exists, goes in the names tried here."""
    for name in ("variances_flagged", "_variances_flagged"):
        fn = getattr(exact, name, None)
        if fn is None:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with np.errstate(all="ignore"):
                res = fn(car, road, params)
        if isinstance(res, tuple) and len(res) == 2:
            return np.asarray(res[1], dtype=bool).reshape(-1)
    return None


def batch_rtol(resolved_alone: bool | None, resolved_in_batch: bool | None) -> float:
    """Property A's relative tolerance for one member: 1e-9, or 1e-7 where either evaluation (alone, in
    the batch) re-solved it by the robust route. ``None``: the evaluator does not say (strict)."""
    return BATCH_RTOL_RESOLVED if (resolved_alone or resolved_in_batch) else BATCH_RTOL


def _mismatches(a: dict, b: dict, ia: int, ib: int, rtol: float) -> list[str]:
    """Metrics where a[ia] and b[ib] differ by more than rtol relative (non-finite agrees only with
    non-finite)."""
    bad = []
    for m in METRICS:
        x, y = float(a[m][ia]), float(b[m][ib])
        fx, fy = math.isfinite(x), math.isfinite(y)
        if fx != fy or (fx and abs(x - y) > rtol * max(abs(x), abs(y))):
            bad.append(f"{m}: {x!r} vs {y!r} (rel {abs(x - y) / max(abs(x), abs(y), 1e-300):.3g})")
    return bad


# ------------------------------------------------------------------------------- property A
@pytest.mark.fuzz
@FUZZ
@given(
    kind=kinds,
    road_name=road_names,
    target=st.data(),
    seed=st.integers(0, 2**32 - 1),
    others=st.integers(1, 64),
    where=st.floats(0.0, 1.0),
)
def test_batch_independence(kind, road_name, target, seed, others, where):
    member = target.draw(members(kind), label="candidate")
    road = ROADS[road_name]
    rest = random_members(kind, np.random.default_rng(seed), others)
    pos = min(int(where * (others + 1)), others)
    batch = rest[:pos] + [member] + rest[pos:]
    note(kind.describe(member, road_name))
    note(f"batch: {others} others from numpy seed {seed}, candidate at index {pos}")
    alone = evaluate(kind, road, [member])
    inb = evaluate(kind, road, batch)
    bad = _mismatches(alone, inb, 0, pos, BATCH_RTOL)
    if bad:  # ask the evaluator which runs re-solved the member (only now: it costs a second solve)
        car = kind.car()
        fa = resolved_members(car, road, _params([member]))
        fb = resolved_members(car, road, _params(batch))
        rtol = batch_rtol(None if fa is None else bool(fa[0]), None if fb is None else bool(fb[pos]))
        note(
            f"re-solved alone: {None if fa is None else bool(fa[0])}, in the batch: "
            f"{None if fb is None else bool(fb[pos])} -> rtol {rtol:g}"
        )
        bad = _mismatches(alone, inb, 0, pos, rtol)
        assert not bad, f"{kind.describe(member, road_name)}\nalone vs in batch: " + "; ".join(bad)
    event(f"source: {kind.source}")


# ------------------------------------------------------------------------------- property B
@pytest.mark.fuzz
@FUZZ
@given(kind=kinds, road_name=road_names, data=st.data())
def test_agrees_with_the_reference(kind, road_name, data):
    member = data.draw(members(kind), label="candidate")
    road = ROADS[road_name]
    note(kind.describe(member, road_name))
    got = evaluate(kind, road, [member])
    with np.errstate(all="ignore"):
        want, (verdict,) = ref.reference_rms(kind.car(), road, _params([member]))
    note(f"reference verdict: {verdict}")
    if not verdict.well_conditioned:
        reasons = sorted({r for p in verdict.parts if not p.weight_zero for r in p.reasons})
        event("reference not well conditioned, skipped: " + ", ".join(reasons))
        return
    event(f"compared: {kind.source}")
    bad = _mismatches(got, want, 0, 0, REFERENCE_RTOL)
    assert not bad, f"{kind.describe(member, road_name)}\nexact vs reference: " + "; ".join(bad)


# ------------------------------------------------------------------------------- property C
@functools.cache
def _passive_rms(road_name: str) -> dict[str, float]:
    return {k: float(v[0]) for k, v in exact.rms(passive_car(), ROADS[road_name]).items()}


def _both_sides(name: str) -> set[str]:
    """A left-side output of the symmetric split and its mirror (the right-side one)."""
    if name[:4] in ("sws_", "dtl_") and name[4] == "l":
        return {name, name[:4] + "r" + name[5:]}
    return {name}


def check_stability_and_zero(kind: Kind, road_name: str, member: dict[str, float], got=None):
    """Property C for one member: (violations, the reference verdict). An output that an unstable or
    marginal mode reaches (controllable from the road, observable in it: ``PartVerdict.diverging``), or
    any output of an unrealisable member, must not be finite; no output may be exactly 0 where the
    passive car's is > 0."""
    road = ROADS[road_name]
    got = evaluate(kind, road, [member]) if got is None else got
    with np.errstate(all="ignore"):
        _, (verdict,) = ref.reference_variances(kind.car(), road, _params([member]))
    out = []
    must_fail: set[str] = set()
    for p in verdict.parts:
        if p.bad:
            must_fail |= set(METRICS)
        elif not p.weight_zero:
            for name in p.diverging:
                must_fail |= _both_sides(name)
    for m in sorted(must_fail):
        if math.isfinite(float(got[m][0])):
            out.append(f"{m} = {float(got[m][0])!r} finite, but an unstable/marginal mode reaches it")
    passive = _passive_rms(road_name)
    for m in METRICS:
        if passive[m] > 0 and float(got[m][0]) == 0.0:
            out.append(f"{m} = 0 exactly (passive {passive[m]!r})")
    return out, verdict


@pytest.mark.fuzz
@FUZZ
@given(kind=kinds, road_name=road_names, data=st.data())
def test_unstable_is_never_finite_and_nothing_is_exactly_zero(kind, road_name, data):
    member = data.draw(members(kind), label="candidate")
    note(kind.describe(member, road_name))
    bad, verdict = check_stability_and_zero(kind, road_name, member)
    note(f"reference verdict: {verdict}")
    event("unstable/marginal" if (verdict.unstable or verdict.marginal) else "stable")
    assert not bad, kind.describe(member, road_name) + "\n" + "; ".join(bad)


# ------------------------------------------------------------------------------ known answers
def _assert_rel(got: dict, want: dict, rtol: float, label: str, ig: int = 0, iw: int = 0):
    bad = _mismatches(got, want, ig, iw, rtol)
    assert not bad, f"{label}: " + "; ".join(bad)


SHORT_NETLIST = "R1 a c\nR2 b c\nL1 a d\nC1 c d\n"
SHORT_C = 3138.6
#: (L1, C1) of the shorted-port cases: Table 2 (a)'s, both at their Eq. 16 floors, both at their upper
#: bounds, and each exactly 0
SHORT_LC = [(18.8e-3, 8e-3), (1e-5, 1e-6), (0.1, 0.01), (0.0, 8e-3), (18.8e-3, 0.0)]


@pytest.mark.parametrize("road_name", list(ROADS)[:2])
@pytest.mark.parametrize(("L1", "C1"), SHORT_LC)
def test_shorted_port_is_the_passive_strut(L1, C1, road_name):
    """R1 = R2 = 0 shorts the port (a = c = b): the mechatronic element is rigid, and the series layout
    k_r || [c_r in series with (b || rigid)] is the passive strut k_r || c_r."""
    road = ROADS[road_name]
    car = build_car(V, "series", parse_netlist(SHORT_NETLIST, port=("a", "b")), {})
    params = {"R1": [0.0], "R2": [0.0], "L1": [L1], "C1": [C1], "c": [SHORT_C]}
    got = exact.rms(car, road, {k: np.array(v) for k, v in params.items()})
    want = exact.rms(passive_car(replace(V, cr=SHORT_C)), road)
    _assert_rel(got, want, 1e-9, f"shorted port, L1 = {L1}, C1 = {C1}, c_r = {SHORT_C}")


def test_shorted_port_is_the_passive_strut_in_one_batch():
    car = build_car(V, "series", parse_netlist(SHORT_NETLIST, port=("a", "b")), {})
    params = {
        "R1": np.zeros(len(SHORT_LC)),
        "R2": np.zeros(len(SHORT_LC)),
        "L1": np.array([lc[0] for lc in SHORT_LC]),
        "C1": np.array([lc[1] for lc in SHORT_LC]),
        "c": np.full(len(SHORT_LC), SHORT_C),
    }
    got = exact.rms(car, PAPER_ROAD, params)
    want = exact.rms(passive_car(replace(V, cr=SHORT_C)), PAPER_ROAD)
    for i, lc in enumerate(SHORT_LC):
        _assert_rel(got, want, 1e-9, f"shorted port in a batch, (L1, C1) = {lc}", ig=i)


#: a Q ~ 1800 strut resonance (0.006 Hz wide at 10.5 Hz; tests/test_exact.py's SHARP_A)
SHARP_A = {"C1": 5.40301e-3, "L1": 42.3067e-3, "R1": 0.0, "R2": 4983.5, "R3": 0.0}


@pytest.mark.parametrize("road_name", list(ROADS))
def test_lightly_damped_strut_mode_agrees_with_the_reference(road_name):
    road = ROADS[road_name]
    car = build_car(V, "series", "bridge_a", SHARP_A)
    lam = exact.modes(car)[0]
    q = np.max(np.abs(lam) / (2 * np.abs(lam.real)))
    assert 1000 < q < 3000, q  # the case is what it says
    got = exact.rms(car, road)
    want, (verdict,) = ref.reference_rms(car, road)
    assert verdict.well_conditioned, str(verdict)
    _assert_rel(got, want, REFERENCE_RTOL, f"Q = {q:.0f} strut mode")


def _defective_cases():
    """(label, car, params): cars with a repeated or defective mode."""
    out = []
    # two identical parallel R-L branches: Y_e = 2 (R + s L) / (R + s L)^2, the unreduced double pole a
    # Jordan block of the strut's companion realisation (a defective mode)
    twin = parse_netlist("R1 a c\nL1 c b\nR2 a d\nL2 d b\n", port=("a", "b"))
    for layout in ("series", "parallel"):
        car = build_car(V, layout, twin, {"R1": 2908.0, "R2": 2908.0, "L1": 18.8e-3, "L2": 18.8e-3})
        out.append((f"twin R-L branches, {layout}", car, None))
    # a cancelled strut mode exactly on the road pole -alpha: Y = k_r / s + g (s'/x + 1) / (s'/x + 1)
    alpha, _ = PAPER_ROAD.ou_parameters()
    w0 = 2 * math.pi
    fam = PositiveRealFamily(2, level="strut", static_stiffness=V.kr)
    x0 = alpha / w0
    vals = {"g": V.cr, "num1_s1": 1.0, "num1_s0": x0, "den1_s1": 1.0, "den1_s0": x0}
    out.append(("cancelled strut mode on the road pole", build_car(V, fam, None, {}), vals))
    # a cancelled strut mode exactly on a body mode of the car it makes (k_r || c_r: the passive car)
    lam = exact.modes(passive_car())[0]
    body = lam[(lam.imag > 0) & (np.abs(lam) < 20)]
    mode = body[np.argmin(body.real)]
    mag2 = abs(mode) ** 2
    fam3 = PositiveRealFamily(3, level="strut", static_stiffness=V.kr)
    quad = {"s2": w0**2 / mag2, "s1": -2 * mode.real * w0 / mag2, "s0": 1.0}
    vals3 = {"g": V.cr}
    for part in ("num", "den"):
        vals3.update({f"{part}1_{k}": v for k, v in quad.items()})
    out.append(("cancelled strut mode on a body mode", build_car(V, fam3, None, {}), vals3))
    return out


DEFECTIVE = _defective_cases()


@pytest.mark.parametrize("case", range(len(DEFECTIVE)), ids=[c[0] for c in DEFECTIVE])
def test_repeated_or_defective_mode_is_finite_and_agrees(case):
    label, car, vals = DEFECTIVE[case]
    params = None if vals is None else {k: np.array([v]) for k, v in vals.items()}
    got = exact.rms(car, PAPER_ROAD, params)
    want, (verdict,) = ref.reference_rms(car, PAPER_ROAD, params)
    assert all(np.isfinite(got[m][0]) for m in METRICS), {m: float(got[m][0]) for m in METRICS}
    assert all(p.residual < ref.RESIDUAL_LIMIT for p in verdict.parts), str(verdict)
    if label == "cancelled strut mode on a body mode":
        # the strut reduces to k_r / s + c_r: the known answer is the passive car, whose state has no
        # hidden mode (another state dimension and modal basis); the Lyapunov reference agrees with it.
        # The modal route's residues at the coinciding pair (one hidden mode on one body mode) are
        # mixed by inverse iteration: measured 2.2e-7 relative on some machines, not flagged by the
        # amplification bound (no cancellation). Held to MIXED_PAIR_RTOL until near-repeated modes are
        # sent to the Lyapunov route.
        passive = exact.rms(passive_car(), PAPER_ROAD)
        _assert_rel(want, passive, 1e-9, "the reference vs the passive car")
        _assert_rel(got, passive, MIXED_PAIR_RTOL, label + " vs the passive car")
        return
    _assert_rel(got, want, DEFECTIVE_RTOL, label)


def test_defective_cases_are_what_they_say():
    """The twin branches give a defective strut mode, the cancelled ones a mode on the road pole / on a
    car mode (so the cases above test what they claim)."""
    alpha, _ = PAPER_ROAD.ou_parameters()
    for label, car, vals in DEFECTIVE:
        params = None if vals is None else {k: np.array([v]) for k, v in vals.items()}
        _, (verdict,) = ref.reference_variances(car, PAPER_ROAD, params)
        lam = exact.modes(car, params)[0]
        if "road pole" in label:
            assert np.min(np.abs(lam + alpha)) < 1e-9 * alpha, np.min(np.abs(lam + alpha))
        else:  # a double eigenvalue in the symmetric part (a Jordan block splits by ~ sqrt(rounding))
            sym = exact.symmetric_parts(car, params)[0]
            ls = np.linalg.eigvals(sym.A[0])
            gaps = np.abs(ls[:, None] - ls[None, :]) / np.abs(ls)[:, None]
            gaps[np.diag_indices(len(ls))] = np.inf
            assert np.min(gaps) < 1e-4, (label, np.min(gaps), str(verdict))


def test_candidate_sources():
    """The three sources are all there: PR degrees 1-4, the 65 networks (x 2 layouts x 2 b x c fixed /
    tuned), the 6 paper networks x 2 layouts."""
    assert {k.key[1] for k in SOURCES["positive_real"]} == {1, 2, 3, 4}
    assert len({k.key[1] for k in SOURCES["structure"]}) == 65
    assert len(SOURCES["structure"]) == 65 * 8
    assert len(SOURCES["paper"]) == 12


def test_marginal_free_strut_is_not_finite():
    """A known marginal case of source 1: the free strut-level family at g = 0 (Y = 0: no rear strut),
    the rear wheels undamped on their tyres and the body free to pivot about the front axle."""
    fam = PositiveRealFamily(2, level="strut")
    car = build_car(V, fam, None, {})
    vals = {n: 0.5 for n in fam.names}
    vals["g"] = 0.0
    kind = Kind("positive_real", "free strut, g = 0", ("pr_strut", 2, False), _family_coords(fam))
    assert kind.car().struts["lr"] == car.struts["lr"]
    bad, verdict = check_stability_and_zero(kind, "class C, 20 km/h (optimisation)", vals)
    assert verdict.marginal, str(verdict)
    # the undamped rear wheel hop reaches the rear outputs; the body's free pivot about the front axle is
    # hidden (no force excites it): the body and front outputs stay finite
    assert {"sws_lr", "dtl_lr"} <= verdict.parts[0].diverging, str(verdict)
    assert "body_acc" not in verdict.parts[0].diverging, str(verdict)
    assert not bad, "; ".join(bad)
