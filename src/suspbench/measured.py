"""RMS and peak-to-peak of measured time series (the paper's road test, Section 5, Table 6).

The paper's test sampled at 0.005 s for 10 s the centroid (body) acceleration, roll and pitch angular
acceleration, suspension working space and dynamic tyre load. A CSV file holds one column per signal and,
optionally, a ``time`` column. Signals are taken in the SI units of :data:`suspbench.physics.metrics.UNITS`;
nothing is filtered, resampled or rescaled. The only preprocessing is the optional removal of the mean or of a
least-squares linear trend (``detrend``), and :class:`Measured.preprocessing` says exactly what was done.

Frequency-weighted RMS (ISO 2631-1): where the record has the body acceleration (roll, pitch
acceleration), :attr:`Measured.weighted` also holds ``body_acc_wk`` (``roll_acc_we``, ``pitch_acc_we``):
the same detrended signal filtered by the weighting (:func:`suspbench.physics.weighting.filter_signal`,
bilinear sections at the record's rate, started in the steady state of the first sample so that a
record that does not start at zero has no start-up step), with its RMS, interval and peak-to-peak as
for the others. They are kept apart from :attr:`Measured.series` (the signals as recorded) and are not
compared with a results directory (whose files hold the eleven metrics only).

Confidence intervals (:func:`rms_interval`): a 10 s record is one sample of a random process, so its RMS
scatters from record to record (about 6 % for body acceleration, 12 % for working space in our model).
The 95 % interval of each RMS comes from the record's own spectrum: for a stationary Gaussian signal the
variance of the sample mean square is (1/N^2) sum_l (N - |l|) (2 R(l)^2 + 4 mu^2 R(l)), with R the
autocovariance (the inverse transform of the spectrum) and mu the mean.  R is estimated from the record
(biased estimator, Parzen lag window over half the record), and the mean square is taken as a scaled
chi-square with nu = 2 m^2 / Var(m) degrees of freedom (Satterthwaite), which keeps the interval
asymmetric like the RMS's distribution.  Why not a block bootstrap: 10 s of a signal correlated over
1-2 s (working space) holds only 5-10 independent blocks, too few for a bootstrap, and the result depends
on the block length; the spectral form is the closed form the road test's Monte-Carlo is checked against
(tests/test_roadtest.py).  The half-record lag window makes Var(m) biased high for short correlations
(+26 % for an AR(1) correlated over 33 samples), which offsets the uncertainty of estimating it from the
same 10 s; a bias-corrected estimate undercovers (85-95 %).  Measured coverage of the true RMS by the
95 % interval, 300 simulated 10 s records each: the paper's passive car 94 % (pitch), 95 % (rear working
space), 97 % (rear tyre load), 98 % (body acceleration); AR(1) records 91-97 % (tests/test_measured.py
checks 88-99 %).  The interval assumes a stationary signal: drift, a bump or a transient make it
meaningless.

:func:`compare_records` puts two records side by side (e.g. passive and modified car) and tests whether
their RMS differ: z = ln(RMS_a / RMS_b) / sd with var(ln RMS) = Var(m) / (4 m^2) per record, two-sided 5 %.
It treats the records as independent; two runs on the same road section are positively correlated,
which makes the test conservative.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from suspbench.errors import ResultsError
from suspbench.physics.metrics import METRICS, UNITS, WEIGHTED, p2p, rms

DETREND: tuple[str, ...] = ("none", "mean", "linear")
CI_LEVEL = 0.95
#: Lag window of the autocovariance used for the RMS interval: Parzen over this fraction of the record.
CI_LAG_FRACTION = 0.5
CI_METHOD = (
    "95 % interval from the record's own autocovariance (Gaussian stationary signal, Parzen lag window "
    "over half the record, scaled chi-square)"
)
DEFAULT_RATE_HZ = 200.0  # the paper's 0.005 s sampling interval
TIME_COLUMN = "time"
#: Relative tolerance on the sampling interval (covers times printed with a few decimals).
DT_RTOL = 1e-3


@dataclass(frozen=True)
class Series:
    metric: str
    column: str
    unit: str
    n: int
    mean: float  # of the raw signal
    slope: float | None  # removed linear trend, unit/s (detrend=linear)
    removed: str  # what was removed: "nothing" | "mean" | "linear trend"
    rms: float
    p2p: float
    rms_lo: float | None = None  # 95 % interval of the RMS
    rms_hi: float | None = None
    dof: float | None = None  # effective degrees of freedom of the mean square
    ms_var: float | None = None  # variance of the sample mean square, unit^2 squared


@dataclass
class Measured:
    path: str
    n: int
    dt: float
    dt_source: str
    detrend: str
    series: list[Series]
    preprocessing: list[str] = field(default_factory=list)
    #: ISO 2631-1 weighted versions of the recorded accelerations (``body_acc_wk`` ...), see the module
    weighted: list[Series] = field(default_factory=list)

    @property
    def all_series(self) -> list[Series]:
        """:attr:`series`, then :attr:`weighted`."""
        return list(self.series) + list(self.weighted)

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.dt

    @property
    def duration(self) -> float:
        return self.n * self.dt

    def values(self, statistic: str = "rms") -> dict[str, float]:
        return {s.metric: getattr(s, statistic) for s in self.all_series}

    def to_dict(self) -> dict:
        return {
            "file": self.path,
            "samples": self.n,
            "dt_s": self.dt,
            "rate_hz": self.rate_hz,
            "duration_s": self.duration,
            "dt_source": self.dt_source,
            "detrend": self.detrend,
            "preprocessing": list(self.preprocessing),
            "ci_method": CI_METHOD,
            "metrics": {
                s.metric: {
                    "column": s.column,
                    "unit": s.unit,
                    "rms": s.rms,
                    "rms_ci95": [s.rms_lo, s.rms_hi],
                    "rms_dof": s.dof,
                    "p2p": s.p2p,
                    "mean": s.mean,
                    "trend_slope": s.slope,
                    "removed": s.removed,
                }
                for s in self.all_series
            },
        }


def mean_square_variance(y: np.ndarray, lag_fraction: float = CI_LAG_FRACTION) -> float:
    """Variance of the sample mean square of a stationary Gaussian record, from its own autocovariance.

    (1/N^2) sum_{|l| < M} (N - |l|) w(l / M) (2 R(l)^2 + 4 mu^2 R(l)), R the biased sample autocovariance
    (by FFT), mu the sample mean, w the Parzen window, M = ``lag_fraction`` x N.
    """
    y = np.asarray(y, dtype=float)
    n = y.size
    mu = float(y.mean())
    x = y - mu
    spec = np.fft.rfft(x, 2 * n)
    r = np.fft.irfft(np.abs(spec) ** 2, 2 * n)[:n] / n
    m = max(2, min(n, int(round(lag_fraction * n))))
    u = np.arange(m) / m
    w = np.where(u <= 0.5, 1 - 6 * u**2 + 6 * u**3, 2 * (1 - u) ** 3)
    lw = (n - np.arange(m)) * w
    lw[1:] *= 2.0
    rr = r[:m]
    return max(float(np.sum(lw * (2.0 * rr * rr + 4.0 * mu * mu * rr)) / (n * n)), 0.0)


def rms_interval(y: np.ndarray, level: float = CI_LEVEL) -> tuple[float, float, float, float]:
    """(lo, hi, nu, Var(m)): the ``level`` interval of the RMS of record ``y`` (see the module docstring)."""
    from scipy import stats

    y = np.asarray(y, dtype=float)
    ms = float(np.mean(y * y))
    var = mean_square_variance(y)
    if ms == 0.0:
        return 0.0, 0.0, math.inf, var
    if var == 0.0:
        return math.sqrt(ms), math.sqrt(ms), math.inf, var
    nu = 2.0 * ms * ms / var
    a = (1.0 - level) / 2.0
    lo = math.sqrt(ms * nu / stats.chi2.ppf(1.0 - a, nu))
    hi = math.sqrt(ms * nu / stats.chi2.ppf(a, nu))
    return lo, hi, nu, var


def parse_map(items: list[str] | None) -> dict[str, str]:
    """``["body_acc=az", ...]`` -> ``{"body_acc": "az"}``; metric names are ours (``physics.metrics``)."""
    out: dict[str, str] = {}
    for item in items or []:
        for part in item.split(","):
            part = part.strip()
            if not part:
                continue
            metric, sep, col = part.partition("=")
            metric, col = metric.strip(), col.strip()
            if not sep or not metric or not col:
                raise ResultsError("--map", part, "METRIC=COLUMN, e.g. body_acc=az")
            if metric not in METRICS:
                raise ResultsError("--map", part, f"a metric name, one of {', '.join(METRICS)}")
            if metric in out:
                raise ResultsError("--map", part, f"each metric once ({metric} is mapped twice)")
            out[metric] = col
    return out


def _read_columns(path: Path) -> tuple[list[str], list[list[str]], list[int]]:
    """Header, rows of fields and their 1-based line numbers. Blank lines are skipped."""
    if path.is_dir():
        raise ResultsError(str(path), "a directory", "a CSV file")
    if not path.exists():
        raise ResultsError(str(path), "missing file", "an existing CSV file")
    text = path.read_text(encoding="utf-8-sig", errors="replace")
    if not text.strip():
        raise ResultsError(str(path), "an empty file", "a header row and at least two rows of samples")
    first = text.splitlines()[0]
    try:
        dialect = csv.Sniffer().sniff(first, delimiters=",;\t")
        delimiter = dialect.delimiter
    except csv.Error:
        delimiter = ","
    reader = csv.reader(text.splitlines(), delimiter=delimiter)
    header: list[str] | None = None
    rows: list[list[str]] = []
    lines: list[int] = []
    for lineno, fields in enumerate(reader, start=1):
        if not fields or all(not f.strip() for f in fields):
            continue
        if header is None:
            header = [f.strip() for f in fields]
            dup = sorted({h for h in header if header.count(h) > 1})
            if dup:
                raise ResultsError(f"{path} line {lineno}", ",".join(dup), "unique column names")
            continue
        if len(fields) != len(header):
            raise ResultsError(
                f"{path} line {lineno}", f"{len(fields)} fields", f"{len(header)} fields as in the header"
            )
        rows.append(fields)
        lines.append(lineno)
    assert header is not None
    if len(rows) < 2:
        raise ResultsError(
            str(path), f"{len(rows)} rows of samples", "a header row and at least two rows of samples"
        )
    return header, rows, lines


def _numeric(path: Path, header: list[str], rows: list[list[str]], lines: list[int], col: str) -> np.ndarray:
    j = header.index(col)
    out = np.empty(len(rows))
    for i, r in enumerate(rows):
        s = r[j].strip()
        try:
            x = float(s)
        except ValueError:
            x = math.nan
        if not math.isfinite(x):
            raise ResultsError(f"{path} line {lines[i]}, column {col!r}", s, "a finite number")
        out[i] = x
    return out


def _check_time(path: Path, t: np.ndarray, lines: list[int]) -> float:
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ResultsError(
            f"{path} line {lines[i]}, column {TIME_COLUMN!r}", float(t[i]), f"a time after {t[i - 1]:.9g} s"
        )
    dt0 = float(np.median(dt))
    off = np.flatnonzero(np.abs(dt - dt0) > DT_RTOL * dt0)
    if off.size:
        i = int(off[0]) + 1
        raise ResultsError(
            f"{path} line {lines[i]}, column {TIME_COLUMN!r}",
            f"interval {dt[i - 1]:.9g} s (t = {t[i - 1]:.9g} -> {t[i]:.9g} s)",
            f"even sampling at the median interval {dt0:.9g} s (relative tolerance {DT_RTOL:g})",
        )
    # the mean interval is the least-squares estimate for evenly spaced samples
    return float((t[-1] - t[0]) / (len(t) - 1))


def _detrend(x: np.ndarray, t: np.ndarray, how: str) -> tuple[np.ndarray, float | None, str]:
    if how == "none":
        return x, None, "nothing"
    if how == "mean":
        return x - x.mean(), None, "mean"
    tc = t - t.mean()
    slope = float(np.dot(tc, x - x.mean()) / np.dot(tc, tc))
    return x - x.mean() - slope * tc, slope, "linear trend"


def measure(
    path: str | Path,
    mapping: dict[str, str] | None = None,
    rate: float | None = None,
    detrend: str = "none",
    weighted: bool = True,
) -> Measured:
    """RMS and peak-to-peak of each mapped signal of a CSV file.

    ``mapping`` is metric -> column; when empty, every column named like a metric is used. Sampling comes
    from a ``time`` column (checked to be even) or else from ``rate`` (Hz, default 200 = the paper's 0.005 s).
    ``weighted``: also the ISO 2631-1 weighted RMS of the recorded accelerations (:attr:`Measured.weighted`,
    see the module docstring).
    """
    path = Path(path)
    if detrend not in DETREND:
        raise ResultsError("--detrend", detrend, f"one of {', '.join(DETREND)}")
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise ResultsError("--rate", rate, "a positive sampling rate in Hz")
    header, rows, lines = _read_columns(path)
    given = dict(mapping or {})
    # columns named like metrics are used too, unless the map names that metric or uses that column
    auto = {m: m for m in METRICS if m in header and m not in given and m not in given.values()}
    mapping = {**auto, **given}
    if not mapping:
        raise ResultsError(
            f"{path} header",
            ",".join(header),
            f"columns named like metrics ({', '.join(METRICS)}) or --map METRIC=COLUMN",
        )
    for metric, col in mapping.items():
        if col not in header:
            raise ResultsError(f"{path} column for {metric}", col, f"one of the columns: {', '.join(header)}")

    n = len(rows)
    steps = [f"read {n} samples of {len(mapping)} signal(s) from {path}"]
    if given and auto:
        steps.append(
            "mapped by --map: "
            + ", ".join(f"{m}={c}" for m, c in given.items())
            + "; taken by name: "
            + ", ".join(auto)
        )
    if TIME_COLUMN in header:
        t = _numeric(path, header, rows, lines, TIME_COLUMN)
        dt = _check_time(path, t, lines)
        if rate is not None and abs(rate * dt - 1.0) > DT_RTOL:
            raise ResultsError(
                "--rate", rate, f"{1.0 / dt:.6g} Hz as given by the {TIME_COLUMN!r} column, or no --rate"
            )
        dt_source = f"column {TIME_COLUMN!r}"
        steps.append(
            f"sampling interval {dt:.6g} s ({1.0 / dt:.6g} Hz) from column {TIME_COLUMN!r}, "
            f"checked even within a relative tolerance of {DT_RTOL:g}"
        )
    else:
        r = DEFAULT_RATE_HZ if rate is None else rate
        dt = 1.0 / r
        t = np.arange(n) * dt
        dt_source = "--rate" if rate is not None else "default rate (the paper's 0.005 s)"
        steps.append(f"no {TIME_COLUMN!r} column: sampling interval {dt:.6g} s ({r:.6g} Hz) from {dt_source}")
    steps.append(f"duration {n * dt:.6g} s ({n} samples x {dt:.6g} s)")
    steps.append(
        {
            "none": "no detrending: RMS and peak-to-peak of the raw signals",
            "mean": "mean removed from each signal before RMS and peak-to-peak (which it does not change)",
            "linear": "least-squares line a + b*t removed from each signal before RMS and peak-to-peak",
        }[detrend]
    )
    steps.append(CI_METHOD + "; it assumes a stationary signal")
    steps.append(
        "no filtering, resampling or unit conversion: values are taken in SI units ("
        + ", ".join(f"{m} {UNITS[m]}" for m in mapping)
        + ")"
    )

    def one(metric: str, col: str, x: np.ndarray, y: np.ndarray, slope, removed: str) -> Series:
        lo, hi, nu, var = rms_interval(y)
        return Series(
            metric=metric,
            column=col,
            unit=UNITS[metric],
            n=n,
            mean=float(x.mean()),
            slope=slope,
            removed=removed,
            rms=float(rms(y)),
            p2p=float(p2p(y)),
            rms_lo=lo,
            rms_hi=hi,
            dof=nu,
            ms_var=var,
        )

    series, detrended = [], {}
    for metric in (m for m in METRICS if m in mapping):
        col = mapping[metric]
        x = _numeric(path, header, rows, lines, col)
        y, slope, removed = _detrend(x, t, detrend)
        detrended[metric] = (x, y, slope, removed)
        series.append(one(metric, col, x, y, slope, removed))
    extra = []
    if weighted:
        from suspbench.physics import weighting

        for name, (base, w) in WEIGHTED.items():
            if base not in detrended:
                continue
            x, y, slope, removed = detrended[base]
            yw = weighting.filter_signal(w, y, 1.0 / dt, initial="steady")
            extra.append(one(name, mapping[base], x, yw, slope, f"{removed}; then ISO 2631-1 {w} weighted"))
        if extra:
            steps.append(
                ", ".join(s.metric for s in extra)
                + ": the recorded "
                + ", ".join(WEIGHTED[s.metric][0] for s in extra)
                + " filtered by the ISO 2631-1 weighting (these rows only; W_k vertical, W_e rotational; "
                f"bilinear sections at {1.0 / dt:.6g} Hz, started in the steady state of the first sample)"
            )
    return Measured(
        path=str(path),
        n=n,
        dt=dt,
        dt_source=dt_source,
        detrend=detrend,
        series=series,
        preprocessing=steps,
        weighted=extra,
    )


def measured_table(m: Measured):
    """The measured metrics as a :class:`~suspbench.report.tables.Table`."""
    from suspbench.report.tables import Column, Table

    cols = [
        Column("metric", "text"),
        Column("column", "text"),
        Column("unit", "text"),
        Column("rms"),
        Column("rms 95 % lo"),
        Column("rms 95 % hi"),
        Column("p2p"),
        Column("mean (raw)"),
    ]
    if m.detrend == "linear":
        cols.append(Column("trend slope /s"))
    rows = []
    for s in m.all_series:
        row = [s.metric, s.column, s.unit, s.rms, s.rms_lo, s.rms_hi, s.p2p, s.mean]
        if m.detrend == "linear":
            row.append(s.slope)
        rows.append(row)
    title = f"Measured metrics: {m.path}"
    return Table(title, cols, rows, notes=list(m.preprocessing))


def measured_vs_simulated(
    m: Measured,
    results_dir: str | Path,
    condition: str | None = None,
    network: str | None = None,
    aggregate: str = "best",
):
    """Measured RMS next to the simulated passive and network RMS of a results directory (random road).

    The default condition is the paper's road test: random road at 20 km/h (Table 6). The default network is
    ``bridge_a`` when present, else the only one.
    """
    from suspbench import paper
    from suspbench.report import results
    from suspbench.report.tables import Column, Table

    res = results.load_results(results_dir)
    speed = None if condition else paper.SPEEDS["road_test"]
    try:
        cond = results.select_condition(res, "rms", "random", speed, condition)
    except ResultsError:
        if condition:
            raise
        cond = results.select_condition(res, "rms", "random")
    nets = sorted(set(res.done["network"]))
    if network is None:
        if "bridge_a" in nets:
            network = "bridge_a"
        elif len(nets) == 1:
            network = nets[0]
        else:
            raise ResultsError("--network", None, f"one of the networks in {results_dir}: {', '.join(nets)}")
    long = results.metric_long(res, "rms", cond, [s.metric for s in m.series], aggregate, [network])
    grp = long.set_index("metric")
    cols = [
        Column("metric", "text"),
        Column("unit", "text"),
        Column("measured"),
        Column("sim passive"),
        Column(f"sim {network}"),
        Column("measured / sim passive"),
        Column(f"measured / sim {network}"),
        Column("sim passive in 95 %", "text"),
        Column(f"sim {network} in 95 %", "text"),
    ]

    def inside(s: Series, v: float) -> str:
        if s.rms_lo is None or s.rms_hi is None or not math.isfinite(v):
            return "-"
        return "yes" if s.rms_lo <= v <= s.rms_hi else "no"

    rows = []
    for s in m.series:
        r = grp.loc[s.metric]
        p, v = float(r["passive"]), float(r["value"])
        rows.append([s.metric, s.unit, s.rms, p, v, s.rms / p, s.rms / v, inside(s, p), inside(s, v)])
    notes = [
        f"measured: {m.path} (detrend={m.detrend}, preprocessing as above); simulated: {res.path}, condition "
        f"{results.describe_condition(res, cond)}",
        "ratios > 1: the measured RMS is larger than the simulated one; 'in 95 %': the simulated stationary "
        "RMS lies inside the measured record's 95 % interval",
    ]
    return Table(f"Measured RMS vs simulated ({network})", cols, rows, notes)


def compare_records(a: Measured, b: Measured, level: float = CI_LEVEL):
    """Two records side by side (``a`` the reference, e.g. passive): RMS with intervals, the improvement
    (a - b) / a x 100 with its interval, and whether the difference is significant (two-sided, 1 - level).

    ln(RMS_a / RMS_b) is taken as normal with variance Var(m_a) / (4 m_a^2) + Var(m_b) / (4 m_b^2) (delta
    method on each record's mean square; the records are treated as independent).
    """
    from scipy import stats

    from suspbench.report.tables import Column, Table

    sb = {s.metric: s for s in b.all_series}
    common = [s for s in a.all_series if s.metric in sb]
    if not common:
        raise ResultsError(
            "--compare",
            b.path,
            f"a record with one of the metrics of {a.path}: {', '.join(s.metric for s in a.series)}",
        )
    z_crit = float(stats.norm.ppf(0.5 + level / 2.0))
    cols = [
        Column("metric", "text"),
        Column("unit", "text"),
        Column("rms A"),
        Column("A 95 %", "text"),
        Column("rms B"),
        Column("B 95 %", "text"),
        Column("impr. %", "pct"),
        Column("impr. 95 %", "text"),
        Column("p-value"),
        Column("significant", "text"),
    ]
    rows = []
    for s in common:
        t = sb[s.metric]
        ci = lambda x: f"[{x.rms_lo:.5g}, {x.rms_hi:.5g}]"  # noqa: E731
        imp = 100.0 * (s.rms - t.rms) / s.rms if s.rms > 0 else None
        if s.rms > 0 and t.rms > 0:
            var = s.ms_var / (4 * (s.rms**2) ** 2) + t.ms_var / (4 * (t.rms**2) ** 2)
            d = math.log(s.rms / t.rms)
            sd = math.sqrt(var)
            lo, hi = (100.0 * (1.0 - math.exp(-(d + k * z_crit * sd))) for k in (-1, 1))
            p = float(2.0 * stats.norm.sf(abs(d) / sd)) if sd > 0 else (0.0 if d else 1.0)
            sig = "yes" if p < 1.0 - level else "no"
            rows.append([s.metric, s.unit, s.rms, ci(s), t.rms, ci(t), imp, f"[{lo:.1f}, {hi:.1f}]", p, sig])
        else:
            rows.append([s.metric, s.unit, s.rms, ci(s), t.rms, ci(t), imp, "-", None, "-"])
    notes = [
        f"A = {a.path}, B = {b.path}; impr. % = (A - B) / A x 100 (positive = B lower, the paper's sign)",
        f"significant: the two-sided test of equal RMS rejects at {100 * (1 - level):g} % ({CI_METHOD}; "
        "the records are treated as independent, conservative for two runs on the same road section)",
    ]
    if abs(a.dt - b.dt) > DT_RTOL * a.dt:
        notes.append(f"the records have different sampling intervals ({a.dt:.6g} s vs {b.dt:.6g} s)")
    return Table("Measured records compared (RMS)", cols, rows, notes)
