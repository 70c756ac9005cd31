"""A virtual road test: one run of the paper's measurement protocol (Section 5), pure and seeded.

The paper compares one 10 s run of the passive car with one run of the modified car, sampled at
0.005 s, "on the same road section, along the white line" (Tables 6, 7).  This module simulates one
such test pair; :mod:`suspbench.roadtest` runs many of them through the runner and does the
statistics.

The road is a field in space
----------------------------
A test car drives a road *section*: the road heights are a function of position x (m) along each
wheel track, and the car samples them at x(t) = x0 + v t.  Two runs on the same section with
different start offsets x0 or speeds v see the same heights at different times.  So the road is
generated in space, at exactly the positions the wheels pass:

* ``filtered`` (and ``eq17``): the first-order filtered road is an Ornstein-Uhlenbeck process in x,
  dz/dx = -a z + noise with a = alpha / u (= 2 pi n00 for ``filtered``, independent of speed) and the
  stationary variance of :meth:`RoadSpec.variance`.  It is Markov, so its values at any sorted set of
  positions are drawn *exactly* by the AR(1) recursion with the step-dependent coefficient
  exp(-a dx) (:func:`ou_at`).  ``eq17`` is not a spatial road (its spatial spectrum depends on the
  speed); it is taken at the config's nominal speed.
* ``iso8608``: random-phase harmonic synthesis in space with the exact power of each spatial-frequency
  bin on a 1 cm grid spanning the positions, linearly interpolated (the band ends at 2.83 cycles/m,
  35 cm, so a 1 cm grid loses < 0.1 % of the variance).

The rear wheels follow the front ones at the axle gap ``road.delay * road.speed`` (m; the config's
``rear_delay`` option resolved at the nominal speed, e.g. l1 + l2), on the same track.  The right track
is ``rho * left + sqrt(1 - rho^2) * independent`` (``road.coherence``).  Every car in a list given to
:func:`road_inputs` samples ONE realisation: cars at identical positions get identical inputs.

One test pair
-------------
:func:`random_pair` drives the passive car and the candidate over the section:

* ``same-section``: both cars on one realisation, each with its own start offset (sd
  ``offset_jitter``, m) and speed (nominal + sd ``speed_jitter``, m/s, constant over the run);
* ``independent``: each car on its own realisation (different road sections).

A real test car is already moving when the logger starts: each car first drives ``run_in`` seconds of
the same road from the static state, and only the following ``duration`` seconds are logged.  The
transient of the static start then decays by exp(-run_in / tau) per mode; with the Table 2 network
(slowest mode tau = 10.8 s, a near pole-zero cancellation of the network) the 10 s RMS changes by
< 2e-5 relative between 10 s and 80 s of run-in (tested), far below the test's scatter.  The logger
samples every 1 / ``rate`` s; the simulation runs at that step with the exact first-order-hold
discretisation of :mod:`suspbench.physics.timedomain` (the road is exact at the samples and linear in
between).  Each logged channel gets independent white Gaussian sensor noise of sd ``sensor_noise``
(SI units of :data:`suspbench.physics.metrics.UNITS`).  The statistic is the RMS of the logged record
(nothing removed).

:func:`pulse_pair` is the pulse test (Table 7): the config's bump at each car's jittered speed, logged
from the flat road before the bump (the static state is the exact state there).  With
``offset_jitter > 0`` the logger's sampling instants fall at a uniformly random phase relative to the
bump (a real logger is not synchronised with the road); the statistic is the peak-to-peak of the
logged, noisy record.

Random streams: one :class:`numpy.random.SeedSequence` ``[seed, run]`` per run, spawned into
independent children for the roads, the jitters and the noise of each test, so a run's numbers do not
depend on which worker runs it, on the other runs, or on whether e.g. sensor noise is switched on
(the roads stay the same).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as _fft

from suspbench.physics import timedomain
from suspbench.physics.metrics import METRICS
from suspbench.physics.metrics import p2p as _p2p
from suspbench.physics.metrics import rms as _rms
from suspbench.physics.road import ISO_BAND, PulseSpec, RoadSpec

PAIRINGS: tuple[str, ...] = ("same-section", "independent")
#: Road positions are rounded to this many decimals of a metre (1 nm) before sampling the OU road.
POSITION_DECIMALS = 9
#: Grid spacing (m) of the spatial harmonic synthesis of the ``iso8608`` road.
ISO_GRID_M = 0.01
#: a * dx above which the cumulative OU formula is re-referenced (exp(300) is far from overflow).
_OU_BLOCK = 300.0
#: Children of a run's SeedSequence (fixed count so that streams never shift).
_STREAMS = ("road_a", "road_b", "jitter", "noise", "pulse_jitter", "pulse_noise")


@dataclass(frozen=True)
class Protocol:
    """The measurement protocol of one test pair (SI units).

    ``duration`` logged time (s), ``rate`` logger sampling rate (Hz), ``pairing`` one of
    :data:`PAIRINGS`, ``speed_jitter`` sd of each run's speed (m/s), ``offset_jitter`` sd of each run's
    start position (m), ``sensor_noise`` sd of additive white noise per metric (SI, metric -> sd),
    ``run_in`` time driven before the logger starts (s).
    """

    duration: float = 10.0
    rate: float = 200.0
    pairing: str = "same-section"
    speed_jitter: float = 0.0
    offset_jitter: float = 0.0
    sensor_noise: Mapping[str, float] = field(default_factory=dict)
    run_in: float = 10.0

    def __post_init__(self) -> None:
        if self.pairing not in PAIRINGS:
            raise ValueError(f"pairing must be one of {PAIRINGS}, got {self.pairing!r}")
        for name in ("duration", "rate"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        for name in ("speed_jitter", "offset_jitter", "run_in"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        noise = dict(self.sensor_noise)
        for m, v in noise.items():
            if m not in METRICS:
                raise ValueError(f"sensor_noise: {m!r} is not a metric (one of {', '.join(METRICS)})")
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"sensor_noise.{m} must be finite and >= 0, got {v!r}")
        object.__setattr__(self, "sensor_noise", {m: float(noise[m]) for m in METRICS if m in noise})

    @property
    def dt(self) -> float:
        return 1.0 / self.rate

    @property
    def samples(self) -> int:
        """Logged samples per run."""
        return max(2, int(round(self.duration * self.rate)))

    @property
    def run_in_samples(self) -> int:
        return int(round(self.run_in * self.rate))

    def to_dict(self) -> dict:
        return {
            "duration": self.duration,
            "rate": self.rate,
            "pairing": self.pairing,
            "speed_jitter": self.speed_jitter,
            "offset_jitter": self.offset_jitter,
            "sensor_noise": dict(self.sensor_noise),
            "run_in": self.run_in,
        }


@dataclass(frozen=True)
class PreparedCar:
    """A car's state-space model and its discretisation at the logger's step (reused over runs)."""

    ss: timedomain.StateSpace
    dm: timedomain.DiscreteModel


def prepare_car(car, dt: float, params: Mapping[str, float] | None = None) -> PreparedCar:
    """Precompute a car for :func:`random_pair` / :func:`pulse_pair` at sampling step ``dt`` (s)."""
    ss = timedomain.state_space(car, params)
    return PreparedCar(ss, timedomain.discretise(ss, dt, "foh"))


def run_streams(seed: int, run: int) -> dict[str, np.random.Generator]:
    """The independent random streams of run ``run`` of a test with seed ``seed``."""
    children = np.random.SeedSequence([int(seed), int(run)]).spawn(len(_STREAMS))
    return {name: np.random.default_rng(c) for name, c in zip(_STREAMS, children, strict=True)}


# --------------------------------------------------------------------------------------------- the road
def axle_gap(road: RoadSpec) -> float:
    """Distance (m) from the front to the rear axle along the road: the resolved delay at the speed."""
    return float(road.delay * road.speed)


def ou_at(x: np.ndarray, a: float, sigma: float, eps: np.ndarray) -> np.ndarray:
    """A stationary OU process z(x) (covariance sigma^2 exp(-a |dx|)) at sorted distinct positions.

    ``eps`` are standard normal draws, one per position.  Exact:
    z_0 = sigma eps_0, z_i = phi_i z_{i-1} + sigma sqrt(1 - phi_i^2) eps_i with phi_i = exp(-a dx_i),
    evaluated in closed form as z_i = e^{-c_i} (z_0 + sum_k e^{c_k} innovation_k), c = a (x - x_0),
    re-referenced every ``_OU_BLOCK`` units of c so that nothing overflows.
    """
    x = np.asarray(x, dtype=float)
    eps = np.asarray(eps, dtype=float)
    n = x.size
    if n == 0:
        return np.zeros(0)
    z = np.empty(n)
    z[0] = sigma * eps[0]
    if n == 1:
        return z
    dx = np.diff(x)
    if np.any(dx <= 0):
        raise ValueError("ou_at needs strictly increasing positions")
    innov = sigma * np.sqrt(-np.expm1(-2.0 * a * dx)) * eps[1:]
    c = a * (x - x[0])
    start = 0  # z[start] is known
    while start < n - 1:
        stop = int(np.searchsorted(c, c[start] + _OU_BLOCK, side="right"))
        stop = min(max(stop, start + 2), n)
        cc = c[start:stop] - c[start]
        acc = np.cumsum(innov[start : stop - 1] * np.exp(cc[1:]))
        z[start + 1 : stop] = np.exp(-cc[1:]) * (z[start] + acc)
        start = stop - 1
    return z


def _iso_track(road: RoadSpec, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """ISO 8608 band-limited road at positions x: spatial harmonic synthesis on a grid, interpolated."""
    lo, hi = float(x.min()), float(x.max())
    n_grid = int(math.ceil((hi - lo) / ISO_GRID_M)) + 2
    nf = _fft.next_fast_len(n_grid + 2, real=True)
    if nf % 2:
        nf += 1
    dn = 1.0 / (nf * ISO_GRID_M)  # cycles/m
    k = np.arange(nf // 2 + 1)
    u = road.speed  # temporal band variance at speed u over [n u, n' u] = spatial over [n, n']
    power = road.band_variance((k - 0.5).clip(min=0.0) * dn * u, (k + 0.5) * dn * u)
    power[0] = 0.0
    power[-1] = 0.0
    phase = rng.uniform(0.0, 2.0 * math.pi, size=k.size)
    spec = 0.5 * nf * np.sqrt(2.0 * power) * np.exp(1j * phase)
    grid = _fft.irfft(spec, n=nf)[:n_grid]
    return np.interp(x, lo + ISO_GRID_M * np.arange(n_grid), grid)


def track_heights(road: RoadSpec, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One realisation of one wheel track's height (m) at positions ``x`` (any order, repeats allowed).

    Equal positions (to 1 nm) get exactly equal heights.  See the module docstring for the models.
    """
    x = np.asarray(x, dtype=float)
    if road.model == "iso8608":
        if ISO_BAND[1] * ISO_GRID_M > 0.1:  # pragma: no cover - constants
            raise AssertionError("grid too coarse for the ISO band")
        return _iso_track(road, x.ravel(), rng).reshape(x.shape)
    # positions are snapped to 1 nm so that positions equal in exact arithmetic (a start offset of a
    # whole number of samples) coincide exactly despite rounding
    xs, inverse = np.unique(np.round(x.ravel(), POSITION_DECIMALS), return_inverse=True)
    alpha, _ = road.ou_parameters()
    z = ou_at(xs, alpha / road.speed, road.rms(), rng.standard_normal(xs.size))
    return z[inverse].reshape(x.shape)


def road_inputs(road: RoadSpec, fronts: Sequence[np.ndarray], rng: np.random.Generator) -> list[np.ndarray]:
    """Wheel inputs (4, N_i) [lf, rf, lr, rr] of cars whose front axles pass ``fronts[i]`` (m).

    All cars sample ONE realisation of the section (left track and an independent track for the right
    one's incoherent part); the rear axle is :func:`axle_gap` behind the front one.
    """
    gap = axle_gap(road)
    pos = [np.concatenate([np.asarray(f, float), np.asarray(f, float) - gap]) for f in fronts]
    allpos = np.concatenate(pos)
    left = track_heights(road, allpos, rng)
    other = track_heights(road, allpos, rng)
    rho = float(road.coherence)
    right = rho * left + math.sqrt(max(0.0, 1.0 - rho * rho)) * other
    out, start = [], 0
    for f in fronts:
        n = len(f)
        sl, sr = slice(start, start + n), slice(start + n, start + 2 * n)
        out.append(np.stack([left[sl], right[sl], left[sr], right[sr]]))
        start += 2 * n
    return out


# ------------------------------------------------------------------------------------------- the runs
#: The named random streams of one run (:func:`run_streams`) and what a pair of tests returns.
Streams = Mapping[str, np.random.Generator]
Record = dict[str, np.ndarray]


def _speed(nominal: float, jitter: float, rng: np.random.Generator) -> float:
    v = nominal + jitter * rng.standard_normal()
    if not v > 0:
        raise ValueError(f"a jittered speed came out non-positive ({v:.4g} m/s): reduce speed_jitter")
    return float(v)


def _noisy(y: np.ndarray, protocol: Protocol, rng: np.random.Generator) -> np.ndarray:
    """Add each metric's sensor noise (fresh draws for every channel with a positive sd)."""
    if not protocol.sensor_noise:
        return y
    y = y.copy()
    for i, m in enumerate(METRICS):
        sd = protocol.sensor_noise.get(m, 0.0)
        if sd > 0:
            y[i] += sd * rng.standard_normal(y.shape[1])
    return y


def random_pair(cars: Sequence[PreparedCar], road: RoadSpec, protocol: Protocol, streams: Streams) -> Record:
    """One random-road test of each car (passive first, then the candidate): RMS of the logged record.

    Returns ``{"rms": (n_cars, 11), "speed": (n_cars,) m/s, "offset": (n_cars,) m}``.
    """
    dt, n, n_in = protocol.dt, protocol.samples, protocol.run_in_samples
    t = (np.arange(n_in + n) - n_in) * dt
    speeds = np.array([_speed(road.speed, protocol.speed_jitter, streams["jitter"]) for _ in cars])
    offsets = protocol.offset_jitter * streams["jitter"].standard_normal(len(cars))
    fronts = [x0 + v * t for x0, v in zip(offsets, speeds, strict=True)]
    if protocol.pairing == "same-section":
        inputs = road_inputs(road, fronts, streams["road_a"])
    else:
        rngs = (streams["road_a"], streams["road_b"])
        if len(cars) > len(rngs):
            raise ValueError("independent pairing supports two cars")
        inputs = [road_inputs(road, [f], r)[0] for f, r in zip(fronts, rngs, strict=False)]
    out = np.empty((len(cars), len(METRICS)))
    for i, (car, q) in enumerate(zip(cars, inputs, strict=True)):
        y = timedomain.simulate_discrete(car.ss, car.dm, q)[:, n_in:]
        out[i] = _rms(_noisy(y, protocol, streams["noise"]), axis=1)
    return {"rms": out, "speed": speeds, "offset": offsets}


def pulse_pair(cars: Sequence[PreparedCar], pulse: PulseSpec, protocol: Protocol, streams: Streams) -> Record:
    """One pulse test of each car at its jittered speed: peak-to-peak of the logged record.

    The bump's rear delay is the pulse's axle gap (``pulse.delay * pulse.speed``) at each car's speed.
    Returns ``{"p2p": (n_cars, 11), "speed": (n_cars,) m/s, "phase": (n_cars,) in [0, 1) samples}``.
    """
    dt = protocol.dt
    rng = streams["pulse_jitter"]
    gap = pulse.delay * pulse.speed
    out = np.empty((len(cars), len(METRICS)))
    speeds, phases = np.empty(len(cars)), np.zeros(len(cars))
    for i, car in enumerate(cars):
        v = _speed(pulse.speed, protocol.speed_jitter, rng)
        phase = float(rng.uniform()) * (protocol.offset_jitter > 0)  # always drawn: streams never shift
        p = PulseSpec(
            shape=pulse.shape,
            height=pulse.height,
            length=pulse.length,
            speed=v,
            delay=gap / v,
            lead_in=pulse.lead_in + phase * dt,
            settle=pulse.settle,
        )
        t = p.times(dt)
        y = timedomain.simulate_discrete(car.ss, car.dm, p.profile(t))
        out[i] = _p2p(_noisy(y, protocol, streams["pulse_noise"]), axis=1)
        speeds[i], phases[i] = v, phase
    return {"p2p": out, "speed": speeds, "phase": phases}


def simulate_pair(
    cars: Sequence[PreparedCar],
    road: RoadSpec,
    pulse: PulseSpec | None,
    protocol: Protocol,
    seed: int,
    run: int,
) -> dict[str, dict[str, np.ndarray]]:
    """Run ``run`` of seed ``seed``: ``{"random": random_pair(...), "pulse": pulse_pair(...)}``."""
    streams = run_streams(seed, run)
    out = {"random": random_pair(cars, road, protocol, streams)}
    if pulse is not None:
        out["pulse"] = pulse_pair(cars, pulse, protocol, streams)
    return out


__all__ = [
    "PAIRINGS",
    "Protocol",
    "PreparedCar",
    "axle_gap",
    "ou_at",
    "pulse_pair",
    "random_pair",
    "road_inputs",
    "run_streams",
    "prepare_car",
    "simulate_pair",
    "track_heights",
]
