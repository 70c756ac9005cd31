"""Calibrate ``road.scale`` (amplitude) and ``road.coherence`` (left/right) to published passive RMS values.

The paper's Eq. 17 does not balance dimensionally, so its road amplitude cannot be reproduced from the text;
its passive baseline (Table 3) can still be matched. With r_i(s, rho) the simulated passive RMS of metric i
(spectral evaluator) and R_i the published value, the fit minimises

    sum_i [ ln r_i(s, rho) - ln R_i ]^2        over s > 0 and rho in [0, 1]

with :func:`scipy.optimize.least_squares` (parameters ln s, unbounded, and rho, bounded: so s > 0 holds by
construction). Log ratios weigh every metric equally whatever its unit.

Checks reported with the fit:

* RMS is linear in ``road.scale`` (the road PSD carries scale^2), so ln r_i = ln s + ln r_i(1, rho) and for a
  given rho the best scale is closed form: ln s* = mean_i [ln R_i - ln r_i(1, rho)]. The fitted s must equal
  s*(rho_fit); the relative difference is reported.
* The linearity itself: r_i(2 s, rho) / r_i(s, rho) = 2 for every metric.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from suspbench.errors import ResultsError
from suspbench.physics.metrics import METRICS, PAPER_METRICS, UNITS

#: Accepted units per SI unit of a metric (factor to SI).
UNIT_ALIASES: dict[str, dict[str, float]] = {
    "m/s^2": {"m/s^2": 1.0, "m/s2": 1.0, "m*s^-2": 1.0, "m·s⁻²": 1.0},
    "rad/s^2": {"rad/s^2": 1.0, "rad/s2": 1.0, "rad*s^-2": 1.0, "rad·s⁻²": 1.0, "1/s^2": 1.0},
    "m": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
    "N": {"N": 1.0, "kN": 1e3},
}


@dataclass
class Fit:
    config: str
    reference: str
    road: str  # which road was fitted (config road or an evaluate condition)
    metrics: list[str]
    reference_values: dict[str, float]
    simulated: dict[str, float]  # passive RMS at the fitted scale and coherence
    scale: float
    coherence: float
    start: tuple[float, float]
    closed_form_scale: float
    linearity: float  # max |r(2s)/r(s) - 2| / 2 over the metrics
    cost: float
    success: bool
    message: str
    nfev: int
    notes: list[str] = field(default_factory=list)

    @property
    def residuals(self) -> dict[str, float]:
        return {m: math.log(self.simulated[m] / self.reference_values[m]) for m in self.metrics}

    def to_dict(self) -> dict:
        return {
            "config": self.config,
            "reference": self.reference,
            "road": self.road,
            "scale": self.scale,
            "coherence": self.coherence,
            "start": {"scale": self.start[0], "coherence": self.start[1]},
            "metrics": {
                m: {
                    "unit": UNITS[m],
                    "reference": self.reference_values[m],
                    "simulated": self.simulated[m],
                    "log_residual": self.residuals[m],
                    "residual_pct": 100.0 * (self.simulated[m] / self.reference_values[m] - 1.0),
                }
                for m in self.metrics
            },
            "checks": {
                "closed_form_scale": self.closed_form_scale,
                "closed_form_rel_diff": abs(self.scale / self.closed_form_scale - 1.0),
                "scale_linearity_rel_error": self.linearity,
            },
            "cost": self.cost,
            "success": self.success,
            "message": self.message,
            "evaluations": self.nfev,
            "notes": list(self.notes),
        }


# ------------------------------------------------------------------------------------------ reference
def _convert(metric: str, value: object, unit: str | None, where: str) -> float:
    if metric not in METRICS:
        raise ResultsError(where, metric, f"a metric name, one of {', '.join(METRICS)}")
    if isinstance(value, str):
        text = value.strip()
        num, _, u = text.partition(" ")
        value, unit = num, (u.strip() or unit)
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ResultsError(f"{where}.{metric}", value, f"a number in {UNITS[metric]}") from None
    si = UNITS[metric]
    factors = UNIT_ALIASES[si]
    if unit not in (None, ""):
        if unit not in factors:
            raise ResultsError(f"{where}.{metric}", unit, f"a unit of {si}: one of {', '.join(factors)}")
        x *= factors[unit]
    if not (math.isfinite(x) and x > 0):
        raise ResultsError(f"{where}.{metric}", value, "a positive finite RMS value")
    return x


def paper_alias(ref: str) -> str:
    """``ref`` itself, or ``paper`` when it names a CSV in the form of the shipped ``paper_tables.csv``."""
    path = Path(ref)
    if path.suffix.lower() == ".csv" and path.is_file():
        with path.open(newline="", encoding="utf-8-sig") as fh:
            header = next(csv.reader(fh), [])
        if {"table", "network", "value_si"} <= set(header):
            return "paper"
    return ref


def read_reference(ref: str) -> tuple[dict[str, float], str]:
    """Published passive RMS values (SI) by metric, and a description of where they come from.

    ``paper`` or ``paper:3`` = Table 3's passive column (simulation, 20 m/s); ``paper:6`` = Table 6's (road
    test, 20 km/h). Otherwise a CSV file with columns ``metric,value[,unit]`` (or the shipped
    ``paper_tables.csv``, whose Table 3 passive column is read) or a YAML/JSON mapping ``metric: value`` (a
    number in SI, or a string with a unit, e.g. ``"1.9287 kN"``).
    """
    if paper_alias(ref) != ref:
        vals, desc = read_reference("paper")
        return vals, f"{ref}: {desc}"
    if ref == "paper" or ref.startswith("paper:"):
        from suspbench import paper

        table = int(ref.split(":", 1)[1]) if ":" in ref else 3
        if table not in (3, 4, 6):
            raise ResultsError("--reference", ref, "paper, paper:3, paper:4 or paper:6 (passive RMS tables)")
        vals = {m: paper.paper_value(table, "passive", m) for m in PAPER_METRICS}
        return vals, f"paper Table {table} passive column (SI)"
    path = Path(ref)
    if not path.is_file():
        raise ResultsError("--reference", ref, "a CSV/YAML/JSON file of passive RMS values, or 'paper'")
    out: dict[str, float] = {}
    if path.suffix.lower() == ".csv":
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh))
        if not rows or "metric" not in rows[0] or "value" not in rows[0]:
            raise ResultsError(str(path), "no metric,value columns", "a CSV with columns metric,value[,unit]")
        for i, r in enumerate(rows, start=2):
            metric = (r.get("metric") or "").strip()
            out[metric] = _convert(metric, r.get("value"), (r.get("unit") or "").strip(), f"{path} line {i}")
    else:
        text = path.read_text(encoding="utf-8")
        try:
            if path.suffix.lower() == ".json":
                data = json.loads(text)
            else:
                import yaml

                data = yaml.safe_load(text)
        except Exception as err:
            raise ResultsError(
                str(path), type(err).__name__, "a YAML or JSON mapping metric: value"
            ) from None
        if not isinstance(data, dict):
            raise ResultsError(str(path), type(data).__name__, "a mapping metric: value")
        for metric, v in data.items():
            out[str(metric)] = _convert(str(metric), v, None, str(path))
    if len(out) < 2:
        raise ResultsError(
            "--reference", f"{len(out)} metric(s)", "at least two metrics to fit two parameters"
        )
    return out, str(path)


# ------------------------------------------------------------------------------------------ fit
def _road_for_fit(exp, condition: str | None, reference: str) -> tuple[object, str]:
    random = [c for c in exp.conditions if c.excitation == "random"]
    if condition is not None:
        hit = [c for c in random if c.name == condition]
        if not hit:
            names = ", ".join(c.name for c in random) or "none"
            raise ResultsError("--condition", condition, f"a random-road evaluate condition ({names})")
        return hit[0].road, f"evaluate condition '{condition}' ({hit[0].road.speed:.4g} m/s)"
    if reference in ("paper", "paper:3", "paper:4"):
        from suspbench import paper

        v = paper.SPEEDS["simulation"]
        at20 = [c for c in random if math.isclose(c.road.speed, v, rel_tol=1e-9)]
        if at20:
            return at20[0].road, f"evaluate condition '{at20[0].name}' ({v:g} m/s, as Table 3)"
        if not math.isclose(exp.road.speed, v, rel_tol=1e-9):
            raise ResultsError(
                "--reference", reference, "a config with a road or evaluate condition at 20 m/s (Table 3)"
            )
    return exp.road, f"config road ({exp.road.speed:.4g} m/s)"


def calibrate(
    config: str | Path,
    reference: str,
    overrides: list[str] | None = None,
    metrics: list[str] | None = None,
    condition: str | None = None,
) -> Fit:
    """Fit ``road.scale`` and ``road.coherence`` of ``config`` to the passive RMS values of ``reference``."""
    from suspbench.config.build import build_experiment
    from suspbench.config.loader import load_config

    ref = read_reference(reference)  # bad references fail before the config is read
    exp = build_experiment(load_config(config, list(overrides or [])))
    return calibrate_experiment(exp, reference, metrics, condition, str(config), ref)


def calibrate_experiment(
    exp,
    reference: str,
    metrics: list[str] | None = None,
    condition: str | None = None,
    config: str = "",
    ref: tuple[dict[str, float], str] | None = None,
) -> Fit:
    """:func:`calibrate` on already built physics (``config.build.Experiment``)."""
    from scipy.optimize import least_squares

    from suspbench.physics import exact

    ref, ref_desc = ref or read_reference(reference)
    if metrics:
        missing = [m for m in metrics if m not in ref]
        if missing:
            raise ResultsError("--metrics", ",".join(missing), f"metrics of the reference ({', '.join(ref)})")
        ref = {m: ref[m] for m in metrics}
    names = [m for m in METRICS if m in ref]
    if len(names) < 2:
        raise ResultsError("--metrics", ",".join(names), "at least two metrics to fit two parameters")
    road0, road_desc = _road_for_fit(exp, condition, paper_alias(reference))
    evaluator = exp.config.evaluator
    log_ref = np.log([ref[m] for m in names])
    nfev = 0

    def sim(scale: float, rho: float) -> np.ndarray:
        nonlocal nfev
        nfev += 1
        r = exact.stationary_rms(exp.passive, replace(road0, scale=scale, coherence=rho), None, evaluator)
        return np.array([float(np.asarray(r[m]).reshape(-1)[0]) for m in names])

    def resid(x: np.ndarray) -> np.ndarray:
        return np.log(sim(math.exp(x[0]), float(x[1]))) - log_ref

    s0 = float(road0.scale) if road0.scale > 0 else 1.0
    rho0 = float(road0.coherence) if 0.0 < road0.coherence < 1.0 else 0.5
    sol = least_squares(
        resid, x0=[math.log(s0), rho0], bounds=([-np.inf, 0.0], [np.inf, 1.0]), x_scale=[1.0, 0.1], xtol=1e-12
    )
    scale, rho = math.exp(float(sol.x[0])), float(sol.x[1])
    at_fit = sim(scale, rho)
    unit_scale = sim(1.0, rho)
    closed = math.exp(float(np.mean(log_ref - np.log(unit_scale))))
    doubled = sim(2.0 * scale, rho)
    linearity = float(np.max(np.abs(doubled / at_fit - 2.0)) / 2.0)
    notes = [f"road fitted: {road_desc}; reference: {ref_desc}"]
    if rho <= 1e-9 or rho >= 1.0 - 1e-9:
        notes.append(f"coherence ended at its bound {rho:g}: the reference asks for a value outside [0, 1]")
    if "roll_acc" not in names:
        notes.append("no roll_acc in the reference: the coherence is poorly determined without it")
    return Fit(
        config=config,
        reference=reference,
        road=road_desc,
        metrics=names,
        reference_values={m: ref[m] for m in names},
        simulated=dict(zip(names, map(float, at_fit), strict=True)),
        scale=scale,
        coherence=rho,
        start=(s0, rho0),
        closed_form_scale=closed,
        linearity=linearity,
        cost=float(sol.cost),
        success=bool(sol.success),
        message=str(sol.message),
        nfev=nfev,
        notes=notes,
    )


def fit_table(fit: Fit):
    from suspbench.report.tables import Column, Table

    cols = [
        Column("metric", "text"),
        Column("unit", "text"),
        Column("reference"),
        Column("simulated"),
        Column("ln ratio"),
        Column("residual %", "pct"),
    ]
    res = fit.residuals
    rows = [
        [m, UNITS[m], fit.reference_values[m], fit.simulated[m], res[m], 100.0 * math.expm1(res[m])]
        for m in fit.metrics
    ]
    d = fit.to_dict()["checks"]
    notes = [
        f"fitted road.scale = {fit.scale:.6g}, road.coherence = {fit.coherence:.6g} "
        f"(start {fit.start[0]:g}, {fit.start[1]:g}; {fit.nfev} evaluations; {fit.message})",
        f"check: closed-form scale at the fitted coherence = {fit.closed_form_scale:.6g} "
        f"(relative difference {d['closed_form_rel_diff']:.1e})",
        f"check: RMS(2 x scale) / RMS(scale) = 2 within {fit.linearity:.1e}",
        *fit.notes,
    ]
    return Table("Calibration of road.scale and road.coherence (passive RMS)", cols, rows, notes)


def yaml_snippet(fit: Fit, config: str, reference: str) -> str:
    return (
        f"# calibration: road.scale and road.coherence fitted by `suspbench calibrate {config} --reference "
        f"{reference}`\n# (least squares on log ratios of simulated to published passive RMS). They are "
        "calibration values,\n# not measured road properties.\n"
        f"road:\n  scale: {fit.scale:.6g}  # calibration\n  coherence: {fit.coherence:.6g}  # calibration\n"
    )
