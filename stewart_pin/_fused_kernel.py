"""The numba kernel of :mod:`stewart_pin.fused`: Eq. 1-25 per mechanism, sample and leg.

Private: imported by :mod:`stewart_pin.fused` on its first evaluation, so that importing
the package does not load numba. The equations and their derivation are those of
:mod:`stewart_pin.kinematics` and :mod:`stewart_pin.analytic` (same symbols).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["kernel", "kernel_into", "scratch", "ZERO_LENGTH", "SINGULAR_UJOINT", "SINGULAR_JACOBIAN"]

# status codes of a mechanism's first failure (0: finished); fused then lets the numpy route name it
ZERO_LENGTH, SINGULAR_UJOINT, SINGULAR_JACOBIAN = 1, 2, 3


# nogil: a caller may run the kernel in one thread while others read and write files
_jit = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, nogil=True)
# without numba's runtime (no reference counts, no allocation): kernel_into and what it
# calls. A call of the NRT version pays two atomic count updates per array argument
# (~40), more than the physics of one sample costs
_jit_bare = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, nogil=True, _nrt=False)
# inlined into the caller's IR (numba's inline="always"): small helpers of the compiled loops
_inline = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, nogil=True, inline="always")


# 3-vectors as tuples: numba keeps them in registers
@_jit_bare
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_jit_bare
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@_jit_bare
def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@_jit_bare
def _comb(s, a, t, b):
    """``s a + t b``."""
    return (s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2])


@_jit_bare
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit_bare
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_jit_bare
def _norm_unit(a):
    """``(|a|, a / |a|)``."""
    r = math.sqrt(_dot(a, a))
    return r, _scale(1.0 / r, a)


@_jit_bare
def _fail(status, m, code, k, i):
    """Record the first failure of mechanism m: ``status[m] = (code, sample, leg)``."""
    status[m, 0], status[m, 1], status[m, 2] = code, k, i
    return True


@_jit_bare
def _mat(R, v):
    """``R v`` for R a row-major 9-tuple."""
    return (R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
            R[6] * v[0] + R[7] * v[1] + R[8] * v[2])


@_jit_bare
def _mat_t(R, v):
    """``R^T v`` for R a row-major 9-tuple."""
    return (R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
            R[2] * v[0] + R[5] * v[1] + R[8] * v[2])


@_jit_bare
def _vec(a, m, i):
    """Row ``a[m, i]`` (3,) of an (M, L, 3) array as a tuple."""
    return (a[m, i, 0], a[m, i, 1], a[m, i, 2])


@_jit_bare
def _platform(X, Xd, Xdd, pm):
    """Per sample into the first N rows of pm (>= N, 15): R row-major (9), Omega (3),
    Omegadot (3) in B, with ``R = Rz(psi) Ry(theta) Rx(phi)``, ``Omega = E eulerdot``,
    ``Omegadot = E eulerddot + Edot eulerdot`` (as :func:`stewart_pin.kinematics.platform_motion`)."""
    N = X.shape[0]
    for k in range(N):
        cf, sf = math.cos(X[k, 3]), math.sin(X[k, 3])
        ct, st = math.cos(X[k, 4]), math.sin(X[k, 4])
        cp, sp = math.cos(X[k, 5]), math.sin(X[k, 5])
        fd, td, pd = Xd[k, 3], Xd[k, 4], Xd[k, 5]
        fdd, tdd, pdd = Xdd[k, 3], Xdd[k, 4], Xdd[k, 5]
        r = pm[k]
        r[0] = cp * ct
        r[1] = cp * st * sf - sp * cf
        r[2] = cp * st * cf + sp * sf
        r[3] = sp * ct
        r[4] = sp * st * sf + cp * cf
        r[5] = sp * st * cf - cp * sf
        r[6] = -st
        r[7] = ct * sf
        r[8] = ct * cf
        # E = [[cp ct, -sp, 0], [sp ct, cp, 0], [-st, 0, 1]]
        r[9] = cp * ct * fd - sp * td
        r[10] = sp * ct * fd + cp * td
        r[11] = -st * fd + pd
        # Edot = [[-sp pd ct - cp st td, -cp pd, 0], [cp pd ct - sp st td, -sp pd, 0], [-ct td, 0, 0]]
        r[12] = cp * ct * fdd - sp * tdd + (-sp * pd * ct - cp * st * td) * fd - cp * pd * td
        r[13] = sp * ct * fdd + cp * tdd + (cp * pd * ct - sp * st * td) * fd - sp * pd * td
        r[14] = -st * fdd + pdd - ct * td * fd


@_jit_bare
def _solve6(A, b):
    """Solve ``A x = b`` (6x6) in place by Gaussian elimination with partial pivoting (the
    LU of LAPACK's gesv); ``b`` becomes ``x`` and ``A`` its factors ``P A = L U`` (the
    multipliers of L below the diagonal). False when a pivot is exactly zero."""
    for c in range(6):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, 6):
            v = abs(A[r, c])
            if v > best:
                best, p = v, r
        if not best > 0.0:
            return False
        if p != c:
            for q in range(6):
                A[c, q], A[p, q] = A[p, q], A[c, q]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, 6):
            fac = A[r, c] * inv
            A[r, c] = fac
            if fac != 0.0:
                for q in range(c + 1, 6):
                    A[r, q] -= fac * A[c, q]
                b[r] -= fac * b[c]
    for c in range(5, -1, -1):
        s = b[c]
        for q in range(c + 1, 6):
            s -= A[c, q] * b[q]
        b[c] = s / A[c, c]
    return True


@_jit_bare
def _inverse_frobenius2(LU, y):
    """``||A^-1||_F^2`` from the factors ``P A = L U`` of :func:`_solve6` (the row
    permutation leaves the Frobenius norm unchanged: ``A^-1 = U^-1 L^-1 P``); y (6,): working space."""
    total = 0.0
    for j in range(6):  # column j of U^-1 L^-1: forward on e_j, then back
        for r in range(6):
            s = 1.0 if r == j else 0.0
            for q in range(j, r):
                s -= LU[r, q] * y[q]
            y[r] = s if r >= j else 0.0
        for c in range(5, -1, -1):
            s = y[c]
            for q in range(c + 1, 6):
                s -= LU[c, q] * y[q]
            y[c] = s / LU[c, c]
            total += y[c] * y[c]
    return total


@_inline
def _lu6(A, piv):
    """LU factorization with partial pivoting of A (6x6) in place (L unit-lower below the
    diagonal, U on and above; rows swapped as in LAPACK getrf, ``piv[c]`` the row swapped
    with row c); False when a pivot is exactly zero. With :func:`_lu_solve6`, for callers
    that solve several right-hand sides with one factorization (:func:`_solve6` solves one
    while it factorizes)."""
    for c in range(6):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, 6):
            if abs(A[r, c]) > best:
                best, p = abs(A[r, c]), r
        if not best > 0.0:
            return False
        piv[c] = p
        if p != c:
            for q in range(6):
                A[c, q], A[p, q] = A[p, q], A[c, q]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, 6):
            A[r, c] *= inv
            fac = A[r, c]
            if fac != 0.0:
                for q in range(c + 1, 6):
                    A[r, q] -= fac * A[c, q]
    return True


@_inline
def _lu_solve6(A, piv, b):
    """``b = M^-1 b`` in place with M's factors from :func:`_lu6`."""
    for c in range(6):  # the row swaps first (whole rows were swapped), then L y = P b
        p = piv[c]
        if p != c:
            b[c], b[p] = b[p], b[c]
    for c in range(6):
        for r in range(c + 1, 6):
            b[r] -= A[r, c] * b[c]
    for c in range(5, -1, -1):
        acc = b[c]
        for q in range(c + 1, 6):
            acc -= A[c, q] * b[q]
        b[c] = acc / A[c, c]


@_jit
def scratch(N, L):
    """The working arrays of :func:`kernel_into` for up to N samples and L legs:
    (pm (N, 15), A (6, 6), rhs (6,), nl, latl, zmu (L, 3), hl, dl (L,))."""
    return (np.empty((N, 15)), np.empty((6, 6)), np.empty(6), np.empty((L, 3)), np.empty((L, 3)),
            np.empty((L, 3)), np.empty(L), np.zeros(L))


@_jit
def kernel(X, Xd, Xdd, ext, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c,
           load_I, grav, fp_const, fpn, drive, singular_tol, full, F, lengths, speeds, accels, sph, MB,
           status, stroke_lo, stroke_hi, stroke, cond):
    """Eq. 1-25 (:func:`kernel_into`, which this calls with fresh working arrays)."""
    pm, A, rhs, nl, latl, zmu, hl, dl = scratch(X.shape[0], base.shape[1])
    kernel_into(X, Xd, Xdd, ext, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c,
                load_I, grav, fp_const, fpn, drive, singular_tol, full, F, lengths, speeds, accels, sph,
                MB, status, stroke_lo, stroke_hi, stroke, cond, pm, A, rhs, nl, latl, zmu, hl, dl)


@_jit_bare
def kernel_into(X, Xd, Xdd, ext, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c,
                load_I, grav, fp_const, fpn, drive, singular_tol, full, F, lengths, speeds, accels, sph, MB,
                status, stroke_lo, stroke_hi, stroke, cond, pm, A, rhs, nl, latl, zmu, hl, dl):
    """Eq. 1-25 for M mechanisms x N samples x L legs (see the module docstring).

    Inputs (C-contiguous float64): X, Xd, Xdd (N, 6); ext (N, 6) external wrench on the
    load (moment about P) or (0, 6); per mechanism: base, plat, xax (M, L, 3), zh (M,),
    mc, cc, mp, cpis (M, L), inertia (M, L, 3) = I_c + I_p principal, load_m (M,), load_c
    (M, 3), load_I (M, 3, 3), grav (M, 3), fp_const (M,) the constant pneumatic force,
    fpn (M, N, L - 6) prescribed pneumatic forces (overrides fp_const) or (0, 0, 0);
    drive (M, 4) = (m_eq, Fc, cv, vs) of the electric legs' drive (:mod:`stewart_pin.drives`:
    F_i += m_eq lddot_i + Fc tanh(ldot_i / vs) + cv ldot_i; m_eq = Fc = cv = 0 adds nothing).
    ``full`` False: lengths and speeds only. Outputs: F, lengths, speeds, accels (lddot)
    (M, N, L); sph, MB
    (M, N, L, 3) or (0, 0, 0, 3); status (M, 3) = (code, sample, leg) of the first failure.

    Checks in the same pass (``full`` only): stroke_lo, stroke_hi (M, L) the allowed leg
    lengths (tolerance included) or (0, 0): stroke (M, 2) = (sample, leg) of the first
    length outside them in time (lowest leg at that sample; -1 when none: the caller
    fills it); cond (M, N) or (0, 0): the upper bound ``||J||_F ||J^-1||_F`` of the
    electric legs' Jacobian's 2-norm condition number (J rows ``[n_i; R s'_i x n_i]``,
    the transpose of the solve's matrix: the same norms), from the solve's own LU
    (:func:`stewart_pin.kinematics.jacobian_condition_screened`'s screen).

    Working arrays from the caller (:func:`scratch`; allocation-free, for the compiled
    simulation's one-sample calls): pm (>= N, 15), A (6, 6), rhs (6,), nl, latl, zmu
    (L, 3), hl, dl (L,); their contents on entry do not matter.
    """
    N = X.shape[0]
    M, L = base.shape[0], base.shape[1]
    _platform(X, Xd, Xdd, pm)
    has_ext = ext.shape[0] > 0
    has_fpn = fpn.shape[0] > 0
    want_reactions = sph.shape[0] > 0
    want_stroke = stroke_lo.shape[0] > 0
    want_cond = cond.shape[0] > 0
    # dl: the drive's part of F_i (electric legs), zeroed per mechanism
    for m in range(M):
        meq, dfc, dcv, dvs = drive[m, 0], drive[m, 1], drive[m, 2], drive[m, 3]
        has_drive = meq != 0.0 or dfc != 0.0 or dcv != 0.0
        dl[:] = 0.0
        g = (grav[m, 0], grav[m, 1], grav[m, 2])
        lm = load_m[m]
        com = (load_c[m, 0], load_c[m, 1], load_c[m, 2])
        I = load_I[m]
        Il = (I[0, 0], I[0, 1], I[0, 2], I[1, 0], I[1, 1], I[1, 2], I[2, 0], I[2, 1], I[2, 2])
        failed = False
        for k in range(N):
            r = pm[k]
            R = (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8])
            Om, Omd = (r[9], r[10], r[11]), (r[12], r[13], r[14])
            P = (X[k, 0], X[k, 1], X[k, 2] + zh[m])
            Pd, Pdd = (Xd[k, 0], Xd[k, 1], Xd[k, 2]), (Xdd[k, 0], Xdd[k, 1], Xdd[k, 2])
            if full:
                # platform wrench (Eq. 21-22, load alone): W = [m (a_t - G); I_t Omd +
                # Omega x I_t Omega + r_t x m (a_t - G)] - external, I_t v = R I (R^T v)
                rt = _mat(R, com)
                at = _add(Pdd, _add(_cross(Omd, rt), _cross(Om, _cross(Om, rt))))
                fa = _scale(lm, _sub(at, g))
                IOm = _mat(R, _mat(Il, _mat_t(R, Om)))
                mom = _add(_add(_mat(R, _mat(Il, _mat_t(R, Omd))), _cross(Om, IOm)), _cross(rt, fa))
                for j in range(3):
                    rhs[j], rhs[3 + j] = fa[j], mom[j]
                if has_ext:
                    for j in range(6):
                        rhs[j] -= ext[k, j]
            for i in range(L):
                # Eq. 1-2
                arm = _mat(R, _vec(plat, m, i))  # R s'
                lv = _sub(_add(arm, P), _vec(base, m, i))
                l, n = _norm_unit(lv)
                if not l >= 1e-12:
                    failed = _fail(status, m, ZERO_LENGTH, k, i)
                    break
                il = 1.0 / l
                # Eq. 3-5: qdot = Pdot + Omega x R s', ldot = qdot . n, ndot = (qdot - ldot n) / l
                w = _cross(Om, arm)
                qd = _add(w, Pd)
                ld = _dot(qd, n)
                lengths[m, k, i] = l
                speeds[m, k, i] = ld
                if not full:
                    continue
                if want_stroke and stroke[m, 0] < 0 and not (stroke_lo[m, i] <= l <= stroke_hi[m, i]):
                    stroke[m, 0], stroke[m, 1] = k, i
                nd = _comb(il, qd, -ld * il, n)
                # U-joint frame: y = n x x / |n x x|, z = x x y, b = n.z = |n x x|, a = n.x
                x = _vec(xax, m, i)
                b, y = _norm_unit(_cross(n, x))
                if not b >= singular_tol:
                    failed = _fail(status, m, SINGULAR_UJOINT, k, i)
                    break
                ib = 1.0 / b
                z = _cross(x, y)
                a = _dot(n, x)
                # Eq. 9-11
                wx = -_dot(nd, y) * ib
                wy = _dot(nd, x) * ib
                # Eq. 8: qddot = Pddot + Omd x R s' + Omega x (Omega x R s'),
                # lddot = qddot . n + l |ndot|^2, nddot = (qddot - lddot n - 2 ldot ndot) / l
                qdd = _add(Pdd, _add(_cross(Omd, arm), _cross(Om, w)))
                ldd = _dot(qdd, n) + l * _dot(nd, nd)
                accels[m, k, i] = ldd
                if has_drive and i < 6:
                    dl[i] = meq * ldd + dfc * math.tanh(ld / dvs) + dcv * ld
                ndd = _scale(il, _sub(qdd, _comb(ldd, n, 2.0 * ld, nd)))
                # Eq. 13-15: lambda / l = nddot - omega x ndot - wx wy a y
                wxwy = wx * wy
                lam = _sub(ndd, _add(_comb(wx, _cross(x, nd), wy, _cross(y, nd)), _scale(wxwy * a, y)))
                wxd = -_dot(lam, y) * ib
                wyd = _dot(lam, x) * ib
                # Eq. 19 in the leg frame (e_x, y, n), e_x = y x n (see analytic._leg_terms)
                I1, I2, I3 = inertia[m, i, 0], inertia[m, i, 1], inertia[m, i, 2]
                t1 = I1 * wxd * b + (I3 - I2 - I1) * wxwy * a
                t2 = I2 * wyd + (I1 - I3) * wx * wx * a * b
                t3 = I3 * wxd * a + (I3 + I2 - I1) * wxwy * b
                # m_p (a_p - G), a_p = lddot n + 2 ldot ndot + (l - c_p) nddot;
                # K = m_c c_c (a_c - G) + (l - c_p) m_p (a_p - G), a_c = c_c nddot
                dp = l - cpis[m, i]
                fp = _scale(mp[m, i], _sub(_add(_comb(ldd, n, 2.0 * ld, nd), _scale(dp, ndd)), g))
                K = _comb(mc[m, i] * cc[m, i], _sub(_scale(cc[m, i], ndd), g), dp, fp)
                h = _dot(fp, n)  # Eq. 20
                mu = t3 / b  # Eq. 17: M_B = mu z
                # Eq. 18: G = -F^l_M = ((K.n) n - K - t2 e_x + (t1 + mu a) y) / l
                G = _scale(il, _add(_sub(_scale(_dot(K, n), n), K),
                                    _comb(t1 + mu * a, y, -t2, _cross(y, n))))
                # platform (Eq. 21-24): J_V row [n; R s' x n]; rhs -= [G; R s' x G]
                jm = _cross(arm, n)
                Gm = _cross(arm, G)
                for j in range(3):
                    rhs[j] -= G[j]
                    rhs[3 + j] -= Gm[j]
                if i < 6:
                    for j in range(3):
                        A[j, i], A[3 + j, i] = n[j], jm[j]
                else:  # Eq. 23-24: the pneumatic f = F - h is known
                    Fi = fpn[m, k, i - 6] if has_fpn else fp_const[m]
                    F[m, k, i] = Fi
                    f = Fi - h
                    for j in range(3):
                        rhs[j] -= f * n[j]
                        rhs[3 + j] -= f * jm[j]
                hl[i] = h
                for j in range(3):
                    nl[i, j], latl[i, j], zmu[i, j] = n[j], G[j], mu * z[j]
            if failed:
                break
            if not full:
                continue
            if want_cond:
                jf2 = 0.0
                for c in range(6):
                    for j in range(6):
                        jf2 += A[j, c] * A[j, c]
            if not _solve6(A, rhs):
                _fail(status, m, SINGULAR_JACOBIAN, k, 0)
                break
            for i in range(6):  # Eq. 25: F_i = f_i + h_i (+ the drive's part)
                F[m, k, i] = rhs[i] + hl[i] + dl[i]
            if want_reactions:
                for i in range(L):
                    f = F[m, k, i] - hl[i] - (dl[i] if i < 6 else 0.0)
                    for j in range(3):
                        sph[m, k, i, j] = f * nl[i, j] + latl[i, j]
                        MB[m, k, i, j] = zmu[i, j]
            if want_cond:  # rhs is free now: the working space
                cond[m, k] = math.sqrt(jf2 * _inverse_frobenius2(A, rhs))
