"""The compiled loop of :mod:`stewart_pin.simulation`: controller, current loop, and the
fixed-step integrator (Adams-Bashforth 4 or classical RK4).

Private: imported by :mod:`stewart_pin.simulation` on its first run (numba). No dynamics is
written here: the platform acceleration comes from the inverse-dynamics kernel of
:mod:`stewart_pin._fused_kernel` (``kernel``), by the unit-vector method (the actuator-
space mass matrix, refreshed every ``refresh`` steps) and a chord iteration on the
kernel's residual at every Runge-Kutta stage or Adams node (see ``docs/simulation.md``). The one other
force law it evaluates, the gas spring of the pneumatic legs, is the formula of
:func:`stewart_pin.pneumatics.gas_forces` (tested equal).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._fused_kernel import _lu6, _lu_solve6, kernel_into

__all__ = ["run", "gas_force", "quintic", "OK", "NON_FINITE", "DIVERGED", "NO_CONVERGENCE"]

# status codes after the kernel's (1-3: zero length, U-joint singularity, singular Jacobian)
OK, NON_FINITE, DIVERGED, NO_CONVERGENCE = 0, 4, 5, 6

_jit = numba.njit(cache=True, error_model="numpy", fastmath={"contract"})
# helpers inlined into `run` (a call passing dozens of arrays costs their reference counts)
_inline = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
# the loop itself without numba's runtime (no reference counts: see _fused_kernel._jit_bare)
_jit_bare = numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, _nrt=False)

# rows of the gas table (GasLaw fields, in order)
_AREA, _HOME, _P0, _V0, _N, _PAMB, _REG, _FC, _FS, _VS, _CV, _VSM = range(12)


@_jit
def quintic(t, y, yd, ydd, tq, pos, vel, acc):
    """The piecewise quintic Hermite through y, yd, ydd (N, D) at knots t (N,), and its
    two derivatives, at the increasing times tq (M,) into pos, vel, acc (M, D) (see
    :func:`stewart_pin.simulation.quintic_hermite`)."""
    N, D = y.shape
    i = 0
    for m in range(tq.shape[0]):
        x = min(max(tq[m], t[0]), t[N - 1])
        while i < N - 2 and x >= t[i + 1]:
            i += 1
        h = t[i + 1] - t[i]
        s = (x - t[i]) / h
        s2 = s * s
        s3 = s2 * s
        s4 = s3 * s
        s5 = s4 * s
        b = (1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5, 0.5 * (s2 - 3 * s3 + 3 * s4 - s5),
             10 * s3 - 15 * s4 + 6 * s5, -4 * s3 + 7 * s4 - 3 * s5, 0.5 * (s3 - 2 * s4 + s5))
        db = (-30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4, 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4),
              30 * s2 - 60 * s3 + 30 * s4, -12 * s2 + 28 * s3 - 15 * s4, 0.5 * (3 * s2 - 8 * s3 + 5 * s4))
        ddb = (-60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3, 0.5 * (2 - 18 * s + 36 * s2 - 20 * s3),
               60 * s - 180 * s2 + 120 * s3, -24 * s + 84 * s2 - 60 * s3, 0.5 * (6 * s - 24 * s2 + 20 * s3))
        for d in range(D):
            c0, c1, c2 = y[i, d], yd[i, d] * h, ydd[i, d] * h * h
            c3, c4, c5 = y[i + 1, d], yd[i + 1, d] * h, ydd[i + 1, d] * h * h
            pos[m, d] = b[0] * c0 + b[1] * c1 + b[2] * c2 + b[3] * c3 + b[4] * c4 + b[5] * c5
            vel[m, d] = (db[0] * c0 + db[1] * c1 + db[2] * c2 + db[3] * c3 + db[4] * c4 + db[5] * c5) / h
            acc[m, d] = (ddb[0] * c0 + ddb[1] * c1 + ddb[2] * c2 + ddb[3] * c3 + ddb[4] * c4
                         + ddb[5] * c5) / (h * h)


@_jit_bare
def gas_force(gas, j, l, v):
    """Force (N, + pushing) of pneumatic leg j at length l, rate v: ``(p - p_amb) A -
    F_f(v)`` as :func:`stewart_pin.pneumatics.gas_forces` (rows of ``gas``: the GasLaw
    fields in order). A volume <= 0 gives NaN (caught as a failure)."""
    V = gas[_V0, j] + gas[_AREA, j] * (l - gas[_HOME, j])
    if gas[_REG, j] > 0.5:
        p = gas[_P0, j]
    elif V > 0.0:
        p = gas[_P0, j] * math.exp(gas[_N, j] * math.log(gas[_V0, j] / V))
    else:
        return math.nan
    x = v / gas[_VS, j]
    bump = gas[_FC, j] + (gas[_FS, j] - gas[_FC, j]) * math.exp(-x * x)
    return (p - gas[_PAMB, j]) * gas[_AREA, j] - (bump * math.tanh(v / gas[_VSM, j]) + gas[_CV, j] * v)


@_inline
def _inverse(mech, X, Xd, Xdd, fpn, full, F, lengths, speeds, status):
    """The inverse-dynamics kernel on the stacked mechanism ``mech``
    (:func:`stewart_pin.simulation.kernel_stack`), with the working arrays it carries
    (no allocation). The one place that calls it."""
    status[0, 0] = 0
    w = mech[20]
    # full as a run-time bool (not the call sites' literal): one compiled kernel_into for
    # every caller instead of one per literal (each ~8 s to compile from an empty cache)
    full = status[0, 0] == 0 and full
    kernel_into(X, Xd, Xdd, mech[14], mech[0], mech[1], mech[2], mech[3], mech[4], mech[5], mech[6],
                mech[7], mech[8], mech[9], mech[10], mech[11], mech[12], mech[13], fpn, mech[16], 1e-6, full,
                F, lengths, speeds, mech[17], mech[15], mech[15], status, mech[18], mech[18], mech[19], mech[18],
                w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7])
    return status[0, 0]


@_inline
def _pneumatic(mech, gas, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st):
    """Gas forces of the pneumatic legs at the state in X1, Xd1 into fpn1 (kinematics by
    the kernel with ``full=False``); returns the status."""
    code = _inverse(mech, X1, Xd1, Xdd1, fpn1, False, F1, le1, sp1, st)
    if code != 0:
        return code
    L = le1.shape[2]
    for j in range(L - 6):
        fpn1[0, 0, j] = gas_force(gas, j, le1[0, 0, 6 + j], sp1[0, 0, 6 + j])
        if not math.isfinite(fpn1[0, 0, j]):
            st[0, 2] = 6 + j
            return NON_FINITE
    return 0


@_inline
def _mass_matrix(mech, gas, has_gas, X, Xd, M, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st, X7, Xd7,
                 Xdd7, fpn7, F7, le7, sp7):
    """The 6x6 actuator-space mass matrix ``M[i, j] = dF_i / dXdd_j`` at (X, Xd) by the
    unit-vector method: the kernel at Xdd = 0 and the six unit accelerations, one call."""
    if has_gas:
        for j in range(6):
            X1[0, j], Xd1[0, j] = X[j], Xd[j]
        code = _pneumatic(mech, gas, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st)
        if code != 0:
            return code
        for r in range(7):
            for j in range(fpn7.shape[2]):
                fpn7[0, r, j] = fpn1[0, 0, j]
    for r in range(7):
        for j in range(6):
            X7[r, j], Xd7[r, j] = X[j], Xd[j]
            Xdd7[r, j] = 1.0 if r == j + 1 else 0.0
    code = _inverse(mech, X7, Xd7, Xdd7, fpn7, True, F7, le7, sp7, st)
    if code != 0:
        return code
    for i in range(6):
        for j in range(6):
            M[i, j] = F7[0, j + 1, i] - F7[0, 0, i]
    return 0


@_inline
def _adams_history(LU, piv, fcmd, f0, qv, Ah, Fh, Gh, n_hist, corr):
    """For the Adams steps of a control period with command fcmd and lag start f0 (the
    force ``fcmd + (f0 - fcmd) exp(-lam tau)``): ``qv = M^-1 (f0 - fcmd)``, the lag's part
    of the acceleration at tau = 0, and the history's smooth part ``Gh = Ah + M^-1 (fcmd -
    Fh)``, the accelerations at the last nodes as they would be under the force fcmd (the
    acceleration is affine in the force, (S1))."""
    for j in range(6):
        qv[j] = f0[j] - fcmd[j]
    _lu_solve6(LU, piv, qv)
    for d in range(n_hist):
        for j in range(6):
            corr[j] = fcmd[j] - Fh[d, j]
        _lu_solve6(LU, piv, corr)
        for j in range(6):
            Gh[d, j] = Ah[d, j] + corr[j]


@_inline
def _acceleration(mech, gas, has_gas, X, Xd, f, a, LU, piv, delta, rtol, atol, max_iter,
                  X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st, corr):
    """Platform acceleration ``a`` (6,) (Euler coordinates) at (X, Xd) under electric
    forces f (6,): solves ``F(X, Xd, a)[:6] = f`` (the inverse-dynamics kernel) by chord
    iterations from the guess in ``a`` with the matrix M (its factors LU, piv); stops when the estimated
    error ``delta |corr|`` is below ``atol + rtol |a|``. Returns (status, iterations);
    the kernel's forces at the solution are left in F1."""
    for j in range(6):
        X1[0, j], Xd1[0, j] = X[j], Xd[j]
    if has_gas:
        code = _pneumatic(mech, gas, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st)
        if code != 0:
            return code, 0
    for it in range(max_iter):
        for j in range(6):
            Xdd1[0, j] = a[j]
        code = _inverse(mech, X1, Xd1, Xdd1, fpn1, True, F1, le1, sp1, st)
        if code != 0:
            return code, it
        for i in range(6):
            corr[i] = f[i] - F1[0, 0, i]
        _lu_solve6(LU, piv, corr)
        big, size = 0.0, 0.0
        for j in range(6):
            a[j] += corr[j]
            big = max(big, abs(corr[j]))
            size = max(size, abs(a[j]))
        if not math.isfinite(big):
            return NON_FINITE, it
        if delta * big <= atol + rtol * size:
            return 0, it + 1
    return NO_CONVERGENCE, max_iter


@_inline
def _limit(speeds_grid, force_grid, v):
    """Force limit (N) at leg speed |v| (m/s): linear interpolation in the table, its end
    values outside it."""
    v = abs(v)
    G = speeds_grid.shape[0]
    if v <= speeds_grid[0]:
        return force_grid[0]
    for g in range(1, G):
        if v <= speeds_grid[g]:
            w = (v - speeds_grid[g - 1]) / (speeds_grid[g] - speeds_grid[g - 1])
            return force_grid[g - 1] + w * (force_grid[g] - force_grid[g - 1])
    return force_grid[G - 1]


@_jit
def run(mech, gas, has_gas, X0, Xd0, l_ref, ff, kp, ki, kd, period, n_sub, beta_d, resolution,
        n_delay, lam, lag_w, speeds_grid, force_grid, refresh, rtol, atol, max_iter, lo, hi,
        Xo, Xdo, fo, uo, sato, leno, spdo, stats, status, adams, ab_v, ab_x, lag_e):
    """The closed loop from the state (X0, Xd0) (6,) over the K + 1 control ticks of
    ``l_ref``, ``ff`` (K + 1, 6) (reference leg lengths, m; feedforward forces, N).

    Per tick k (t = k period): measure the leg lengths (kinematics, quantized to
    ``resolution`` m when > 0, delayed by ``n_delay`` ticks), PID (gains (6,) kp, ki, kd;
    derivative filter factor ``beta_d``; conditional integration as anti-windup) + ff,
    clip to the force limit at the present leg speed (table ``speeds_grid``,
    ``force_grid``), hold the command for one period; the actuator force follows it by the
    current loop's first-order lag of rate ``lam`` 1/s (inf = ideal; within each RK4
    step its decay enters as the quadratic of the same moments, values ``lag_w`` at the
    stage times 0, h/2, h) while ``n_sub`` RK4 steps of ``period / n_sub`` integrate the
    platform.

    Records at each tick: pose Xo, rate Xdo, leg forces fo (L) (electric: the mean
    force over the period that follows, pneumatic: at the tick),
    the PID + ff command uo (6) before clipping, sato (6) 1 where clipped, leg lengths
    leno and speeds spdo (L) (the kinematics of the state). ``lo``, ``hi``
    (L,): leg lengths beyond which the run counts as diverged. ``stats`` (3,) int:
    kernel evaluations, mass-matrix refreshes, extra iterations. ``status`` (4,): code,
    tick, leg of the first failure and the last recorded tick. ``refresh`` steps between
    mass-matrix updates (0: at every stage, the exact unit-vector method).

    ``adams``: once the history holds 3 nodes (RK4 for the run's first 3 steps), each step
    is Adams-Bashforth 4 with one kernel evaluation, at its start: the acceleration is
    ``G + q exp(-lam tau)`` with q = M^-1 (f0 - f_cmd) the current loop's decaying part
    (tau from the tick) and G = a + M^-1 (f_cmd - f) the rest (smooth within the period;
    the history's G is recomputed for each period's command and after each refresh of M);
    G by the cubic through the last 4 nodes (weights ``ab_v``, ``ab_x`` of h and h^2 for
    the rate and the position), the exponential exactly (``lag_e`` = its integrals over a
    step, times ``exp(-lam tau)`` at the step's start).
    """
    L = fo.shape[1]
    Lp = L - 6
    X1, Xd1, Xdd1 = np.zeros((1, 6)), np.zeros((1, 6)), np.zeros((1, 6))
    fpn1 = np.zeros((1, 1, Lp)) if has_gas else np.zeros((0, 0, 0))
    F1, le1, sp1 = np.zeros((1, 1, L)), np.zeros((1, 1, L)), np.zeros((1, 1, L))
    st = np.zeros((1, 3), dtype=np.int64)
    X7, Xd7, Xdd7 = np.zeros((7, 6)), np.zeros((7, 6)), np.zeros((7, 6))
    fpn7 = np.zeros((1, 7, Lp)) if has_gas else np.zeros((0, 0, 0))
    F7, le7, sp7 = np.zeros((1, 7, L)), np.zeros((1, 7, L)), np.zeros((1, 7, L))
    LU, Mnew = np.zeros((6, 6)), np.zeros((6, 6))
    piv = np.zeros(6, dtype=np.int64)
    corr = np.zeros(6)
    X, Xd = X0.copy(), Xd0.copy()
    Xs, Xds = np.zeros(6), np.zeros(6)
    kx = np.zeros((4, 6))
    ka = np.zeros((4, 6))
    a, a_prev = np.zeros(6), np.zeros(6)
    f, f0, fcmd, fstage, f_last = np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6)
    integ, e_prev, dfilt = np.zeros(6), np.zeros(6), np.zeros(6)
    hist = np.zeros((n_delay + 1, 6))
    fp = np.zeros(max(Lp, 0))
    Ah, Fh, Gh, qv = np.zeros((4, 6)), np.zeros((4, 6)), np.zeros((4, 6)), np.zeros(6)
    work = (Ah, Fh, Gh, qv, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st, X7, Xd7, Xdd7, fpn7, F7, le7, sp7, LU, Mnew,
            piv, corr, X, Xd, Xs, Xds, kx, ka, a, a_prev, f, f0, fcmd, fstage, f_last, integ, e_prev, dfilt, hist, fp)
    _loop(mech, gas, has_gas, X0, Xd0, l_ref, ff, kp, ki, kd, period, n_sub, beta_d, resolution,
          n_delay, lam, lag_w, speeds_grid, force_grid, refresh, rtol, atol, max_iter, lo, hi,
          Xo, Xdo, fo, uo, sato, leno, spdo, stats, status, adams, ab_v, ab_x, lag_e, work)


@_jit_bare
def _loop(mech, gas, has_gas, X0, Xd0, l_ref, ff, kp, ki, kd, period, n_sub, beta_d, resolution,
          n_delay, lam, lag_w, speeds_grid, force_grid, refresh, rtol, atol, max_iter, lo, hi,
          Xo, Xdo, fo, uo, sato, leno, spdo, stats, status, adams, ab_v, ab_x, lag_e, work):
    """The body of :func:`run` without numba's runtime: its working arrays (``work``)
    come from ``run``, so the many kernel calls per step pay no reference counts."""
    K = l_ref.shape[0] - 1
    L = fo.shape[1]
    Lp = L - 6
    h = period / n_sub
    (Ah, Fh, Gh, qv, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st, X7, Xd7, Xdd7, fpn7, F7, le7, sp7, LU, Mnew,
     piv, corr, X, Xd, Xs, Xds, kx, ka, a, a_prev, f, f0, fcmd, fstage, f_last, integ, e_prev, dfilt, hist, fp) = work
    delta = 1.0  # M's drift estimate (unknown before the second refresh)
    steps_since = 0
    have_M = False
    n_hist = 0  # Adams: nodes in the history (Ah, Fh, Gh, newest first)
    ideal = not math.isfinite(lam)
    # the lag's mean over one period: f_cmd + (f0 - f_cmd) (1 - exp(-lam T)) / (lam T)
    mean_decay = 0.0 if ideal else -math.expm1(-lam * period) / (lam * period)
    status[0], status[1], status[2], status[3] = 0, 0, 0, -1
    for k in range(K + 1):
        # --- measure (the legs follow from the platform pose)
        for j in range(6):
            X1[0, j], Xd1[0, j], Xdd1[0, j] = X[j], Xd[j], 0.0
        code = _inverse(mech, X1, Xd1, Xdd1, fpn1, False, F1, le1, sp1, st)
        if code != 0:
            status[0], status[1], status[2] = code, k, st[0, 2]
            return
        for i in range(6):
            if not (math.isfinite(X[i]) and math.isfinite(Xd[i])):
                status[0], status[1], status[2] = NON_FINITE, k, 0
                return
        for i in range(L):
            li = le1[0, 0, i]
            if not (lo[i] <= li <= hi[i]):
                status[0], status[1], status[2] = DIVERGED, k, i
                return
        if has_gas:
            for j in range(Lp):
                fp[j] = gas_force(gas, j, le1[0, 0, 6 + j], sp1[0, 0, 6 + j])
                if not math.isfinite(fp[j]):
                    status[0], status[1], status[2] = NON_FINITE, k, 6 + j
                    return
        else:
            for j in range(Lp):
                fp[j] = mech[13][0]
        for d in range(n_delay, 0, -1):  # the measurement history, newest first
            for i in range(6):
                hist[d, i] = hist[d - 1, i]
        for i in range(6):
            meas = le1[0, 0, i]
            if resolution > 0.0:
                meas = resolution * math.floor(meas / resolution + 0.5)
            for d in range(n_delay + 1 if k == 0 else 1):
                hist[d, i] = meas
        # --- control law (PID + feedforward, clipped)
        for i in range(6):
            e = l_ref[k, i] - hist[n_delay, i]
            if k == 0:
                e_prev[i] = e
            dfilt[i] += beta_d * ((e - e_prev[i]) / period - dfilt[i])
            e_prev[i] = e
            u = kp[i] * e + ki[i] * (integ[i] + e * period) + kd[i] * dfilt[i] + ff[k, i]
            flim = _limit(speeds_grid, force_grid, sp1[0, 0, i])
            uo[k, i] = u
            sat = u > flim or u < -flim
            sato[k, i] = 1 if sat else 0
            # conditional integration: not while the clipped command pushes the same way
            if not sat or (u > 0.0) != (e > 0.0):
                integ[i] += e * period
            fcmd[i] = min(max(u, -flim), flim)
            if ideal or k == 0:  # the lag starts settled on the first command
                f[i] = fcmd[i]
        # --- record the tick
        for j in range(6):
            Xo[k, j], Xdo[k, j] = X[j], Xd[j]
            fo[k, j] = fcmd[j] + (f[j] - fcmd[j]) * mean_decay
        for j in range(Lp):
            fo[k, 6 + j] = fp[j]
        for i in range(L):
            leno[k, i], spdo[k, i] = le1[0, 0, i], sp1[0, 0, i]
        status[3] = k
        if k == K:
            break
        # --- integrate one control period (n_sub steps: RK4, or Adams once 3 nodes are known)
        for i in range(6):
            f0[i] = f[i]
        if adams and have_M:  # the new force law: its lag's part q and the history's smooth part
            _adams_history(LU, piv, fcmd, f0, qv, Ah, Fh, Gh, n_hist, corr)
        for s in range(n_sub):
            ab = adams and n_hist >= 3
            # the lag's decay exp(-lam tau) at the step's start (Adams: exact at the node)
            en = 0.0 if ideal else math.exp(-lam * s * h)
            for q in range(1 if ab else 4):
                c = 0.0 if q == 0 else (0.5 if q < 3 else 1.0)
                for j in range(6):
                    if q == 0:
                        Xs[j], Xds[j] = X[j], Xd[j]
                    else:
                        Xs[j] = X[j] + c * h * kx[q - 1, j]
                        Xds[j] = Xd[j] + c * h * ka[q - 1, j]
                # RK4: the decay as the quadratic with its moments over the step (lag_weights
                # at tau = 0, h/2, h): RK4 then integrates it exactly
                decay = en if ab else en * lag_w[0 if q == 0 else (1 if q < 3 else 2)]
                for i in range(6):
                    fstage[i] = fcmd[i] + (f0[i] - fcmd[i]) * decay
                if refresh == 0 or not have_M or (q == 0 and steps_since >= refresh):
                    code = _mass_matrix(mech, gas, has_gas, Xs, Xds, Mnew, X1, Xd1, Xdd1, fpn1, F1,
                                        le1, sp1, st, X7, Xd7, Xdd7, fpn7, F7, le7, sp7)
                    if code != 0:
                        status[0], status[1], status[2] = code, k, st[0, 2]
                        return
                    stats[1] += 1
                    if refresh == 0:
                        delta = 0.0
                    elif have_M:  # drift of M over the last interval: |M_old^-1 M_new - I|
                        delta = 0.0
                        for j in range(6):
                            for i in range(6):
                                corr[i] = Mnew[i, j]
                            _lu_solve6(LU, piv, corr)
                            for i in range(6):
                                delta = max(delta, abs(corr[i] - (1.0 if i == j else 0.0)))
                        delta *= 6.0
                    if not _lu6(Mnew, piv):
                        status[0], status[1], status[2] = 3, k, 0
                        return
                    for i in range(6):
                        for j in range(6):
                            LU[i, j] = Mnew[i, j]
                    have_M = True
                    steps_since = 0
                    if adams:  # the history's smooth part with the new M
                        _adams_history(LU, piv, fcmd, f0, qv, Ah, Fh, Gh, n_hist, corr)
                if ab:  # guess: the history's polynomial at the node, and the lag's part
                    for j in range(6):
                        if n_hist >= 4:
                            a[j] = 4.0 * Gh[0, j] - 6.0 * Gh[1, j] + 4.0 * Gh[2, j] - Gh[3, j]
                        else:
                            a[j] = 3.0 * Gh[0, j] - 3.0 * Gh[1, j] + Gh[2, j]
                        a[j] += qv[j] * en
                # guess: the previous stage (same time for stages 1 and 3), else extrapolated
                elif q == 1:
                    for j in range(6):
                        a[j] = ka[0, j] + 0.5 * (ka[0, j] - a_prev[j])
                elif q == 3:
                    for j in range(6):
                        a[j] = 2.0 * ka[2, j] - ka[0, j]
                elif q == 2:
                    for j in range(6):
                        a[j] = ka[1, j]
                # the guess follows a change of the applied force exactly: da = M^-1 df
                for i in range(6):
                    corr[i] = fstage[i] - f_last[i]
                    f_last[i] = fstage[i]
                if have_M and not ab:
                    _lu_solve6(LU, piv, corr)
                    for j in range(6):
                        a[j] += corr[j]
                # M drifts about linearly: the part of the last interval's drift since the refresh
                drift = delta * (steps_since + c) / refresh if refresh > 0 else 0.0
                code, it = _acceleration(mech, gas, has_gas, Xs, Xds, fstage, a, LU, piv, drift, rtol, atol,
                                         max_iter, X1, Xd1, Xdd1, fpn1, F1, le1, sp1, st, corr)
                stats[0] += it
                stats[2] += max(it - 1, 0)
                if code != 0:
                    status[0], status[1], status[2] = code, k, st[0, 2]
                    return
                for j in range(6):
                    kx[q, j] = Xds[j]
                    ka[q, j] = a[j]
            if adams:  # the node at the step's start: its acceleration and force
                for d in range(3, 0, -1):
                    for j in range(6):
                        Ah[d, j], Fh[d, j], Gh[d, j] = Ah[d - 1, j], Fh[d - 1, j], Gh[d - 1, j]
                for j in range(6):
                    Ah[0, j] = ka[0, j]
                    Fh[0, j] = fcmd[j] + (f0[j] - fcmd[j]) * (en if ab else en * lag_w[0])
                    corr[j] = fcmd[j] - Fh[0, j]
                _lu_solve6(LU, piv, corr)
                for j in range(6):
                    Gh[0, j] = Ah[0, j] + corr[j]
                n_hist = min(n_hist + 1, 4)
            if ab:  # Adams-Bashforth 4 on the smooth part, the lag's exponential exactly
                for j in range(6):
                    gv = ab_v[0] * Gh[0, j] + ab_v[1] * Gh[1, j] + ab_v[2] * Gh[2, j] + ab_v[3] * Gh[3, j]
                    gx = ab_x[0] * Gh[0, j] + ab_x[1] * Gh[1, j] + ab_x[2] * Gh[2, j] + ab_x[3] * Gh[3, j]
                    X[j] += h * Xd[j] + h * h * gx + qv[j] * en * lag_e[1]
                    Xd[j] += h * gv + qv[j] * en * lag_e[0]
            else:
                for j in range(6):
                    X[j] += h / 6.0 * (kx[0, j] + 2.0 * kx[1, j] + 2.0 * kx[2, j] + kx[3, j])
                    Xd[j] += h / 6.0 * (ka[0, j] + 2.0 * ka[1, j] + 2.0 * ka[2, j] + ka[3, j])
            steps_since += 1
            for j in range(6):
                a_prev[j] = ka[0, j]
                a[j] = ka[3, j]
        for i in range(6):
            f[i] = fcmd[i] if ideal else fcmd[i] + (f0[i] - fcmd[i]) * math.exp(-lam * period)
