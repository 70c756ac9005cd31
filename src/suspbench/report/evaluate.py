"""``suspbench evaluate``: the passive baseline against the configured strut, without optimising.

:func:`evaluate_experiment` runs the physics of one resolved config (RMS on ``road`` with the spectral
evaluator, peak-to-peak on ``pulse`` in the time domain) and computes the change % with the one rule of
:func:`suspbench.physics.metrics.change_pct`; :func:`metrics_table` and :func:`describe` lay it out.
"""

from __future__ import annotations

import math
from typing import Any

from suspbench.physics.metrics import EXTRA_METRICS, METRICS, STATISTICS, UNITS, change_pct_or_none
from suspbench.report.summary import IMPROVEMENT_NOTE
from suspbench.report.tables import Column, Table, columns

Evaluation = dict[str, dict[str, dict[str, float | None]]]


def _metrics(stat: str) -> tuple[str, ...]:
    """The metrics of a statistic: the eleven, and for the stationary RMS also the ISO 2631-1 weighted
    accelerations (:data:`~suspbench.physics.metrics.EXTRA_METRICS`; weightings apply to random
    vibration, not to a pulse's peak-to-peak)."""
    return METRICS + EXTRA_METRICS if stat == "rms" else METRICS


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def evaluate_experiment(cfg: Any) -> Evaluation:
    """The ``evaluate --json`` object of one resolved config.

    ``{"passive": {"rms": {...}, "p2p": {...}}, "candidate": {...}, "change_pct": {...}}`` with the eleven
    metric names of :mod:`suspbench.physics.metrics`, in SI; ``rms`` also has the ISO 2631-1 weighted
    accelerations ``body_acc_wk``, ``roll_acc_we`` and ``pitch_acc_we`` (computed on request by
    :func:`suspbench.physics.exact.stationary_rms`); change % is signed (negative = reduction) and null
    where the passive value is a numerical zero.
    """
    from suspbench.config.build import build_experiment, require_values
    from suspbench.physics import exact, timedomain

    require_values(cfg)
    ex = build_experiment(cfg)
    out: Evaluation = {"passive": {}, "candidate": {}, "change_pct": {}}
    for case, car in (("passive", ex.passive), ("candidate", ex.car)):
        r = exact.stationary_rms(car, ex.road, None, cfg.evaluator, metrics=EXTRA_METRICS)
        out[case]["rms"] = {m: _finite(float(r[m].reshape(-1)[0])) for m in _metrics("rms")}
        p = timedomain.pulse_p2p(car, ex.pulse, ex.pulse_dt)
        out[case]["p2p"] = {m: _finite(float(p[m])) for m in METRICS}
    for stat in STATISTICS.values():
        pas, cand = out["passive"][stat], out["candidate"][stat]
        out["change_pct"][stat] = {
            m: None if pas[m] is None or cand[m] is None else change_pct_or_none(cand[m], pas[m])
            for m in _metrics(stat)
        }
    return out


def describe(cfg: Any) -> list[str]:
    """One line each for the strut, the random road and the pulse of a resolved config."""
    from suspbench.config.quantities import convert

    r, p, s = cfg.road, cfg.pulse, cfg.suspension
    cls = f"Gd0 = {r.gd0:.4g} m^3" if r.gd0 is not None else f"class {r.road_class}"
    return [
        f"strut: {s.layout_name} layout, network {s.network_name}"
        + (" (" + ", ".join(f"{k} = {v:.6g}" for k, v in s.values.items()) + ")" if s.values else ""),
        f"random road: {r.model}, {cls}, {r.speed:.6g} m/s ({convert(r.speed, 'km/h'):.4g} km/h), "
        f"coherence {r.coherence:g}, scale {r.scale:g}, rear delay {r.rear_delay}",
        f"pulse: {p.shape} {p.height * 1e3:.4g} mm x {p.length:g} m at {p.speed:.6g} m/s "
        f"({convert(p.speed, 'km/h'):.4g} km/h), dt {p.dt * 1e3:g} ms",
    ]


def metrics_table(res: Evaluation, title: str = "") -> Table:
    """Passive, candidate and the improvement % per statistic and metric (positive = better, the paper's
    sign; ``-`` where it is undefined)."""

    def impr(v):
        return None if v is None else -v

    rows = [
        [
            stat,
            m,
            UNITS[m],
            res["passive"][stat][m],
            res["candidate"][stat][m],
            impr(res["change_pct"][stat][m]),
        ]
        for stat in STATISTICS.values()
        for m in _metrics(stat)
    ]
    cols = [*columns("text", "stat", "metric", "unit"), *columns("value", "passive", "candidate")]
    cols.append(Column("impr. %", "pct"))
    return Table(title, cols, rows, [IMPROVEMENT_NOTE])
