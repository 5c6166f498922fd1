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

The kernel (:mod:`stewart_pin._fused_kernel`) is imported and compiled on first use
(numba, ``cache=True``: later processes load it from numba's cache).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

from .errors import KinematicsError
from .geometry import Mechanism
from .kinematics import leg_kinematics, motion_samples, sample_label
from . import analytic

__all__ = ["LegForces", "leg_forces", "leg_lengths", "BatchForces", "actuator_forces_batch"]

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
    drive: np.ndarray  # (M, 4): m_eq, Fc, cv, vs of the electric legs' drive


def _drive_row(mech: Mechanism) -> tuple[float, float, float, float]:
    d = mech.drive
    if d is None:
        return (0.0, 0.0, 0.0, 1.0)
    return (d.reflected_mass, d.coulomb_friction, d.viscous_friction, d.friction_smoothing)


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
        drive=arr([_drive_row(m) for m in mechanisms]),
    )


_NO_EXT = np.zeros((0, 6))
_NO_FPN = np.zeros((0, 0, 0))
_NO_REACTIONS = np.zeros((0, 0, 0, 3))
_NO_LIMITS = np.zeros((0, 0))


def _writable(a: np.ndarray) -> np.ndarray:
    """``a`` as a C-contiguous, writable float64 array (one compiled kernel type for all
    inputs: numba specializes on layout and read-only flags)."""
    a = np.ascontiguousarray(a, dtype=float)
    return a if a.flags.writeable else a.copy()


def _run(s: _Stack, X, Xd, Xdd, ext, fpn, singular_tol: float, full: bool, F, lengths, speeds,
         accels, sph, MB, stroke_lo=_NO_LIMITS, stroke_hi=_NO_LIMITS,
         cond=_NO_LIMITS) -> tuple[np.ndarray, np.ndarray]:
    """Run the kernel; (status (M, 3), stroke (M, 2)) (see the kernel's docstring)."""
    from ._fused_kernel import kernel  # numba (and the scipy it loads) only when forces are computed

    status = np.zeros((s.base.shape[0], 3), dtype=np.int64)
    stroke = np.full((s.base.shape[0], 2), -1, dtype=np.int64)
    X, Xd, Xdd, ext = (_writable(a) for a in (X, Xd, Xdd, ext))
    kernel(X, Xd, Xdd, ext, s.base, s.plat, s.xax, s.zh, s.mc, s.cc, s.mp, s.cpis, s.inertia,
            s.load_m, s.load_c, s.load_I, s.grav, s.fp_const, fpn, s.drive, float(singular_tol), full,
            F, lengths, speeds, accels, sph, MB, status, stroke_lo, stroke_hi, stroke, cond)
    return status, stroke


def _evaluate(mechanisms: Sequence[Mechanism], X, Xdot, Xddot, external_wrench, reactions: bool,
              singular_tol: float, stroke_tol: float | None = None, condition: bool = False, out=None):
    """Kernel outputs (M, N, L) for the validated motion; ``failed``: the indices of the
    mechanisms the kernel could not finish (zero length, singular pose), ``gas_errors``:
    {index: message} of those whose gas law failed (a gas volume <= 0); ``stroke`` (M, 2)
    the first (sample, leg) outside the stroke +- ``stroke_tol`` (-1: none; not checked
    with None); ``cond`` (M, N) the condition-number bounds (``condition``, else None); ``out``:
    the (F, lengths, speeds, accelerations) arrays to write into (:func:`_out_arrays`), else new ones."""
    s = _stack(mechanisms)
    M, N, L = len(mechanisms), X.shape[0], s.base.shape[1]
    ext = _NO_EXT if external_wrench is None else external_wrench
    F, lengths, speeds, accels = (tuple(np.empty((M, N, L)) for _ in range(4)) if out is None
                                  else _out_arrays(out, (M, N, L)))
    sph = np.empty((M, N, L, 3)) if reactions else _NO_REACTIONS
    MB = np.empty((M, N, L, 3)) if reactions else _NO_REACTIONS
    fpn = _NO_FPN
    failed: set[int] = set()
    gas_errors: dict[int, str] = {}
    gas = [j for j, mech in enumerate(mechanisms) if mech.gas is not None]
    if gas:  # the gas law needs each pneumatic leg's length and rate first
        status, _ = _run(s, X, Xdot, Xddot, ext, fpn, singular_tol, False, F, lengths, speeds, accels, sph, MB)
        failed.update(np.flatnonzero(status[:, 0]).tolist())
        fpn = np.empty((M, N, L - 6))
        fpn[:] = s.fp_const[:, None, None]
        for j in set(gas) - failed:
            try:
                fpn[j] = mechanisms[j].pneumatic_forces(lengths[j, :, 6:], speeds[j, :, 6:])
            except KinematicsError as exc:
                gas_errors[j] = str(exc)
                fpn[j] = 0.0
    lo = hi = _NO_LIMITS
    if stroke_tol is not None:
        lo = np.array([m.min_length - stroke_tol for m in mechanisms], dtype=float)
        hi = np.array([m.max_length + stroke_tol for m in mechanisms], dtype=float)
    cond = np.empty((M, N)) if condition else _NO_LIMITS
    status, stroke = _run(s, X, Xdot, Xddot, ext, fpn, singular_tol, True, F, lengths, speeds, accels,
                          sph, MB, lo, hi, cond)
    failed.update(np.flatnonzero(status[:, 0]).tolist())
    return (F, lengths, speeds, accels, sph, MB, sorted(failed - set(gas_errors)), gas_errors, stroke,
            cond if condition else None)


def _out_arrays(out, shape: tuple[int, int, int]) -> tuple[np.ndarray, ...]:
    """The four output arrays ``out`` of :func:`actuator_forces_batch`, each checked to be a
    writable C-contiguous float64 array of ``shape`` (what the kernel writes into)."""
    out = tuple(out)
    if len(out) != 4:
        raise KinematicsError(f"out: must be 4 arrays (forces, lengths, speeds, accelerations), got {len(out)}")
    for name, a in zip(("forces", "lengths", "speeds", "accelerations"), out):
        if not (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape
                and a.flags.c_contiguous and a.flags.writeable):
            raise KinematicsError(f"out: {name} must be a writable C-contiguous float64 array of shape {shape}, "
                                  f"got {getattr(a, 'shape', type(a).__name__)}")
    return out


def _reference(mech: Mechanism, X, Xdot, Xddot, external_wrench, times, singular_tol):
    """The numpy route (raises the named error where the kernel stopped)."""
    kin = leg_kinematics(mech, X, Xdot, Xddot, times=times, singular_tol=singular_tol)
    return kin, analytic.inverse_dynamics(mech, kin, external_wrench)


@dataclass(frozen=True)
class LegForces:
    """Result of :func:`leg_forces` (N samples, L legs, base frame B, SI).

    forces (N, L) N, + pushing (legs 1-6 electric, 7-9 pneumatic; with a drive the
    electric legs' drive force, :mod:`stewart_pin.drives`); lengths (N, L) m; speeds (N, L)
    m/s; accelerations (N, L) m/s^2 (lddot); spherical_reactions (N, L, 3) N, the force each leg exerts on the
    platform, and ujoint_moments (N, L, 3) N m, the moment of the base on each leg at its
    universal joint (both only with ``reactions=True``, else None).
    """

    forces: np.ndarray
    lengths: np.ndarray
    speeds: np.ndarray
    accelerations: np.ndarray
    spherical_reactions: np.ndarray | None = None
    ujoint_moments: np.ndarray | None = None
    within_stroke: bool | None = None
    condition_bounds: np.ndarray | None = None


def leg_forces(mech: Mechanism, X, Xdot=None, Xddot=None, *, times=None, external_wrench=None,
               reactions: bool = False, singular_tol: float = 1e-6, stroke_tol: float | None = None,
               condition: bool = False) -> LegForces:
    """Leg forces, lengths and speeds of ``mech`` along poses ``X`` (N, 6) with rates
    ``Xdot``, ``Xddot`` (default zero): Eq. 1-25 in the fused kernel, the same numbers as
    ``analytic.inverse_dynamics(mech, kinematics.leg_kinematics(mech, X, Xdot, Xddot))``.

    ``external_wrench``: force and moment about the platform origin applied on the load
    (base frame), (6,) or (N, 6). ``reactions``: also return the spherical-joint reactions
    and universal-joint moments. Raises :class:`KinematicsError` as the numpy route does
    (bad shapes, non-finite input, zero-length leg, universal-joint singularity, singular
    electric Jacobian), naming the leg and the time (``times``, s) or sample.

    Checks in the same pass, from what the kernel has in hand (no second Jacobian):
    ``stroke_tol`` (m, or None: not checked) sets ``within_stroke`` (every length inside
    ``[min_length - tol, max_length + tol]``, as
    :func:`~stewart_pin.kinematics.stroke_violations`); ``condition`` sets
    ``condition_bounds`` (N,): ``||J||_F ||J^-1||_F`` of the electric legs' Jacobian, an
    upper bound of its 2-norm condition number within a factor 6 (the screen of
    :func:`~stewart_pin.kinematics.jacobian_condition_screened`). Both stay None when the
    kernel handed a mechanism to the numpy route.
    """
    X, Xdot, Xddot = motion_samples(X, Xdot, Xddot, times)
    ext = analytic.check_external_wrench(external_wrench, X.shape[0])
    F, lengths, speeds, accels, sph, MB, failed, gas_errors, stroke, cond = _evaluate(
        [mech], X, Xdot, Xddot, ext, reactions, singular_tol, stroke_tol, condition)
    if gas_errors:
        raise KinematicsError(gas_errors[0])
    if failed:
        kin, dyn = _reference(mech, X, Xdot, Xddot, ext, times, singular_tol)
        return LegForces(dyn.leg_forces, kin.lengths, kin.speeds, kin.accelerations,
                         dyn.spherical_reactions if reactions else None,
                         dyn.ujoint_moments if reactions else None)
    return LegForces(F[0], lengths[0], speeds[0], accels[0], sph[0] if reactions else None,
                     MB[0] if reactions else None,
                     None if stroke_tol is None else bool(stroke[0, 0] < 0),
                     None if cond is None else cond[0])


def leg_lengths(mech: Mechanism, X, Xdot=None, *, times=None) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths (N, L) m and speeds (N, L) m/s of ``mech`` at poses ``X`` (N, 6) with
    rates ``Xdot`` (default zero): Eq. 1-5, the kernel's kinematics-only pass (no
    dynamics), the same numbers as :func:`stewart_pin.kinematics.leg_vectors` and
    ``leg_kinematics`` (tested to 1e-15), about 10 times faster. Raises
    :class:`KinematicsError` as they do (a zero-length leg, named with its time)."""
    X, Xdot, Xddot = motion_samples(X, Xdot, None, times)
    s = _stack([mech])
    N, L = X.shape[0], s.base.shape[1]
    out = [np.empty((1, N, L)) for _ in range(4)]
    status, _ = _run(s, X, Xdot, Xddot, _NO_EXT, _NO_FPN, 1e-6, False, *out, _NO_REACTIONS, _NO_REACTIONS)
    if status[0, 0]:
        leg_kinematics(mech, X, Xdot, Xddot, times=times)  # raises the named error
        raise KinematicsError(f"leg {status[0, 2] + 1}: zero length at {sample_label(int(status[0, 1]), times)}")
    return out[1][0], out[2][0]


@dataclass(frozen=True)
class BatchForces:
    """Result of :func:`actuator_forces_batch` (M mechanisms, N samples, L legs, SI).

    forces (M, N, L) N, + pushing (legs 1-6 electric, then the pneumatic ones); lengths
    (M, N, L) m; speeds (M, N, L) m/s; accelerations (M, N, L) m/s^2; errors (M,): None, or for a mechanism that could
    not be evaluated (``on_error="mark"``) the error message, and then its rows of
    forces, lengths and speeds are NaN.
    """

    forces: np.ndarray
    lengths: np.ndarray
    speeds: np.ndarray
    accelerations: np.ndarray
    errors: tuple[str | None, ...]

    @property
    def actuator_forces(self) -> np.ndarray:
        """(M, N, 6) forces of the electric actuators."""
        return self.forces[:, :, :6]

    @property
    def valid(self) -> np.ndarray:
        """(M,) bool: the mechanisms evaluated without error."""
        return np.array([e is None for e in self.errors], dtype=bool)

    def split(self, counts: Sequence[int]) -> list["BatchForces"]:
        """The result cut along the samples into consecutive parts of ``counts`` samples
        (e.g. ``[t.n_samples for t in trajectories]`` when their samples were concatenated
        into one motion): one BatchForces (M, counts[k], L) each, views of this one."""
        edges = np.cumsum([0, *counts])
        if edges[-1] != self.forces.shape[1] or np.any(np.diff(edges) < 0):
            raise KinematicsError(f"counts: must be >= 0 and add up to the {self.forces.shape[1]} samples, "
                                  f"got {list(counts)}")
        return [BatchForces(self.forces[:, a:b], self.lengths[:, a:b], self.speeds[:, a:b],
                            self.accelerations[:, a:b], self.errors)
                for a, b in zip(edges[:-1], edges[1:])]


def actuator_forces_batch(mechanisms: Sequence[Mechanism], X, Xdot=None, Xddot=None, *,
                          times=None, external_wrench=None, singular_tol: float = 1e-6,
                          on_error: Literal["raise", "mark"] = "raise", out=None) -> BatchForces:
    """Leg forces, lengths and speeds of M mechanisms along ONE motion, in one call.

    ``mechanisms``: M :class:`Mechanism` with the same number of legs L; everything else
    may differ (joints, U axes, ``zh``, stroke, leg bodies, load, gravity, pneumatic force
    or gas law), e.g. ``[geometry.mechanism(p, pwcs=True) for p in candidate_params]``.
    ``X`` (N, 6), ``Xdot``, ``Xddot`` (default zero): the platform-origin motion
    (displacement from home; ``zh`` of each mechanism only shifts P). Several trajectories
    are evaluated in one call by concatenating their samples (rows are independent;
    :meth:`BatchForces.split` cuts the result back).
    ``external_wrench``: (6,) or (N, 6) on the load, moment about P, base frame.

    Returns :class:`BatchForces` with (M, N, L) arrays: row m equals
    ``analytic.inverse_dynamics(mechanisms[m], kinematics.leg_kinematics(mechanisms[m], X,
    Xdot, Xddot))`` (~1e-12). Memory: 32 N L bytes per mechanism.

    Errors: bad motion arrays raise :class:`KinematicsError` whatever ``on_error``. A
    mechanism that meets a zero-length leg, a universal-joint singularity, an exactly
    singular electric Jacobian, a gas volume <= 0 or non-finite forces:
    ``on_error="raise"`` raises KinematicsError ``"mechanisms[m]: leg i at t=... s ..."``
    (the numpy route's message, ``times`` given, else ``sample k``); ``"mark"`` records the
    message in ``errors[m]`` and sets that mechanism's rows to NaN (for optimizers, which
    count it as infeasible). Stroke limits are not checked here: compare ``lengths`` with
    each mechanism's ``min_length``/``max_length``.

    ``out``: four writable C-contiguous float64 arrays (M, N, L) (forces, lengths, speeds,
    accelerations; e.g. consecutive rows of a whole population's arrays) that the result
    is written into and whose views it returns (KinematicsError otherwise); default new
    arrays.
    """
    if on_error not in ("raise", "mark"):
        raise KinematicsError(f"on_error: must be 'raise' or 'mark', got {on_error!r}")
    mechanisms = list(mechanisms)
    if not mechanisms:
        raise KinematicsError("mechanisms: need at least one mechanism")
    X, Xdot, Xddot = motion_samples(X, Xdot, Xddot, times)
    ext = analytic.check_external_wrench(external_wrench, X.shape[0])
    F, lengths, speeds, accels, _, _, failed, gas_errors, _, _ = _evaluate(mechanisms, X, Xdot, Xddot, ext,
                                                                           False, singular_tol, out=out)
    errors: list[str | None] = [gas_errors.get(j) for j in range(len(mechanisms))]
    for j in failed:
        try:
            kin, dyn = _reference(mechanisms[j], X, Xdot, Xddot, ext, times, singular_tol)
        except KinematicsError as exc:
            errors[j] = str(exc)
        else:  # the kernel's exact-zero pivot test was stricter than LAPACK's
            F[j], lengths[j], speeds[j], accels[j] = dyn.leg_forces, kin.lengths, kin.speeds, kin.accelerations
    for j in np.flatnonzero(~np.isfinite(F).all(axis=(1, 2))):  # e.g. overflow near a singular pose
        if errors[j] is None:
            k = int(np.argwhere(~np.isfinite(F[j]))[0, 0])
            errors[j] = f"forces: non-finite result at {sample_label(k, times)}; the pose is singular"
    for j, err in enumerate(errors):
        if err is None:
            continue
        if on_error == "raise":
            raise KinematicsError(f"mechanisms[{j}]: {err}")
        F[j] = lengths[j] = speeds[j] = accels[j] = np.nan
    return BatchForces(F, lengths, speeds, accels, tuple(errors))
