"""Robot description: frozen, validated parameter records read from TOML or a dict.

This is the lowest layer. Everything is SI (m, kg, kg m^2, N, s, rad). In the file,
keys ending in ``_deg`` hold degrees and are converted here. The file format is
documented key by key in ``docs/config.md``; this module is its single implementation.

Frames: B is the base frame (z up, origin at the centre of the base-joint plane); M is
the moving frame (origin at the centre of the spherical-joint plane, at ``(0, 0, zh)``
in B at home, axes parallel to B at home).
"""

from __future__ import annotations

import copy
import enum
import math
import sys
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ._io import read_text
from .errors import ConfigError, FileError
from .joints import electric_base_joints, electric_platform_joints, pneumatic_joints

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "UJointAxis",
    "RigidBody",
    "LegBodies",
    "Limits",
    "SHAPE_KEYS",
    "Geometry",
    "PwcsModel",
    "GasMode",
    "GasSpring",
    "Pwcs",
    "Cueing",
    "DofLimits",
    "Workspace",
    "Drive",
    "RobotParams",
    "DOF_NAMES",
    "params_from_dict",
    "load_params",
    "default_config_path",
    "params_to_dict",
]

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
_SECTION_GIVES = {  # what an optional table gives, for the message of RobotParams.require
    "pwcs": "the pneumatic legs",
    "workspace": "the ranges, velocities and accelerations of the standard trajectories",
}
_CIRCLE_KEYS = {"geometry": ("rb", "db", "rp", "dp"), "pwcs": ("rb", "rp", "alpha_deg", "beta_deg")}
_ANGULAR = {"roll", "pitch", "yaw"}
_MIN_JOINT_SEPARATION = 1e-6  # m; closer joints are "coincident"


class UJointAxis(str, enum.Enum):
    """Orientation of the universal joint's base-fixed axis x_i (always horizontal).

    - ``perpendicular``: normal to the leg at home (both U angles are zero at home).
    - ``tangential``: tangent to the circle through the base joints, counter-clockwise.
    - ``radial``: along the horizontal line from the base centre to the joint.
    """

    PERPENDICULAR = "perpendicular"
    TANGENTIAL = "tangential"
    RADIAL = "radial"


@dataclass(frozen=True)
class RigidBody:
    """A rigid body: mass (kg), centre of mass (m, moving frame M) and inertia tensor
    (kg m^2, 3x3, about the centre of mass, M axes)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class LegBodies:
    """Mass properties of one kind of UPS leg (cylinder + piston).

    ``cylinder_com``: distance (m) of the cylinder's centre of mass from the universal-
    joint centre along the leg. ``piston_com``: distance (m) of the piston's centre of mass
    from the spherical-joint centre along the leg towards the base. Inertias are principal,
    about each body's centre of mass, ``[Ixx, Iyy, Izz]`` in the leg body frame: z along the
    leg (base to platform), y along the universal joint's second axis, x = y cross z.

    Shapes (m; ``None`` = the documented default, :func:`stewart_pin.geometry.leg_shapes`):
    the cylinder is a tube of ``tube_radius`` from the universal-joint centre along the
    leg, ``tube_length`` long; the piston a rod of ``rod_radius`` from the spherical-joint
    centre back along the leg, ``rod_length`` long. The collision model, the feasibility
    check and the pictures are built from them.
    """

    cylinder_mass: float
    cylinder_com: float
    cylinder_inertia: np.ndarray
    piston_mass: float
    piston_com: float
    piston_inertia: np.ndarray
    tube_radius: float | None = None
    tube_length: float | None = None
    rod_radius: float | None = None
    rod_length: float | None = None


SHAPE_KEYS = ("tube_radius", "tube_length", "rod_radius", "rod_length")


@dataclass(frozen=True)
class Limits:
    """Feasibility limits (the ``[limits]`` table); ``None`` = reported, not enforced.

    ``ujoint_angle``, ``spherical_angle`` (rad): largest angle between the leg axis and
    its home direction at the universal joint (base frame) and at the spherical joint
    (platform frame). ``clearance`` (m): smallest surface distance between the bodies of
    two different legs. ``pneumatic_stroke`` (m): smallest margin of a pneumatic leg's
    length to the ends of its range ``[dead_length + stroke, dead_length + 2 stroke]``
    (needs ``pwcs.stroke`` and ``pwcs.dead_length``). ``condition_number``: largest
    condition number of the dimensionally homogeneous Jacobian of the electric legs
    (:mod:`stewart_pin.feasibility`).
    """

    ujoint_angle: float | None = None
    spherical_angle: float | None = None
    clearance: float | None = None
    pneumatic_stroke: float | None = None
    condition_number: float | None = None


@dataclass(frozen=True)
class Geometry:
    """Electric legs: joint coordinates (always filled) and the circle parameters they
    came from (``None`` when explicit coordinates were given).

    ``base_joints`` (6, 3) in B, ``platform_joints`` (6, 3) in M; leg i joins base joint i
    to platform joint i. ``zh``: height of M's origin above B's origin at home (m).
    Leg length limits: ``[dead_length + stroke, dead_length + 2 stroke]``.
    """

    base_joints: np.ndarray
    platform_joints: np.ndarray
    zh: float
    stroke: float
    dead_length: float
    ujoint_axis: UJointAxis
    rb: float | None = None
    db: float | None = None
    rp: float | None = None
    dp: float | None = None

    @property
    def min_length(self) -> float:
        return self.dead_length + self.stroke

    @property
    def max_length(self) -> float:
        return self.dead_length + 2.0 * self.stroke


class PwcsModel(str, enum.Enum):
    """The force law of the pneumatic legs (``[pwcs] model``).

    - ``constant``: the paper's ideal leg, a constant force ``Fp`` (``pwcs.force``);
    - ``gas_spring``: a cylinder fed by a tank (``[pwcs.gas]``, :class:`GasSpring`), the
      force follows from the gas pressure and the seal friction
      (:mod:`stewart_pin.pneumatics`).
    """

    CONSTANT = "constant"
    GAS_SPRING = "gas_spring"


class GasMode(str, enum.Enum):
    """``passive``: a sealed gas volume, ``p V^n = const``; ``regulated``: a regulator
    holds the pressure at ``pressure`` (the ideal limit: a constant force)."""

    PASSIVE = "passive"
    REGULATED = "regulated"


@dataclass(frozen=True)
class GasSpring:
    """A pneumatic leg as a gas spring (the ``[pwcs.gas]`` table, the same for legs 7-9).

    A single-acting cylinder: the cap side (bore ``bore``, m) is pressurized, the rod side
    vented to ambient; ``rod`` (m) is reported only. ``pressure`` (Pa, absolute) is the
    gas pressure with the platform at home; ``volume`` (m^3) the total gas volume of ONE
    leg at home (tank + lines + the cylinder's cap-side volume at home).
    ``polytropic_index`` n of ``p V^n = const`` (1 isothermal, 1.4 adiabatic air);
    ``ambient_pressure`` (Pa); ``mode`` :class:`GasMode`. Seal friction (N, N, m/s, N s/m,
    m/s): ``coulomb_friction``, ``breakaway_friction`` (>= Coulomb), ``stribeck_velocity``,
    ``viscous_friction``, ``friction_smoothing``. Design limits (Pa, absolute):
    ``max_pressure``, ``min_pressure`` (the pressure must stay within them along the
    trajectories: :mod:`stewart_pin.feasibility`). The law is in ``docs/pneumatics.md``.
    """

    bore: float
    rod: float
    pressure: float
    volume: float
    polytropic_index: float
    ambient_pressure: float
    mode: GasMode
    coulomb_friction: float
    breakaway_friction: float
    stribeck_velocity: float
    viscous_friction: float
    friction_smoothing: float
    max_pressure: float
    min_pressure: float

    @property
    def area(self) -> float:
        """Piston area ``A = pi bore^2 / 4`` (m^2)."""
        return math.pi * self.bore ** 2 / 4.0

    @property
    def home_force(self) -> float:
        """Gas force at home at rest, ``(pressure - ambient_pressure) A`` (N, pushing)."""
        return (self.pressure - self.ambient_pressure) * self.area


@dataclass(frozen=True)
class Pwcs:
    """Pneumatic weight-compensation system: three passive UPS legs.

    ``model``: their force law (:class:`PwcsModel`). ``constant``: ``force`` (N, positive =
    pushing the platform away from the base); ``gas_spring``: ``gas`` (:class:`GasSpring`)
    and ``force`` is None. Joint angles
    ``alpha`` (base, from the base y axis) and ``beta`` (platform, from the platform y'
    axis), counter-clockwise about z, rad; ``theta`` rotates both layouts about z.
    ``base_joints``/``platform_joints`` (3, 3) are always filled.
    """

    enabled: bool
    force: float | None
    base_joints: np.ndarray
    platform_joints: np.ndarray
    legs: LegBodies
    rb: float | None = None
    rp: float | None = None
    alpha: np.ndarray | None = None
    beta: np.ndarray | None = None
    theta: float = 0.0
    stroke: float | None = None
    dead_length: float | None = None
    model: PwcsModel = PwcsModel.CONSTANT
    gas: GasSpring | None = None

    @property
    def static_force(self) -> float:
        """Force of one pneumatic leg at home at rest (N): ``force``, or the gas spring's
        :attr:`GasSpring.home_force`."""
        return self.gas.home_force if self.gas is not None else self.force


@dataclass(frozen=True)
class Cueing:
    """Classical washout motion cueing (the ``[cueing]`` table; :mod:`stewart_pin.cueing`
    has the structure, the equations and the sources of the defaults). SI, rad.

    Translational channel (x, y, z): ``translational_scale`` on the specific force,
    smoothly limited to ``translational_limit`` m/s^2, high-passed by a second-order
    filter (``translational_cutoff`` rad/s, damping ``translational_damping``) times a
    first-order one (``translational_washout`` rad/s), integrated twice. Tilt
    coordination (roll, pitch): the low-passed (``tilt_cutoff`` rad/s, damping
    ``tilt_damping``) scaled specific force as a tilt, at most ``tilt_limit`` rad and
    ``tilt_rate_limit`` rad/s. Rotational channel: ``rotational_scale`` on the angular
    velocity, high-passed by a second-order filter (``rotational_cutoff`` rad/s, damping
    ``rotational_damping``), integrated.
    """

    translational_scale: float = 0.5
    translational_limit: float = 3.0
    translational_cutoff: float = 2.5
    translational_damping: float = 1.0
    translational_washout: float = 0.2
    tilt_cutoff: float = 2.0
    tilt_damping: float = 1.0
    tilt_limit: float = math.radians(10.0)
    tilt_rate_limit: float = math.radians(3.0)
    rotational_scale: float = 0.5
    rotational_cutoff: float = 1.0
    rotational_damping: float = 1.0


@dataclass(frozen=True)
class DofLimits:
    """One row of the workspace table: range (+-), max velocity, max acceleration (SI)."""

    range: float
    max_velocity: float
    max_acceleration: float


@dataclass(frozen=True)
class Workspace:
    """The workspace table (method section 6) and the motion reference point ``mrp``
    (m, moving frame) about which the standard rotations turn."""

    surge: DofLimits
    sway: DofLimits
    heave: DofLimits
    roll: DofLimits
    pitch: DofLimits
    yaw: DofLimits
    mrp: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def limits(self, dof: str) -> DofLimits:
        return getattr(self, dof)


@dataclass(frozen=True)
class Drive:
    """The electric actuators' drive train (the optional ``[drive]`` table): a servo motor,
    a gear (``gear_ratio`` motor revolutions per screw revolution) and a ball screw
    (``screw_lead``, m of leg travel per screw revolution). ``efficiency_motoring`` =
    mechanical power out / electrical power in while the motor drives the leg (power
    ``f ldot > 0``), ``efficiency_braking`` = electrical power out / mechanical power in
    while the load drives the motor (``f ldot < 0``, regeneration), both in (0, 1];
    ``torque_constant`` (N m/A) of the motor."""

    screw_lead: float
    gear_ratio: float
    efficiency_motoring: float
    efficiency_braking: float
    torque_constant: float

    def motor_speed(self, leg_speed: np.ndarray) -> np.ndarray:
        """Motor speed (rad/s) at leg speed ``leg_speed`` (m/s), same shape and sign."""
        return np.asarray(leg_speed) * (2.0 * math.pi * self.gear_ratio / self.screw_lead)

    def motor_torque(self, force: np.ndarray, power: np.ndarray) -> np.ndarray:
        """Motor torque (N m, sign of the force) for actuator force ``force`` (N) at
        mechanical power ``power`` = force x leg speed (W), same shape: the ideal torque
        ``f lead / (2 pi gear_ratio)`` divided by the motoring efficiency when
        ``power >= 0`` (holding at rest counts as motoring: the conservative reading),
        times the braking efficiency when ``power < 0``."""
        ideal = np.asarray(force) * (self.screw_lead / (2.0 * math.pi * self.gear_ratio))
        return np.where(np.asarray(power) >= 0.0, ideal / self.efficiency_motoring,
                        ideal * self.efficiency_braking)


@dataclass(frozen=True)
class RobotParams:
    """A complete, validated robot description.

    ``pwcs`` is None for a plain 6-UPS machine (no ``[pwcs]`` table); ``workspace`` is None
    when the description has no ``[workspace]`` table (no standard trajectories). What
    needs a missing one asks for it with :meth:`require`.
    """

    name: str
    gravity: np.ndarray
    geometry: Geometry
    legs: LegBodies
    payload: RigidBody
    platform: RigidBody
    pwcs: Pwcs | None
    workspace: Workspace | None
    limits: Limits = field(default_factory=Limits)
    cueing: Cueing = field(default_factory=Cueing)
    drive: Drive | None = None
    raw: Mapping[str, Any] = field(repr=False, compare=False, default_factory=dict)

    def require(self, *sections: str, purpose: str) -> None:
        """Raise ConfigError naming the optional tables of ``sections`` (``"workspace"``,
        ``"pwcs"``) this description lacks, what they give and what needs them
        (``purpose``, e.g. ``"the study"``)."""
        missing = [name for name in sections if getattr(self, name) is None]
        if missing:
            needs = " and ".join(f"[{name}] ({_SECTION_GIVES[name]})" for name in missing)
            raise ConfigError(f"[{missing[0]}]: {purpose} needs {needs}, which robot {self.name!r} "
                              f"does not have; add {'them' if len(missing) > 1 else 'it'} to its "
                              "description (docs/config.md)")

    def uses_pwcs(self, override: bool | None = None) -> bool:
        """Whether the machine has its pneumatic legs: ``override`` if given, else
        ``pwcs.enabled`` (False without ``[pwcs]``; True without it raises ConfigError)."""
        if override is None:
            return self.pwcs is not None and self.pwcs.enabled
        if override:
            self.require("pwcs", purpose="a machine with the pneumatic legs (PWCS)")
        return bool(override)

    @property
    def moving_load(self) -> RigidBody:
        """Platform structure + payload as one body (mass, com and inertia in M)."""
        return combine_bodies(self.platform, self.payload)

    def with_pwcs(self, **changes: Any) -> "RobotParams":
        """A copy with PWCS fields changed (``rb``, ``rp``, ``force``, ``theta_deg``,
        ``enabled``, ...), re-validated from the raw description (:meth:`with_values`). Needs ``[pwcs]``."""
        self.require("pwcs", purpose="changing the PWCS")
        return self.with_values({f"pwcs.{key}": value for key, value in changes.items()})

    def with_values(self, values: Mapping[str, Any]) -> "RobotParams":
        """A copy with description values changed by dotted key (``"pwcs.rb"``,
        ``"pwcs.gas.pressure"``, ``"geometry.zh"``, ...; the keys of ``docs/config.md``),
        re-validated from the raw description: a bad key or value raises
        :class:`ConfigError` naming it. Setting a circle parameter of ``[geometry]`` or
        ``[pwcs]`` (``rb``, ``rp``, ...) drops that section's explicit joints."""
        raw = copy.deepcopy(dict(self.raw))
        for key, value in values.items():
            *path, leaf = str(key).split(".")
            table = raw
            for depth, part in enumerate(path):
                table = table.setdefault(part, {})
                if not isinstance(table, dict):
                    raise ConfigError(f"{'.'.join(path[:depth + 1])}: is not a table, cannot set {key}")
            if not leaf or not all(path):
                raise ConfigError(f"{key}: not a dotted key of the description (e.g. pwcs.rb)")
            if leaf in _CIRCLE_KEYS.get(".".join(path), ()):
                table.pop("base_joints", None)
                table.pop("platform_joints", None)
            table[leaf] = value
        return params_from_dict(raw)


def combine_bodies(a: RigidBody, b: RigidBody) -> RigidBody:
    """Sum of two rigid bodies (parallel-axis theorem), about the combined centre of mass."""
    m = a.mass + b.mass
    com = (a.mass * a.com + b.mass * b.com) / m
    inertia = np.zeros((3, 3))
    for body in (a, b):
        d = body.com - com
        inertia += body.inertia + body.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return RigidBody(m, com, inertia)


# ----------------------------------------------------------------------------- readers
class _Section:
    """Reads one table of the description, tracking used keys to reject unknown ones."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, Mapping):
            raise ConfigError(f"{path}: must be a table, got {type(data).__name__}")
        self.data = data
        self.path = path
        self.used: set[str] = set()
        self.optional: set[str] = set()

    def allow(self, *keys: str) -> None:
        """Declare optional keys that are valid here even when not read (for messages)."""
        self.optional.update(keys)

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = ..., required: bool = True) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is not ... or not required:
            return None if default is ... else default
        raise ConfigError(f"{self.name(key)}: missing required key")

    def number(self, key: str, *, positive=False, nonneg=False, default: Any = ...) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{self.name(key)}: must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{self.name(key)}: must be finite, got {value!r}")
        if positive and value <= 0:
            raise ConfigError(f"{self.name(key)}: must be > 0, got {value:g}")
        if nonneg and value < 0:
            raise ConfigError(f"{self.name(key)}: must be >= 0, got {value:g}")
        return value

    def array(self, key: str, shape: tuple[int, ...], default: Any = ...) -> np.ndarray:
        value = self.raw(key, default)
        return _as_array(value, shape, self.name(key))

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ConfigError(f"{self.name(key)}: must be true or false, got {value!r}")
        return value

    def table(self, key: str) -> "_Section":
        self.used.add(key)
        if key not in self.data:
            raise ConfigError(f"{self.name(key)}: missing required table")
        return _Section(self.data[key], self.name(key))

    def finish(self) -> None:
        allowed = self.used | self.optional
        unknown = sorted(set(self.data) - allowed)
        if unknown:
            where = self.path or "top level"
            raise ConfigError(
                f"{self.name(unknown[0])}: unknown key in {where}; allowed: "
                + ", ".join(sorted(allowed))
            )


def _as_array(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: must be numbers of shape {list(shape)}, got {value!r}")
    if arr.shape != shape:
        raise ConfigError(f"{name}: must have shape {list(shape)}, got {list(arr.shape)}")
    if any(isinstance(v, bool) for v in np.ravel(np.array(value, dtype=object))):
        raise ConfigError(f"{name}: must be numbers (not true/false), got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    return arr


def _inertia(sec: _Section, key: str) -> np.ndarray:
    """A principal [I1, I2, I3] or full 3x3 inertia; checks sign and triangle inequality."""
    value = sec.raw(key)
    shape = np.shape(np.array(value, dtype=object))
    if shape == (3, 3):
        mat = _as_array(value, (3, 3), sec.name(key))
        if not np.allclose(mat, mat.T, atol=1e-12 * max(1.0, np.abs(mat).max())):
            i, j = np.unravel_index(np.argmax(np.abs(mat - mat.T)), mat.shape)
            raise ConfigError(
                f"{sec.name(key)}: a 3x3 inertia must be symmetric, got "
                f"[{i}][{j}] = {mat[i, j]:g} but [{j}][{i}] = {mat[j, i]:g}"
            )
        principal = np.linalg.eigvalsh(mat)
    else:
        principal = _as_array(value, (3,), sec.name(key))
        mat = np.diag(principal)
    _check_principal(principal, sec.name(key))
    return mat


def _check_principal(p: np.ndarray, name: str) -> None:
    tol = 1e-9 * max(1.0, float(np.max(np.abs(p))))
    if np.any(p < -tol):
        raise ConfigError(f"{name}: principal moments must be >= 0, got {np.round(p, 6).tolist()}")
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        if p[j] + p[k] < p[i] - tol:
            raise ConfigError(
                f"{name}: violates the triangle inequality (I{j+1} + I{k+1} >= I{i+1}), "
                f"got {np.round(p, 6).tolist()}"
            )


def _leg_bodies(sec: _Section) -> LegBodies:
    out = {}
    for part in ("cylinder", "piston"):
        out[f"{part}_mass"] = sec.number(f"{part}_mass", nonneg=True)
        out[f"{part}_com"] = sec.number(f"{part}_com", nonneg=True)
        inertia = sec.array(f"{part}_inertia", (3,))
        _check_principal(inertia, sec.name(f"{part}_inertia"))
        out[f"{part}_inertia"] = inertia
    sec.allow(*SHAPE_KEYS)
    for key in SHAPE_KEYS:
        if sec.has(key):
            out[key] = sec.number(key, positive=True)
    sec.finish()
    return LegBodies(**out)


def _rigid_body(sec: _Section, positive_mass: bool) -> RigidBody:
    mass = sec.number("mass", positive=positive_mass, nonneg=True)
    body = RigidBody(mass, sec.array("com", (3,)), _inertia(sec, "inertia"))
    sec.finish()
    return body


def _geometry(sec: _Section) -> Geometry:
    zh = sec.number("zh", positive=True)
    stroke = sec.number("stroke", positive=True)
    dead = sec.number("dead_length", positive=True)
    axis_name = sec.raw("ujoint_axis", "perpendicular")
    try:
        axis = UJointAxis(axis_name)
    except ValueError:
        raise ConfigError(
            f"{sec.name('ujoint_axis')}: must be one of "
            f"{', '.join(a.value for a in UJointAxis)}, got {axis_name!r}"
        )
    sec.allow("rb", "db", "rp", "dp", "base_joints", "platform_joints")
    explicit = sec.has("base_joints") or sec.has("platform_joints")
    circle = [k for k in ("rb", "db", "rp", "dp") if sec.has(k)]
    if explicit and circle:
        raise ConfigError(
            f"{sec.name(circle[0])}: give either rb, db, rp, dp or explicit "
            "base_joints and platform_joints, not both"
        )
    if explicit:
        base = sec.array("base_joints", (6, 3))
        plat = sec.array("platform_joints", (6, 3))
        radii: dict[str, float | None] = dict(rb=None, db=None, rp=None, dp=None)
    else:
        radii = {k: sec.number(k, positive=True) for k in ("rb", "db", "rp", "dp")}
        for r, d in (("rb", "db"), ("rp", "dp")):
            if radii[d] >= 2.0 * radii[r]:
                raise ConfigError(
                    f"{sec.name(d)}: must be < 2 * {r} = {2 * radii[r]:g} m "
                    f"(pair chord on a circle), got {radii[d]:g} m"
                )
        base = electric_base_joints(radii["rb"], radii["db"])
        plat = electric_platform_joints(radii["rp"], radii["dp"])
    sec.finish()
    return Geometry(base, plat, zh, stroke, dead, axis, **radii)


_GAS_DEFAULTS = {"polytropic_index": 1.4, "ambient_pressure": 101325.0, "coulomb_friction": 0.0,
                 "stribeck_velocity": 0.01, "viscous_friction": 0.0, "friction_smoothing": 1e-3}
GAUGE_MAX_PRESSURE = 8e5  # Pa: default max_pressure = ambient + 8 bar
GAUGE_MIN_PRESSURE = 0.5e5  # Pa: default min_pressure = ambient + 0.5 bar


def _gas(sec: _Section) -> GasSpring:
    out: dict[str, Any] = {}
    for key in ("bore", "rod", "pressure", "volume"):
        out[key] = sec.number(key, positive=True)
    for key, default in _GAS_DEFAULTS.items():
        out[key] = sec.number(key, default=default, positive=key in ("ambient_pressure", "stribeck_velocity",
                                                                     "friction_smoothing"),
                              nonneg=True)
    out["breakaway_friction"] = sec.number("breakaway_friction", default=out["coulomb_friction"], nonneg=True)
    mode = sec.raw("mode", "passive")
    try:
        out["mode"] = GasMode(mode)
    except ValueError:
        raise ConfigError(f"{sec.name('mode')}: must be one of {', '.join(m.value for m in GasMode)}, "
                          f"got {mode!r}") from None
    amb = out["ambient_pressure"]
    out["max_pressure"] = sec.number("max_pressure", default=amb + GAUGE_MAX_PRESSURE, positive=True)
    out["min_pressure"] = sec.number("min_pressure", default=amb + GAUGE_MIN_PRESSURE, positive=True)
    sec.finish()
    n = out["polytropic_index"]
    if not 1.0 <= n <= 1.67:
        raise ConfigError(f"{sec.name('polytropic_index')}: must be in [1, 1.67] (1 isothermal, 1.4 adiabatic "
                          f"air, 1.67 monatomic gas), got {n:g}")
    if out["bore"] <= out["rod"]:
        raise ConfigError(f"{sec.name('bore')}: must be > rod = {out['rod']:g} m, got {out['bore']:g} m")
    if out["pressure"] < amb:
        raise ConfigError(f"{sec.name('pressure')}: must be >= ambient_pressure = {amb:g} Pa (absolute; below "
                          f"it the leg would pull), got {out['pressure']:g} Pa")
    if out["breakaway_friction"] < out["coulomb_friction"]:
        raise ConfigError(f"{sec.name('breakaway_friction')}: must be >= coulomb_friction = "
                          f"{out['coulomb_friction']:g} N, got {out['breakaway_friction']:g} N")
    if out["min_pressure"] < amb:
        raise ConfigError(f"{sec.name('min_pressure')}: must be >= ambient_pressure = {amb:g} Pa, "
                          f"got {out['min_pressure']:g} Pa")
    if out["max_pressure"] <= out["min_pressure"]:
        raise ConfigError(f"{sec.name('max_pressure')}: must be > min_pressure = {out['min_pressure']:g} Pa, "
                          f"got {out['max_pressure']:g} Pa")
    return GasSpring(**out)


def _pwcs(sec: _Section) -> Pwcs:
    enabled = sec.boolean("enabled", True)
    model_name = sec.raw("model", "constant")
    try:
        model = PwcsModel(model_name)
    except ValueError:
        raise ConfigError(f"{sec.name('model')}: must be one of {', '.join(m.value for m in PwcsModel)}, "
                          f"got {model_name!r}") from None
    sec.allow("force", "gas")
    gas = None
    if model is PwcsModel.GAS_SPRING:
        if sec.has("force"):
            raise ConfigError(f"{sec.name('force')}: not given with model = \"gas_spring\" (the force "
                              "follows from [pwcs.gas]); remove it")
        force = None
        gas = _gas(sec.table("gas"))
    else:
        if sec.has("gas"):
            raise ConfigError(f"{sec.name('gas')}: only with model = \"gas_spring\" (the constant model "
                              "takes pwcs.force)")
        force = sec.number("force", nonneg=True)
    theta = math.radians(sec.number("theta_deg", default=0.0))
    sec.allow("rb", "rp", "alpha_deg", "beta_deg", "base_joints", "platform_joints",
              "stroke", "dead_length")
    explicit = sec.has("base_joints") or sec.has("platform_joints")
    circle = [k for k in ("rb", "rp", "alpha_deg", "beta_deg") if sec.has(k)]
    if explicit and circle:
        raise ConfigError(
            f"{sec.name(circle[0])}: give either rb, rp, alpha_deg, beta_deg or explicit "
            "base_joints and platform_joints, not both"
        )
    kw: dict[str, Any] = {}
    if explicit:
        # theta_deg rotates explicit coordinates about z too (same as the circle layout).
        c, s = math.cos(theta), math.sin(theta)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        base = sec.array("base_joints", (3, 3)) @ rz.T
        plat = sec.array("platform_joints", (3, 3)) @ rz.T
    else:
        kw["rb"] = sec.number("rb", positive=True)
        kw["rp"] = sec.number("rp", positive=True)
        kw["alpha"] = np.radians(sec.array("alpha_deg", (3,), default=[0.0, 120.0, 240.0]))
        kw["beta"] = np.radians(sec.array("beta_deg", (3,), default=[0.0, 120.0, 240.0]))
        base = pneumatic_joints(kw["rb"], kw["alpha"], theta)
        plat = pneumatic_joints(kw["rp"], kw["beta"], theta)
    given = [k for k in ("stroke", "dead_length") if sec.has(k)]
    if len(given) == 1:
        missing = "dead_length" if given[0] == "stroke" else "stroke"
        raise ConfigError(
            f"{sec.name(missing)}: missing; give both pwcs.stroke and pwcs.dead_length "
            "(pneumatic length limits) or neither"
        )
    for key in given:
        kw[key] = sec.number(key, positive=True)
    legs = _leg_bodies(sec.table("legs"))
    sec.finish()
    return Pwcs(enabled, force, base, plat, legs, theta=theta, model=model, gas=gas, **kw)


def _workspace(sec: _Section) -> Workspace:
    rows = {}
    for dof in DOF_NAMES:
        row = sec.table(dof)
        suffix = "_deg" if dof in _ANGULAR else ""
        scale = math.pi / 180.0 if dof in _ANGULAR else 1.0
        vals = [
            row.number(k + suffix, positive=True) * scale
            for k in ("range", "max_velocity", "max_acceleration")
        ]
        row.finish()
        rows[dof] = DofLimits(*vals)
    mrp = sec.array("mrp", (3,), default=[0.0, 0.0, 0.0])
    sec.finish()
    return Workspace(mrp=mrp, **rows)


def _cueing(sec: _Section) -> Cueing:
    """The ``[cueing]`` table: every key optional (defaults of :class:`Cueing`); angles
    in keys ending ``_deg``."""
    out: dict[str, float] = {}
    for f in fields(Cueing):
        angular = f.name in ("tilt_limit", "tilt_rate_limit")
        key = f.name + ("_deg" if angular else "")
        default = math.degrees(f.default) if angular else f.default
        value = sec.number(key, positive=True, default=default)
        out[f.name] = math.radians(value) if angular else value
    if out["tilt_limit"] >= math.pi / 2:
        raise ConfigError(f"{sec.name('tilt_limit_deg')}: must be < 90, got {math.degrees(out['tilt_limit']):g}")
    sec.finish()
    return Cueing(**out)


def _limits(sec: _Section, pwcs: Pwcs | None) -> Limits:
    out: dict[str, float] = {}
    for key in ("ujoint_angle", "spherical_angle"):
        name = key + "_deg"
        if sec.has(name):
            deg = sec.number(name, positive=True)
            if deg >= 180.0:
                raise ConfigError(f"{sec.name(name)}: must be an angle in (0, 180) deg, got {deg:g}")
            out[key] = math.radians(deg)
    for key in ("clearance", "pneumatic_stroke"):
        if sec.has(key):
            out[key] = sec.number(key, nonneg=True)
    if sec.has("condition_number"):
        cond = sec.number("condition_number")
        if cond < 1.0:
            raise ConfigError(f"{sec.name('condition_number')}: must be >= 1 (a condition "
                              f"number is never smaller), got {cond:g}")
        out["condition_number"] = cond
    if "pneumatic_stroke" in out and (pwcs is None or pwcs.stroke is None):
        raise ConfigError(f"{sec.name('pneumatic_stroke')}: needs pwcs.stroke and "
                          "pwcs.dead_length (the pneumatic legs' length range)")
    sec.allow("ujoint_angle_deg", "spherical_angle_deg", "clearance", "pneumatic_stroke",
              "condition_number")
    sec.finish()
    return Limits(**out)


def _drive(sec: _Section) -> Drive:
    lead = sec.number("screw_lead", positive=True)
    ratio = sec.number("gear_ratio", positive=True)
    eff = {}
    for key in ("efficiency_motoring", "efficiency_braking"):
        eff[key] = sec.number(key, positive=True)
        if eff[key] > 1.0:
            raise ConfigError(f"{sec.name(key)}: must be in (0, 1], got {eff[key]:g}")
    kt = sec.number("torque_constant", positive=True)
    sec.finish()
    return Drive(lead, ratio, eff["efficiency_motoring"], eff["efficiency_braking"], kt)


def params_from_dict(data: Mapping[str, Any]) -> RobotParams:
    """Validate a description given as nested dicts (the parsed TOML) into RobotParams.

    Raises :class:`ConfigError` naming the first offending field.
    """
    top = _Section(data, "")
    name = top.raw("name")
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"name: must be a non-empty string, got {name!r}")
    gravity = top.array("gravity", (3,), default=[0.0, 0.0, -9.81])
    geometry = _geometry(top.table("geometry"))
    legs = _leg_bodies(top.table("legs"))
    payload = _rigid_body(top.table("payload"), positive_mass=True)
    platform = _rigid_body(top.table("platform"), positive_mass=False)
    top.allow("pwcs", "workspace", "limits")
    pwcs = _pwcs(top.table("pwcs")) if top.has("pwcs") else None
    workspace = _workspace(top.table("workspace")) if top.has("workspace") else None
    limits = _limits(top.table("limits"), pwcs) if top.has("limits") else Limits()
    top.allow("cueing")
    cueing = _cueing(top.table("cueing")) if top.has("cueing") else Cueing()
    top.allow("drive")
    drive = _drive(top.table("drive")) if top.has("drive") else None
    top.finish()
    params = RobotParams(
        name, gravity, geometry, legs, payload, platform, pwcs, workspace, limits, cueing,
        drive=drive, raw=copy.deepcopy(dict(data)),
    )
    _check_assembly(params)
    return params


def _norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis that does not overflow for huge coordinates."""
    return np.hypot(np.hypot(v[..., 0], v[..., 1]), v[..., 2])


def _metres(x: float) -> str:
    return f"{x:.4f}" if abs(x) < 1e9 else f"{x:.4g}"


def _check_assembly(p: RobotParams) -> None:
    """Checks that need the whole description: coincident joints, home leg lengths."""
    with np.errstate(over="ignore", invalid="ignore"):  # absurd sizes fail the checks, quietly
        _check_joints_and_lengths(p)


def _check_joints_and_lengths(p: RobotParams) -> None:
    g = p.geometry
    pneumatic = [] if p.pwcs is None else [p.pwcs]
    base = np.vstack([g.base_joints, *(pw.base_joints for pw in pneumatic)])
    plat = np.vstack([g.platform_joints, *(pw.platform_joints for pw in pneumatic)])
    for pts, what in ((base, "base_joints"), (plat, "platform_joints")):
        d = _norm(pts[:, None, :] - pts[None, :, :])
        i, j = np.triu_indices(len(pts), 1)
        close = d[i, j] < _MIN_JOINT_SEPARATION
        if np.any(close):
            a, b = i[close][0], j[close][0]
            sec = lambda k: "geometry" if k < 6 else "pwcs"  # noqa: E731
            raise ConfigError(
                f"{sec(b)}.{what}: joints of leg {a + 1} and leg {b + 1} coincide "
                f"(distance {d[a, b]:.3g} m, must be >= {_MIN_JOINT_SEPARATION:g} m)"
            )
    home = np.array([0.0, 0.0, g.zh])
    lengths = _norm(home + g.platform_joints - g.base_joints)
    for i, length in enumerate(lengths):
        if not (g.min_length - 1e-12 <= length <= g.max_length + 1e-12):
            raise ConfigError(
                f"geometry: leg {i + 1} is {_metres(length)} m long at home, outside "
                f"[dead_length + stroke, dead_length + 2 stroke] = "
                f"[{_metres(g.min_length)}, {_metres(g.max_length)}] m"
            )
    for pw in pneumatic:
        pw_lengths = _norm(home + pw.platform_joints - pw.base_joints)
        for i, length in enumerate(pw_lengths):
            if length < 1e-3:
                raise ConfigError(f"pwcs: leg {i + 7} has zero length at home ({length:.3g} m)")
        gas = pw.gas
        if gas is not None and pw.stroke is not None:
            # the shortest length the leg can reach: V(l) = volume + A (l - l_home) must stay > 0
            shortest = pw.dead_length + pw.stroke
            for i, length in enumerate(pw_lengths):
                v = gas.volume + gas.area * (shortest - length)
                if v <= 0.0:
                    raise ConfigError(
                        f"pwcs.gas.volume: the gas volume of leg {i + 7} would be {v:.4g} m^3 <= 0 at its "
                        f"shortest length {shortest:.4f} m (pwcs.dead_length + pwcs.stroke; "
                        f"V(l) = volume + A (l - l_home), l_home {length:.4f} m); must be > "
                        f"{gas.area * (length - shortest):.4g} m^3, got {gas.volume:g} m^3")


def default_config_path() -> Path:
    """Path of the built-in default robot ``fum``."""
    return Path(str(resources.files("stewart_pin") / "robots" / "fum.toml"))


def load_params(config: str | Path | Mapping[str, Any] | RobotParams | None = None) -> RobotParams:
    """Read and validate a robot description.

    ``config``: ``None`` (the built-in ``fum``), a built-in robot name, a TOML path, a
    dict with the same structure, or an already validated :class:`RobotParams`.
    """
    if isinstance(config, RobotParams):
        return config
    if isinstance(config, Mapping):
        return params_from_dict(config)
    if config is None:
        path = default_config_path()
    else:
        path = Path(config)
        builtins = sorted(p.stem for p in default_config_path().parent.glob("*.toml"))
        if not path.exists() and str(config) in builtins:
            path = default_config_path().parent / f"{config}.toml"
        elif not path.exists():
            raise FileError(f"config {str(path)!r}: file not found (nor a built-in robot: "
                            f"{', '.join(builtins)})")
    text = read_text(path, "config")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config {str(path)!r}: not valid TOML: {exc}") from None
    return params_from_dict(data)


def params_to_dict(params: RobotParams) -> dict[str, Any]:
    """The raw description of ``params`` (what :func:`params_from_dict` accepts)."""
    return copy.deepcopy(dict(params.raw))
