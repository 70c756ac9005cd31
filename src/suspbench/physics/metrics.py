"""The eleven output metrics: names, units, order and the statistics taken of them.

Every table, Parquet column and JSON output reads names and units from here.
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

UNITS: dict[str, str] = {
    "body_acc": "m/s^2",
    "roll_acc": "rad/s^2",
    "pitch_acc": "rad/s^2",
    **{f"sws_{c}": "m" for c in CORNERS},
    **{f"dtl_{c}": "N" for c in CORNERS},
}

DESCRIPTIONS: dict[str, str] = {
    "body_acc": "vertical acceleration of the body centre of mass",
    "roll_acc": "body roll angular acceleration",
    "pitch_acc": "body pitch angular acceleration",
    **{f"sws_{c}": f"suspension working space {c} (wheel minus body attachment)" for c in CORNERS},
    **{f"dtl_{c}": f"dynamic tyre load {c}, K_t (Q - Z)" for c in CORNERS},
}

#: The seven metrics the paper's tables report (left side only; the vehicle is symmetric).
PAPER_METRICS: tuple[str, ...] = ("body_acc", "roll_acc", "pitch_acc", "sws_lf", "dtl_lf", "sws_lr", "dtl_lr")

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


def change_pct(candidate: np.ndarray | float, passive: np.ndarray | float) -> np.ndarray:
    """Signed change of ``candidate`` against ``passive`` in %: negative = reduction (better)."""
    c = np.asarray(candidate, dtype=float)
    p = np.asarray(passive, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(p != 0, 100.0 * (c - p) / p, np.nan)
