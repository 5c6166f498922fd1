"""The numba pass of the rest linearization (:func:`stewart_pin.modes.rest_linearization`)
and of the natural-frequency screen (``stewart_pin.design.frequency.FrequencyScreen``).

Private: imported on the first call, so that importing the package does not load numba.
The equations are the fused kernel's (:mod:`stewart_pin._fused_kernel`, Eq. 1-25, same
symbols) at rest, ``Xdot = 0``: then ``Omega = 0``, ``ldot = 0``, ``ndot = 0``, ``w_x =
w_y = 0``, and every term is either static (gravity, the pneumatic forces) or linear in
``Xddot``. Per mechanism and pose the kinematics (``R``, ``E``, each leg's ``n``, ``l``,
U-joint frame ``(e_x, y, n)``, ``b = |n x x|``, ``a = n . x``) and the LU of the solve's
matrix ``A_s`` (columns ``[n_i; R s'_i x n_i]``, Eq. 23) are computed once. With ``H v =
[v; R s' x v]`` (a force at the spherical joint as a wrench about P; ``H^T [Pdot; Omega]``
the joint's velocity) and ``T_E = diag(I, E)`` (``[Pdot; Omega] = T_E Xdot``; ``J_L = A_s^T
T_E``, Eq. 7):

- ``f0``: the static forces, ``A_s f = w``, ``F_i = f_i + h_i`` (Eq. 23-25) with per leg
  ``h = -m_p g . n`` and the lateral force ``G_i = ((K . n) n - K) / l``, ``K = -(m_c c_c +
  (l - c_p) m_p) g`` (Eq. 18-20 at ``nddot = 0``), ``w`` = the load's ``[-m g; r_t x (-m
  g)]`` (``r_t = R c``) minus each leg's ``H G_i`` and each pneumatic leg's ``(F - h) H n``.
- ``A = A_s^-1 Mw T_E + diag(m_p + m_eq) J_L``: Eq. 8-19 with ``nddot = (qddot - lddot n) /
  l`` written out in the leg frame (``x - a n = b e_x``) make each leg's lateral force
  ``G_i = -(a_y (qddot . y) y + a_x (qddot . e_x) e_x)``, ``a_y = (c + I1 + I3 a^2 / b^2) /
  l^2``, ``a_x = (c + I2) / l^2``, ``c = m_c c_c^2 + m_p (l - c_p)^2``, and ``h = m_p lddot``:
  ``Mw`` is the load's spatial inertia about P plus ``H (a_y y y^T + a_x e_x e_x^T) H^T`` per
  leg (``+ m_p H n n^T H^T`` for a pneumatic leg, its ``h``); ``m_eq`` the drive's
  reflected mass (its friction is zero at rest).
- ``G = dF0/dX = A_s^-1 Dw T_E + Dh`` analytically: a displacement moves the platform by
  ``dP`` and turns it by ``omega = E dtheta`` (``dR = [omega]x R``); differentiating ``A_s f
  = w`` at the static ``f``, each leg's joint force ``phi = G_i + f_i n`` changes by ``Phi
  dq`` (``dq = H^T [dP; omega]``, ``Phi = s I + a n^T + n b^T`` from ``dn = (dq - (n . dq)
  n) / l``; a gas spring's ``dF = -k_pn dl``, :func:`stewart_pin.modes.pneumatic_stiffness`)
  and its moment arm turns (``(omega x R s') x phi``): ``Dw = -sum H Phi H^T + [0, 0; 0,
  rot]``; ``Dh`` the rows ``dh_i/dX``.

:func:`rest_terms` gives ``f0``, ``A``, ``G`` (12 back-substitutions per pose).
:func:`lowest_frequencies` needs none: ``M = J_L^T A = T_E^T Mw T_E + J_L^T diag(m_p +
m_eq) J_L`` and ``K_X = J_L^T (G + diag(k) J_L) = T_E^T Dw T_E + J_L^T (Dh + diag(k)
J_L)`` (``J_L^T A_s^-1 = T_E^T``), then the lowest eigenvalue of the pencil
(:func:`lowest_eigenvalue`). The tests hold ``f0``, ``A``, ``G`` to the fused kernel on the
rest-dynamics samples (``G`` by central differences), the frequencies to
``modes.frequencies_batch`` and the eigenvalue to numpy's ``eigh``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._fused_kernel import (SINGULAR_JACOBIAN, SINGULAR_UJOINT, ZERO_LENGTH, _add, _comb, _cross, _dot, _lu6,
                            _lu_solve6, _mat, _norm_unit, _scale, _sub, _vec)

__all__ = ["rest_terms", "lowest_frequencies", "lowest_eigenvalue"]

_jit = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, nogil=True)
# the per-pose functions without numba's runtime (no reference counts on the views), as
# _fused_kernel.kernel_into
_jit_bare = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, nogil=True, _nrt=False)

_EPS = 2.220446049250313e-16


@_jit_bare
def _rotations(X, RE):
    """``RE[k]`` (18,) <- ``R = Rz(psi) Ry(theta) Rx(phi)`` and ``E`` (``Omega = E eulerdot``)
    of pose ``X[k]``, row-major (as :func:`stewart_pin._fused_kernel._platform`)."""
    for k in range(X.shape[0]):
        cf, sf = math.cos(X[k, 3]), math.sin(X[k, 3])
        ct, st = math.cos(X[k, 4]), math.sin(X[k, 4])
        cp, sp = math.cos(X[k, 5]), math.sin(X[k, 5])
        r = RE[k]
        r[0], r[1], r[2] = cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf
        r[3], r[4], r[5] = sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf
        r[6], r[7], r[8] = -st, ct * sf, ct * cf
        # E = [[cp ct, -sp, 0], [sp ct, cp, 0], [-st, 0, 1]]
        r[9], r[10], r[11] = cp * ct, -sp, 0.0
        r[12], r[13], r[14] = sp * ct, cp, 0.0
        r[15], r[16], r[17] = -st, 0.0, 1.0


@_jit_bare
def _rank1(S, c, u, v):
    """``S += c u v^T`` (6x6; u, v 6-tuples)."""
    for a in range(6):
        ca = c * u[a]
        for b in range(6):
            S[a, b] += ca * v[b]


@_jit_bare
def _rank1_lower(S, c, u):
    """The lower triangle of ``S += c u u^T`` (6x6)."""
    for a in range(6):
        ca = c * u[a]
        for b in range(a + 1):
            S[a, b] += ca * u[b]


@_jit_bare
def _rank2_lower(S, c, u, v):
    """The lower triangle of ``S += c (u v^T + v u^T)`` (6x6)."""
    for a in range(6):
        cu, cv = c * u[a], c * v[a]
        for b in range(a + 1):
            S[a, b] += cu * v[b] + cv * u[b]


@_jit_bare
def _mirror_lower(S):
    """``S``'s upper triangle <- its lower one."""
    for a in range(6):
        for b in range(a):
            S[b, a] = S[a, b]


@_jit_bare
def _twist(v, arm):
    """``H v = [v; R s' x v]``: the platform wrench (force and moment about P) of a force
    ``v`` at the spherical joint, and the joint's velocity ``H^T [Pdot; Omega]``."""
    w = _cross(arm, v)
    return (v[0], v[1], v[2], w[0], w[1], w[2])


@_jit_bare
def _pose_matrices(m, k, X, RE, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c, load_I, grav,
                   fp_const, fpn, kpn, drive, singular_tol, full, f0, JL, Mw, Dw, Dh, dm, Em, lengths, lg, As, piv,
                   rhs, status):
    """The rest linearization of mechanism m at pose k in the solve's coordinates (module
    docstring), from which ``A = A_s^-1 Mw T_E + diag(dm) J_L`` and ``G = A_s^-1 Dw T_E + Dh``
    (``T_E = diag(I, E)``: ``[Pdot; Omega] = T_E Xdot``; ``A_s`` the solve's matrix, its LU
    left in ``As``, ``piv``; ``J_L = A_s^T T_E``):

    - ``f0`` (6,) the static forces; ``JL`` (6, 6) Eq. 7; ``lengths`` (L,);
    - ``Mw`` (6, 6): the load's spatial inertia about P ``[[m I, -m [r_t]x], [m [r_t]x, I_t -
      m [r_t]x^2]]`` plus each leg's inertia seen at its spherical joint, ``H (a_y y y^T +
      a_x e_x e_x^T) H^T`` (``H v = [v; R s' x v]``; a pneumatic leg adds ``m_p n n^T``,
      its ``h``); ``dm`` (6,) ``m_p + m_eq`` of the electric legs (their ``h`` and drive);
    - ``Dw`` (6, 6): ``d(w - A_s f) / d[P; theta]`` at the static ``f``, with ``w`` the
      right-hand side (the load's weight, the legs' static lateral forces, the pneumatic
      forces): per leg the joint force ``phi = G_i + f_i n`` changes by ``Phi dq`` (``dq =
      H^T [dP; omega]``), ``Phi = s I + a n^T + n b^T``, and its moment arm turns (``(omega
      x R s') x phi``); ``Dh`` (6, 6) rows ``dh_i / dX`` of the electric legs;
    - ``Em`` (3, 3) ``E``.

    ``full`` False: ``Dw`` only its symmetric part (what ``K_X``'s needs: one rank-2
    update per leg instead of two rank-1 ones).

    ``RE`` (N, 18): ``R`` and ``E`` of the poses, row-major (:func:`_rotations`). ``lg``
    (L, 18), ``As`` (6, 6), ``piv`` (6,), ``rhs`` (6,): working space. False (and
    ``status[m]`` = (code, k, leg)) where the fused kernel would fail."""
    L = base.shape[1]
    re = RE[k]
    R = (re[0], re[1], re[2], re[3], re[4], re[5], re[6], re[7], re[8])
    for a in range(3):
        for b in range(3):
            Em[a, b] = re[9 + 3 * a + b]
    P = (X[k, 0], X[k, 1], X[k, 2] + zh[m])
    g = (grav[m, 0], grav[m, 1], grav[m, 2])
    lm = load_m[m]
    meq = drive[m, 0]
    has_fpn = fpn.shape[0] > 0
    rt = _mat(R, (load_c[m, 0], load_c[m, 1], load_c[m, 2]))
    fa0 = _scale(-lm, g)
    mo0 = _cross(rt, fa0)
    for j in range(3):
        rhs[j], rhs[3 + j] = fa0[j], mo0[j]
    # the load's spatial inertia about P
    for a in range(3):  # R I into Dw's corner (free until Dw is built)
        for q in range(3):
            Dw[a, q] = R[3 * a] * load_I[m, 0, q] + R[3 * a + 1] * load_I[m, 1, q] + R[3 * a + 2] * load_I[m, 2, q]
    for a in range(3):
        for b in range(3):
            t = Dw[a, 0] * R[3 * b] + Dw[a, 1] * R[3 * b + 1] + Dw[a, 2] * R[3 * b + 2]  # I_t = R I R^T
            Mw[3 + a, 3 + b] = t + lm * ((rt[0] * rt[0] + rt[1] * rt[1] + rt[2] * rt[2]) * (a == b) - rt[a] * rt[b])
            Mw[a, b] = lm if a == b else 0.0
            Mw[a, 3 + b] = 0.0
    Mw[0, 4], Mw[0, 5], Mw[1, 5] = lm * rt[2], -lm * rt[1], lm * rt[0]  # -m [r_t]x
    Mw[1, 3], Mw[2, 3], Mw[2, 4] = -lm * rt[2], lm * rt[1], -lm * rt[0]
    for a in range(3):
        for b in range(3):
            Mw[3 + a, b] = Mw[b, 3 + a]
    # the legs: kinematics, static terms, the solve's matrix, the inertia at the joints
    for i in range(L):
        arm = _mat(R, _vec(plat, m, i))
        l, n = _norm_unit(_sub(_add(arm, P), _vec(base, m, i)))
        if not l >= 1e-12:
            status[m, 0], status[m, 1], status[m, 2] = ZERO_LENGTH, k, i
            return False
        x = _vec(xax, m, i)
        b, y = _norm_unit(_cross(n, x))
        if not b >= singular_tol:
            status[m, 0], status[m, 1], status[m, 2] = SINGULAR_UJOINT, k, i
            return False
        a = _dot(n, x)
        il = 1.0 / l
        dp = l - cpis[m, i]
        kappa = mc[m, i] * cc[m, i] + dp * mp[m, i]
        ng = _dot(n, g)
        u = _comb(1.0, g, -ng, n)  # P_perp g
        Gl = _scale(kappa * il, u)  # ((K.n) n - K) / l, K = -kappa g
        hn = _twist(n, arm)
        Gm = _cross(arm, Gl)
        for j in range(3):
            rhs[j] -= Gl[j]
            rhs[3 + j] -= Gm[j]
        h0 = -mp[m, i] * ng
        c = mc[m, i] * cc[m, i] * cc[m, i] + mp[m, i] * dp * dp
        ay = (c + inertia[m, i, 0] + inertia[m, i, 2] * a * a / (b * b)) * il * il
        ax = (c + inertia[m, i, 1]) * il * il
        hy = _twist(y, arm)
        hx = _twist(_cross(y, n), arm)  # e_x
        _rank1_lower(Mw, ay, hy)
        _rank1_lower(Mw, ax, hx)
        fpl = 0.0
        kp = 0.0
        if i < 6:
            for j in range(6):
                As[j, i] = hn[j]
        else:
            Fi = fpn[m, k, i - 6] if has_fpn else fp_const[m]
            kp = kpn[m, k, i - 6] if has_fpn else 0.0
            fpl = Fi - h0
            for j in range(6):
                rhs[j] -= fpl * hn[j]
            _rank1_lower(Mw, mp[m, i], hn)
        r = lg[i]
        r[0], r[1], r[2] = arm
        r[3], r[4], r[5] = n
        r[6], r[7], r[8] = u
        r[9], r[10], r[11] = l, kappa, ng
        r[12], r[13], r[14] = h0, fpl, kp
        r[15], r[16], r[17] = hn[3], hn[4], hn[5]  # R s' x n
        lengths[i] = l
    for i in range(6):  # J_L rows [n_i, (R s'_i x n_i)^T E] (Eq. 7)
        for j in range(3):
            JL[i, j] = As[j, i]
            JL[i, 3 + j] = As[3, i] * Em[0, j] + As[4, i] * Em[1, j] + As[5, i] * Em[2, j]
    if not _lu6(As, piv):
        status[m, 0], status[m, 1], status[m, 2] = SINGULAR_JACOBIAN, k, 0
        return False
    _lu_solve6(As, piv, rhs)
    for i in range(6):
        f0[i] = rhs[i] + lg[i, 12]
        lg[i, 13] = rhs[i]  # the static f of the electric legs
        dm[i] = mp[m, i] + meq
    # Dw: the joint forces phi = G_i + f n along dq, and their turning moment arms
    for a in range(6):
        for b in range(6):
            Dw[a, b] = 0.0
    rot = (rt[0] * fa0[0], rt[0] * fa0[1], rt[0] * fa0[2], rt[1] * fa0[0], rt[1] * fa0[1], rt[1] * fa0[2],
           rt[2] * fa0[0], rt[2] * fa0[1], rt[2] * fa0[2])
    rdot = _dot(rt, fa0)
    for i in range(L):
        r = lg[i]
        arm, n, u = (r[0], r[1], r[2]), (r[3], r[4], r[5]), (r[6], r[7], r[8])
        l, kappa, ng, fi, kp = r[9], r[10], r[11], r[13], r[14]
        il = 1.0 / l
        phi = _comb(kappa * il, u, fi, n)
        # Phi = s I + a n^T + n b^T (dGl + f dn, and the gas spring's df n)
        s = fi * il - kappa * il * il * ng
        av = _scale((mp[m, i] - kappa * il) * il, u)
        c3 = -kappa * il * il + (mp[m, i] * il if i >= 6 else 0.0)
        bv = _comb(c3, u, -(s + kp), n)
        hn = (n[0], n[1], n[2], r[15], r[16], r[17])
        if full:
            _rank1(Dw, -1.0, _twist(av, arm), hn)
            _rank1(Dw, -1.0, hn, _twist(bv, arm))
        else:  # sym(H a n^T H^T + H n b^T H^T) = sym(H n (a + b)^T H^T)
            _rank2_lower(Dw, -0.5, hn, _twist(_add(av, bv), arm))
        # - s H H^T, H H^T = [[I, [arm]x^T], [[arm]x, |arm|^2 I - arm arm^T]]
        a2 = _dot(arm, arm)
        for q in range(3):
            Dw[q, q] -= s
            Dw[3 + q, 3 + q] -= s * a2
            for p in range(3):
                Dw[3 + q, 3 + p] += s * arm[q] * arm[p]
        Dw[0, 4] -= s * arm[2]
        Dw[0, 5] += s * arm[1]
        Dw[1, 3] += s * arm[2]
        Dw[1, 5] -= s * arm[0]
        Dw[2, 3] -= s * arm[1]
        Dw[2, 4] += s * arm[0]
        Dw[4, 0] -= s * arm[2]
        Dw[5, 0] += s * arm[1]
        Dw[3, 1] += s * arm[2]
        Dw[5, 1] -= s * arm[0]
        Dw[3, 2] -= s * arm[1]
        Dw[4, 2] += s * arm[0]
        # the turning arm: - (omega x R s') x phi = -(arm phi^T - (arm . phi) I) omega
        rot = (rot[0] - arm[0] * phi[0], rot[1] - arm[0] * phi[1], rot[2] - arm[0] * phi[2],
               rot[3] - arm[1] * phi[0], rot[4] - arm[1] * phi[1], rot[5] - arm[1] * phi[2],
               rot[6] - arm[2] * phi[0], rot[7] - arm[2] * phi[1], rot[8] - arm[2] * phi[2])
        rdot -= _dot(arm, phi)
        if i < 6:  # dh_i / dX = -(m_p / l) [u, (R s' x u)^T E]
            cu = _cross(arm, u)
            w = -mp[m, i] * il
            for j in range(3):
                Dh[i, j] = w * u[j]
                Dh[i, 3 + j] = w * (cu[0] * Em[0, j] + cu[1] * Em[1, j] + cu[2] * Em[2, j])
    for a in range(3):
        for b in range(3):
            Dw[3 + a, 3 + b] += (rot[3 * a + b] if full else 0.5 * (rot[3 * a + b] + rot[3 * b + a])) - \
                (rdot if a == b else 0.0)
    _mirror_lower(Mw)
    if not full:
        _mirror_lower(Dw)
    return True


@_jit
def _scratch(L):
    """The working arrays of :func:`_pose_matrices`: lg (L, 18), As (6, 6), piv (6,), rhs (6,)."""
    return np.empty((L, 18)), np.empty((6, 6)), np.empty(6, dtype=np.int64), np.empty(6)


@_jit_bare
def _solved(As, piv, W, Em, out, col):
    """``out = A_s^-1 W T_E`` (6x6) from the LU of ``A_s`` (:func:`_lu6`); ``col`` (6,)
    working space."""
    for j in range(6):
        for i in range(6):
            col[i] = W[i, j] if j < 3 else W[i, 3] * Em[0, j - 3] + W[i, 4] * Em[1, j - 3] + W[i, 5] * Em[2, j - 3]
        _lu_solve6(As, piv, col)
        for i in range(6):
            out[i, j] = col[i]


@_jit
def rest_terms(X, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c, load_I, grav, fp_const,
               fpn, kpn, drive, singular_tol, f0, A, G, JL, lengths, status):
    """The rest linearization of M mechanisms at N poses (module docstring).

    Inputs (C-contiguous float64): X (N, 6); per mechanism the arrays of
    :func:`stewart_pin._fused_kernel.kernel_into` (base, plat, xax (M, L, 3), zh (M,), mc,
    cc, mp, cpis (M, L), inertia (M, L, 3), load_m (M,), load_c (M, 3), load_I (M, 3, 3),
    grav (M, 3), fp_const (M,), drive (M, 4)); fpn, kpn (M, N, L - 6) the pneumatic legs'
    static forces and stiffness ``-dF/dl`` at the poses, or (0, 0, 0): ``fp_const``, no
    stiffness. Outputs: f0 (M, N, 6), A, G, JL (M, N, 6, 6), lengths (M, N, L), status (M,
    3) = (code, pose, leg) of a mechanism's first failure (0: none; the fused kernel's codes)."""
    M, N, L = base.shape[0], X.shape[0], base.shape[1]
    lg, As, piv, rhs = _scratch(L)
    RE = np.empty((N, 18))
    _rotations(X, RE)
    Mw, Dw, Dh, Em = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((3, 3))
    dm = np.empty(6)
    for m in range(M):
        for k in range(N):
            if not _pose_matrices(m, k, X, RE, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c, load_I,
                                  grav, fp_const, fpn, kpn, drive, singular_tol, True, f0[m, k], JL[m, k], Mw, Dw, Dh, dm,
                                  Em, lengths[m, k], lg, As, piv, rhs, status):
                break
            _solved(As, piv, Mw, Em, A[m, k], rhs)
            _solved(As, piv, Dw, Em, G[m, k], rhs)
            for i in range(6):  # A += diag(m_p + m_eq) J_L, G += Dh
                for j in range(6):
                    A[m, k, i, j] += dm[i] * JL[m, k, i, j]
                    G[m, k, i, j] += Dh[i, j]


# ----------------------------------------------------------------------------- the spectra
@_jit_bare
def _cholesky(S, C):
    """``S = C C^T`` (6x6, C lower, its upper part untouched). False when ``S`` is not
    positive definite (a pivot not > 0)."""
    for j in range(6):
        d = S[j, j]
        for p in range(j):
            d -= C[j, p] * C[j, p]
        if not d > 0.0:
            return False
        C[j, j] = math.sqrt(d)
        for i in range(j + 1, 6):
            v = S[i, j]
            for p in range(j):
                v -= C[i, p] * C[j, p]
            C[i, j] = v / C[j, j]
    return True


@_jit_bare
def _sturm_count(d, e2, x, pivmin):
    """The number of eigenvalues below ``x`` of the symmetric tridiagonal matrix with
    diagonal ``d`` and squared off-diagonal ``e2`` (Sylvester: the negative pivots of its
    LDL^T; a pivot smaller than ``pivmin`` taken as ``-pivmin``, as LAPACK's dstebz)."""
    n = d.shape[0]
    q = d[0] - x
    if abs(q) < pivmin:
        q = -pivmin
    count = 1 if q < 0.0 else 0
    for i in range(1, n):
        q = d[i] - x - e2[i - 1] / q
        if abs(q) < pivmin:
            q = -pivmin
        if q < 0.0:
            count += 1
    return count


@_jit_bare
def _symmetrize_lower(S):
    """The lower triangle of the 6x6 ``S`` <- the mean of ``S`` and ``S^T`` there."""
    for a in range(6):
        for b in range(a):
            S[a, b] = 0.5 * (S[a, b] + S[b, a])


@_jit
def lowest_eigenvalue(Ms, Ks, C, S, d, e2, v):
    """The lowest eigenvalue of the symmetric pencil ``K x = lambda M x`` (6x6 ``Ms``,
    ``Ks``; symmetrized into their lower triangles), ``M`` positive definite: of :func:`_pencil_lowest`;
    NaN when ``M`` is not positive definite. ``C``, ``S`` (6, 6), ``d``, ``e2``, ``v`` (6,):
    working space."""
    _symmetrize_lower(Ms)
    _symmetrize_lower(Ks)
    if not _cholesky(Ms, C):
        return math.nan
    return _pencil_lowest(C, Ks, S, d, e2, v)


@_jit_bare
def _pencil_lowest(C, Ks, S, d, e2, v):
    """The lowest eigenvalue of ``S = C^-1 K C^-T`` (``K`` from its lower triangle, ``C``
    lower from :func:`_cholesky`), by Householder tridiagonalization of ``S`` and
    bisection of the Sturm count from the Gershgorin bracket down to rounding (``|error|
    <~ 2 eps (|lambda| + ||S||)``, what LAPACK's syevd gives): in place of a full
    eigensolver, only the lowest eigenvalue is needed. NaN when not finite."""
    for b in range(6):  # S = C^-1 K (forward substitution per column of the symmetric K)
        for i in range(6):
            t = Ks[i, b] if i >= b else Ks[b, i]
            for p in range(i):
                t -= C[i, p] * S[p, b]
            S[i, b] = t / C[i, i]
    for a in range(6):  # S <- C^-1 S^T = C^-1 K C^-T (rows a, lower triangle enough)
        for i in range(6):
            v[i] = S[a, i]
        for i in range(6):
            t = v[i]
            for p in range(i):
                t -= C[i, p] * v[p]
            v[i] = t / C[i, i]
        for i in range(6):
            S[a, i] = v[i]
    for a in range(6):  # symmetric to rounding: use the mean
        for b in range(a + 1, 6):
            S[a, b] = S[b, a] = 0.5 * (S[a, b] + S[b, a])
    n = 6
    for c in range(n - 2):  # Householder: S <- H S H, H = I - 2 u u^T zeroing S[c+2:, c]
        alpha2 = 0.0
        for i in range(c + 1, n):
            alpha2 += S[i, c] * S[i, c]
        alpha = math.sqrt(alpha2)
        if S[c + 1, c] > 0.0:
            alpha = -alpha
        d[c] = S[c, c]
        e2[c] = alpha * alpha
        norm2 = alpha2 - 2.0 * alpha * S[c + 1, c] + alpha * alpha  # |x - alpha e1|^2
        if not norm2 > 0.0:
            continue
        inv = 1.0 / math.sqrt(norm2)
        for i in range(n):
            v[i] = 0.0
        v[c + 1] = (S[c + 1, c] - alpha) * inv
        for i in range(c + 2, n):
            v[i] = S[i, c] * inv
        # p = S v, q = p - (v.p) v, S <- S - 2 v q^T - 2 q v^T (on the trailing block)
        vp = 0.0
        for i in range(c + 1, n):
            t = 0.0
            for j in range(c + 1, n):
                t += S[i, j] * v[j]
            d[i] = t  # p, kept in d above the current index
            vp += v[i] * t
        for i in range(c + 1, n):
            d[i] -= vp * v[i]
        for i in range(c + 1, n):
            for j in range(c + 1, n):
                S[i, j] -= 2.0 * (v[i] * d[j] + d[i] * v[j])
    d[n - 2] = S[n - 2, n - 2]
    d[n - 1] = S[n - 1, n - 1]
    e2[n - 2] = S[n - 1, n - 2] * S[n - 1, n - 2]
    lo, hi, big = math.inf, -math.inf, 0.0
    for i in range(n):
        r = 0.0
        if i > 0:
            r += math.sqrt(e2[i - 1])
        if i < n - 1:
            r += math.sqrt(e2[i])
        lo = min(lo, d[i] - r)
        hi = max(hi, d[i] + r)
    big = max(abs(lo), abs(hi))
    if not math.isfinite(big):
        return math.nan
    pivmin = max(1e-300, 1e-290 * big)
    tol = 2.0 * _EPS * big
    lo -= tol
    hi += tol
    while hi - lo > tol + 2.0 * _EPS * max(abs(lo), abs(hi)):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if _sturm_count(d, e2, mid, pivmin) >= 1:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@_jit_bare
def _congruence(W, Em, T, out):
    """``out = T_E^T W T_E`` (6x6), ``T_E = diag(I, E)``; ``T`` (6, 6) working space."""
    for i in range(6):
        for j in range(6):
            T[i, j] = W[i, j] if j < 3 else W[i, 3] * Em[0, j - 3] + W[i, 4] * Em[1, j - 3] + W[i, 5] * Em[2, j - 3]
    for i in range(6):
        for j in range(6):
            out[i, j] = T[i, j] if i < 3 else Em[0, i - 3] * T[3, j] + Em[1, i - 3] * T[4, j] + Em[2, i - 3] * T[5, j]


@_jit
def lowest_frequencies(X, order, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c, load_I, grav,
                       fp_const, fpn, kpn, drive, singular_tol, k, out, status):
    """``out`` (M,) <- the lowest natural frequency (Hz) of M mechanisms over the N poses
    ``X`` (the arguments of :func:`rest_terms`; ``k`` (M, N, 6) the electric legs'
    stiffness at the poses), as ``modes.frequencies_batch`` defines it: per pose ``M =
    J_L^T A``, ``K_X = J_L^T (G + diag(k) J_L)`` (both symmetrized), ``lambda`` the lowest
    eigenvalue of ``K_X x = lambda M x`` and ``f = sign(lambda) sqrt(|lambda|) / 2 pi``; the
    lowest over the poses. With ``J_L = A_s^T T_E`` (:func:`_pose_matrices`) the solves
    cancel: ``M = T_E^T Mw T_E + J_L^T diag(dm) J_L``, ``K_X = T_E^T Dw T_E + J_L^T (Dh +
    diag(k) J_L)``. NaN for a mechanism whose mass matrix is not positive definite at some
    pose (the caller raises) or whose eigenvalue is not finite; ``status`` as
    :func:`rest_terms` (``out[m]`` then untouched).

    Only the lowest over the poses is wanted: a pose whose ``K_X - lambda_low M`` is
    positive definite (its Cholesky succeeds; ``lambda_low`` the lowest eigenvalue so far)
    has no eigenvalue below ``lambda_low`` and needs no spectrum. The poses are taken in
    ``order`` (N,) (the likely lowest first), each mechanism starting at the previous
    one's lowest pose (a population's machines are alike)."""
    M, N, L = base.shape[0], X.shape[0], base.shape[1]
    lg, As, piv, rhs = _scratch(L)
    RE = np.empty((N, 18))
    _rotations(X, RE)
    f0, dm = np.empty(6), np.empty(6)
    JL, Mw, Dw, Dh, Em = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((3, 3))
    Ms, Ks, C, S, D = np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6)), np.empty((6, 6))
    lengths = np.empty(L)
    d, e2, v = np.empty(6), np.empty(6), np.empty(6)
    start = order[0]
    for m in range(M):
        low = math.inf
        low_pose = start
        failed = False
        for t in range(-1, N):
            n = start if t < 0 else order[t]
            if t >= 0 and n == start:
                continue
            if not _pose_matrices(m, n, X, RE, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c, load_I,
                                  grav, fp_const, fpn, kpn, drive, singular_tol, False, f0, JL, Mw, Dw, Dh, dm, Em,
                                  lengths, lg, As, piv, rhs, status):
                failed = True
                break
            _congruence(Mw, Em, S, Ms)
            _congruence(Dw, Em, S, Ks)
            for a in range(6):  # the lower triangles (T_E^T Dw T_E symmetric: Dw is)
                for b in range(a + 1):
                    sm = 0.0
                    sk = 0.0
                    for i in range(6):
                        sm += JL[i, a] * (dm[i] * JL[i, b])
                        sk += JL[i, a] * (0.5 * Dh[i, b] + k[m, n, i] * JL[i, b]) + 0.5 * Dh[i, a] * JL[i, b]
                    Ms[a, b] += sm
                    Ks[a, b] += sk
            if not _cholesky(Ms, C):
                low = math.nan
                break
            if low < math.inf:  # skip the pose when K_X - low M is positive definite
                for a in range(6):
                    for b in range(a + 1):
                        D[a, b] = Ks[a, b] - low * Ms[a, b]
                if _cholesky(D, S):
                    continue
            lam = _pencil_lowest(C, Ks, S, d, e2, v)
            if not math.isfinite(lam):
                low = math.nan
                break
            if lam < low:
                low, low_pose = lam, n
        if failed:
            continue
        start = low_pose
        f = math.sqrt(abs(low)) / (2.0 * math.pi) if math.isfinite(low) else math.nan
        out[m] = f if low >= 0.0 else -f
