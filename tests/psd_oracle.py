"""Test oracle: the output PSD sampled pointwise from the frequency responses (|H|^2 with the delay
inside), the independent route the quadrature and exact evaluators are checked against.

It lives with the tests because only the tests use it: the library's evaluators integrate the same
responses with Filon weights (:mod:`suspbench.physics.spectral`) or in closed form
(:mod:`suspbench.physics.exact`).
"""

from __future__ import annotations

import numpy as np

from suspbench.physics.metrics import METRICS
from suspbench.physics.spectral import track_frf, wheel_frf
from suspbench.physics.vehicle import CarModel


def track_frf_general(car: CarModel, f, params=None, delay: float = 0.0):
    """(H_L, H_R): (B, F, 11) responses to the left and right tracks from the general solve."""
    h = wheel_frf(car, f, params)
    s = 2j * np.pi * np.asarray(f, dtype=float)
    e = np.exp(-s * delay)[None, :, None]
    hl = h[..., 0] + h[..., 2] * e
    hr = h[..., 1] + h[..., 3] * e
    return hl, hr


def output_psd(car: CarModel, road, f: np.ndarray, params=None, method: str = "auto") -> np.ndarray:
    """One-sided PSD of the 11 outputs, shape (B, F, 11), in METRICS order."""
    g = np.asarray(road.psd(f), dtype=float)
    rho = float(road.coherence)
    if method == "auto":
        method = "fast" if car.symmetric else "general"
    if method == "fast":
        hs, ha = track_frf(car, f, params, road.delay)
        bsz = max(np.shape(x)[0] for x in hs.values())
        out = np.empty((bsz, len(f), len(METRICS)))
        for j, name in enumerate(METRICS):
            a = np.abs(hs[name]) ** 2
            b = np.abs(ha[name]) ** 2
            out[:, :, j] = (0.5 * (1 + rho)) * a + (0.5 * (1 - rho)) * b
    elif method == "general":
        hl, hr = track_frf_general(car, f, params, road.delay)
        out = np.abs(hl) ** 2 + np.abs(hr) ** 2 + 2 * rho * np.real(hl * np.conj(hr))
    else:
        raise ValueError(f"method {method!r}: expected auto, fast or general")
    return out * g[None, :, None]
