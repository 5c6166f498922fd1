"""Geometry layer: the machine as plain arrays (:class:`Mechanism`), built from params.

Both inverse-dynamics formulations start from the same robot description, but only
the analytic one reads a :class:`Mechanism`; the Pinocchio one reads the URDF model.

Leg order: legs 1-6 electric (rows 0-5), legs 7-9 pneumatic (rows 6-8, present only
when the PWCS is enabled).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .errors import KinematicsError
from .joints import circle_points  # noqa: F401  (re-exported for users)
from .params import SHAPE_KEYS, LegBodies, RigidBody, RobotParams, UJointAxis
from .drives import DriveLoad, drive_load
from .pneumatics import GasLaw, gas_forces, gas_law

__all__ = ["Mechanism", "mechanism", "ujoint_axes", "home_leg_vectors", "LegShapes", "leg_shapes",
           "shape_rows", "body_shapes", "machine_scale", "REFERENCE_SIZE"]


@dataclass(frozen=True)
class Mechanism:
    """Everything numeric that kinematics and the analytic dynamics need (SI units).

    Attributes (L = 9 with the PWCS, 6 without):
        base_joints: (L, 3) universal-joint centres u_i, base frame B.
        platform_joints: (L, 3) spherical-joint centres s'_i, moving frame M.
        ujoint_axes: (L, 3) unit base-fixed universal-joint axes x_i, frame B.
        zh: height of M's origin above B's origin at home (m).
        min_length, max_length: (L,) allowed leg lengths (m); pneumatic legs without a
            configured stroke get (0, inf).
        cylinder_mass, cylinder_com, piston_mass, piston_com: (L,) (kg, m).
        cylinder_inertia, piston_inertia: (L, 3) principal [Ixx, Iyy, Izz] about the
            body's centre of mass in the leg frame (z along the leg, y the second U axis).
        load: platform + payload as one rigid body (M frame).
        gravity: (3,) m/s^2 in B.
        pneumatic_force: Fp (N, pushing) of each pneumatic leg of the constant model (0
            without the PWCS and with gas springs).
        gas: the gas-spring law of the pneumatic legs (rows 6..L-1), None for the
            constant model; :meth:`pneumatic_forces` gives the force of either model.
        drive: what the ``[drive]`` adds to each electric leg's force (reflected mass and
            friction, :class:`~stewart_pin.drives.DriveLoad`), None when it adds nothing.
    """

    base_joints: np.ndarray
    platform_joints: np.ndarray
    ujoint_axes: np.ndarray
    zh: float
    min_length: np.ndarray
    max_length: np.ndarray
    cylinder_mass: np.ndarray
    cylinder_com: np.ndarray
    cylinder_inertia: np.ndarray
    piston_mass: np.ndarray
    piston_com: np.ndarray
    piston_inertia: np.ndarray
    load: RigidBody
    gravity: np.ndarray
    pneumatic_force: float
    gas: GasLaw | None = None
    drive: DriveLoad | None = None

    @property
    def n_legs(self) -> int:
        return self.base_joints.shape[0]

    def pneumatic_forces(self, lengths, speeds) -> np.ndarray:
        """Forces (N, L - 6) N (+ pushing) of the pneumatic legs at their lengths and
        speeds (N, L - 6) m, m/s: ``pneumatic_force`` (constant model) or the gas-spring
        law (:func:`stewart_pin.pneumatics.gas_forces`; KinematicsError where a gas
        volume would be <= 0)."""
        lengths = np.asarray(lengths, dtype=float)
        if self.gas is None:
            return np.full(lengths.shape, self.pneumatic_force)
        return gas_forces(self.gas, lengths, speeds)

    @property
    def has_pwcs(self) -> bool:
        return self.n_legs == 9


def home_leg_vectors(base: np.ndarray, platform: np.ndarray, zh: float) -> np.ndarray:
    """Leg vectors (L, 3) at home, Eq. (1) with P = (0, 0, zh), R = I."""
    return np.array([0.0, 0.0, zh]) + platform - base


def ujoint_axes(
    base: np.ndarray, platform: np.ndarray, zh: float, convention: UJointAxis
) -> np.ndarray:
    """Unit base-fixed universal-joint axes x_i (L, 3) in B for ``convention``.

    All three conventions give horizontal axes; see :class:`UJointAxis`. The leg must
    never be parallel to x_i (checked by the model when it is built).
    """
    convention = UJointAxis(convention)
    if convention is UJointAxis.PERPENDICULAR:
        n0 = home_leg_vectors(base, platform, zh)
        axes = np.cross(n0, [0.0, 0.0, 1.0])
        # A vertical leg has no horizontal normal: fall back to the tangent.
        vertical = np.linalg.norm(axes, axis=1) < 1e-9 * np.linalg.norm(n0, axis=1)
        if vertical.any():
            axes[vertical] = np.cross([0.0, 0.0, 1.0], base[vertical])
    elif convention is UJointAxis.TANGENTIAL:
        axes = np.cross([0.0, 0.0, 1.0], base)
    else:
        axes = base * np.array([1.0, 1.0, 0.0])
    norms = np.linalg.norm(axes, axis=1)
    bad = norms < 1e-9
    if np.any(bad):
        # A joint at the base centre has no tangent or radius direction: use x.
        axes[bad] = [1.0, 0.0, 0.0]
        norms[bad] = 1.0
    return axes / norms[:, None]


def _stack_bodies(groups: list[tuple[LegBodies, int]]) -> dict[str, np.ndarray]:
    out: dict[str, list] = {}
    for bodies, count in groups:
        for name in ("cylinder_mass", "cylinder_com", "piston_mass", "piston_com",
                     "cylinder_inertia", "piston_inertia"):
            out.setdefault(name, []).extend([getattr(bodies, name)] * count)
    return {k: np.array(v, dtype=float) for k, v in out.items()}


def mechanism(params: RobotParams, pwcs: bool | None = None) -> Mechanism:
    """The :class:`Mechanism` of ``params``; ``pwcs`` overrides ``params.pwcs.enabled``
    (False removes the pneumatic legs: no mass, no force)."""
    g = params.geometry
    use_pwcs = params.uses_pwcs(pwcs)
    base = g.base_joints
    plat = g.platform_joints
    lo = np.full(6, g.min_length)
    hi = np.full(6, g.max_length)
    groups = [(params.legs, 6)]
    if use_pwcs:
        pw = params.pwcs
        base = np.vstack([base, pw.base_joints])
        plat = np.vstack([plat, pw.platform_joints])
        if pw.stroke is not None and pw.dead_length is not None:
            lo = np.append(lo, [pw.dead_length + pw.stroke] * 3)
            hi = np.append(hi, [pw.dead_length + 2 * pw.stroke] * 3)
        else:
            lo = np.append(lo, [0.0] * 3)
            hi = np.append(hi, [np.inf] * 3)
        groups.append((pw.legs, 3))
    gas = None
    if use_pwcs and params.pwcs.gas is not None:
        gas = gas_law(params.pwcs.gas, np.linalg.norm(home_leg_vectors(base[6:], plat[6:], g.zh), axis=1))
    return Mechanism(
        base_joints=base.copy(),
        platform_joints=plat.copy(),
        ujoint_axes=ujoint_axes(base, plat, g.zh, g.ujoint_axis),
        zh=g.zh,
        min_length=lo,
        max_length=hi,
        load=params.moving_load,
        gravity=params.gravity.copy(),
        pneumatic_force=params.pwcs.force if use_pwcs and gas is None else 0.0,
        gas=gas,
        drive=drive_load(params.drive),
        **_stack_bodies(groups),
    )


# ----------------------------------------------------------------------------- shapes
@dataclass(frozen=True)
class LegShapes:
    """The leg bodies as round shapes, one entry per leg (L,), m: the one source of the
    collision model, the feasibility check and the pictures.

    Leg i is two bodies on its axis n_i: the **tube** (cylinder body) from the universal-
    joint centre u_i towards the platform, ``tube_length[i]`` long, radius
    ``tube_radius[i]``; the **rod** (piston body) from the spherical-joint centre back
    towards the base, ``rod_length[i]`` long, radius ``rod_radius[i]``. ``is_default``
    (L, 4), in the order tube_radius, tube_length, rod_radius, rod_length: True where the description
    gives no value and the size default of :func:`leg_shapes` is used.
    """

    tube_radius: np.ndarray
    tube_length: np.ndarray
    rod_radius: np.ndarray
    rod_length: np.ndarray
    is_default: np.ndarray | None = None  # (L, 4) bool: which of SHAPE_KEYS are defaults

    @property
    def n_legs(self) -> int:
        return self.tube_radius.shape[0]


_DEFAULT_RADII = {"electric": (0.09, 0.045), "pneumatic": (0.07, 0.03)}  # (tube, rod), m at scale 1
_DEFAULT_ENDS = (0.05, 0.10)  # m at scale 1: tube end short of the shortest leg, rod overlap + that

#: The FUM's sizes (m) the size defaults are stated for (:func:`machine_scale` = 1): the
#: longest home length of its electric legs and the largest radii of their base and
#: platform joints.
REFERENCE_SIZE = {"leg_length": 2.6453422170706573, "base_radius": 1.884, "platform_radius": 1.006}


def machine_scale(params: RobotParams) -> float:
    """The size of the machine relative to the FUM (the built-in ``fum``: 1.0 exactly),
    the factor of every size default (leg shapes, plates, joint spheres, arrows, grid):
    the smallest of the three ratios of its electric legs' longest home length and of the
    largest radii (from the z axis, m) of their base joints (frame B) and platform joints
    (frame M) to those of :data:`REFERENCE_SIZE`, rounded to 6 decimals (so that the FUM's
    defaults are its numbers to the last digit). The smallest ratio, so that a machine
    narrow for its height gets legs slender enough for its joint circles; the largest
    sizes, so that moving some joints inwards does not shrink the machine."""
    g = params.geometry
    lengths = np.linalg.norm(home_leg_vectors(g.base_joints, g.platform_joints, g.zh), axis=1)
    sizes = {"leg_length": lengths.max(),
             "base_radius": np.linalg.norm(g.base_joints[:, :2], axis=1).max(),
             "platform_radius": np.linalg.norm(g.platform_joints[:, :2], axis=1).max()}
    return round(float(min(sizes[k] / REFERENCE_SIZE[k] for k in REFERENCE_SIZE)), 6)


def leg_shapes(params: RobotParams, pwcs: bool | None = None) -> LegShapes:
    """The :class:`LegShapes` of ``params`` (legs 1-6, and 7-9 when the PWCS is used;
    ``pwcs`` overrides ``params.pwcs.enabled``).

    Keys given in ``[legs]`` / ``[pwcs.legs]`` are used as they are; the defaults follow the
    machine's size ``s`` (:func:`machine_scale`, 1 for the FUM, whose defaults these are):

    - radii: tube 0.09 s m, rod 0.045 s m (electric); tube 0.07 s m, rod 0.03 s m (pneumatic);
    - lengths, for a leg with a length range ``[lo, hi] = [D + S, D + 2 S]`` (the electric
      legs; the pneumatic legs when ``pwcs.stroke`` and ``pwcs.dead_length`` are given):
      ``tube_length = lo - 0.05 s`` (the tube ends 5 s cm short of the spherical joint at
      the shortest leg) and ``rod_length = hi - lo + 0.10 s`` (at the longest leg the rod
      still overlaps the tube by 5 s cm);
    - lengths of a pneumatic leg without a stroke: ``0.55 x`` its home length each (10 %
      overlap at home).

    ``LegShapes.is_default`` says which entries are these defaults.
    """
    mech = mechanism(params, pwcs)
    home = np.linalg.norm(home_leg_vectors(mech.base_joints, mech.platform_joints, mech.zh), axis=1)
    scale = machine_scale(params)
    groups = [(params.legs, "electric", slice(0, 6))]
    if mech.n_legs > 6:
        groups.append((params.pwcs.legs, "pneumatic", slice(6, 9)))
    rows = [body_shapes(bodies, kind, mech.min_length[k], mech.max_length[k], home[k], scale)
            for bodies, kind, k in groups]
    given = [np.tile([getattr(bodies, key) is None for key in SHAPE_KEYS], (k.stop - k.start, 1))
             for bodies, _, k in groups]
    return LegShapes(*np.concatenate(rows).T.copy(), is_default=np.concatenate(given))


def shape_rows(machines: Sequence[tuple[RobotParams, Mechanism]]) -> np.ndarray:
    """(L M, 4) the leg shapes of M machines, each (its description, its
    :func:`mechanism`; L legs each), leg ``L m + j`` in the columns of
    ``SHAPE_KEYS`` (tube radius, tube length, rod radius, rod length): the rows of :func:`leg_shapes` of each
    (the same numbers, tested), the rules of :func:`body_shapes` applied once per kind of
    leg to all the machines whose leg bodies give the same shape keys (e.g. the
    candidates of a co-design that does not design them) instead of machine by machine."""
    mechs = [mech for _, mech in machines]
    if not mechs:
        return np.zeros((0, 4))
    L = mechs[0].n_legs
    if any(m.n_legs != L for m in mechs):
        raise KinematicsError("machines: need the same number of legs")
    base = np.array([m.base_joints for m in mechs])
    plat = np.array([m.platform_joints for m in mechs])
    up = np.zeros((len(mechs), 1, 3))
    up[:, 0, 2] = [m.zh for m in mechs]
    home = np.linalg.norm(up + plat - base, axis=2)                   # home_leg_vectors, per machine
    lo = np.array([m.min_length for m in mechs])
    hi = np.array([m.max_length for m in mechs])
    scale = np.array([machine_scale(p) for p, _ in machines])
    groups: dict[tuple, list[int]] = {}  # by the shape keys the bodies give (all body_shapes reads)
    for i, (p, _) in enumerate(machines):
        kinds = (p.legs, p.pwcs.legs) if L > 6 else (p.legs,)
        groups.setdefault(tuple(getattr(b, k) for b in kinds for k in SHAPE_KEYS), []).append(i)
    out = np.empty((len(mechs), L, 4))
    for rows in groups.values():
        p = machines[rows[0]][0]
        kinds = [(p.legs, "electric", slice(0, 6))] + ([(p.pwcs.legs, "pneumatic", slice(6, L))] if L > 6 else [])
        for bodies, kind, k in kinds:
            n = k.stop - k.start
            out[rows, k] = body_shapes(bodies, kind, lo[rows, k].ravel(), hi[rows, k].ravel(), home[rows, k].ravel(),
                                       np.repeat(scale[rows], n)).reshape(len(rows), n, 4)
    return out.reshape(-1, 4)


def body_shapes(bodies: LegBodies, kind: str, min_length, max_length, home_length,
                scale: float = 1.0) -> np.ndarray:
    """The shapes (L, 4) ``[tube_radius, tube_length, rod_radius, rod_length]`` (m) of L legs
    of one ``kind`` (``"electric"`` or ``"pneumatic"``) with the bodies' given keys and
    per-leg length ranges and home lengths (L,), the defaults at the machine's ``scale``
    (:func:`machine_scale`): the rules of :func:`leg_shapes`."""
    lo, hi, home = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (min_length, max_length, home_length)))
    finite = np.isfinite(hi)
    span = np.where(finite, hi, lo) - lo
    tube_r, rod_r = (scale * r for r in _DEFAULT_RADII[kind])
    short, overlap = (scale * d for d in _DEFAULT_ENDS)
    default = {"tube_radius": tube_r, "tube_length": np.where(finite, lo - short, 0.55 * home),
               "rod_radius": rod_r, "rod_length": np.where(finite, span + overlap, 0.55 * home)}
    cols = [default[k] if getattr(bodies, k) is None else getattr(bodies, k) for k in SHAPE_KEYS]
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), lo.shape) for c in cols], axis=1)
