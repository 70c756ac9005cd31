"""ISO 2631-1:1997 frequency weightings W_k, W_d and W_e: transfer functions, realisations, filters.

ISO 2631-1:1997 (Annex A, normative) defines each weighting as a product of four analogue factors in
the Laplace variable s (rad/s), with omega_i = 2 pi f_i:

* band-limiting high-pass, 2nd-order Butterworth (Q1 = 1/sqrt(2)) at f1,
  H_h(s) = s^2 / (s^2 + omega_1 s / Q1 + omega_1^2);
* band-limiting low-pass, 2nd-order Butterworth (Q2 = 1/sqrt(2)) at f2,
  H_l(s) = omega_2^2 / (s^2 + omega_2 s / Q2 + omega_2^2);
* acceleration-velocity transition (proportional to acceleration below f3, to velocity above f4),
  H_t(s) = (1 + s/omega_3) / (1 + s/(Q4 omega_4) + s^2/omega_4^2);
* upward step (W_k only; steepness about 6 dB per octave between f5 and f6),
  H_s(s) = (1 + s/(Q5 omega_5) + s^2/omega_5^2) / (1 + s/(Q6 omega_6) + s^2/omega_6^2) (omega_5/omega_6)^2,

so that H = H_h H_l H_t H_s with no further gain factor (all three weightings have the gain K = 1 of
ISO 8041). The parameters, from Annex A's table of transfer-function parameters (ISO 8041:2005 tabulates
the same values for instruments):

=========  ====  =====  =====  =====  ====  ====  ====  ====  ====  ======================================
weighting  f1    f2     f3     f4     Q4    f5    Q5    f6    Q6    use (ISO 2631-1 clauses 6 to 8)
=========  ====  =====  =====  =====  ====  ====  ====  ====  ====  ======================================
W_k        0.4   100    12.5   12.5   0.63  2.37  0.91  3.35  0.91  vertical (z) acceleration, m/s^2
W_d        0.4   100    2.0    2.0    0.63  --    --    --    --    horizontal (x, y) acceleration, m/s^2
W_e        0.4   100    1.0    1.0    0.63  --    --    --    --    rotational (roll, pitch, yaw), rad/s^2
=========  ====  =====  =====  =====  ====  ====  ====  ====  ====  ======================================

Frequencies in Hz, Q1 = Q2 = 1/sqrt(2) for all; "--" is a factor that is absent (f5 = f6 = infinity in
the standard's table, H_s = 1). W_k and W_d are the standard's principal weightings (its Table 3 gives
their values in one-third octave bands), W_e an additional one (Table 4). The multiplying factors k of
the evaluation clauses (per axis and posture) are not part of the weighting and are not applied here.

Every factor is a biquad (a second-order section), and the numbers are computed from those sections:

* :func:`sections` gives the four (or three) factors as (num, den) in s, each denominator monic;
* :func:`transfer_function` multiplies them out (``numpy.polymul``) into one num(s)/den(s);
* :func:`response` and :func:`magnitude` evaluate H(j 2 pi f) section by section, which avoids the
  poor conditioning of the expanded polynomials (their roots span 0.4 Hz to 100 Hz);
* :func:`state_space` realises the cascade of sections with states scaled per section (below);
* :func:`sos` and :func:`filter_signal` discretise each section by the bilinear transform;
* :func:`weighted_rms_from_psd` integrates |H|^2 against a one-sided PSD.

State-space realisation: each section (b2 s^2 + b1 s + b0)/(s^2 + (omega/Q) s + omega^2) is written with
the states x1 = z, x2 = z'/omega of z = omega^2/(s^2 + (omega/Q) s + omega^2) u,

    A_i = [[0, omega], [-omega, -omega/Q]],  B_i = [0, omega]^T,
    C_i = [b0/omega^2 - b2, b1/omega - b2/Q],  D_i = b2,

so every entry of A_i and B_i scales with its own omega and the states of each section are of the
order of its input (unit DC gain to x1); the sections are chained output to input (A block lower
triangular). This cascade keeps the 0.4 Hz and 100 Hz dynamics in separate, equally scaled blocks,
where a controllable canonical form of the expanded denominator would mix coefficients from 1 to 7e12
(W_k). The realisation is minimal (order 8 for W_k, 6 for W_d and W_e): no zero of any factor
coincides with a pole of another.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.signal

from suspbench.errors import SuspbenchError

#: Quality factor of the 2nd-order Butterworth band limits (ISO 2631-1 Annex A: Q1 = Q2 = 1/sqrt(2)).
BUTTERWORTH_Q = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class Weighting:
    """The constants of one ISO 2631-1 frequency weighting, as the standard gives them (Hz).

    Attributes
    ----------
    name : str
        The standard's symbol, e.g. ``"Wk"``.
    doc : str
        What the weighting is applied to.
    f1, f2 : float
        Corner frequencies of the high-pass and low-pass band limits, Hz.
    f3, f4 : float
        Acceleration-velocity transition: zero at f3, pole pair at f4, Hz.
    q4 : float
        Quality factor of the transition's pole pair.
    f5, q5, f6, q6 : float or None
        Upward step: zero pair at f5 (quality q5), pole pair at f6 (quality q6); ``None`` when the
        weighting has no upward step.
    q1, q2 : float
        Quality factors of the band limits (1/sqrt(2), Butterworth).

    Examples
    --------
    >>> w = WEIGHTINGS["Wk"]
    >>> w.f5, w.f6, w.has_step
    (2.37, 3.35, True)
    >>> round(w.omega(w.f4), 4)  # rad/s
    78.5398
    """

    name: str
    doc: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None
    q1: float = BUTTERWORTH_Q
    q2: float = BUTTERWORTH_Q

    @property
    def has_step(self) -> bool:
        """Whether the weighting has the upward-step factor H_s."""
        return self.f5 is not None

    @staticmethod
    def omega(f_hz: float) -> float:
        """Angular frequency 2 pi f (rad/s) of a frequency in Hz."""
        return 2.0 * math.pi * f_hz


#: The weightings of ISO 2631-1:1997 Annex A (table of transfer-function parameters), by symbol.
WEIGHTINGS: Mapping[str, Weighting] = {
    "Wk": Weighting(
        "Wk",
        "vertical (z-axis) acceleration, seated, standing and recumbent (principal weighting)",
        f1=0.4,
        f2=100.0,
        f3=12.5,
        f4=12.5,
        q4=0.63,
        f5=2.37,
        q5=0.91,
        f6=3.35,
        q6=0.91,
    ),
    "Wd": Weighting(
        "Wd",
        "horizontal (x- and y-axis) acceleration, seated, standing and recumbent (principal weighting)",
        f1=0.4,
        f2=100.0,
        f3=2.0,
        f4=2.0,
        q4=0.63,
    ),
    "We": Weighting(
        "We",
        "rotational (roll, pitch and yaw) angular acceleration, seated (additional weighting)",
        f1=0.4,
        f2=100.0,
        f3=1.0,
        f4=1.0,
        q4=0.63,
    ),
}


def _weighting(name: str) -> Weighting:
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        raise SuspbenchError("weighting", name, "one of " + ", ".join(map(repr, WEIGHTINGS))) from None


def sections(name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The factors of a weighting as second-order sections in s, in the order H_h, H_l, H_t, H_s.

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS` (``"Wk"``, ``"Wd"``, ``"We"``).

    Returns
    -------
    list of (num, den)
        One pair per factor, each an array of three coefficients (s^2, s, 1), highest power first,
        with ``den`` monic: high-pass, low-pass, acceleration-velocity transition and, for W_k, the
        upward step. H(s) is the product of num(s)/den(s) over the list.

    Examples
    --------
    >>> [len(sections(n)) for n in ("Wk", "Wd", "We")]
    [4, 3, 3]
    >>> num, den = sections("We")[2]  # transition at f3 = f4 = 1 Hz: omega (s + omega)/(s^2 + ...)
    >>> np.allclose(num, [0.0, 2 * np.pi, (2 * np.pi) ** 2]), round(float(den[1] / (2 * np.pi)), 4)
    (True, 1.5873)
    """
    w = _weighting(name)
    w1, w2, w3, w4 = (w.omega(f) for f in (w.f1, w.f2, w.f3, w.f4))
    out = [
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / w.q1, w1 * w1])),
        (np.array([0.0, 0.0, w2 * w2]), np.array([1.0, w2 / w.q2, w2 * w2])),
        # (1 + s/w3)/(1 + s/(q4 w4) + s^2/w4^2) times w4^2/w4^2
        (np.array([0.0, w4 * w4 / w3, w4 * w4]), np.array([1.0, w4 / w.q4, w4 * w4])),
    ]
    if w.has_step:
        w5, w6 = w.omega(w.f5), w.omega(w.f6)
        # (w5/w6)^2 (1 + s/(q5 w5) + s^2/w5^2)/(1 + s/(q6 w6) + s^2/w6^2): both quadratics monic
        out.append((np.array([1.0, w5 / w.q5, w5 * w5]), np.array([1.0, w6 / w.q6, w6 * w6])))
    return out


def transfer_function(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of H(s) = num(s)/den(s), the product of the weighting's factors.

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.

    Returns
    -------
    num, den : ndarray
        Real polynomial coefficients in s (rad/s), highest power first, ``den`` monic, ``num`` without
        leading zeros (degrees 5/8 for W_k, 3/6 for W_d and W_e: strictly proper). The products are
        exact up to floating-point rounding of the coefficients (``numpy.polymul`` of the sections).

    See Also
    --------
    sections : the factors, better conditioned for evaluation.

    Examples
    --------
    >>> num, den = transfer_function("Wk")
    >>> len(num) - 1, len(den) - 1
    (5, 8)
    >>> s = 2j * np.pi * 1.0
    >>> round(float(abs(np.polyval(num, s) / np.polyval(den, s))), 4)  # 0.482 in ISO 2631-1 Table 3
    0.4825
    """
    num, den = np.array([1.0]), np.array([1.0])
    for b, a in sections(name):
        num, den = np.polymul(num, b), np.polymul(den, a)
    return np.trim_zeros(num, "f"), den


def response(name: str, f_hz) -> np.ndarray:
    """Complex frequency response H(j 2 pi f) of a weighting, vectorised over ``f_hz``.

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.
    f_hz : array_like
        Frequencies in Hz, any shape.

    Returns
    -------
    ndarray of complex
        H(j 2 pi f), the shape of ``f_hz``; the product of the sections evaluated one by one.

    Examples
    --------
    >>> h = response("Wd", [1.0, 10.0])
    >>> [round(float(v), 4) for v in np.abs(h)]  # ISO 2631-1 Table 3: 1011 at 1 Hz
    [1.011, 0.2017]
    """
    s = 2j * np.pi * np.asarray(f_hz, dtype=float)
    h = np.ones_like(s)
    for b, a in sections(name):
        h = h * (np.polyval(b, s) / np.polyval(a, s))
    return h


def magnitude(name: str, f_hz) -> np.ndarray:
    """Weighting factor |H(j 2 pi f)|, vectorised over ``f_hz``.

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.
    f_hz : array_like
        Frequencies in Hz, any shape.

    Returns
    -------
    ndarray of float
        |H(j 2 pi f)|, the shape of ``f_hz`` (ISO 2631-1 Tables 3 and 4 list 1000 times this value at
        the nominal one-third octave frequencies, rounded to three significant figures).

    Examples
    --------
    >>> np.round(1000 * magnitude("Wk", [0.5, 1.0, 2.0, 4.0, 8.0]))  # Table 3: 418 482 531 967 1036
    array([ 418.,  482.,  531.,  967., 1036.])
    >>> round(1000 * float(magnitude("We", 1.0)))  # Table 4: 880
    880
    """
    return np.abs(response(name, f_hz))


def _section_state_space(b: np.ndarray, a: np.ndarray):
    """(A, B, C, D) of one section (b2 s^2 + b1 s + b0)/(s^2 + a1 s + a0), states scaled by omega."""
    b2, b1, b0 = b
    _, a1, a0 = a
    w = math.sqrt(a0)
    q = w / a1
    A = np.array([[0.0, w], [-w, -w / q]])
    B = np.array([[0.0], [w]])
    C = np.array([[b0 / (w * w) - b2, b1 / w - b2 / q]])
    D = np.array([[b2]])
    return A, B, C, D


def state_space(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A minimal real realisation (A, B, C, D) of the weighting: a cascade of scaled biquads.

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.

    Returns
    -------
    A : ndarray, shape (n, n)
        Block lower triangular, one 2 x 2 block per section (n = 8 for W_k, 6 for W_d and W_e).
    B : ndarray, shape (n, 1)
    C : ndarray, shape (1, n)
    D : ndarray, shape (1, 1)
        Zero: the low-pass band limit makes every weighting strictly proper.

    Notes
    -----
    C (sI - A)^-1 B + D = num(s)/den(s) of :func:`transfer_function`. Section i has the states
    x1 = z, x2 = z'/omega_i of z = omega_i^2/den_i(s) u_i, so A_i = [[0, w], [-w, -w/Q]] and
    B_i = [0, w]^T scale with the section's own natural frequency w, and section i + 1 is driven by the
    output C_i x_i + D_i u_i of section i. The eigenvalues of A are the poles of the sections, all in the
    open left half-plane.

    Examples
    --------
    >>> A, B, C, D = state_space("Wk")
    >>> A.shape, B.shape, C.shape, D.shape
    ((8, 8), (8, 1), (1, 8), (1, 1))
    >>> bool(np.all(np.linalg.eigvals(A).real < 0))
    True
    >>> s = 2j * np.pi * 4.0
    >>> h = (C @ np.linalg.solve(s * np.eye(8) - A, B) + D).item()
    >>> round(abs(h), 4)  # 0.967 in ISO 2631-1 Table 3
    0.9672
    """
    return tuple(m.copy() for m in _state_space(_weighting(name).name))


@functools.cache
def _state_space(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for b, a in sections(name):
        Ai, Bi, Ci, Di = _section_state_space(b, a)
        n = A.shape[0]
        A = np.block([[A, np.zeros((n, 2))], [Bi @ C, Ai]])
        B = np.vstack([B, Bi @ D])
        C = np.hstack([Di @ C, Ci])
        D = Di @ D
    return A, B, C, D


def _bilinear_biquad(b: np.ndarray, a: np.ndarray, fs: float) -> np.ndarray:
    """One ``sos`` row [n0, n1, n2, 1, d1, d2] of the bilinear transform s = 2 fs (1 - z^-1)/(1 + z^-1)."""
    k = 2.0 * fs

    def z_coefficients(p):
        p2, p1, p0 = p[0] * k * k, p[1] * k, p[2]
        return np.array([p2 + p1 + p0, 2.0 * (p0 - p2), p2 - p1 + p0])

    num, den = z_coefficients(b), z_coefficients(a)
    return np.concatenate([num / den[0], den / den[0]])


def sos(name: str, fs: float) -> np.ndarray:
    """Digital second-order sections of the weighting at sampling rate ``fs`` (bilinear transform).

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.
    fs : float
        Sampling rate, Hz.

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Rows [b0, b1, b2, 1, a1, a2] in z^-1, as ``scipy.signal.sosfilt`` takes them, one per analogue
        section of :func:`sections` (each transformed on its own, without pre-warping).

    Notes
    -----
    The bilinear transform maps the analogue response exactly onto a warped frequency axis: the digital
    response at f is the analogue one at f_a = (fs/pi) tan(pi f/fs), so f_a/f - 1 ~ (pi f/fs)^2/3 and
    the magnitude error is about that times the local log-log slope of |H|. Over 0.1..80 Hz it is at
    most 0.13 % up to 20 Hz and 3.4 % up to 80 Hz at fs = 1 kHz, and 0.03 % and 0.84 % at fs = 2 kHz
    (it falls as fs^-2). The poles map into the open unit disc (the filter is stable) and there is no
    aliasing.

    Examples
    --------
    >>> coeffs = sos("Wk", 1000.0)
    >>> coeffs.shape
    (4, 6)
    >>> _, h = scipy.signal.sosfreqz(coeffs, worN=[4.0], fs=1000.0)
    >>> round(float(abs(h[0])), 4)
    0.9672
    """
    if not (np.isfinite(fs) and fs > 0):
        raise SuspbenchError("fs", fs, "a sampling rate > 0 (Hz)")
    return np.array([_bilinear_biquad(b, a, float(fs)) for b, a in sections(name)])


def filter_signal(name: str, x, fs: float, axis: int = -1, initial: str = "rest") -> np.ndarray:
    """Apply a weighting to a sampled signal in the time domain (bilinear-transformed sections).

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.
    x : array_like
        Samples (acceleration in m/s^2 for W_k and W_d, angular acceleration in rad/s^2 for W_e), any
        shape; filtered along ``axis``, each other index an independent signal.
    fs : float
        Sampling rate, Hz.
    axis : int, optional
        The time axis (default the last).
    initial : {"rest", "steady"}, optional
        The filter's initial state: ``rest`` (zero, the default), or ``steady``: the steady state of a
        constant input equal to each signal's first sample (``scipy.signal.sosfilt_zi``), which removes
        the start-up step of a record that does not start at zero (a measured one).

    Returns
    -------
    ndarray of float
        The weighted signal, the shape of ``x``.

    Notes
    -----
    With ``initial="rest"`` the filter starts from a zero state. The slowest start-up transient is that of the
    0.4 Hz high-pass, decaying as e^{-sigma t} with sigma = omega_1/(2 Q1) = 1.78 /s, so the first
    8 s or so of the output (down to 1e-6 of the input) are not stationary. The discretisation error
    is that of :func:`sos`: the digital response at f equals |H| at (fs/pi) tan(pi f/fs), within
    0.13 % of |H(f)| up to 20 Hz at fs = 1 kHz and within 1 % up to 80 Hz for fs >= 2 kHz.

    Examples
    --------
    >>> fs = 1000.0
    >>> t = np.arange(0, 30.0, 1 / fs)
    >>> y = filter_signal("Wk", np.sin(2 * np.pi * 5.0 * t), fs)
    >>> steady = y[t >= 10.0]
    >>> round(float(np.sqrt(2 * np.mean(steady**2))), 3)  # amplitude; |W_k(5 Hz)| = 1.039
    1.039
    """
    coeffs = sos(name, fs)
    x = np.asarray(x, dtype=float)
    if initial == "rest":
        return scipy.signal.sosfilt(coeffs, x, axis=axis)
    if initial != "steady":
        raise SuspbenchError("initial", initial, "'rest' or 'steady'")
    xm = np.moveaxis(x, axis, -1)  # (..., N)
    if xm.shape[-1] == 0:
        return x.copy()
    step = scipy.signal.sosfilt_zi(coeffs)  # (n_sections, 2): the state for a unit step
    zi = step.reshape((step.shape[0],) + (1,) * (xm.ndim - 1) + (2,)) * xm[None, ..., :1]
    return np.moveaxis(scipy.signal.sosfilt(coeffs, xm, axis=-1, zi=zi)[0], -1, axis)


def weighted_rms_from_psd(name: str, f_hz, psd) -> np.ndarray | float:
    """Frequency-weighted RMS sqrt(int |H(j 2 pi f)|^2 S(f) df) of a one-sided PSD (trapezoid rule).

    Parameters
    ----------
    name : str
        A key of :data:`WEIGHTINGS`.
    f_hz : array_like, shape (n,)
        Increasing frequencies in Hz, n >= 2.
    psd : array_like, shape (..., n)
        One-sided power spectral density S(f) per Hz (e.g. (m/s^2)^2/Hz), so that int_0^inf S df is the
        variance; the last axis matches ``f_hz``, other axes are independent spectra.

    Returns
    -------
    float or ndarray
        The weighted RMS (units of the signal), shape ``psd.shape[:-1]``.

    Notes
    -----
    One-sided convention: white noise of unit intensity (autocorrelation delta(tau), two-sided PSD 1
    per Hz on -inf < f < inf, or 1/(2 pi) per rad/s) has S(f) = 2. Only the band covered by ``f_hz``
    is integrated; the weightings fall as f^2 below 0.4 Hz and as f^-3 (W_k, W_d, W_e) above 100 Hz.

    Examples
    --------
    >>> f = np.geomspace(0.01, 1000.0, 20001)
    >>> round(float(weighted_rms_from_psd("Wk", f, np.full(f.size, 0.01))), 3)  # 0.01 (m/s^2)^2/Hz
    0.457
    """
    f = np.asarray(f_hz, dtype=float)
    s = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0):
        raise SuspbenchError("f_hz", f_hz, "a 1-D increasing array of at least 2 frequencies")
    if s.shape[-1:] != f.shape:
        raise SuspbenchError("psd", s.shape, f"an array whose last axis has {f.size} values (f_hz)")
    var = scipy.integrate.trapezoid(magnitude(name, f) ** 2 * s, f, axis=-1)
    return np.sqrt(var) if np.ndim(var) else float(np.sqrt(var))
