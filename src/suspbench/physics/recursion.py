"""First-order linear recursions, compiled: the inner loop of the time-domain runs and the road's AR(1).

``y[k + 1] = pole * y[k] + x[k]``, ``y[0] = y0``: a single mode of a discrete-time linear system
driven by ``x`` (:mod:`suspbench.physics.timedomain`) and an Ornstein-Uhlenbeck process sampled exactly
(:mod:`suspbench.physics.road`). The arithmetic is the same, operation for operation, as
``scipy.signal.lfilter([0, 1], [1, -pole], x, zi=[y0])`` (direct form II transposed: one multiply and one
add per sample), so the two give the same numbers to the last bit; scipy.signal itself is not imported,
because importing it costs most of a second in a fresh process. Compiled by numba with ``cache=True``,
like :mod:`suspbench.physics.kernel`.

Examples
--------
>>> import numpy as np
>>> first_order(0.5, np.array([1.0, 0.0, 0.0, 2.0]), 4.0)
array([4.  , 3.  , 1.5 , 0.75])
>>> first_order(0.5j, np.array([1.0 + 0.0j, 0.0]), 0.0j)
array([0.+0.j, 1.+0.j])
>>> ar1(0.5, np.array([1.0, 0.0, 2.0]))
array([1.  , 0.5 , 2.25])
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["ar1", "first_order"]


@nb.njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def _run(pole, x, y0, out):  # pragma: no cover - compiled
    y = y0
    for k in range(x.shape[0]):
        out[k] = y
        y = x[k] + pole * y
    return out


def first_order(pole: complex, x: np.ndarray, y0: complex) -> np.ndarray:
    """``y`` with ``y[0] = y0`` and ``y[k + 1] = x[k] + pole * y[k]`` for ``k < len(x) - 1``: as long as
    ``x`` (the last sample of ``x`` drives nothing), real when ``pole``, ``x`` and ``y0`` all are, else
    complex."""
    x = np.ascontiguousarray(x)
    cplx = np.iscomplexobj(x) or isinstance(pole, complex) or isinstance(y0, complex)
    cplx = cplx or np.iscomplexobj(np.asarray(pole)) or np.iscomplexobj(np.asarray(y0))
    if cplx:
        x = x.astype(np.complex128, copy=False)
        return _run(complex(pole), x, complex(y0), np.empty(x.shape[0], np.complex128))
    x = x.astype(np.float64, copy=False)
    return _run(float(pole), x, float(y0), np.empty(x.shape[0], np.float64))


def ar1(a: float, x: np.ndarray) -> np.ndarray:
    """``g[0] = x[0]``, ``g[n] = x[n] + a * g[n - 1]``: ``scipy.signal.lfilter([1], [1, -a], x)``."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.shape[0] == 0:
        return x.copy()
    shifted = np.empty_like(x)
    shifted[:-1] = x[1:]
    shifted[-1] = 0.0
    return _run(float(a), shifted, float(x[0]), np.empty(x.shape[0], np.float64))
