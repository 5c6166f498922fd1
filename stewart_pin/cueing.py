r"""Motion cueing: vehicle motion -> a platform trajectory, by the classical washout.

Input (:class:`VehicleMotion`): the specific force ``f = a - g`` (m/s^2; ``(0, 0, +9.81)``
for a vehicle at rest) and the angular velocity ``w`` (rad/s) of the vehicle, both in the
vehicle frame at the driver's head (x forward, y left, z up), uniformly sampled.
Output: a platform :class:`~stewart_pin.trajectory.Trajectory` that moves the motion
reference point (``workspace.mrp``, the occupant's head) as below, converted to the
platform origin (:func:`~stewart_pin.trajectory.about_point`).

The classical washout (Reid & Nahon 1985, UTIAS Report 296; Nahon & Reid 1990, J.
Guidance 13(2)), parameters in the ``[cueing]`` table (:class:`stewart_pin.params.Cueing`):

- **Translational channel** (x, y, z): ``u = L(s_t (f - g0))`` with ``g0 = (0, 0, 9.81)``
  and the smooth limit ``L(v) = v_max tanh(v / v_max)`` per axis; the head's acceleration
  is ``a = H_t(s) u`` with the third-order high-pass

      H_t(s) = s^2 / (s^2 + 2 zeta_t w_t s + w_t^2) * s / (s + w_b),

  so its position ``H_t(s) / s^2 u`` and velocity ``H_t(s) / s u`` wash out to zero for a
  sustained input (the filter is proper in all three outputs: one state-space model
  gives position, velocity and acceleration exactly).
- **Tilt coordination** (the sustained part as gravity): ``c = W(s) L(s_t f_xy)`` with the
  low-pass ``W(s) = w_l^2 / (s^2 + 2 zeta_l w_l s + w_l^2)``; the tilt that makes gravity
  press the occupant as ``c`` does: pitch ``theta = -asin(c_x / g)``, roll
  ``phi = asin(c_y / g)`` (``R = Rz Ry Rx``: the specific force of gravity in the tilted
  platform is ``(-g sin theta, g cos theta sin phi, ...)``), clipped to ``tilt_limit``, and
  rate-limited to ``tilt_rate_limit`` (below the semicircular canals' threshold, about 3
  deg/s: Groen & Bles 2004, J. Vestib. Res. 14(5)), sample by sample.
- **Rotational channel**: the Euler-angle rates ``H_r(s) s_r w`` with the second-order
  high-pass ``H_r(s) = s^2 / (s^2 + 2 zeta_r w_r s + w_r^2)`` (the angle ``H_r(s) / s``
  washes out); roll and pitch add to the tilt. Using the rates for the body angular
  velocity is the small-angle reading; the felt angular velocity below is exact.

Derivatives: the translational channel gives exact velocity and acceleration (the same
filter times s and s^2, discretized with a first-order hold: exact for inputs linear
between samples), the rotational channel exact rates (its angular acceleration, which
would need the input's derivative, is the central difference of those rates); the
rate-limited tilt is a sampled signal, differentiated by central differences (second
order in the step).

What the occupant feels (:func:`felt_motion`): ``f_felt = R^T (a_head - g_world)`` and
``w_felt = R^T E(eta) eta_dot`` (body frame), compared with the vehicle's in
:class:`CueResult` (the cue error).

The defaults are starting values in the range the washout literature reports for
car simulators; they are not a tuning for a particular vehicle or machine. The machine's
workspace is enforced by scaling: :func:`cue` reduces ``translational_scale`` and
``rotational_scale`` together until every pose is inside the workspace ranges and every
leg inside its stroke (``CueResult.scale_factor`` says by how much).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ._io import read_text
from .errors import TrajectoryError
from .geometry import mechanism
from .kinematics import euler_rate_matrix, leg_vectors, rotation_matrices, stroke_violations
from .params import DOF_NAMES, Cueing, RobotParams
from .trajectory import Trajectory, about_point

__all__ = ["VehicleMotion", "read_vehicle", "CueResult", "translational_filter", "tilt_filter",
           "rotational_filter", "washout", "felt_motion", "cue", "VEHICLE_COLUMNS"]

VEHICLE_COLUMNS = ("t", "fx", "fy", "fz", "wx", "wy", "wz")
G0 = 9.81  # m/s^2, the gravity the specific force at rest shows
_UNIFORM_RTOL = 1e-6


@dataclass(frozen=True, eq=False)
class VehicleMotion:
    """Vehicle motion at the driver's head: ``times`` (N,) s, uniform; ``specific_force``
    (N, 3) m/s^2 and ``angular_velocity`` (N, 3) rad/s in the vehicle frame."""

    times: np.ndarray
    specific_force: np.ndarray
    angular_velocity: np.ndarray
    name: str = "vehicle"

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or len(t) < 3:
            raise TrajectoryError(f"vehicle {self.name!r}: needs at least 3 samples, got {t.shape}")
        for attr in ("specific_force", "angular_velocity"):
            a = np.asarray(getattr(self, attr), dtype=float)
            if a.shape != (len(t), 3):
                raise TrajectoryError(f"vehicle {self.name!r}: {attr} must have shape ({len(t)}, 3), got {a.shape}")
            if not np.all(np.isfinite(a)):
                k = int(np.argwhere(~np.isfinite(a))[0, 0])
                raise TrajectoryError(f"vehicle {self.name!r}: {attr} row {k + 1} is not finite")
        dt = np.diff(t)
        if not np.all(np.isfinite(t)) or np.any(dt <= 0):
            raise TrajectoryError(f"vehicle {self.name!r}: times must be finite and strictly increasing")
        if np.max(np.abs(dt - dt.mean())) > _UNIFORM_RTOL * dt.mean():
            k = int(np.argmax(np.abs(dt - dt.mean())))
            raise TrajectoryError(f"vehicle {self.name!r}: times must be uniformly sampled (the washout "
                                  f"filters run at one step); row {k + 2} has dt = {dt[k]:.6g} s, "
                                  f"the mean is {dt.mean():.6g} s")

    @property
    def dt(self) -> float:
        return float((self.times[-1] - self.times[0]) / (len(self.times) - 1))


def read_vehicle(path) -> VehicleMotion:
    """A vehicle log CSV with the header ``t,fx,fy,fz,wx,wy,wz`` (any order; SI, vehicle
    frame at the driver's head; BOM and CRLF accepted). FileError names an unreadable
    path, TrajectoryError the path, row and column of bad content."""
    path = Path(path)
    where = f"vehicle {str(path)!r}"
    try:
        rows = [r for r in csv.reader(io.StringIO(read_text(path, "vehicle"))) if any(c.strip() for c in r)]
    except csv.Error as exc:
        raise TrajectoryError(f"{where}: not a CSV file: {exc}") from None
    if not rows:
        raise TrajectoryError(f"{where}: file is empty (expected the header {','.join(VEHICLE_COLUMNS)})")
    header = [c.strip() for c in rows[0]]
    missing = [c for c in VEHICLE_COLUMNS if c not in header]
    if missing or len(set(header)) != len(header):
        raise TrajectoryError(f"{where}: header must hold each of {', '.join(VEHICLE_COLUMNS)} once; "
                              f"missing {', '.join(missing) or 'none'}")
    values = np.empty((len(rows) - 1, len(header)))
    for r, cells in enumerate(rows[1:], start=1):
        if len(cells) != len(header):
            raise TrajectoryError(f"{where}: row {r} has {len(cells)} cells, the header has {len(header)}")
        for c, cell in enumerate(cells):
            try:
                values[r - 1, c] = float(cell)
            except ValueError:
                raise TrajectoryError(f"{where}: row {r}, column {header[c]}: not a number: {cell!r}") from None
    col = {name: values[:, header.index(name)] for name in VEHICLE_COLUMNS}
    return VehicleMotion(col["t"], np.column_stack([col["fx"], col["fy"], col["fz"]]),
                         np.column_stack([col["wx"], col["wy"], col["wz"]]), path.stem)


# ----------------------------------------------------------------------------- filters
def _second_order_den(w: float, zeta: float) -> list[float]:
    return [1.0, 2.0 * zeta * w, w * w]


def translational_filter(c: Cueing):
    """``(num, den)`` of the head position per unit input: ``H_t(s) / s^2``."""
    return [1.0, 0.0], np.polymul(_second_order_den(c.translational_cutoff, c.translational_damping),
                                  [1.0, c.translational_washout]).tolist()


def tilt_filter(c: Cueing):
    """``(num, den)`` of the tilt low-pass ``W(s)``."""
    return [c.tilt_cutoff ** 2], _second_order_den(c.tilt_cutoff, c.tilt_damping)


def rotational_filter(c: Cueing):
    """``(num, den)`` of the angle per unit angular velocity: ``H_r(s) / s``."""
    return [1.0, 0.0], _second_order_den(c.rotational_cutoff, c.rotational_damping)


def _response(num, den, u: np.ndarray, dt: float) -> np.ndarray:
    """(3, N, k): the output of ``num/den`` and its first two time derivatives for the
    inputs ``u`` (N, k) sampled at ``dt`` from rest. Each derivative ``s^j num/den`` that
    is proper is filtered exactly (first-order hold: exact for inputs linear between
    samples; ``scipy.signal.cont2discrete`` and ``lfilter``); the second derivative of a
    filter proper by one order only is the central difference of the exact first."""
    from scipy import signal

    num = np.atleast_1d(np.asarray(num, dtype=float))
    out = np.empty((3,) + u.shape)
    for order in range(3):  # y, ydot, yddot: the numerator times s^order
        n = np.polymul(num, [1.0] + [0.0] * order) if order else num
        if len(np.trim_zeros(n, "f")) > len(den):  # improper: differentiate the last exact one
            out[order] = np.gradient(out[order - 1], dt, axis=0, edge_order=2)
            continue
        numd, dend, _ = signal.cont2discrete((n, den), dt, method="foh")
        out[order] = signal.lfilter(np.ravel(numd), dend, u, axis=0)
    return out


def _soft_limit(v: np.ndarray, limit: float) -> np.ndarray:
    return limit * np.tanh(v / limit)


def _rate_limit(x: np.ndarray, rate: float, dt: float) -> np.ndarray:
    """Each column of ``x`` (N, k) followed at most ``rate`` per second, from rest at 0."""
    step = rate * dt
    y = np.empty_like(x)
    for j in range(x.shape[1]):  # plain floats: this loop is sequential by nature
        prev, col, out = 0.0, x[:, j].tolist(), []
        for v in col:
            prev += min(max(v - prev, -step), step)
            out.append(prev)
        y[:, j] = out
    return y


def _derivatives(y: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Central differences (one-sided at the ends) of the columns of ``y`` (N, k)."""
    yd = np.gradient(y, dt, axis=0, edge_order=2)
    return yd, np.gradient(yd, dt, axis=0, edge_order=2)


# ----------------------------------------------------------------------------- washout
def washout(vehicle: VehicleMotion, c: Cueing) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The head's motion (N, 6): ``X, Xdot, Xddot`` = [x, y, z displacement m, roll,
    pitch, yaw rad] and derivatives, by the classical washout (module docstring)."""
    dt = vehicle.dt
    f, w = vehicle.specific_force, vehicle.angular_velocity
    u = _soft_limit(c.translational_scale * (f - np.array([0.0, 0.0, G0])), c.translational_limit)
    pos = _response(*translational_filter(c), u, dt)                      # (3, N, 3)
    lp = _response(*tilt_filter(c), _soft_limit(c.translational_scale * f[:, :2], c.translational_limit), dt)[0]
    target = np.column_stack([np.arcsin(np.clip(lp[:, 1] / G0, -1, 1)),     # roll from f_y
                              -np.arcsin(np.clip(lp[:, 0] / G0, -1, 1))])   # pitch from f_x
    tilt = _rate_limit(np.clip(target, -c.tilt_limit, c.tilt_limit), c.tilt_rate_limit, dt)
    tilt_d, tilt_dd = _derivatives(tilt, dt)
    rot = _response(*rotational_filter(c), c.rotational_scale * w, dt)     # (3, N, 3)
    X = np.hstack([pos[0], rot[0]])
    Xd = np.hstack([pos[1], rot[1]])
    Xdd = np.hstack([pos[2], rot[2]])
    X[:, 3:5] += tilt
    Xd[:, 3:5] += tilt_d
    Xdd[:, 3:5] += tilt_dd
    return X, Xd, Xdd


def felt_motion(X, Xdot, Xddot) -> tuple[np.ndarray, np.ndarray]:
    """What an occupant at the head point feels: specific force ``R^T (a - g)`` (N, 3)
    m/s^2 and angular velocity ``R^T E eta_dot`` (N, 3) rad/s, in the platform frame;
    ``X`` etc. (N, 6) the head's motion (not the platform origin's)."""
    X, Xdot, Xddot = (np.asarray(v, dtype=float) for v in (X, Xdot, Xddot))
    R = rotation_matrices(X[:, 3:])
    a = Xddot[:, :3] - np.array([0.0, 0.0, -G0])
    f = np.einsum("nji,nj->ni", R, a)
    omega = np.einsum("nij,nj->ni", euler_rate_matrix(X[:, 3:]), Xdot[:, 3:])
    return f, np.einsum("nji,nj->ni", R, omega)


@dataclass(frozen=True, eq=False)
class CueResult:
    """A cued trajectory and how well it cues.

    ``trajectory``: the platform origin's motion; ``head``: the head's (MRP's) X, Xdot,
    Xddot (N, 6 each); ``felt_force``, ``felt_rate`` (N, 3): what the occupant feels;
    ``force_error``, ``rate_error`` (N, 3): felt minus the vehicle's; ``scale_factor``:
    the factor on both channel scales that kept the motion inside the workspace (1 = as
    configured); ``cueing``: the parameters used (scales included).
    """

    trajectory: Trajectory
    head: tuple[np.ndarray, np.ndarray, np.ndarray]
    felt_force: np.ndarray
    felt_rate: np.ndarray
    force_error: np.ndarray
    rate_error: np.ndarray
    scale_factor: float
    cueing: Cueing

    def summary(self) -> dict[str, object]:
        """RMS and largest cue errors per axis (m/s^2, rad/s), the scale factor."""
        rms = lambda e: np.sqrt(np.mean(e ** 2, axis=0)).tolist()  # noqa: E731
        return {"force_error_rms": rms(self.force_error),
                "force_error_max": np.abs(self.force_error).max(axis=0).tolist(),
                "rate_error_rms": rms(self.rate_error),
                "rate_error_max": np.abs(self.rate_error).max(axis=0).tolist(),
                "scale_factor": self.scale_factor}


def _inside_test(params: RobotParams):
    """``inside(X_head, X_platform)``: every head pose inside the workspace ranges, every
    leg inside its stroke (the ranges and the machine's arrays built once)."""
    ranges = np.array([params.workspace.limits(d).range for d in DOF_NAMES]) * (1 + 1e-9)
    mech = mechanism(params, params.uses_pwcs())

    def inside(X: np.ndarray, Xp: np.ndarray) -> bool:
        if np.any(np.abs(X) > ranges):
            return False
        _, lengths, _ = leg_vectors(mech, Xp)
        return not stroke_violations(mech, lengths).any()

    return inside


def _cue_at(vehicle: VehicleMotion, params: RobotParams, c: Cueing, name: str):
    X, Xd, Xdd = washout(vehicle, c)
    head = Trajectory(vehicle.times - vehicle.times[0], X, Xd, Xdd, name)
    return head, about_point(head, params.workspace.mrp)


def cue(vehicle: VehicleMotion, params: RobotParams, *, name: str | None = None,
        fit_workspace: bool = True, iterations: int = 14) -> CueResult:
    """Cue ``vehicle`` onto the machine of ``params`` (its ``[cueing]`` parameters, its
    workspace and MRP). With ``fit_workspace``, the channel scales are reduced together
    (bisection on a common factor in (0, 1]) until the motion stays inside the workspace
    ranges and the legs' strokes; TrajectoryError if even a tiny factor does not."""
    params.require("workspace", purpose="motion cueing (the head point and the ranges)")
    c0 = params.cueing
    name = name or f"cued {vehicle.name}"
    scaled = lambda k: replace(c0, translational_scale=k * c0.translational_scale,  # noqa: E731
                               rotational_scale=k * c0.rotational_scale)
    factor = 1.0
    head, traj = _cue_at(vehicle, params, c0, name)
    inside = _inside_test(params)
    if fit_workspace and not inside(head.X, traj.X):
        lo, hi = 0.0, 1.0
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            h, t = _cue_at(vehicle, params, scaled(mid), name)
            if inside(h.X, t.X):
                lo = mid
            else:
                hi = mid
        if lo == 0.0:
            raise TrajectoryError(f"cue: {vehicle.name!r} leaves the workspace at any scale "
                                  "(the tilt alone? lower [cueing] tilt_limit_deg)")
        factor = lo
        head, traj = _cue_at(vehicle, params, scaled(lo), name)
    traj = Trajectory(traj.times, traj.X, traj.Xdot, traj.Xddot, name,
                      (f"classical washout of {vehicle.name}, channel scales x{factor:.4g}",))
    felt_f, felt_w = felt_motion(head.X, head.Xdot, head.Xddot)
    return CueResult(traj, (head.X, head.Xdot, head.Xddot), felt_f, felt_w,
                     felt_f - vehicle.specific_force, felt_w - vehicle.angular_velocity,
                     factor, scaled(factor))
