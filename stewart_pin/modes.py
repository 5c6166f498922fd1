"""Natural frequencies and mode shapes of the loaded platform, by two routes.

Contract (``docs/modes.md``): at a pose ``X0`` at rest the six electric legs are linear
springs of axial stiffness ``k_i`` (:mod:`stewart_pin.params.stiffness`) about the
static equilibrium, preloaded by the static actuator forces ``f0``; the pneumatic legs
follow their force law (a gas spring's ``-dF/dL``; zero for the constant force and the
regulated mode). Linearizing the electric actuator forces of the inverse dynamics
``f(X, Xdot, Xddot)`` (Eq. 16-25) at ``(X0, 0, 0)``:

    A = df/dXddot,  G = df/dX,  J_L = dL/dX (Eq. 7, legs 1-6),  K = G + diag(k) J_L

(6x6 each, X = [x, y, z, phi, theta, psi]; ``G`` carries gravity, the pneumatic laws and
the geometric stiffness of the preloads). The equations of motion ``A dXdd + K dX = 0``
give the natural frequencies ``sqrt(eig(A^-1 K)) / 2 pi`` (Hz, six, ascending) and the
mode shapes (eigenvectors, given as unit platform twists ``[Pdot; Omega]``, base frame).
Both are properties of the machine at the pose, not of the coordinates ``X``.

The spectrum is computed from the symmetric pair ``M = J_L^T A`` (the mass matrix of the
closed machine in X coordinates) and ``K_X = J_L^T K`` (its stiffness: the Hessian of
the potential energy, symmetric because every force here is conservative): ``A^-1 K =
M^-1 K_X``, solved as ``eigh(C^-1 K_X C^-T)`` with ``M = C C^T`` (batched over poses,
real eigenvalues). A negative eigenvalue (the preloads buckle the machine: statically
unstable) is reported as a negative frequency ``-sqrt(-lambda) / 2 pi``.

Routes, sharing no code:

- ``method="analytic"``: the fused kernel's Newton-Euler equations (Eq. 1-25) at rest, in
  the compiled rest linearization (:func:`rest_linearization`, :mod:`stewart_pin._rest_kernel`):
  at rest the forces are exactly linear in ``Xddot``, so per pose one pass of the
  kinematics and one LU of the solve give ``f0`` and ``A``; ``G`` is the static forces
  differentiated analytically (forward mode by hand). The tests hold it to the fused
  kernel on 19 rest-dynamics samples per pose (``A e_j = f(X0, 0, e_j) - f0``, ``G`` by
  central differences, step ``1e-5``: truncation and round-off ~1e-10 of ``G``), the route
  :func:`frequencies_batch` keeps as the reference. ``reflected_mass`` (6,) kg adds a
  drive's reflected inertia ``m_eq lddot`` to each electric leg (``A += diag(m_eq) J_L``)
  for a mechanism that does not carry it itself (its ``drive``).
- ``method="pinocchio"``: the model only. The closure Jacobian ``J_c`` (Pinocchio's nine
  point anchors) gives the velocities of the whole tree that keep the loops closed, ``v =
  T Xdot`` (``J_c T = 0``); ``M = T^T M_tree T`` with ``M_tree`` from ``pin.crba`` (so
  ``model.armature`` is included: a drive's reflected inertia on the six sliders), the
  generalized static force ``Q(X) = T^T (g(q) - S_pas^T F_p)`` (``g`` Pinocchio's
  generalized gravity, ``F_p`` the pneumatic law at the sliders' lengths) with
  ``J_L^T f0 = Q``, and ``K_X = d/dX [Q(X) - J_L(X)^T f0] + J_L^T diag(k) J_L`` by the
  fourth-order central difference (step ``1e-3``; error ~ ``h^4 f^(5) / 30``). A loop
  over poses: for checks and single poses.

:func:`free_vibration` simulates the nonlinear closed machine (``pin.constraintDynamics``)
released from a small displacement along a mode: the tests measure its frequency.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
import pinocchio as pin

from . import fused, kinematics
from .assembly import tree_motion
from .errors import ConfigError, KinematicsError, StewartPinError
from .geometry import Mechanism
from .model import EULER_JOINTS, StewartRobot
from .pneumatics import gas_stiffness
from .params import RobotParams
from .params.stiffness import LegStiffness
from .rnea import pneumatic_forces

__all__ = ["ModeMethod", "Modes", "FreeVibration", "natural_modes", "electric_stiffness", "pneumatic_stiffness",
           "dominant_dofs", "free_vibration", "TWIST_NAMES", "require_stiffness", "rest_dynamics",
           "frequencies_batch", "rest_linearization"]

ModeMethod = Literal["analytic", "pinocchio"]
TWIST_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""The DoF of each twist component ``[vx, vy, vz, wx, wy, wz]`` (base frame)."""

_FD_STEP = 1e-5        # central differences of the analytic route (m, rad)
_FD4_STEP = 1e-3       # fourth-order differences of the Pinocchio route (m, rad)
_NAME_SHARE = 0.3      # a twist component >= this share of the largest is named


@dataclass(frozen=True)
class Modes:
    """Natural modes at N poses (SI; X coordinates as in ``docs/notation.md``).

    Fields:
        poses (N, 6): the poses X0.
        frequencies (N, 6) Hz, ascending (negative: an unstable mode, see the module).
        shapes (N, 6, 6): ``shapes[n, k]`` the unit twist ``[vx, vy, vz, wx, wy, wz]``
            (m/s, rad/s, base frame, at the platform origin; largest component positive)
            of mode k.
        mass (N, 6, 6) ``M = J_L^T A`` (kg, kg m, kg m^2); stiffness (N, 6, 6) ``K_X =
            J_L^T K`` (N/m, N/rad, N m/rad), both in X coordinates.
        static_forces (N, 6) N: the preloads ``f0`` (+ pushing).
        leg_stiffness (N, 6) N/m: ``k_i`` of the electric legs at the pose.
        method: the route.
    """

    poses: np.ndarray
    frequencies: np.ndarray
    shapes: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    static_forces: np.ndarray
    leg_stiffness: np.ndarray
    method: str

    @property
    def lowest(self) -> np.ndarray:
        """(N,) the lowest natural frequency (Hz) at each pose."""
        return self.frequencies[:, 0]

    def names(self, pose: int = 0) -> list[str]:
        """The dominant DoF of each mode at pose ``pose`` (:func:`dominant_dofs`)."""
        return [dominant_dofs(s) for s in self.shapes[pose]]


def require_stiffness(params: RobotParams, purpose: str = "computing the natural frequencies") -> LegStiffness:
    """The electric legs' stiffness of ``params``; ConfigError naming the keys that give
    it and ``purpose`` (what needs it) when the description has none."""
    if params.stiffness is None:
        raise ConfigError(f"legs.axial_stiffness: {purpose} needs the electric legs' axial "
                          "stiffness: set [legs] axial_stiffness (N/m) or the screw keys "
                          "[drive] screw_root_diameter, nut_stiffness, bearing_stiffness, "
                          "screw_free_length_at_home (docs/config.md)")
    return params.stiffness


def _home_lengths(mech: Mechanism) -> np.ndarray:
    home = mech.platform_joints[:6] + np.array([0.0, 0.0, mech.zh]) - mech.base_joints[:6]
    return np.linalg.norm(home, axis=1)


def electric_stiffness(params: RobotParams, mech: Mechanism, lengths) -> np.ndarray:
    """Axial stiffness (N/m) of the electric legs at ``lengths`` (N, 6) m (ConfigError
    without one in the description)."""
    return require_stiffness(params).at(lengths, _home_lengths(mech))


def pneumatic_stiffness(mech: Mechanism, lengths) -> np.ndarray:
    """``-dF/dL`` (N, L - 6) N/m of the pneumatic legs at ``lengths`` (N, L - 6): the gas
    spring's (:func:`stewart_pin.pneumatics.gas_stiffness`), zero for the constant force."""
    lengths = np.asarray(lengths, dtype=float)
    if mech.gas is None:
        return np.zeros(lengths.shape)
    return gas_stiffness(mech.gas, lengths)


def dominant_dofs(twist) -> str:
    """The DoF names of the twist components (6,) at least 30 % of the largest, largest
    first, joined by ``" + "`` (e.g. ``"roll + sway"``)."""
    a = np.abs(np.asarray(twist, dtype=float))
    order = np.argsort(-a, kind="stable")
    return " + ".join(TWIST_NAMES[i] for i in order if a[i] >= _NAME_SHARE * a[order[0]])


def _spectrum(M: np.ndarray, K: np.ndarray):
    """Eigenvalues (N, 6) ascending and M-orthonormal eigenvectors (N, 6, 6) (columns) of
    ``M x'' + K x = 0``, symmetrized (both are symmetric in exact arithmetic)."""
    Ms = 0.5 * (M + np.swapaxes(M, 1, 2))
    Ks = 0.5 * (K + np.swapaxes(K, 1, 2))
    try:
        C = np.linalg.cholesky(Ms)
    except np.linalg.LinAlgError:
        raise KinematicsError("natural modes: the mass matrix is not positive definite at some "
                              "pose (a singular pose?)") from None
    Ci = np.linalg.inv(C)
    lam, Y = np.linalg.eigh(Ci @ Ks @ np.swapaxes(Ci, 1, 2))
    return lam, np.swapaxes(Ci, 1, 2) @ Y


def _result(X, M, K, f0, k, method: str) -> Modes:
    lam, V = _spectrum(M, K)
    if not np.all(np.isfinite(lam)):
        n = int(np.argwhere(~np.isfinite(lam))[0, 0])
        raise KinematicsError(f"natural modes: non-finite eigenvalues at pose {n} (singular pose)")
    freq = np.sign(lam) * np.sqrt(np.abs(lam)) / (2.0 * np.pi)
    twists = kinematics.jacobian_e(X) @ V                       # (N, 6 components, 6 modes)
    twists = np.swapaxes(twists, 1, 2)
    twists /= np.linalg.norm(twists, axis=2, keepdims=True)
    big = np.take_along_axis(twists, np.abs(twists).argmax(axis=2)[..., None], axis=2)
    twists *= np.sign(big)
    return Modes(X, freq, twists, M, K, f0, k, method)


def _poses(X) -> np.ndarray:
    X = np.atleast_2d(np.asarray(X, dtype=float))
    if X.ndim != 2 or X.shape[1] != 6 or len(X) == 0:
        raise KinematicsError(f"X: poses must have shape (N, 6), got {np.shape(X)}")
    if not np.all(np.isfinite(X)):
        raise KinematicsError("X: poses must be finite")
    return X


def natural_modes(robot: StewartRobot, X, method: ModeMethod = "analytic", *,
                  reflected_mass=None, times=None, check_stroke: bool = True) -> Modes:
    """Natural frequencies and mode shapes of ``robot`` at rest at poses ``X`` (N, 6) (the
    module's contract), by ``method`` (``"analytic"`` compiled, ``"pinocchio"`` a loop).

    ``reflected_mass`` (6,) kg or None: a drive's reflected inertia added to each
    electric leg by the analytic route (the Pinocchio route reads ``model.armature``).
    ``times`` (N,) s name the samples in errors. Raises ConfigError without the legs'
    stiffness, KinematicsError naming the leg and sample when a pose leaves the stroke
    (``check_stroke=False``: evaluated there too, as the feasibility check does) or
    cannot be assembled.
    """
    if method not in get_args(ModeMethod):
        raise StewartPinError(f"method: must be one of {', '.join(get_args(ModeMethod))}, got {method!r}")
    require_stiffness(robot.params)
    X = _poses(X)
    mech = robot.mechanism
    if check_stroke:
        kinematics.check_stroke(mech, kinematics.leg_vectors(mech, X)[1], times)
    if method == "analytic":
        m_eq = np.zeros(6) if reflected_mass is None else np.asarray(reflected_mass, dtype=float)
        if m_eq.shape != (6,) or not np.all(np.isfinite(m_eq)) or np.any(m_eq < 0):
            raise StewartPinError(f"reflected_mass: must be 6 finite masses >= 0 (kg), got {m_eq!r}")
        return _analytic(robot.params, mech, X, m_eq)
    if reflected_mass is not None:
        raise StewartPinError("reflected_mass: the Pinocchio route takes the drive from "
                              "model.armature; pass it to the analytic route only")
    return _pinocchio(robot, X)


def _rest_motion(X: np.ndarray, stiffness: bool):
    """The rest-dynamics samples of poses X (N, 6): rows X0 | X0 with Xddot = e_j (6 N)
    | X0 + h e_j (6 N) | X0 - h e_j (6 N) (the last two with ``stiffness``)."""
    N = len(X)
    eye = np.eye(6)
    parts = [X, np.tile(X, (6, 1))]
    if stiffness:
        parts += [(X[None] + _FD_STEP * eye[:, None]).reshape(-1, 6),
                  (X[None] - _FD_STEP * eye[:, None]).reshape(-1, 6)]
    Xs = np.concatenate(parts)
    Xdd = np.zeros_like(Xs)
    Xdd[N:7 * N] = np.repeat(eye, N, axis=0)
    return Xs, Xdd


def _rest_terms(F: np.ndarray, N: int, stiffness: bool):
    """``(f0, A, G)`` from the electric forces F (..., 19 N or 7 N, 6) of :func:`_rest_motion`:
    (..., N, 6), (..., N, 6, 6), (..., N, 6, 6) or None; ``A[..., n, i, j]`` = dF_i/dXddot_j."""
    lead = F.shape[:-2]
    f0 = F[..., :N, :]
    rows = lambda a, b: np.moveaxis(F[..., a:b, :].reshape(*lead, 6, N, 6), -3, -1)  # noqa: E731
    A = rows(N, 7 * N) - f0[..., None]
    G = (rows(7 * N, 13 * N) - rows(13 * N, 19 * N)) / (2 * _FD_STEP) if stiffness else None
    return f0, A, G


def rest_dynamics(mech: Mechanism, X, reflected_mass=None, stiffness: bool = True):
    """The electric actuator forces linearized at rest at poses ``X`` (N, 6), by the
    compiled rest linearization (:func:`rest_linearization`, analytic route): ``(f0, A, G,
    lengths)`` with ``f0`` (N, 6) the static forces (N), ``A = df/dXddot`` (N, 6, 6) (plus
    ``diag(m_eq) J_L`` for ``reflected_mass`` (6,) kg), ``G = df/dX`` (N, 6, 6) (None when
    ``stiffness`` is False) and the leg lengths (N, L) m. ``A[n, i, j]`` is leg i's force
    per unit acceleration of DoF j. Raises KinematicsError as the fused kernel does (a
    zero-length leg, a universal-joint singularity, naming the leg and the sample; a gas
    volume <= 0)."""
    X = _poses(X)
    f0, A, G, JL, lengths, errors = rest_linearization([mech], X)
    if errors[0] is not None:
        kinematics.leg_kinematics(mech, X)  # raises the numpy route's named error
        raise KinematicsError(errors[0])
    f0, A, G, JL, lengths = f0[0], A[0], G[0], JL[0], lengths[0]
    if reflected_mass is not None:
        A = A + np.asarray(reflected_mass, dtype=float)[None, :, None] * JL
    return f0, A, G if stiffness else None, lengths


def _rest_dynamics_by_differences(mech: Mechanism, X):
    """:func:`rest_dynamics` by the fused kernel on the 19 rest-dynamics samples per pose
    (:func:`_rest_motion`, ``G`` by central differences): the reference the tests hold the
    compiled rest linearization to."""
    res = fused.leg_forces(mech, *_rest_motion(X, True))
    f0, A, G = _rest_terms(res.forces[:, :6], len(X), True)
    return f0, A, G, res.lengths[:len(X)]


_REST_FAILURES = {1: "zero length", 2: "universal-joint singularity", 3: "singular electric Jacobian"}


def _rest_inputs(mechanisms, X: np.ndarray, singular_tol: float = 1e-6):
    """The inputs of the compiled rest linearization (:mod:`stewart_pin._rest_kernel`) of
    M mechanisms with the same number of legs at poses X (N, 6): ``(stack, lengths, fpn,
    kpn, errors)`` with the kernel's stacked arrays (:func:`stewart_pin.fused._stack`),
    the leg lengths (M, N, L) m of the kernel's lengths-only pass, the pneumatic legs'
    forces and stiffness ``-dF/dl`` (M, N, L - 6) at them (the gas law of those with gas
    springs; (0, 0, 0) when none has one) and ``errors`` {index: message} of the mechanisms
    with a zero-length leg or a gas volume <= 0."""
    s = fused._stack(mechanisms)
    M, N, L = len(mechanisms), len(X), s.base.shape[1]
    lengths, F, speeds, accels = (np.empty((M, N, L)) for _ in range(4))
    zero = np.zeros_like(X)
    status, _ = fused._run(s, X, zero, zero, fused._NO_EXT, fused._NO_FPN, singular_tol, False, F, lengths,
                           speeds, accels, fused._NO_REACTIONS, fused._NO_REACTIONS)
    errors = {int(m): f"leg {status[m, 2] + 1}: zero length at sample {status[m, 1]}"
              for m in np.flatnonzero(status[:, 0])}
    fpn = kpn = fused._NO_FPN
    gas = [j for j, mech in enumerate(mechanisms) if mech.gas is not None and j not in errors]
    if gas:
        fpn = np.empty((M, N, L - 6))
        fpn[:] = s.fp_const[:, None, None]
        kpn = np.zeros((M, N, L - 6))
        for j in gas:
            try:
                fpn[j] = mechanisms[j].pneumatic_forces(lengths[j, :, 6:], np.zeros((N, L - 6)))
                kpn[j] = pneumatic_stiffness(mechanisms[j], lengths[j, :, 6:])
            except KinematicsError as exc:
                errors[j] = str(exc)
    return s, lengths, fpn, kpn, errors


def rest_linearization(mechanisms, X, singular_tol: float = 1e-6):
    """The electric actuator forces of M mechanisms (the same number of legs) linearized at
    rest at poses ``X`` (N, 6), by the compiled pass of :mod:`stewart_pin._rest_kernel`
    (the fused kernel's equations at rest, each pose's kinematics and LU once; ``G``
    analytic): ``(f0, A, G, JL, lengths, errors)``, ``f0`` (M, N, 6) N, ``A = df/dXddot``,
    ``G = df/dX``, ``J_L = dL/dX`` (M, N, 6, 6) (the drive's reflected mass included, as
    the fused kernel carries it), the leg lengths (M, N, L) m and ``errors`` (M,): None or
    the reason a mechanism could not be evaluated (its rows then NaN). The same numbers
    as :func:`rest_dynamics` (its ``G`` by central differences: ~1e-10 relative)."""
    from ._rest_kernel import rest_terms

    X = np.require(_poses(X), float, ["C", "W"])  # one compiled signature (not a read-only view's)
    mechanisms = list(mechanisms)
    s, _, fpn, kpn, errors = _rest_inputs(mechanisms, X, singular_tol)
    M, N, L = len(mechanisms), len(X), s.base.shape[1]
    f0, lengths = np.full((M, N, 6), np.nan), np.full((M, N, L), np.nan)
    A, G, JL = (np.full((M, N, 6, 6), np.nan) for _ in range(3))
    status = np.zeros((M, 3), dtype=np.int64)
    rest_terms(X, s.base, s.plat, s.xax, s.zh, s.mc, s.cc, s.mp, s.cpis, s.inertia, s.load_m, s.load_c,
               s.load_I, s.grav, s.fp_const, fpn, kpn, s.drive, float(singular_tol), f0, A, G, JL, lengths, status)
    for m in np.flatnonzero(status[:, 0]):
        errors.setdefault(int(m), f"leg {status[m, 2] + 1}: {_REST_FAILURES[int(status[m, 0])]} at "
                                  f"sample {status[m, 1]}")
    for m in errors:
        f0[m] = A[m] = G[m] = JL[m] = lengths[m] = np.nan
    return f0, A, G, JL, lengths, tuple(errors.get(m) for m in range(M))


def frequencies_batch(machines, X) -> np.ndarray:
    """(M, N, 6) natural frequencies (Hz, ascending) of M machines, given as (validated
    description, its mechanism) with the same number of legs, at poses ``X`` (N, 6), in ONE
    fused-kernel call (:func:`stewart_pin.fused.actuator_forces_batch`) on the 19
    rest-dynamics samples per pose (:func:`_rest_motion`, ``G`` by central differences)
    and numpy's ``eigh``: the reference of the compiled screen
    (``design.frequency.FrequencyScreen``). A machine the kernel cannot evaluate (a
    singular pose) gets ``-inf``; ConfigError when one lacks the legs' stiffness."""
    X = _poses(X)
    N = len(X)
    Xs, Xdd = _rest_motion(X, True)
    res = fused.actuator_forces_batch([mech for _, mech in machines], Xs, None, Xdd, on_error="mark")
    out = np.full((len(machines), N, 6), -np.inf)
    ok = res.valid
    if not ok.any():
        return out
    f0, A, G = _rest_terms(res.actuator_forces[ok], N, True)
    Ms, Ks = np.empty_like(A), np.empty_like(A)
    for j, m in enumerate(np.nonzero(ok)[0]):
        params, mech = machines[m]
        JL = kinematics.jacobian_x(mech, X)[:, :6]
        k = electric_stiffness(params, mech, res.lengths[m, :N, :6])
        JLt = np.swapaxes(JL, 1, 2)
        Ms[j], Ks[j] = JLt @ A[j], JLt @ (G[j] + k[..., None] * JL)
    lam, _ = _spectrum(Ms.reshape(-1, 6, 6), Ks.reshape(-1, 6, 6))
    out[ok] = (np.sign(lam) * np.sqrt(np.abs(lam)) / (2.0 * np.pi)).reshape(-1, N, 6)
    return out


def _analytic(params: RobotParams, mech: Mechanism, X: np.ndarray, m_eq: np.ndarray) -> Modes:
    f0, A, G, lengths = rest_dynamics(mech, X)
    JL = kinematics.jacobian_x(mech, X)[:, :6]
    k = electric_stiffness(params, mech, lengths[:, :6])
    A = A + m_eq[None, :, None] * JL
    K = G + k[..., None] * JL
    JLt = np.swapaxes(JL, 1, 2)
    return _result(X, JLt @ A, JLt @ K, f0, k, "analytic")


class _ClosedTree:
    """The Pinocchio side: the tree's closed-loop velocity map, mass matrix and static
    generalized force at a pose, from the model and its closure constraints only."""

    def __init__(self, robot: StewartRobot):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        m = self.model
        self.iv_act = np.array([m.idx_vs[j] for j in robot.actuated_joint_ids])
        self.iq_act = np.array([m.idx_qs[j] for j in robot.actuated_joint_ids])
        if robot.platform_joint == "euler":
            self.iv_plat = np.array([m.idx_vs[m.getJointId(k)] for k in EULER_JOINTS])
        else:
            iv = m.idx_vs[robot.platform_joint_id]
            self.iv_plat = np.arange(iv, iv + 6)
        self.iv_rest = np.setdiff1d(np.arange(m.nv), self.iv_plat)

    def state(self, X: np.ndarray):
        """(q, T, Q): configuration, velocity map T (nv, 6) with v = T Xdot and the static
        generalized force Q = T^T (g - S_pas^T F_p) (6,) at pose X (6,)."""
        m, d = self.model, self.data
        # the platform joint's velocity for each unit Euler rate (the legs' from J_c below)
        q, v, _ = tree_motion(self.robot, np.tile(X, (6, 1)), np.eye(6))
        q = q[0]
        pin.computeJointJacobians(m, d, q)
        for cm, cd in zip(self.robot.constraint_models, self.robot.constraint_datas):
            cm.calc(m, d, cd)
        Jc = pin.getConstraintsJacobian(m, d, self.robot.constraint_models, self.robot.constraint_datas)
        T = np.zeros((m.nv, 6))
        T[self.iv_plat] = v[:, self.iv_plat].T
        T[self.iv_rest] = -np.linalg.solve(Jc[:, self.iv_rest], Jc[:, self.iv_plat] @ T[self.iv_plat])
        tau = pin.computeGeneralizedGravity(m, d, q).copy()
        if self.robot.n_legs > 6:
            fp = pneumatic_forces(self.robot, q[None], np.zeros((1, m.nv)))[0]
            for j, f in zip(self.robot.passive_joint_ids, fp):
                tau[m.idx_vs[j]] -= f
        return q, T, T.T @ tau

    def mass(self, q: np.ndarray, T: np.ndarray) -> np.ndarray:
        M = pin.crba(self.model, self.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        return T.T @ M @ T


def _pinocchio(robot: StewartRobot, X: np.ndarray) -> Modes:
    tree = _ClosedTree(robot)
    h = _FD4_STEP
    N = len(X)
    M, K, F0, Ks = (np.empty((N, 6, 6)), np.empty((N, 6, 6)), np.empty((N, 6)), np.empty((N, 6)))
    home = robot.q_home[tree.iq_act]
    stiffness = require_stiffness(robot.params)

    def phi(x, f0):
        """The generalized force at pose x with the electric legs' forces held at f0."""
        _, Tx, Qx = tree.state(x)
        return Qx - Tx[tree.iv_act].T @ f0

    for n in range(N):
        q, T, Q = tree.state(X[n])
        JL = T[tree.iv_act]
        f0 = np.linalg.solve(JL.T, Q)
        D = np.empty((6, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            D[:, j] = (8 * (phi(X[n] + e, f0) - phi(X[n] - e, f0))
                       - (phi(X[n] + 2 * e, f0) - phi(X[n] - 2 * e, f0))) / (12 * h)
        k = stiffness.at(q[tree.iq_act], home)
        M[n] = tree.mass(q, T)
        K[n] = D + JL.T @ (k[:, None] * JL)
        F0[n], Ks[n] = f0, k
    return _result(X, M, K, F0, Ks, "pinocchio")


@dataclass(frozen=True)
class FreeVibration:
    """A simulated free response: ``times`` (S,) s, ``poses`` (S, 6) X of the platform."""

    times: np.ndarray
    poses: np.ndarray


def free_vibration(robot: StewartRobot, X0, displacement, duration: float, dt: float) -> FreeVibration:
    """Release the closed machine at rest from ``X0 + displacement`` (6,) and simulate it
    (Pinocchio ``constraintDynamics`` with the nine closures, RK4, step ``dt`` s) for
    ``duration`` s: the electric legs as springs ``f = f0 - k (L - L0)`` about the static
    equilibrium at ``X0`` (``f0``, ``k`` at ``X0``), the pneumatic legs by their law.
    Returns the platform's poses (X coordinates, from the Euler platform joint)."""
    if robot.platform_joint != "euler":
        raise StewartPinError("free_vibration: needs the Euler platform joint "
                              "(robot.variant(platform_joint='euler'))")
    X0 = _poses(X0)[0]
    start = natural_modes(robot, X0[None], "pinocchio")
    f0, k = start.static_forces[0], start.leg_stiffness[0]
    model = robot.model
    data, cms, cds = robot.constraint_dynamics_setup()
    iq_act = [model.idx_qs[j] for j in robot.actuated_joint_ids]
    iv_act = [model.idx_vs[j] for j in robot.actuated_joint_ids]
    iq_pas = [model.idx_qs[j] for j in robot.passive_joint_ids]
    iv_pas = [model.idx_vs[j] for j in robot.passive_joint_ids]
    L0 = tree_motion(robot, X0[None])[0][0, iq_act]
    q, _, _ = tree_motion(robot, (X0 + np.asarray(displacement, dtype=float))[None])
    q = q[0]
    v = np.zeros(model.nv)
    settings = pin.ProximalSettings(1e-12, 1e-12, 20)
    ix = [model.idx_qs[model.getJointId(name)] for name in EULER_JOINTS]

    def accel(q, v):
        tau = np.zeros(model.nv)
        tau[iv_act] = f0 - k * (q[iq_act] - L0)
        if iq_pas:
            tau[iv_pas] = robot.mechanism.pneumatic_forces(q[iq_pas][None], v[iv_pas][None])[0]
        return pin.constraintDynamics(model, data, q, v, tau, cms, cds, settings).copy()

    steps = int(round(duration / dt))
    out = np.empty((steps + 1, 6))
    out[0] = q[ix]
    for s in range(steps):
        a1 = accel(q, v)
        q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * a1
        a2 = accel(q2, v2)
        q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
        a3 = accel(q3, v3)
        q4, v4 = q + dt * v3, v + dt * a3
        a4 = accel(q4, v4)
        q = q + dt / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        out[s + 1] = q[ix]
    return FreeVibration(dt * np.arange(steps + 1), out)
