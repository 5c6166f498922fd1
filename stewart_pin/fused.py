"""Fused analytic inverse dynamics: the paper's Eq. 1-25 in one compiled loop.

The same equations as :mod:`stewart_pin.kinematics` (Eq. 1-15) and
:mod:`stewart_pin.analytic` (Eq. 16-25), written once more as a single numba kernel
that runs, for each mechanism and sample, through the platform motion, every leg's
kinematics and Newton-Euler terms and the 6x6 solve of the electric legs, keeping every
intermediate in registers. The numpy modules stay the readable reference that returns
every detailed term (leg kinematics, joint reactions, energies); this kernel returns only
what the force evaluation needs: the leg forces, lengths and speeds (and, on request, the
spherical-joint reactions and universal-joint moments). The tests hold it to the numpy
route to ~1e-12 and to the Pinocchio route (:mod:`stewart_pin.rnea`) to 1e-9 relative.

Errors are the numpy route's: when the kernel meets a zero-length leg, a universal-joint
singularity (``n . z_i < singular_tol``) or an exactly singular electric Jacobian, that
mechanism is evaluated again by :func:`stewart_pin.kinematics.leg_kinematics` and
:func:`stewart_pin.analytic.inverse_dynamics`, which raise the error naming the leg and
the sample or time.

Two entry points:

- :func:`leg_forces`: one mechanism along a motion, (N, L) arrays;
- :func:`actuator_forces_batch`: M mechanisms with the same number of legs (e.g. the
  candidates of a co-design generation, each with its own geometry, stroke, bodies, load
  and PWCS) along one motion, (M, N, L) arrays, in one call.

Compiled on first use (``cache=True``: later processes load it from numba's cache).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numba
import numpy as np

from .errors import KinematicsError
from .geometry import Mechanism
from .kinematics import leg_kinematics, motion_samples, sample_label
from . import analytic

__all__ = ["LegForces", "leg_forces", "BatchForces", "actuator_forces_batch"]

# kernel status codes (first failure of a mechanism; the numpy route then names it)
_OK, _ZERO_LENGTH, _SINGULAR_UJOINT, _SINGULAR_JACOBIAN = 0, 1, 2, 3


_jit = numba.njit(cache=True, error_model="numpy", fastmath={"contract"})


# 3-vectors as tuples: numba keeps them in registers
@_jit
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_jit
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@_jit
def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@_jit
def _comb(s, a, t, b):
    """``s a + t b``."""
    return (s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2])


@_jit
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_jit
def _norm_unit(a):
    """``(|a|, a / |a|)``."""
    r = math.sqrt(_dot(a, a))
    return r, _scale(1.0 / r, a)


@_jit
def _fail(status, m, code, k, i):
    """Record the first failure of mechanism m: ``status[m] = (code, sample, leg)``."""
    status[m, 0], status[m, 1], status[m, 2] = code, k, i
    return True


@_jit
def _mat(R, v):
    """``R v`` for R a row-major 9-tuple."""
    return (R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
            R[6] * v[0] + R[7] * v[1] + R[8] * v[2])


@_jit
def _mat_t(R, v):
    """``R^T v`` for R a row-major 9-tuple."""
    return (R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
            R[2] * v[0] + R[5] * v[1] + R[8] * v[2])


@_jit
def _vec(a, m, i):
    """Row ``a[m, i]`` (3,) of an (M, L, 3) array as a tuple."""
    return (a[m, i, 0], a[m, i, 1], a[m, i, 2])


@_jit
def _platform(X, Xd, Xdd):
    """Per sample (N, 15): R row-major (9), Omega (3), Omegadot (3) in B, with
    ``R = Rz(psi) Ry(theta) Rx(phi)``, ``Omega = E eulerdot``, ``Omegadot = E eulerddot +
    Edot eulerdot`` (as :func:`stewart_pin.kinematics.platform_motion`)."""
    N = X.shape[0]
    pm = np.empty((N, 15))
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
    return pm


@_jit
def _solve6(A, b):
    """Solve ``A x = b`` (6x6) in place by Gaussian elimination with partial pivoting (the
    LU of LAPACK's gesv); ``b`` becomes ``x``. False when a pivot is exactly zero."""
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


@_jit
def _kernel(X, Xd, Xdd, ext, base, plat, xax, zh, mc, cc, mp, cpis, inertia, load_m, load_c,
            load_I, grav, fp_const, fpn, singular_tol, full, F, lengths, speeds, sph, MB, status):
    """Eq. 1-25 for M mechanisms x N samples x L legs (see the module docstring).

    Inputs (C-contiguous float64): X, Xd, Xdd (N, 6); ext (N, 6) external wrench on the
    load (moment about P) or (0, 6); per mechanism: base, plat, xax (M, L, 3), zh (M,),
    mc, cc, mp, cpis (M, L), inertia (M, L, 3) = I_c + I_p principal, load_m (M,), load_c
    (M, 3), load_I (M, 3, 3), grav (M, 3), fp_const (M,) the constant pneumatic force,
    fpn (M, N, L - 6) prescribed pneumatic forces (overrides fp_const) or (0, 0, 0).
    ``full`` False: lengths and speeds only. Outputs: F, lengths, speeds (M, N, L); sph, MB
    (M, N, L, 3) or (0, 0, 0, 3); status (M, 3) = (code, sample, leg) of the first failure.
    """
    N = X.shape[0]
    M, L = base.shape[0], base.shape[1]
    pm = _platform(X, Xd, Xdd)
    has_ext = ext.shape[0] > 0
    has_fpn = fpn.shape[0] > 0
    want_reactions = sph.shape[0] > 0
    A = np.empty((6, 6))
    rhs = np.empty(6)
    nl = np.empty((L, 3))
    latl = np.empty((L, 3))
    zmu = np.empty((L, 3))
    hl = np.empty(L)
    for m in range(M):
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
                    failed = _fail(status, m, _ZERO_LENGTH, k, i)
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
                nd = _comb(il, qd, -ld * il, n)
                # U-joint frame: y = n x x / |n x x|, z = x x y, b = n.z = |n x x|, a = n.x
                x = _vec(xax, m, i)
                b, y = _norm_unit(_cross(n, x))
                if not b >= singular_tol:
                    failed = _fail(status, m, _SINGULAR_UJOINT, k, i)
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
            if not _solve6(A, rhs):
                _fail(status, m, _SINGULAR_JACOBIAN, k, 0)
                break
            for i in range(6):  # Eq. 25: F_i = f_i + h_i
                F[m, k, i] = rhs[i] + hl[i]
            if want_reactions:
                for i in range(L):
                    f = F[m, k, i] - hl[i]
                    for j in range(3):
                        sph[m, k, i, j] = f * nl[i, j] + latl[i, j]
                        MB[m, k, i, j] = zmu[i, j]


@dataclass(frozen=True)
class _Stack:
    """The arrays of M mechanisms stacked for the kernel (all C-contiguous float64)."""

    base: np.ndarray
    plat: np.ndarray
    xax: np.ndarray
    zh: np.ndarray
    mc: np.ndarray
    cc: np.ndarray
    mp: np.ndarray
    cpis: np.ndarray
    inertia: np.ndarray
    load_m: np.ndarray
    load_c: np.ndarray
    load_I: np.ndarray
    grav: np.ndarray
    fp_const: np.ndarray


def _stack(mechanisms: Sequence[Mechanism]) -> _Stack:
    L = mechanisms[0].n_legs
    for j, mech in enumerate(mechanisms):
        if mech.n_legs != L:
            raise KinematicsError(f"mechanisms[{j}]: has {mech.n_legs} legs, mechanisms[0] has {L}; "
                                  "a batch needs the same number of legs")

    def arr(values):
        return np.ascontiguousarray(np.array(values, dtype=float))

    return _Stack(
        base=arr([m.base_joints for m in mechanisms]),
        plat=arr([m.platform_joints for m in mechanisms]),
        xax=arr([m.ujoint_axes for m in mechanisms]),
        zh=arr([m.zh for m in mechanisms]),
        mc=arr([m.cylinder_mass for m in mechanisms]),
        cc=arr([m.cylinder_com for m in mechanisms]),
        mp=arr([m.piston_mass for m in mechanisms]),
        cpis=arr([m.piston_com for m in mechanisms]),
        inertia=arr([m.cylinder_inertia + m.piston_inertia for m in mechanisms]),
        load_m=arr([m.load.mass for m in mechanisms]),
        load_c=arr([m.load.com for m in mechanisms]),
        load_I=arr([m.load.inertia for m in mechanisms]),
        grav=arr([m.gravity for m in mechanisms]),
        fp_const=arr([m.pneumatic_force for m in mechanisms]),
    )


_NO_EXT = np.zeros((0, 6))
_NO_FPN = np.zeros((0, 0, 0))
_NO_REACTIONS = np.zeros((0, 0, 0, 3))


def _writable(a: np.ndarray) -> np.ndarray:
    """``a`` as a C-contiguous, writable float64 array (one compiled kernel type for all
    inputs: numba specializes on layout and read-only flags)."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


def _run(s: _Stack, X, Xd, Xdd, ext, fpn, singular_tol: float, full: bool, F, lengths, speeds,
         sph, MB) -> np.ndarray:
    status = np.zeros((s.base.shape[0], 3), dtype=np.int64)
    X, Xd, Xdd, ext = (_writable(a) for a in (X, Xd, Xdd, ext))
    _kernel(X, Xd, Xdd, ext, s.base, s.plat, s.xax, s.zh, s.mc, s.cc, s.mp, s.cpis, s.inertia,
            s.load_m, s.load_c, s.load_I, s.grav, s.fp_const, fpn, float(singular_tol), full,
            F, lengths, speeds, sph, MB, status)
    return status


def _evaluate(mechanisms: Sequence[Mechanism], X, Xdot, Xddot, external_wrench, reactions: bool,
              singular_tol: float):
    """Kernel outputs (M, N, L) for the validated motion; ``failed``: the indices of the
    mechanisms the kernel could not finish (zero length, singular pose), ``gas_errors``:
    {index: message} of those whose gas law failed (a gas volume <= 0)."""
    s = _stack(mechanisms)
    M, N, L = len(mechanisms), X.shape[0], s.base.shape[1]
    ext = _NO_EXT if external_wrench is None else external_wrench
    F = np.empty((M, N, L))
    lengths = np.empty((M, N, L))
    speeds = np.empty((M, N, L))
    sph = np.empty((M, N, L, 3)) if reactions else _NO_REACTIONS
    MB = np.empty((M, N, L, 3)) if reactions else _NO_REACTIONS
    fpn = _NO_FPN
    failed: set[int] = set()
    gas_errors: dict[int, str] = {}
    gas = [j for j, mech in enumerate(mechanisms) if mech.gas is not None]
    if gas:  # the gas law needs each pneumatic leg's length and rate first
        status = _run(s, X, Xdot, Xddot, ext, fpn, singular_tol, False, F, lengths, speeds, sph, MB)
        failed.update(np.flatnonzero(status[:, 0]).tolist())
        fpn = np.empty((M, N, L - 6))
        fpn[:] = s.fp_const[:, None, None]
        for j in set(gas) - failed:
            try:
                fpn[j] = mechanisms[j].pneumatic_forces(lengths[j, :, 6:], speeds[j, :, 6:])
            except KinematicsError as exc:
                gas_errors[j] = str(exc)
                fpn[j] = 0.0
    status = _run(s, X, Xdot, Xddot, ext, fpn, singular_tol, True, F, lengths, speeds, sph, MB)
    failed.update(np.flatnonzero(status[:, 0]).tolist())
    return F, lengths, speeds, sph, MB, sorted(failed - set(gas_errors)), gas_errors


def _reference(mech: Mechanism, X, Xdot, Xddot, external_wrench, times, singular_tol):
    """The numpy route (raises the named error where the kernel stopped)."""
    kin = leg_kinematics(mech, X, Xdot, Xddot, times=times, singular_tol=singular_tol)
    return kin, analytic.inverse_dynamics(mech, kin, external_wrench)


@dataclass(frozen=True)
class LegForces:
    """Result of :func:`leg_forces` (N samples, L legs, base frame B, SI).

    forces (N, L) N, + pushing (legs 1-6 electric, 7-9 pneumatic); lengths (N, L) m;
    speeds (N, L) m/s; spherical_reactions (N, L, 3) N, the force each leg exerts on the
    platform, and ujoint_moments (N, L, 3) N m, the moment of the base on each leg at its
    universal joint (both only with ``reactions=True``, else None).
    """

    forces: np.ndarray
    lengths: np.ndarray
    speeds: np.ndarray
    spherical_reactions: np.ndarray | None = None
    ujoint_moments: np.ndarray | None = None


def leg_forces(mech: Mechanism, X, Xdot=None, Xddot=None, *, times=None, external_wrench=None,
               reactions: bool = False, singular_tol: float = 1e-6) -> LegForces:
    """Leg forces, lengths and speeds of ``mech`` along poses ``X`` (N, 6) with rates
    ``Xdot``, ``Xddot`` (default zero): Eq. 1-25 in the fused kernel, the same numbers as
    ``analytic.inverse_dynamics(mech, kinematics.leg_kinematics(mech, X, Xdot, Xddot))``.

    ``external_wrench``: force and moment about the platform origin applied on the load
    (base frame), (6,) or (N, 6). ``reactions``: also return the spherical-joint reactions
    and universal-joint moments. Raises :class:`KinematicsError` as the numpy route does
    (bad shapes, non-finite input, zero-length leg, universal-joint singularity, singular
    electric Jacobian), naming the leg and the time (``times``, s) or sample.
    """
    X, Xdot, Xddot = motion_samples(X, Xdot, Xddot, times)
    ext = analytic.check_external_wrench(external_wrench, X.shape[0])
    F, lengths, speeds, sph, MB, failed, gas_errors = _evaluate([mech], X, Xdot, Xddot, ext, reactions,
                                                               singular_tol)
    if gas_errors:
        raise KinematicsError(gas_errors[0])
    if failed:
        kin, dyn = _reference(mech, X, Xdot, Xddot, ext, times, singular_tol)
        return LegForces(dyn.leg_forces, kin.lengths, kin.speeds,
                         dyn.spherical_reactions if reactions else None,
                         dyn.ujoint_moments if reactions else None)
    return LegForces(F[0], lengths[0], speeds[0], sph[0] if reactions else None,
                     MB[0] if reactions else None)


@dataclass(frozen=True)
class BatchForces:
    """Result of :func:`actuator_forces_batch` (M mechanisms, N samples, L legs, SI).

    forces (M, N, L) N, + pushing (legs 1-6 electric, then the pneumatic ones); lengths
    (M, N, L) m; speeds (M, N, L) m/s; errors (M,): None, or for a mechanism that could
    not be evaluated (``on_error="mark"``) the error message, and then its rows of
    forces, lengths and speeds are NaN.
    """

    forces: np.ndarray
    lengths: np.ndarray
    speeds: np.ndarray
    errors: tuple[str | None, ...]

    @property
    def actuator_forces(self) -> np.ndarray:
        """(M, N, 6) forces of the electric actuators."""
        return self.forces[:, :, :6]

    @property
    def valid(self) -> np.ndarray:
        """(M,) bool: the mechanisms evaluated without error."""
        return np.array([e is None for e in self.errors], dtype=bool)


def actuator_forces_batch(mechanisms: Sequence[Mechanism], X, Xdot=None, Xddot=None, *,
                          times=None, external_wrench=None, singular_tol: float = 1e-6,
                          on_error: Literal["raise", "mark"] = "raise") -> BatchForces:
    """Leg forces, lengths and speeds of M mechanisms along ONE motion, in one call.

    ``mechanisms``: M :class:`Mechanism` with the same number of legs L; everything else
    may differ (joints, U axes, ``zh``, stroke, leg bodies, load, gravity, pneumatic force
    or gas law), e.g. ``[geometry.mechanism(p, pwcs=True) for p in candidate_params]``.
    ``X`` (N, 6), ``Xdot``, ``Xddot`` (default zero): the platform-origin motion
    (displacement from home; ``zh`` of each mechanism only shifts P). Several trajectories
    are evaluated in one call by concatenating their samples (rows are independent).
    ``external_wrench``: (6,) or (N, 6) on the load, moment about P, base frame.

    Returns :class:`BatchForces` with (M, N, L) arrays: row m equals
    ``analytic.inverse_dynamics(mechanisms[m], kinematics.leg_kinematics(mechanisms[m], X,
    Xdot, Xddot))`` (~1e-12). Memory: 24 N L bytes per mechanism.

    Errors: bad motion arrays raise :class:`KinematicsError` whatever ``on_error``. A
    mechanism that meets a zero-length leg, a universal-joint singularity, an exactly
    singular electric Jacobian, a gas volume <= 0 or non-finite forces: ``on_error="raise"`` raises
    KinematicsError ``"mechanisms[m]: leg i at t=... s ..."``; ``"mark"`` records the
    message in ``errors[m]`` and sets that mechanism's rows to NaN (for optimizers, which
    count it as infeasible). Stroke limits are not checked here: compare ``lengths`` with
    each mechanism's ``min_length``/``max_length``.
    """
    if on_error not in ("raise", "mark"):
        raise KinematicsError(f"on_error: must be 'raise' or 'mark', got {on_error!r}")
    mechanisms = list(mechanisms)
    if not mechanisms:
        raise KinematicsError("mechanisms: need at least one mechanism")
    X, Xdot, Xddot = motion_samples(X, Xdot, Xddot, times)
    ext = analytic.check_external_wrench(external_wrench, X.shape[0])
    F, lengths, speeds, _, _, failed, gas_errors = _evaluate(mechanisms, X, Xdot, Xddot, ext, False,
                                                             singular_tol)
    errors: list[str | None] = [gas_errors.get(j) for j in range(len(mechanisms))]
    for j in failed:
        try:
            kin, dyn = _reference(mechanisms[j], X, Xdot, Xddot, ext, times, singular_tol)
        except KinematicsError as exc:
            errors[j] = str(exc)
        else:  # the kernel's exact-zero pivot test was stricter than LAPACK's
            F[j], lengths[j], speeds[j] = dyn.leg_forces, kin.lengths, kin.speeds
    for j in np.flatnonzero(~np.isfinite(F).all(axis=(1, 2))):  # e.g. overflow near a singular pose
        if errors[j] is None:
            k = int(np.argwhere(~np.isfinite(F[j]))[0, 0])
            errors[j] = f"forces: non-finite result at {sample_label(k, times)}; the pose is singular"
    for j, err in enumerate(errors):
        if err is None:
            continue
        if on_error == "raise":
            raise KinematicsError(f"mechanisms[{j}]: {err}")
        F[j] = lengths[j] = speeds[j] = np.nan
    return BatchForces(F, lengths, speeds, tuple(errors))
