"""Compiled frequency responses of the frequency-grid evaluator (:mod:`suspbench.physics.spectral`).

:func:`track_frf` computes, per parameter set and frequency, what
:func:`suspbench.physics.spectral._track_frf_parts` computes with numpy arrays: each corner's strut
stiffness k(s) = s Y(s), the wheel's elimination, the heave-pitch solve by Cramer's rule and the roll
solve, and the left-side outputs for a unit front and a unit rear input. The loops repeat numpy's
operations in the same order with numpy's own rounding, so every value equals the array code's to the
last bit: a complex product is numpy's (its vectorised loop fuses a multiply and an add:
``re = fma(a.re, b.re, -(a.im b.im))``, ``im = fma(a.re, b.im, a.im b.re)``), a complex quotient is
numpy's (Smith's method with one reciprocal), and a real operand is promoted to a complex one with a
zero imaginary part, as numpy promotes it. Without the temporaries of the array code a dense grid's
responses take a few milliseconds instead of tens.

Compiled by numba with ``cache=True`` (a few seconds on first use, then loaded from the on-disk cache).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic

_OPT = {"cache": True, "error_model": "numpy"}
_INNER = {"cache": True, "error_model": "numpy", "no_cpython_wrapper": True, "no_cfunc_wrapper": True}

#: Output rows of :func:`track_frf` (the symmetric part, then the antisymmetric part).
SYMMETRIC = ("body_acc", "pitch_acc", "sws_lf", "sws_lr", "dtl_lf", "dtl_lr")
ANTISYMMETRIC = ("roll_acc", "sws_lf", "sws_lr", "dtl_lf", "dtl_lr")


@intrinsic
def _fma(typingctx, a, b, c):
    """a * b + c with one rounding (LLVM's ``llvm.fma``)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@nb.njit(**_INNER)
def _mul(a, b):
    """numpy's complex product."""
    ar, ai, br, bi = a.real, a.imag, b.real, b.imag
    return complex(_fma(ar, br, -(ai * bi)), _fma(ar, bi, ai * br))


@nb.njit(**_INNER)
def _div(a, b):
    """numpy's complex quotient."""
    ar, ai, br, bi = a.real, a.imag, b.real, b.imag
    br_abs, bi_abs = abs(br), abs(bi)
    if br_abs >= bi_abs:
        if br_abs == 0.0 and bi_abs == 0.0:
            return complex(ar / br_abs, ai / br_abs)
        rat = bi / br
        scl = 1.0 / (br + bi * rat)
        return complex((ar + ai * rat) * scl, (ai - ar * rat) * scl)
    rat = br / bi
    scl = 1.0 / (bi + br * rat)
    return complex((ar * rat + ai) * scl, (ai * rat - ar) * scl)


@nb.njit(**_INNER)
def _add(a, b):
    return complex(a.real + b.real, a.imag + b.imag)


@nb.njit(**_INNER)
def _sub(a, b):
    return complex(a.real - b.real, a.imag - b.imag)


@nb.njit(**_INNER)
def _c(x):
    """A real number as numpy promotes it to complex."""
    return complex(x, 0.0)


@nb.njit(**_INNER)
def _polyval(c, i, s):
    """netlist.polyval of row ``i`` of the real coefficients ``c`` at the complex point ``s``."""
    out = _c(c[i, 0])
    for j in range(1, c.shape[1]):
        out = _add(_mul(out, s), _c(c[i, j]))
    return out


@nb.njit(**_OPT)
def track_frf(num_f, den_f, num_r, den_r, s, mf, mr, kt, ms, iy, ix, l1, l2, d):
    """Responses (2, 6, B, F) of the symmetric part and (2, 5, B, F) of the antisymmetric part
    (axis 0: unit front input, unit rear input; axis 1: rows :data:`SYMMETRIC`, :data:`ANTISYMMETRIC`;
    each (B, F) block C-contiguous, as numpy's arrays are).

    ``num_f``, ``den_f`` and ``num_r``, ``den_r``: the left front and left rear struts' admittance
    coefficients (rows broadcast over the batch); ``s`` (S, F) = j 2 pi f, one row for every set or
    one per set; the vehicle's unsprung masses, tyre stiffness, body mass and inertias, lever arms and
    track width (SI).
    """
    bsz = max(num_f.shape[0], den_f.shape[0], num_r.shape[0], den_r.shape[0], s.shape[0])
    nf = s.shape[1]
    hs = np.empty((2, 6, bsz, nf), np.complex128)
    ha = np.empty((2, 5, bsz, nf), np.complex128)
    c2, c2l1, c2l2 = 2.0, 2.0 * l1, 2.0 * l2
    c2l1l1, c2l2l2 = 2.0 * l1 * l1, 2.0 * l2 * l2
    chdd = 0.5 * d * d
    mneg2l1 = -2.0 * l1
    mhalfd = -0.5 * d
    for b in range(bsz):
        i_nf, i_df = min(b, num_f.shape[0] - 1), min(b, den_f.shape[0] - 1)
        i_nr, i_dr = min(b, num_r.shape[0] - 1), min(b, den_r.shape[0] - 1)
        i_s = min(b, s.shape[0] - 1)
        for q in range(nf):
            sq = s[i_s, q]
            kf = _div(_mul(sq, _polyval(num_f, i_nf, sq)), _polyval(den_f, i_df, sq))
            kr = _div(_mul(sq, _polyval(num_r, i_nr, sq)), _polyval(den_r, i_dr, sq))
            msf = _mul(_mul(_c(mf), sq), sq)
            msr = _mul(_mul(_c(mr), sq), sq)
            denf = _add(_add(msf, _c(kt)), kf)
            denr = _add(_add(msr, _c(kt)), kr)
            tf = _div(_mul(kf, _c(kt)), denf)
            tr = _div(_mul(kr, _c(kt)), denr)
            ef = _div(_mul(kf, _add(msf, _c(kt))), denf)
            er = _div(_mul(kr, _add(msr, _c(kt))), denr)
            s2 = _mul(sq, sq)
            a11 = _add(_add(_mul(_c(ms), s2), _mul(_c(c2), ef)), _mul(_c(c2), er))
            a12 = _add(_mul(_c(mneg2l1), ef), _mul(_c(c2l2), er))
            a22 = _add(_add(_mul(_c(iy), s2), _mul(_c(c2l1l1), ef)), _mul(_c(c2l2l2), er))
            det = _sub(_mul(a11, a22), _mul(a12, a12))
            droll = _add(_mul(_c(ix), s2), _mul(_c(chdd), _add(ef, er)))
            inv_det = _div(_c(1.0), det)
            inv_f = _div(_c(1.0), denf)
            inv_r = _div(_c(1.0), denr)
            inv_roll = _div(_c(1.0), droll)
            cf = _mul(_add(msf, _c(kt)), inv_f)
            cr = _mul(_add(msr, _c(kt)), inv_r)
            for inp in range(2):
                qf = 1.0 if inp == 0 else 0.0
                qr = 0.0 if inp == 0 else 1.0
                b1 = _add(_mul(_mul(_c(c2), tf), _c(qf)), _mul(_mul(_c(c2), tr), _c(qr)))
                b2 = _sub(_mul(_mul(_c(c2l2), tr), _c(qr)), _mul(_mul(_c(c2l1), tf), _c(qf)))
                z = _mul(_sub(_mul(b1, a22), _mul(a12, b2)), inv_det)
                phi = _mul(_sub(_mul(a11, b2), _mul(a12, b1)), inv_det)
                zb_f = _sub(z, _mul(_c(l1), phi))
                zb_r = _add(z, _mul(_c(l2), phi))
                sws_f = _sub(_mul(_c(kt * qf), inv_f), _mul(cf, zb_f))
                sws_r = _sub(_mul(_c(kt * qr), inv_r), _mul(cr, zb_r))
                hs[inp, 0, b, q] = _mul(s2, z)
                hs[inp, 1, b, q] = _mul(s2, phi)
                hs[inp, 2, b, q] = sws_f
                hs[inp, 3, b, q] = sws_r
                hs[inp, 4, b, q] = _mul(_c(kt), _sub(_sub(_c(qf), zb_f), sws_f))
                hs[inp, 5, b, q] = _mul(_c(kt), _sub(_sub(_c(qr), zb_r), sws_r))
                theta = _mul(_mul(_c(-d), _add(_mul(tf, _c(qf)), _mul(tr, _c(qr)))), inv_roll)
                zb_l = _mul(_c(mhalfd), theta)
                sws_af = _sub(_mul(_c(kt * qf), inv_f), _mul(cf, zb_l))
                sws_ar = _sub(_mul(_c(kt * qr), inv_r), _mul(cr, zb_l))
                ha[inp, 0, b, q] = _mul(s2, theta)
                ha[inp, 1, b, q] = sws_af
                ha[inp, 2, b, q] = sws_ar
                ha[inp, 3, b, q] = _mul(_c(kt), _sub(_sub(_c(qf), zb_l), sws_af))
                ha[inp, 4, b, q] = _mul(_c(kt), _sub(_sub(_c(qr), zb_l), sws_ar))
    return hs, ha
