"""The eleven output metrics: names, units, order and the statistics taken of them.

Every table, Parquet column and JSON output reads names and units from here.

Besides the eleven, the frequency-weighted accelerations of ISO 2631-1 (:data:`WEIGHTED`) are computed
on request only (the ``metrics`` argument of :func:`suspbench.physics.exact.stationary_rms`): they are in
no default table or results file.
"""

from __future__ import annotations

import numpy as np

CORNERS: tuple[str, ...] = ("lf", "rf", "lr", "rr")

#: Output names in their canonical order.
METRICS: tuple[str, ...] = (
    "body_acc",
    "roll_acc",
    "pitch_acc",
    "sws_lf",
    "sws_rf",
    "sws_lr",
    "sws_rr",
    "dtl_lf",
    "dtl_rf",
    "dtl_lr",
    "dtl_rr",
)

#: ISO 2631-1 frequency-weighted RMS accelerations, computed only when asked for: name -> (the metric
#: that is weighted, the weighting of :data:`suspbench.physics.weighting.WEIGHTINGS`). W_k weights the
#: vertical acceleration of the body's centre of gravity, W_e its roll and pitch angular accelerations.
WEIGHTED: dict[str, tuple[str, str]] = {
    "body_acc_wk": ("body_acc", "Wk"),
    "roll_acc_we": ("roll_acc", "We"),
    "pitch_acc_we": ("pitch_acc", "We"),
}

#: The metrics computed on request, in their canonical order.
EXTRA_METRICS: tuple[str, ...] = tuple(WEIGHTED)

UNITS: dict[str, str] = {
    "body_acc": "m/s^2",
    "roll_acc": "rad/s^2",
    "pitch_acc": "rad/s^2",
    **{f"sws_{c}": "m" for c in CORNERS},
    **{f"dtl_{c}": "N" for c in CORNERS},
    "body_acc_wk": "m/s^2",
    "roll_acc_we": "rad/s^2",
    "pitch_acc_we": "rad/s^2",
}

_SIDES = {"lf": "front-left", "rf": "front-right", "lr": "rear-left", "rr": "rear-right"}
#: Short labels for plots and tables.
LABELS: dict[str, str] = {
    "body_acc": "body acceleration",
    "roll_acc": "roll acceleration",
    "pitch_acc": "pitch acceleration",
    **{f"sws_{c}": f"{_SIDES[c]} working space" for c in CORNERS},
    **{f"dtl_{c}": f"{_SIDES[c]} dynamic tyre load" for c in CORNERS},
}

DESCRIPTIONS: dict[str, str] = {
    "body_acc": "vertical acceleration of the body centre of mass",
    "roll_acc": "body roll angular acceleration",
    "pitch_acc": "body pitch angular acceleration",
    **{f"sws_{c}": f"suspension working space {c} (wheel minus body attachment)" for c in CORNERS},
    **{f"dtl_{c}": f"dynamic tyre load {c}, K_t (Q - Z)" for c in CORNERS},
    "body_acc_wk": "vertical acceleration of the body centre of mass, ISO 2631-1 W_k weighted",
    "roll_acc_we": "body roll angular acceleration, ISO 2631-1 W_e weighted",
    "pitch_acc_we": "body pitch angular acceleration, ISO 2631-1 W_e weighted",
}

#: The seven metrics the paper's tables report (left side only; the vehicle is symmetric).
PAPER_METRICS: tuple[str, ...] = ("body_acc", "roll_acc", "pitch_acc", "sws_lf", "dtl_lf", "sws_lr", "dtl_lr")


def extra_metrics(metrics) -> tuple[str, ...]:
    """The on-request metrics (:data:`EXTRA_METRICS`) among ``metrics``, in canonical order.

    Parameters
    ----------
    metrics : iterable of str or None
        Metric names; names of :data:`METRICS` are allowed (and left out of the result), any other name
        is a ValueError. None: no extra metric.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> extra_metrics(["body_acc", "body_acc_wk"])
    ('body_acc_wk',)
    >>> extra_metrics(None)
    ()
    """
    if metrics is None:
        return ()
    names = [metrics] if isinstance(metrics, str) else list(metrics)
    unknown = [m for m in names if m not in METRICS and m not in WEIGHTED]
    if unknown:
        raise ValueError(f"metric {unknown[0]!r}: expected one of {', '.join(METRICS + EXTRA_METRICS)}")
    return tuple(m for m in EXTRA_METRICS if m in names)


#: Statistic per excitation.
STATISTICS = {"random": "rms", "pulse": "p2p"}


def rms(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Root mean square along ``axis``."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(x * x, axis=axis))


def p2p(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Peak-to-peak (max - min) along ``axis``."""
    x = np.asarray(x, dtype=float)
    return np.max(x, axis=axis) - np.min(x, axis=axis)


#: A passive value whose magnitude is at most this (in its SI unit) is a numerical zero, e.g. the roll of a
#: symmetric car on a pulse that both tracks get (~1e-13 rad/s^2): no change % is computed against it. Every
#: real statistic of this model is many orders of magnitude larger (RMS working space ~1e-3 m).
ZERO_TOL = 1e-9


def change_pct(candidate: np.ndarray | float, passive: np.ndarray | float) -> np.ndarray:
    """Signed change of ``candidate`` against ``passive`` in %: negative = reduction (better).

    The one rule for every table, Parquet column and console line: NaN where the passive value is a
    numerical zero (``|passive| <= ZERO_TOL``) or either value is not finite.

    Parameters
    ----------
    candidate, passive : float or ndarray
        The same statistic of the same metric, in SI (broadcast against each other).

    Returns
    -------
    ndarray
        ``100 * (candidate - passive) / passive``, a 0-d array for scalar input.

    Examples
    --------
    >>> float(change_pct(1.5, 2.0))
    -25.0
    >>> bool(np.isnan(change_pct(5.3e-13, 8.2e-14)))
    True
    """
    c = np.asarray(candidate, dtype=float)
    p = np.asarray(passive, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out = 100.0 * (c - p) / p
    return np.where((np.abs(p) > ZERO_TOL) & np.isfinite(out), out, np.nan)


def change_pct_or_none(candidate: float, passive: float) -> float | None:
    """:func:`change_pct` of two scalars as a float, or None where it is not defined (JSON/Parquet null)."""
    v = float(change_pct(candidate, passive))
    return None if np.isnan(v) else v
