r"""Platform trajectories: the validated record, CSV I/O, the standard trajectories of the
method (section 6), the motion reference point (MRP) and the static workspace grid.

Frames and units
----------------
SI units (m, s) and radians throughout. B is the base frame, M the moving frame (see
:mod:`stewart_pin.params`). A pose is ``X = [x, y, z, phi, theta, psi]``:

- ``x, y, z``: the position of M's origin as a DISPLACEMENT from home, in B
  (``P = P_home + X[:3]``; ``z = 0`` at home, not ``zh``);
- ``phi, theta, psi`` (roll, pitch, yaw): ZYX Euler angles,
  ``R = Rz(psi) @ Ry(theta) @ Rx(phi)`` (M axes in B).

``Xdot`` and ``Xddot`` are the time derivatives of ``X`` (Euler-angle rates, not the
angular velocity). The angular velocity in B is ``Omega = E(theta, psi) @ [phidot,
thetadot, psidot]`` with::

    E = [[cos psi cos theta, -sin psi, 0],
         [sin psi cos theta,  cos psi, 0],
         [-sin theta,         0,       1]]

and ``Omegadot = Edot @ eta_dot + E @ eta_ddot`` (``eta`` = the three angles).

Rest-to-rest profile (one segment of a standard trajectory)
-----------------------------------------------------------
Distance ``D > 0`` (the sign is applied at the end), velocity limit ``v``, acceleration
limit ``a``. Trapezoidal when ``D >= v**2 / a``: ``ta = v / a``, ``tc = (D - v**2/a) / v``,
peak ``vp = v``. Triangular when ``D < v**2 / a``: ``ta = sqrt(D / a)``, ``tc = 0``, peak
``vp = sqrt(D a) < v`` (v_max is not reached). Duration ``T = 2 ta + tc``; with
``tau = T - t``::

    0       <= t < ta       : s = a t^2 / 2,              sdot = a t,   sddot = +a
    ta      <= t < ta + tc  : s = a ta^2 / 2 + vp (t-ta),  sdot = vp,    sddot = 0
    ta + tc <= t < T        : s = D - a tau^2 / 2,         sdot = a tau, sddot = -a
    t < 0: s = 0 at rest;  t >= T: s = D at rest.

The acceleration jumps at the phase boundaries; a sample exactly on a boundary takes the
value of the phase that starts there (right-continuous), and the last sample of a
trajectory is at rest (acceleration 0).

A standard trajectory moves one DoF neutral -> +range -> neutral -> -range -> neutral in
four such segments of equal duration ``Ts``, sampled on ``linspace(0, 4 Ts, 4 m + 1)`` with
``m = ceil(Ts * sample_rate)``: every segment boundary is a sample and ``dt <= 1 /
sample_rate``.

Motion reference point
----------------------
``Workspace.mrp = m`` (moving frame) is the point the standard trajectories move. They are
first built as the MRP's displacement ``t`` and the orientation; the platform origin
then is (:func:`about_point`)::

    P - P_home = t + (I - R) m
    Pdot       = tdot  - Omega x (R m)
    Pddot      = tddot - Omegadot x (R m) - Omega x (Omega x (R m))

so the MRP's world position ``P + R m`` equals ``P_home + m + t``: rotations turn about
the MRP. With ``m = 0`` nothing changes.
"""

from __future__ import annotations

import csv
import math
import os
import secrets
import warnings
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

import numpy as np
from scipy.interpolate import make_interp_spline

from .errors import TrajectoryError
from .kinematics import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrices
from .params import DOF_NAMES, DofLimits, Workspace

__all__ = [
    "Trajectory",
    "DerivedDerivativesWarning",
    "RestToRestProfile",
    "rest_to_rest_profile",
    "standard_trajectory",
    "standard_trajectories",
    "about_point",
    "workspace_grid",
    "read_csv",
    "write_csv",
    "resolve_trajectory",
    "POSITION_COLUMNS",
    "VELOCITY_COLUMNS",
    "ACCELERATION_COLUMNS",
    "CSV_COLUMNS",
]

POSITION_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")
VELOCITY_COLUMNS = tuple(f"{c}_dot" for c in POSITION_COLUMNS)
ACCELERATION_COLUMNS = tuple(f"{c}_ddot" for c in POSITION_COLUMNS)
CSV_COLUMNS = ("t",) + POSITION_COLUMNS + VELOCITY_COLUMNS + ACCELERATION_COLUMNS

_DOF_INDEX = {name: i for i, name in enumerate(DOF_NAMES)}
_SPLINE_DEGREE = 5
_MIN_SPLINE_ROWS = _SPLINE_DEGREE + 1
_UNIFORM_RTOL = 1e-9


class DerivedDerivativesWarning(UserWarning):
    """A trajectory file lacked velocity and/or acceleration columns; they were derived."""


# ----------------------------------------------------------------------------- record
@dataclass(frozen=True, eq=False)
class Trajectory:
    """A sampled platform trajectory (see the module docstring for frames and units).

    ``times`` (N,) strictly increasing, s; ``X``, ``Xdot``, ``Xddot`` (N, 6) pose of M's
    origin as displacement from home and its first and second time derivatives; ``name``;
    ``notes``: human-readable remarks on how it was made. N >= 2, all values finite.
    Arrays are copied and made read-only.
    """

    times: np.ndarray
    X: np.ndarray
    Xdot: np.ndarray
    Xddot: np.ndarray
    name: str = "trajectory"
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        label = f"trajectory {self.name!r}" if isinstance(self.name, str) else "trajectory"
        if not isinstance(self.name, str):
            raise TrajectoryError(f"trajectory: name must be a string, got {self.name!r}")
        notes = (self.notes,) if isinstance(self.notes, str) else tuple(self.notes)
        if not all(isinstance(n, str) for n in notes):
            raise TrajectoryError(f"{label}: notes must be strings, got {notes!r}")
        object.__setattr__(self, "notes", notes)

        times = _float_array(self.times, f"{label}: times")
        if times.ndim != 1:
            raise TrajectoryError(f"{label}: times must have shape (N,), got {list(times.shape)}")
        n = times.shape[0]
        if n < 2:
            raise TrajectoryError(f"{label}: needs at least 2 samples, got {n}")
        bad = ~np.isfinite(times)
        if bad.any():
            row = int(np.argmax(bad))
            raise TrajectoryError(f"{label}: times row {row + 1} is {float(times[row])!r} (must be finite)")
        _check_increasing(times, label)
        arrays = {}
        for attr, cols in (("X", POSITION_COLUMNS), ("Xdot", VELOCITY_COLUMNS),
                           ("Xddot", ACCELERATION_COLUMNS)):
            arr = _float_array(getattr(self, attr), f"{label}: {attr}")
            if arr.shape != (n, 6):
                raise TrajectoryError(
                    f"{label}: {attr} must have shape ({n}, 6) to match times, got {list(arr.shape)}"
                )
            bad = ~np.isfinite(arr)
            if bad.any():
                row, col = (int(v) for v in np.argwhere(bad)[0])
                raise TrajectoryError(
                    f"{label}: {attr} row {row + 1}, column {cols[col]} is {float(arr[row, col])!r} "
                    "(must be finite)"
                )
            arrays[attr] = arr
        times.setflags(write=False)
        object.__setattr__(self, "times", times)
        for attr, arr in arrays.items():
            arr.setflags(write=False)
            object.__setattr__(self, attr, arr)

    @property
    def n_samples(self) -> int:
        return int(self.times.shape[0])

    @property
    def duration(self) -> float:
        """Last time minus first time, s."""
        return float(self.times[-1] - self.times[0])

    @property
    def sample_rate(self) -> float | None:
        """Samples per second if the time steps are uniform (relative 1e-9), else None."""
        dt = np.diff(self.times)
        mean = self.duration / (self.n_samples - 1)
        if np.all(np.abs(dt - mean) <= _UNIFORM_RTOL * mean):
            return 1.0 / mean
        return None

    @classmethod
    def at_rest(cls, X, times=None, name: str = "static poses",
                notes: tuple[str, ...] = ()) -> "Trajectory":
        """Static poses ``X`` (N, 6), N >= 2, with ``Xdot = Xddot = 0``; ``times`` default
        ``0, 1, ..., N - 1`` (they only order the poses)."""
        X = _float_array(X, f"trajectory {name!r}: X")
        if X.ndim != 2 or X.shape[1] != 6:
            raise TrajectoryError(f"trajectory {name!r}: X must have shape (N, 6), got {list(X.shape)}")
        if times is None:
            times = np.arange(X.shape[0], dtype=float)
        zeros = np.zeros_like(X)
        return cls(times, X, zeros, zeros.copy(), name,
                   tuple(notes) + ("static poses: Xdot = Xddot = 0",))


def _float_array(value, what: str) -> np.ndarray:
    try:
        return np.array(value, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{what}: must be an array of numbers ({exc})") from None


def _check_increasing(times: np.ndarray, label: str, column: str = "times") -> None:
    bad = np.diff(times) <= 0
    if bad.any():
        row = int(np.argmax(bad)) + 1  # 0-based index of the offending sample
        raise TrajectoryError(
            f"{label}: {column} must be strictly increasing; row {row + 1} has t = "
            f"{float(times[row])!r} after t = {float(times[row - 1])!r} at row {row}"
        )


# ----------------------------------------------------------------------------- MRP
def _mrp_vector(mrp) -> np.ndarray:
    m = np.zeros(3) if mrp is None else np.array(mrp, dtype=float).reshape(-1)
    if m.shape != (3,) or not np.all(np.isfinite(m)):
        raise TrajectoryError(f"mrp: must be 3 finite numbers (m, moving frame), got {mrp!r}")
    return m


def _platform_origin(t, tdot, tddot, angles, rates, accels, m):
    """Platform-origin displacement and derivatives from the MRP's (module docstring)."""
    R = rotation_matrices(angles)
    E = euler_rate_matrix(angles)
    Edot = euler_rate_matrix_dot(angles, rates)
    omega = np.einsum("...ij,...j->...i", E, rates)
    omegadot = np.einsum("...ij,...j->...i", Edot, rates) + np.einsum("...ij,...j->...i", E, accels)
    Rm = R @ m
    P = t + (m - Rm)  # exact t when R = I
    Pdot = tdot - np.cross(omega, Rm)
    Pddot = tddot - np.cross(omegadot, Rm) - np.cross(omega, np.cross(omega, Rm))
    return P, Pdot, Pddot


def about_point(traj: Trajectory, mrp) -> Trajectory:
    """Re-express a trajectory of the motion reference point as one of M's origin.

    ``traj.X[:, :3]`` (and derivatives) are read as the MRP's displacement ``t`` from its
    home position; the angles are the orientation. Returns the trajectory of the platform
    origin, ``P - P_home = t + (I - R) m`` with ``m = mrp`` (3,) in the moving frame, and
    its exact first and second derivatives (general ZYX, using ``E`` and ``Edot``). The
    angles and their derivatives are unchanged. ``mrp = 0`` returns ``traj`` itself.
    """
    m = _mrp_vector(mrp)
    if not np.any(m):
        return traj
    ang, rates, accels = traj.X[:, 3:], traj.Xdot[:, 3:], traj.Xddot[:, 3:]
    P, Pdot, Pddot = _platform_origin(traj.X[:, :3], traj.Xdot[:, :3], traj.Xddot[:, :3],
                                      ang, rates, accels, m)
    note = (f"rotations about the motion reference point mrp = {np.array2string(m, precision=6)} m "
            "(moving frame); X is the platform origin: P - P_home = t + (I - R) mrp")
    return Trajectory(
        traj.times,
        np.hstack([P, ang]),
        np.hstack([Pdot, rates]),
        np.hstack([Pddot, accels]),
        traj.name,
        traj.notes + (note,),
    )


# ----------------------------------------------------------------------------- profile
@dataclass(frozen=True)
class RestToRestProfile:
    """Trapezoidal (or triangular) rest-to-rest motion over ``distance`` (signed).

    ``accel_time`` ``ta``, ``cruise_time`` ``tc``, ``duration`` ``T = 2 ta + tc``,
    ``peak_velocity`` (>= 0, magnitude), ``triangular``: v_max not reached. Equations in
    the module docstring.
    """

    distance: float
    v_max: float
    a_max: float
    accel_time: float
    cruise_time: float
    duration: float
    peak_velocity: float
    triangular: bool

    def evaluate(self, t):
        """``(pos, vel, acc)`` at times ``t`` (any shape) measured from the segment start;
        exact closed forms, right-continuous acceleration, at rest outside ``[0, T)``."""
        t = np.asarray(t, dtype=float)
        a, ta, tc, T, vp = self.a_max, self.accel_time, self.cruise_time, self.duration, self.peak_velocity
        D = abs(self.distance)
        sign = 1.0 if self.distance >= 0 else -1.0
        pos = np.zeros(t.shape)
        vel = np.zeros(t.shape)
        acc = np.zeros(t.shape)
        accel = (t >= 0) & (t < ta)
        cruise = (t >= ta) & (t < ta + tc)
        decel = (t >= ta + tc) & (t < T)
        after = t >= T
        tt = t[accel]
        pos[accel], vel[accel], acc[accel] = 0.5 * a * tt * tt, a * tt, a
        tt = t[cruise]
        pos[cruise], vel[cruise] = 0.5 * a * ta * ta + vp * (tt - ta), vp
        tau = T - t[decel]
        pos[decel], vel[decel], acc[decel] = D - 0.5 * a * tau * tau, a * tau, -a
        pos[after] = D
        return sign * pos, sign * vel, sign * acc


def rest_to_rest_profile(distance: float, v_max: float, a_max: float) -> RestToRestProfile:
    """The time-optimal rest-to-rest profile under ``|v| <= v_max``, ``|a| <= a_max``:
    trapezoidal, or triangular (peak ``sqrt(|distance| a_max) < v_max``) when
    ``|distance| < v_max**2 / a_max``."""
    for name, value in (("distance", distance), ("v_max", v_max), ("a_max", a_max)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                or not math.isfinite(value):
            raise TrajectoryError(f"profile: {name} must be a finite number, got {value!r}")
    if v_max <= 0 or a_max <= 0:
        raise TrajectoryError(f"profile: v_max and a_max must be > 0, got {v_max!r}, {a_max!r}")
    D, v, a = abs(float(distance)), float(v_max), float(a_max)
    if D >= v * v / a:
        ta, tc, vp, tri = v / a, (D - v * v / a) / v, v, False
    else:
        ta, tc, tri = math.sqrt(D / a), 0.0, True
        vp = a * ta
    return RestToRestProfile(float(distance), v, a, ta, tc, 2.0 * ta + tc, vp, tri)


# ----------------------------------------------------------------------------- standard
def _check_sample_rate(sample_rate) -> float:
    if isinstance(sample_rate, bool) or not isinstance(sample_rate, (int, float, np.floating, np.integer)) \
            or not math.isfinite(sample_rate) or sample_rate <= 0:
        raise TrajectoryError(f"sample_rate: must be a finite number > 0 (Hz), got {sample_rate!r}")
    return float(sample_rate)


def _check_dof(dof) -> int:
    if dof not in _DOF_INDEX:
        raise TrajectoryError(
            f"trajectory: unknown degree of freedom {dof!r}; allowed: {', '.join(DOF_NAMES)}"
        )
    return _DOF_INDEX[dof]


def standard_trajectory(dof: str, limits: DofLimits, sample_rate: float = 1000.0,
                        mrp=None) -> Trajectory:
    """The standard trajectory of one DoF (method section 6).

    The DoF (``surge`` .. ``yaw``, moving x, y, z, roll, pitch or yaw) goes neutral ->
    +range -> neutral -> -range -> neutral in four rest-to-rest segments of equal
    duration ``Ts`` (:func:`rest_to_rest_profile` with ``limits.max_velocity`` and
    ``limits.max_acceleration``); the other five stay zero. Samples:
    ``linspace(0, 4 Ts, 4 m + 1)``, ``m = ceil(Ts * sample_rate)``; each sample's value is
    computed from its segment's local time ``Ts * j / m`` so the extremes are exactly
    ``+-range``. With a nonzero ``mrp`` (m, moving frame) the motion is that of the MRP and
    the result is converted to the platform origin by :func:`about_point`.
    """
    index = _check_dof(dof)
    rate = _check_sample_rate(sample_rate)
    for key in ("range", "max_velocity", "max_acceleration"):
        value = getattr(limits, key)
        if not (isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value)
                and value > 0):
            raise TrajectoryError(f"workspace.{dof}.{key}: must be a finite number > 0, got {value!r}")
    rng = float(limits.range)
    profile = rest_to_rest_profile(rng, limits.max_velocity, limits.max_acceleration)
    Ts = profile.duration
    m = max(1, math.ceil(Ts * rate))
    n = 4 * m + 1
    times = np.linspace(0.0, 4.0 * Ts, n)
    i = np.arange(n)
    segment = np.minimum(i // m, 3)
    local = Ts * ((i - segment * m) / m)
    s, sdot, sddot = profile.evaluate(local)
    # segment k goes start_k -> start_k + direction_k * range
    start = np.array([0.0, rng, 0.0, -rng])[segment]
    direction = np.array([1.0, -1.0, -1.0, 1.0])[segment]
    X = np.zeros((n, 6))
    Xdot = np.zeros((n, 6))
    Xddot = np.zeros((n, 6))
    X[:, index] = start + direction * s
    Xdot[:, index] = direction * sdot
    Xddot[:, index] = direction * sddot
    coord = POSITION_COLUMNS[index]
    unit = "rad" if index >= 3 else "m"
    shape = "triangular" if profile.triangular else "trapezoidal"
    notes = [
        f"{dof}: {coord} goes 0 -> +{rng:.6g} -> 0 -> -{rng:.6g} -> 0 {unit} in 4 rest-to-rest "
        f"segments of Ts = {Ts:.6g} s ({shape} velocity: accelerate {profile.accel_time:.6g} s "
        f"at {profile.a_max:.6g} {unit}/s^2, cruise {profile.cruise_time:.6g} s); "
        f"{n} samples, dt = {Ts / m:.6g} s",
    ]
    if profile.triangular:
        notes.append(
            f"{dof}: triangular profile, v_max not reached (peak {profile.peak_velocity:.6g} < "
            f"v_max {profile.v_max:.6g} {unit}/s, because range < v_max^2 / a_max)"
        )
    traj = Trajectory(times, X, Xdot, Xddot, dof, tuple(notes))
    return about_point(traj, mrp)


def standard_trajectories(workspace: Workspace, sample_rate: float = 1000.0) -> dict[str, Trajectory]:
    """All six standard trajectories, ``surge, sway, heave, roll, pitch, yaw``, moving
    ``workspace.mrp``."""
    return {dof: standard_trajectory(dof, workspace.limits(dof), sample_rate, workspace.mrp)
            for dof in DOF_NAMES}


def workspace_grid(workspace: Workspace, points_per_axis: int = 3) -> np.ndarray:
    """Static poses (M, 6) on a full-factorial grid over the six ranges ``[-range, +range]``.

    ``points_per_axis`` (>= 2) equally spaced values per DoF, ends included (so all 64
    corners are in it; an odd count includes 0 exactly, hence home); ``M =
    points_per_axis ** 6``, ordered with surge varying slowest. The grid values are the
    MRP's displacement and the angles; the returned rows are the platform-origin poses
    ``[t + (I - R) mrp, angles]`` (rotations turn about the MRP).
    """
    if isinstance(points_per_axis, bool) or not isinstance(points_per_axis, (int, np.integer)) \
            or points_per_axis < 2:
        raise TrajectoryError(f"points_per_axis: must be an integer >= 2, got {points_per_axis!r}")
    k = int(points_per_axis)
    unit = np.linspace(-1.0, 1.0, k)
    unit[0], unit[-1] = -1.0, 1.0
    if k % 2:
        unit[k // 2] = 0.0
    axes = [float(workspace.limits(dof).range) * unit for dof in DOF_NAMES]
    grid = np.array(list(product(*axes)), dtype=float)
    m = _mrp_vector(workspace.mrp)
    if np.any(m):
        grid[:, :3] += m - rotation_matrices(grid[:, 3:]) @ m
    return grid


# ----------------------------------------------------------------------------- CSV
def read_csv(path) -> Trajectory:
    """Read a trajectory CSV.

    Header (first line, any column order): ``t,x,y,z,roll,pitch,yaw`` required; optionally
    all six of ``x_dot .. yaw_dot`` and/or all six of ``x_ddot .. yaw_ddot``. SI units,
    radians, rows in strictly increasing ``t``; blank lines are ignored. Rows are numbered
    1.. after the header.

    Missing derivative groups are derived, with a :class:`DerivedDerivativesWarning`:
    velocity = first derivative of the interpolating quintic B-spline of the positions
    (``scipy.interpolate.make_interp_spline``, k = 5, not-a-knot ends; works on
    non-uniform times; needs >= 6 rows); acceleration = second derivative of that spline,
    or, when velocity columns are given, the first derivative of the quintic spline of
    those. For smooth motion sampled at step h the error is O(h^5) in velocity and O(h^4)
    in acceleration (measured: a 0.5 Hz sine sampled at 100 Hz gives relative errors
    of 3e-9 in velocity and 5e-7 in acceleration, largest at the ends, ~1e-12 inside;
    tested in ``tests/test_trajectory.py``). The spline assumes smooth motion: for profiles with
    acceleration jumps (the standard trajectories) write the derivative columns.
    """
    path = Path(path)
    where = f"trajectory {str(path)!r}"
    if not path.is_file():
        raise TrajectoryError(f"{where}: file not found" if not path.exists()
                              else f"{where}: not a file")
    try:
        with open(path, newline="") as fh:
            rows = [r for r in csv.reader(fh)]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise TrajectoryError(f"{where}: cannot read: {exc}") from None
    # line numbers (1-based) of non-blank rows
    numbered = [(ln + 1, r) for ln, r in enumerate(rows) if any(c.strip() for c in r)]
    if not numbered:
        raise TrajectoryError(f"{where}: file is empty (expected a header line "
                              f"{','.join(('t',) + POSITION_COLUMNS)})")
    _, header_row = numbered[0]
    header = [c.strip() for c in header_row]
    header[0] = header[0].lstrip("\ufeff")
    allowed = ", ".join(CSV_COLUMNS)
    unknown = [c for c in header if c not in CSV_COLUMNS]
    if unknown:
        raise TrajectoryError(
            f"{where}: unknown column{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(repr(c) for c in unknown)}; allowed: {allowed}"
        )
    dupes = sorted({c for c in header if header.count(c) > 1})
    if dupes:
        raise TrajectoryError(f"{where}: duplicate column {', '.join(repr(c) for c in dupes)}")
    missing = [c for c in ("t",) + POSITION_COLUMNS if c not in header]
    if missing:
        raise TrajectoryError(
            f"{where}: missing required column{'s' if len(missing) > 1 else ''} "
            f"{', '.join(missing)} (required: t, {', '.join(POSITION_COLUMNS)})"
        )
    groups = {}
    for label, cols in (("velocity", VELOCITY_COLUMNS), ("acceleration", ACCELERATION_COLUMNS)):
        present = [c for c in cols if c in header]
        if present and len(present) != 6:
            absent = [c for c in cols if c not in header]
            raise TrajectoryError(
                f"{where}: incomplete {label} columns: has {', '.join(present)} but lacks "
                f"{', '.join(absent)} (give all six {label} columns or none)"
            )
        groups[label] = bool(present)

    data_rows = numbered[1:]
    ncol = len(header)
    values = np.empty((len(data_rows), ncol))
    for r, (line, cells) in enumerate(data_rows, start=1):
        if len(cells) != ncol:
            raise TrajectoryError(
                f"{where}: row {r} (line {line}) has {len(cells)} cells, the header has {ncol}"
            )
        for c, cell in enumerate(cells):
            try:
                values[r - 1, c] = float(cell)
            except ValueError:
                raise TrajectoryError(
                    f"{where}: row {r} (line {line}), column {header[c]}: not a number: {cell!r}"
                ) from None
    bad = ~np.isfinite(values)
    if bad.any():
        r, c = (int(v) for v in np.argwhere(bad)[0])
        raise TrajectoryError(
            f"{where}: row {r + 1} (line {data_rows[r][0]}), column {header[c]}: "
            f"{float(values[r, c])!r} is not finite"
        )
    n = len(data_rows)
    need = 2 if all(groups.values()) else _MIN_SPLINE_ROWS
    if n < need:
        absent = " and ".join(k for k, present in groups.items() if not present)
        why = ("" if need == 2 else
               f" to derive the {absent} by a quintic spline (or give the {absent} columns)")
        raise TrajectoryError(f"{where}: has {n} data rows, needs at least {need}{why}")
    col = {name: values[:, header.index(name)] for name in header}
    times = col["t"]
    _check_increasing(times, where, "t")
    X = np.column_stack([col[c] for c in POSITION_COLUMNS])
    notes = [f"read from {path}"]
    derived = []
    if groups["velocity"]:
        Xdot = np.column_stack([col[c] for c in VELOCITY_COLUMNS])
    else:
        spline = make_interp_spline(times, X, k=_SPLINE_DEGREE, axis=0)
        Xdot = spline.derivative(1)(times)
        derived.append("velocity (x_dot..yaw_dot) = d/dt of the quintic interpolating spline of the positions")
    if groups["acceleration"]:
        Xddot = np.column_stack([col[c] for c in ACCELERATION_COLUMNS])
    elif groups["velocity"]:
        spline = make_interp_spline(times, Xdot, k=_SPLINE_DEGREE, axis=0)
        Xddot = spline.derivative(1)(times)
        derived.append("acceleration (x_ddot..yaw_ddot) = d/dt of the quintic interpolating spline of the given velocities")
    else:
        Xddot = spline.derivative(2)(times)
        derived.append("acceleration (x_ddot..yaw_ddot) = d2/dt2 of the same spline")
    if derived:
        text = (f"{where}: derivative columns absent, derived: " + "; ".join(derived)
                + " (scipy make_interp_spline k=5, not-a-knot; assumes smooth motion)")
        notes.append("derived " + "; ".join(derived))
        warnings.warn(text, DerivedDerivativesWarning, stacklevel=2)
    return Trajectory(times, X, Xdot, Xddot, path.stem, tuple(notes))


def write_csv(traj: Trajectory, path) -> Path:
    """Write all 19 columns (``t``, positions, ``*_dot``, ``*_ddot``) with ``%.17g`` (exact
    round trip). Atomic: written to a temporary file in the same directory, flushed to
    disk, then moved over ``path`` with ``os.replace``; on any error no file is left and an
    existing ``path`` is untouched. Returns the path."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise TrajectoryError(f"trajectory: cannot write {str(path)!r}: directory {str(directory)!r} does not exist")
    data = np.column_stack([traj.times, traj.X, traj.Xdot, traj.Xddot])
    tmp = directory / f".{path.name}.{os.getpid()}.{secrets.token_hex(6)}.tmp"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(",".join(CSV_COLUMNS) + "\n")
            np.savetxt(fh, data, fmt="%.17g", delimiter=",")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise TrajectoryError(f"trajectory: cannot write {str(path)!r}: {exc.strerror or exc}") from None
        raise
    return path


# ----------------------------------------------------------------------------- resolve
def resolve_trajectory(name_or_path: str, workspace: Workspace, sample_rate: float = 1000.0) -> Trajectory:
    """A standard trajectory name (``surge`` .. ``yaw``; moves ``workspace.mrp``) or the
    path of an existing trajectory CSV (:func:`read_csv`)."""
    if name_or_path in _DOF_INDEX:
        return standard_trajectory(name_or_path, workspace.limits(name_or_path), sample_rate,
                                   workspace.mrp)
    path = Path(name_or_path)
    if path.is_file():
        return read_csv(path)
    raise TrajectoryError(
        f"trajectory: {str(name_or_path)!r} is neither a standard trajectory "
        f"({', '.join(DOF_NAMES)}) nor an existing CSV file"
    )
