"""The numba kernels of :mod:`stewart_pin.sizing`: the drive's view of V designs' electric
legs in one pass over their samples, the peak criterion of one motor, the DC bus power.

Private: imported by the sizing (numba loads with the first drive figures). The
expressions are those of :mod:`stewart_pin.drives` (docs/drives.md) sample by sample, for
each design with its own drive parameters: ``F_load = F - m_eq lddot``, ``w = t ldot``,
``w_dot = t lddot`` with ``t = 2 pi G / p``, ``T_load = F_load / t`` divided by the
motoring efficiency when ``F_load ldot >= 0``, times the braking one otherwise; the
tests hold the sizing built on them to a robot built with each motor
(``tests/test_drives_sizing.py``) and the optimizer's batched figures to
:func:`~stewart_pin.sizing.size_drives` (``tests/test_motor_design.py``).
"""

from __future__ import annotations

import numba
import numpy as np

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
# inlined (numba's IR): a call pays two atomic reference-count updates per array argument
_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")

RPM = 60.0 / (2.0 * np.pi)  # rpm per rad/s (drives.RPM)


@_jit
def drive_pass(F, v, a, rows, m_eq, trans, eff_m, eff_b, weights, offset, r, speed, wdot, tl, fl, ww, wl, ll, rr,
               peak_rpm):
    """One pass over one trajectory's samples of the designs ``rows`` of ``F``, ``v``,
    ``a`` (M, N, 6): fills, from sample ``offset`` of the concatenated motions, ``speed``
    (w, rad/s), ``wdot``, ``tl`` (T_load, N m), ``fl`` (F_load, N) (V, N_total, 6), and
    the motion ``r``'s weighted moments (V, R, 6) ``ww = sum w wdot^2``, ``wl = sum w
    wdot T_load``, ``ll = sum w T_load^2``, ``rr = sum w rpm^2``; ``peak_rpm`` (V, 6) the
    largest |w| in rpm so far (start it at 0); ``weights`` (N,) s. Per design (V,):
    ``m_eq`` (kg), ``trans`` (rad/m), ``eff_m``, ``eff_b``."""
    N, L = F.shape[1], F.shape[2]
    for q in range(len(rows)):
        i = rows[q]
        t, m, em, eb = trans[q], m_eq[q], eff_m[q], eff_b[q]
        for leg in range(L):
            sww = swl = sll = srr = 0.0
            top = peak_rpm[q, leg]
            for n in range(N):
                f_load = F[i, n, leg] - m * a[i, n, leg]
                w = v[i, n, leg] * t
                wd = a[i, n, leg] * t
                ideal = f_load / t
                torque = ideal / em if f_load * v[i, n, leg] >= 0.0 else ideal * eb
                rpm = abs(w) * RPM
                k = offset + n
                speed[q, k, leg], wdot[q, k, leg], tl[q, k, leg], fl[q, k, leg] = w, wd, torque, f_load
                c = weights[n]
                sww += c * wd * wd
                swl += c * wd * torque
                sll += c * torque * torque
                srr += c * rpm * rpm
                if rpm > top:
                    top = rpm
            peak_rpm[q, leg] = top
            ww[q, r, leg], wl[q, r, leg], ll[q, r, leg], rr[q, r, leg] = sww, swl, sll, srr


@_inline
def _curve(x, xp, fp):
    """The piecewise-linear curve (xp, fp) at x in [0, xp[-1]] (np.interp's expression)."""
    k = len(xp)
    if x >= xp[k - 1]:
        return fp[k - 1]
    j = 0
    while x >= xp[j + 1]:
        j += 1
    return (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (x - xp[j]) + fp[j]


@_jit
def peak_used(rows, J, speed, wdot, tl, xp, fp, max_speed, out):
    """The peak criterion of one motor (curve ``xp`` rpm, ``fp`` N m, ``max_speed`` rpm)
    for the designs ``rows`` with total inertias ``J`` (len(rows),): ``out`` (len(rows), 6)
    the largest ``|J w_dot + T_load| / peak(min(|w|, max_speed))`` over the samples (inf
    where the curve gives nothing and a torque is needed)."""
    N, L = speed.shape[1], speed.shape[2]
    for q in range(len(rows)):
        i = rows[q]
        for leg in range(L):
            worst = 0.0
            for n in range(N):
                torque = abs(J[q] * wdot[i, n, leg] + tl[i, n, leg])
                available = _curve(min(abs(speed[i, n, leg]) * RPM, max_speed), xp, fp)
                if available > 0.0:
                    used = torque / available
                else:
                    used = np.inf
                if used > worst:
                    worst = used
            out[q, leg] = worst


@_jit
def bus_power(J, kt, resistance, speed, wdot, tl, start, stop, out):
    """The shared DC bus power ``sum_legs (T w + 1.5 R (T / kt)^2)`` (W) of V designs,
    each with its motor's total inertia ``J``, torque constant ``kt`` and ``resistance``
    (0: no copper loss) (V,), over samples ``start:stop``: ``out`` (stop - start, V)."""
    V, L = speed.shape[0], speed.shape[2]
    for i in range(V):
        for n in range(start, stop):
            p = 0.0
            for leg in range(L):
                torque = J[i] * wdot[i, n, leg] + tl[i, n, leg]
                current = torque / kt[i]
                p += torque * speed[i, n, leg] + 1.5 * resistance[i] * current * current
            out[n - start, i] = p


@_jit
def screw_pass(fl, speed, weights, gear, out):
    """The ball screws' load cycle of V designs over all their samples, per design and leg:
    ``out`` (5, V, 6) = ``sum |F_load|^3 |n| dt``, ``sum |n| dt``, ``sum dt``, the largest
    pushing ``F_load`` (0 if none) and the largest ``|n|``, with ``n = w / gear`` the screw
    speed in rpm (``gear`` (V,) the gear ratios) and ``dt`` the ``weights`` (N,) s."""
    V, N, L = fl.shape
    for i in range(V):
        for leg in range(L):
            s3 = s1 = st = push = nmax = 0.0
            for n in range(N):
                rpm = abs(speed[i, n, leg]) * RPM / gear[i]
                f = abs(fl[i, n, leg])
                revs = rpm * weights[n]
                s3 += f * f * f * revs
                s1 += revs
                st += weights[n]
                if fl[i, n, leg] > push:
                    push = fl[i, n, leg]
                if rpm > nmax:
                    nmax = rpm
            out[0, i, leg], out[1, i, leg], out[2, i, leg], out[3, i, leg], out[4, i, leg] = s3, s1, st, push, nmax
