"""Tests of stewart_pin.trajectory: profiles, standard trajectories, MRP, CSV I/O, grid."""

from __future__ import annotations

import math
import os
import warnings
from itertools import product

import numpy as np
import pytest

from stewart_pin.errors import FileError, TrajectoryError
from stewart_pin.kinematics import rotation_matrices
from stewart_pin.params import DOF_NAMES, DofLimits, Workspace
from stewart_pin.trajectory import (
    CSV_COLUMNS,
    DerivedDerivativesWarning,
    Trajectory,
    about_point,
    read_trajectory,
    resolve_trajectory,
    rest_to_rest_profile,
    standard_trajectories,
    standard_trajectory,
    workspace_grid,
    write_trajectory,
)

D = math.radians
# method section 6, Table 2
TABLE = {
    "surge": DofLimits(0.35, 0.6, 4.0),
    "sway": DofLimits(0.35, 0.6, 4.0),
    "heave": DofLimits(0.35, 0.5, 3.4),
    "roll": DofLimits(D(16), D(25), D(200)),
    "pitch": DofLimits(D(15), D(25), D(200)),
    "yaw": DofLimits(D(25), D(32), D(220)),
}


def make_workspace(mrp=(0.0, 0.0, 0.0)) -> Workspace:
    return Workspace(mrp=np.array(mrp, dtype=float), **TABLE)


@pytest.fixture(scope="module")
def standard():
    return standard_trajectories(make_workspace())


# ----------------------------------------------------------------------------- profile
def test_profile_trapezoid_closed_form():
    p = rest_to_rest_profile(0.35, 0.6, 4.0)
    assert not p.triangular
    assert p.accel_time == pytest.approx(0.15, abs=1e-15)
    assert p.cruise_time == pytest.approx((0.35 - 0.09) / 0.6, abs=1e-15)
    assert p.duration == pytest.approx(0.3 + 0.26 / 0.6, abs=1e-15)
    pos, vel, acc = p.evaluate(np.array([-1.0, 0.0, 0.1, 0.3, p.duration - 0.05, p.duration, 9.0]))
    np.testing.assert_allclose(pos, [0, 0, 0.02, 0.045 + 0.6 * 0.15, 0.35 - 0.005, 0.35, 0.35], atol=1e-15)
    np.testing.assert_allclose(vel, [0, 0, 0.4, 0.6, 0.2, 0, 0], atol=1e-14)
    np.testing.assert_array_equal(acc, [0, 4, 4, 0, -4, 0, 0])
    # negative distance mirrors
    q = rest_to_rest_profile(-0.35, 0.6, 4.0)
    t = np.linspace(0, p.duration, 101)
    for a, b in zip(p.evaluate(t), q.evaluate(t)):
        np.testing.assert_array_equal(a, -b)


def test_profile_triangular():
    p = rest_to_rest_profile(0.05, 0.6, 4.0)  # 0.05 < 0.36 / 4
    assert p.triangular and p.cruise_time == 0.0
    assert p.peak_velocity == pytest.approx(math.sqrt(0.05 * 4.0), rel=1e-15)
    assert p.peak_velocity < 0.6
    pos, vel, _ = p.evaluate(np.array([p.accel_time, p.duration]))
    assert pos[0] == pytest.approx(0.025, abs=1e-16)
    assert vel[0] == pytest.approx(p.peak_velocity, abs=1e-15)
    assert pos[1] == 0.05


def test_profile_rejects_bad_limits():
    with pytest.raises(TrajectoryError, match="v_max and a_max must be > 0"):
        rest_to_rest_profile(1.0, 0.0, 1.0)
    with pytest.raises(TrajectoryError, match="profile: distance: must be a finite number"):
        rest_to_rest_profile(float("nan"), 1.0, 1.0)


# ----------------------------------------------------------------------------- standard
def test_standard_order_and_names(standard):
    assert list(standard) == list(DOF_NAMES)
    assert [t.name for t in standard.values()] == list(DOF_NAMES)


@pytest.mark.parametrize("dof", DOF_NAMES)
def test_standard_trajectory_limits(standard, dof):
    tr = standard[dof]
    lim = TABLE[dof]
    i = DOF_NAMES.index(dof)
    q, qd, qdd = tr.X[:, i], tr.Xdot[:, i], tr.Xddot[:, i]
    assert abs(q.max() - lim.range) <= 1e-12
    assert abs(q.min() + lim.range) <= 1e-12
    assert abs(np.abs(qd).max() - lim.max_velocity) <= 1e-12
    assert abs(np.abs(qdd).max() - lim.max_acceleration) <= 1e-12
    for k in (0, -1):
        assert abs(q[k]) <= 1e-12 and abs(qd[k]) <= 1e-12
    assert tr.Xddot[-1, i] == 0.0
    others = [j for j in range(6) if j != i]
    for arr in (tr.X, tr.Xdot, tr.Xddot):
        assert np.all(arr[:, others] == 0.0)
    # uniform grid, dt <= 1/sample_rate, 4 equal segments on the grid
    dt = np.diff(tr.times)
    assert dt.max() <= 1e-3 + 1e-15
    np.testing.assert_allclose(dt, dt[0], rtol=1e-9)
    assert (tr.n_samples - 1) % 4 == 0
    m = (tr.n_samples - 1) // 4
    np.testing.assert_allclose(q[[0, m, 2 * m, 3 * m, 4 * m]],
                               [0, lim.range, 0, -lim.range, 0], atol=1e-15)
    assert "trapezoidal" in tr.notes[0]
    assert not any("v_max not reached" in n for n in tr.notes)


@pytest.mark.parametrize("dof", ["surge", "roll"])
def test_standard_trajectory_derivatives_match_finite_differences(dof):
    tr = standard_trajectory(dof, TABLE[dof], sample_rate=10000.0)
    i = DOF_NAMES.index(dof)
    t, q, qd, qdd = tr.times, tr.X[:, i], tr.Xdot[:, i], tr.Xddot[:, i]
    h = t[2:] - t[:-2]
    fd_vel = (q[2:] - q[:-2]) / h
    fd_acc = (qd[2:] - qd[:-2]) / h
    a = TABLE[dof].max_acceleration
    dt = t[1] - t[0]
    # everywhere: within one step's worth of acceleration change
    assert np.abs(fd_vel - qd[1:-1]).max() <= a * dt
    assert np.abs(fd_acc - qdd[1:-1]).max() <= a * (1 + 1e-9)
    # away from the acceleration jumps the profile is exactly quadratic: FD is exact
    smooth = (qdd[:-2] == qdd[1:-1]) & (qdd[1:-1] == qdd[2:])
    assert smooth.mean() > 0.99
    assert np.abs(fd_vel - qd[1:-1])[smooth].max() <= 1e-8
    assert np.abs(fd_acc - qdd[1:-1])[smooth].max() <= 1e-6 * a
    # position is C1: no jumps larger than v_max dt
    assert np.abs(np.diff(q)).max() <= TABLE[dof].max_velocity * dt * (1 + 1e-9)


def test_standard_trajectory_triangular_flagged():
    lim = DofLimits(0.05, 0.6, 4.0)
    tr = standard_trajectory("sway", lim)
    assert any("triangular profile, v_max not reached" in n for n in tr.notes)
    peak = math.sqrt(0.05 * 4.0)
    assert np.abs(tr.Xdot[:, 1]).max() <= peak + 1e-12
    assert np.abs(tr.Xdot[:, 1]).max() == pytest.approx(peak, rel=1e-3)
    assert peak < lim.max_velocity
    assert abs(tr.X[:, 1].max() - 0.05) <= 1e-15


def test_standard_trajectory_validation():
    with pytest.raises(TrajectoryError, match="unknown degree of freedom 'spin'; allowed: surge, sway, heave, roll, pitch, yaw"):
        standard_trajectory("spin", TABLE["roll"])
    for bad in (0.0, -5.0, float("inf"), float("nan")):
        with pytest.raises(TrajectoryError, match="sample_rate: must be a finite number > 0"):
            standard_trajectory("roll", TABLE["roll"], sample_rate=bad)
    with pytest.raises(TrajectoryError, match="workspace.roll.range: must be a finite number > 0"):
        standard_trajectory("roll", DofLimits(0.0, 1.0, 1.0))


def test_standard_trajectory_low_sample_rate_grid_contains_boundaries():
    tr = standard_trajectory("heave", TABLE["heave"], sample_rate=3.0)
    m = math.ceil(rest_to_rest_profile(0.35, 0.5, 3.4).duration * 3.0)
    assert tr.n_samples == 4 * m + 1
    np.testing.assert_allclose(tr.X[::m, 2], [0, 0.35, 0, -0.35, 0], atol=1e-15)


# ----------------------------------------------------------------------------- MRP
def _random_rotation_trajectory(rng, times):
    """Smooth sines in all six coordinates with exact derivatives."""
    amp = rng.uniform(0.1, 0.4, 6)
    freq = rng.uniform(0.5, 2.0, 6) * 2 * np.pi
    phase = rng.uniform(0, 2 * np.pi, 6)
    arg = freq * times[:, None] + phase
    X = amp * np.sin(arg)
    Xdot = amp * freq * np.cos(arg)
    Xddot = -amp * freq**2 * np.sin(arg)
    return Trajectory(times, X, Xdot, Xddot, "random", ())


def test_about_point_general_rotation():
    rng = np.random.default_rng(20240611)
    dt = 1e-4
    times = np.arange(0.0, 1.0 + dt / 2, dt)
    mrp_traj = _random_rotation_trajectory(rng, times)
    m = rng.uniform(-1.0, 1.0, 3)
    out = about_point(mrp_traj, m)
    np.testing.assert_array_equal(out.X[:, 3:], mrp_traj.X[:, 3:])
    np.testing.assert_array_equal(out.Xdot[:, 3:], mrp_traj.Xdot[:, 3:])
    np.testing.assert_array_equal(out.Xddot[:, 3:], mrp_traj.Xddot[:, 3:])
    P_home = np.array([0.0, 0.0, 1.7])
    R = rotation_matrices(out.X[:, 3:])
    mrp_world = P_home + out.X[:, :3] + R @ m
    np.testing.assert_allclose(mrp_world, P_home + m + mrp_traj.X[:, :3], atol=1e-14)
    P, Pd, Pdd = out.X[:, :3], out.Xdot[:, :3], out.Xddot[:, :3]
    fd_vel = (P[2:] - P[:-2]) / (2 * dt)
    fd_acc = (Pd[2:] - Pd[:-2]) / (2 * dt)
    scale_v = np.abs(Pd).max()
    scale_a = np.abs(Pdd).max()
    assert np.abs(fd_vel - Pd[1:-1]).max() <= 1e-6 * scale_v
    assert np.abs(fd_acc - Pdd[1:-1]).max() <= 1e-6 * scale_a
    # the MRP's derivatives are the given ones
    assert any("motion reference point" in n for n in out.notes)


def test_about_point_zero_mrp_is_identity():
    tr = standard_trajectory("roll", TABLE["roll"])
    assert about_point(tr, np.zeros(3)) is tr
    assert about_point(tr, None) is tr
    with pytest.raises(TrajectoryError, match="mrp: must be 3 finite numbers"):
        about_point(tr, [0.0, 1.0])


def test_standard_roll_about_raised_mrp():
    h = 1.0
    tr = standard_trajectory("roll", TABLE["roll"], mrp=[0.0, 0.0, h])
    phi = tr.X[:, 3]
    # (I - Rx(phi)) [0, 0, h] = [0, h sin phi, h (1 - cos phi)]
    np.testing.assert_allclose(tr.X[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(tr.X[:, 1], h * np.sin(phi), atol=1e-14)
    np.testing.assert_allclose(tr.X[:, 2], h * (1 - np.cos(phi)), atol=1e-14)
    np.testing.assert_allclose(tr.Xdot[:, 1], h * np.cos(phi) * tr.Xdot[:, 3], atol=1e-14)
    assert tr.X[:, 1].max() == pytest.approx(math.sin(D(16)), abs=1e-12)
    # translations are unaffected by the MRP
    surge = standard_trajectory("surge", TABLE["surge"], mrp=[0.3, -0.2, 1.0])
    np.testing.assert_array_equal(surge.X, standard_trajectory("surge", TABLE["surge"]).X)


# ----------------------------------------------------------------------------- record
def test_trajectory_record_validation_and_helpers():
    t = np.array([0.0, 0.5, 1.0])
    z = np.zeros((3, 6))
    tr = Trajectory(t, z, z, z, "ok", ["a note"])
    assert tr.notes == ("a note",)
    assert tr.duration == 1.0 and tr.n_samples == 3 and tr.sample_rate == 2.0
    assert Trajectory(np.array([0.0, 0.1, 0.3]), z, z, z).sample_rate is None
    with pytest.raises(ValueError):
        tr.X[0, 0] = 1.0  # read-only
    bad = z.copy()
    bad[1, 4] = np.nan
    with pytest.raises(TrajectoryError, match=r"Xdot row 2, column pitch_dot is nan"):
        Trajectory(t, z, bad, z, "t1")
    with pytest.raises(TrajectoryError, match=r"times must be strictly increasing; row 3 has t = 0.5"):
        Trajectory(np.array([0.0, 0.5, 0.5]), z, z, z)
    with pytest.raises(TrajectoryError, match=r"X must have shape \(3, 6\)"):
        Trajectory(t, np.zeros((3, 5)), z, z)
    with pytest.raises(TrajectoryError, match="at least 2 samples, got 1"):
        Trajectory(t[:1], z[:1], z[:1], z[:1])
    with pytest.raises(TrajectoryError, match=r"times row 2 is inf"):
        Trajectory(np.array([0.0, np.inf, 2.0]), z, z, z)
    rest = Trajectory.at_rest(np.ones((4, 6)))
    np.testing.assert_array_equal(rest.times, [0, 1, 2, 3])
    assert not rest.Xdot.any() and not rest.Xddot.any()


# ----------------------------------------------------------------------------- CSV
def test_csv_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.001, 0.01, 50))
    tr = Trajectory(times, rng.normal(size=(50, 6)), rng.normal(size=(50, 6)),
                    rng.normal(size=(50, 6)) * 1e-7, "rt", ())
    path = write_trajectory(tr, tmp_path / "rt.csv")
    assert path.read_text().splitlines()[0] == ",".join(CSV_COLUMNS)
    assert len(CSV_COLUMNS) == 19
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = read_trajectory(path)
    for a in ("times", "X", "Xdot", "Xddot"):
        np.testing.assert_array_equal(getattr(back, a), getattr(tr, a))
    assert back.name == "rt"
    # standard trajectory too
    std = standard_trajectory("yaw", TABLE["yaw"])
    back = read_trajectory(write_trajectory(std, tmp_path / "yaw.csv"))
    np.testing.assert_array_equal(back.Xddot, std.Xddot)
    assert [p.name for p in tmp_path.iterdir()] and not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_write_csv_atomic(tmp_path, monkeypatch):
    tr = standard_trajectory("pitch", TABLE["pitch"], sample_rate=50.0)
    target = tmp_path / "out.csv"
    target.write_text("old content\n")

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr("stewart_pin._tables.TableWriter.write", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        write_trajectory(tr, target)
    assert target.read_text() == "old content\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]
    monkeypatch.undo()
    with pytest.raises(TrajectoryError, match="does not exist"):
        write_trajectory(tr, tmp_path / "nodir" / "x.csv")


def _write(tmp_path, text, name="in.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_read_csv_derives_derivatives(tmp_path):
    w = 2 * np.pi * 0.5
    t = np.arange(401) / 100.0  # 100 Hz, 4 s
    phase = np.arange(6)
    X = 0.1 * np.sin(w * t[:, None] + phase)
    V = 0.1 * w * np.cos(w * t[:, None] + phase)
    A = -w * w * X
    p = tmp_path / "smooth.csv"
    with open(p, "w") as fh:
        fh.write("t,x,y,z,roll,pitch,yaw\n")
        np.savetxt(fh, np.column_stack([t, X]), fmt="%.17g", delimiter=",")
    with pytest.warns(DerivedDerivativesWarning, match=r"derived: velocity .* quintic .*; acceleration"):
        tr = read_trajectory(p)
    # stated accuracy (read_trajectory docstring): ~3e-9 / 5e-7 relative, with margin
    assert np.abs(tr.Xdot - V).max() <= 5e-9 * 0.1 * w
    assert np.abs(tr.Xddot - A).max() <= 1e-6 * 0.1 * w * w
    assert any(n.startswith("derived") for n in tr.notes)

    # velocity given, acceleration derived from it
    cols = ",".join(("t", "x", "y", "z", "roll", "pitch", "yaw",
                     "x_dot", "y_dot", "z_dot", "roll_dot", "pitch_dot", "yaw_dot"))
    p2 = tmp_path / "vel.csv"
    with open(p2, "w") as fh:
        fh.write(cols + "\n")
        np.savetxt(fh, np.column_stack([t, X, V]), fmt="%.17g", delimiter=",")
    with pytest.warns(DerivedDerivativesWarning, match="given velocities"):
        tr2 = read_trajectory(p2)
    np.testing.assert_array_equal(tr2.Xdot, V)
    assert np.abs(tr2.Xddot - A).max() <= 5e-9 * 0.1 * w * w


def test_read_csv_column_order_free_and_blank_lines(tmp_path):
    cols = list(CSV_COLUMNS)[::-1]
    rows = [[0.0] * 19, [1.0] * 19]
    text = ",".join(cols) + "\n\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tr = read_trajectory(_write(tmp_path, text))
    np.testing.assert_array_equal(tr.times, [0.0, 1.0])


HEADER = "t,x,y,z,roll,pitch,yaw"


def _rows(n, fmt=lambda i: f"{i * 0.1},0,0,0,0,0,0"):
    return "\n".join(fmt(i) for i in range(n)) + "\n"


@pytest.mark.parametrize("text, pattern", [
    ("", r"file is empty \(expected a header line t,x,y,z,roll,pitch,yaw\)"),
    (HEADER + ",speed\n" + _rows(8, lambda i: f"{i},0,0,0,0,0,0,1"),
     r"unknown column 'speed'; allowed: t, x, y, z, roll, pitch, yaw, x_dot,"),
    ("t,x,y,z,roll,pitch\n" + _rows(8, lambda i: f"{i},0,0,0,0,0"),
     r"missing required column yaw \(required: t, x, y, z, roll, pitch, yaw\)"),
    (HEADER + ",x_dot,y_dot\n" + _rows(8, lambda i: f"{i},0,0,0,0,0,0,0,0"),
     r"incomplete velocity columns: has x_dot, y_dot but lacks z_dot, roll_dot, pitch_dot, yaw_dot"),
    (HEADER + "\n" + _rows(8, lambda i: f"{i},0,0,{'nan' if i == 4 else 0},0,0,0"),
     r"row 5 \(line 6\), column z: nan is not finite"),
    (HEADER + "\n" + _rows(8, lambda i: f"{i},0,0,0,0,{'inf' if i == 2 else 0},0"),
     r"row 3 \(line 4\), column pitch: inf is not finite"),
    (HEADER + "\n" + _rows(8, lambda i: f"{i},0,{'abc' if i == 1 else 0},0,0,0,0"),
     r"row 2 \(line 3\), column y: not a number: 'abc'"),
    (HEADER + "\n" + _rows(8, lambda i: f"{i if i != 6 else 4},0,0,0,0,0,0"),
     r"t must be strictly increasing; row 7 has t = 4.0 after t = 5.0 at row 6"),
    (HEADER + "\n" + _rows(8, lambda i: f"{i},0,0,0"),
     r"row 1 \(line 2\) has 4 cells, the header has 7"),
    (HEADER + "\n" + _rows(5),
     r"has 5 data rows, needs at least 6 to derive the velocity and acceleration by a quintic spline"),
    (",".join(CSV_COLUMNS) + "\n" + _rows(1, lambda i: ",".join(["0"] * 19)),
     r"has 1 data rows, needs at least 2$"),
    (HEADER + ",t\n" + _rows(8, lambda i: f"{i},0,0,0,0,0,0,{i}"), r"duplicate column 't'"),
])
def test_read_csv_rejects(tmp_path, text, pattern):
    path = _write(tmp_path, text)
    with pytest.raises(TrajectoryError, match=pattern) as info:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DerivedDerivativesWarning)
            read_trajectory(path)
    assert str(path) in str(info.value)


def test_read_csv_missing_file(tmp_path):
    with pytest.raises(FileError, match=r"nope.csv'?: file not found"):
        read_trajectory(tmp_path / "nope.csv")


# ----------------------------------------------------------------------------- grid
def test_workspace_grid():
    ws = make_workspace()
    grid = workspace_grid(ws)
    assert grid.shape == (729, 6)
    ranges = np.array([TABLE[d].range for d in DOF_NAMES])
    assert len({tuple(r) for r in grid}) == 729
    rows = {tuple(r) for r in grid}
    for signs in product((-1.0, 1.0), repeat=6):
        assert tuple(np.array(signs) * ranges) in rows
    assert (0.0,) * 6 in rows
    assert np.all(np.abs(grid) <= ranges)
    assert workspace_grid(ws, 2).shape == (64, 6)
    with pytest.raises(TrajectoryError, match="points_per_axis: must be an integer >= 2"):
        workspace_grid(ws, 1)


def test_workspace_grid_with_mrp():
    m = np.array([0.1, -0.2, 1.0])
    grid = workspace_grid(make_workspace(m))
    plain = workspace_grid(make_workspace())
    np.testing.assert_array_equal(grid[:, 3:], plain[:, 3:])
    R = rotation_matrices(grid[:, 3:])
    # the MRP's displacement is the plain grid value
    np.testing.assert_allclose(grid[:, :3] + R @ m - m, plain[:, :3], atol=1e-15)
    assert (0.0,) * 6 in {tuple(r) for r in grid}


# ----------------------------------------------------------------------------- resolve
def test_resolve_trajectory(tmp_path):
    ws = make_workspace([0.0, 0.0, 0.5])
    tr = resolve_trajectory("pitch", ws, sample_rate=200.0)
    np.testing.assert_array_equal(tr.X, standard_trajectory("pitch", TABLE["pitch"], 200.0, ws.mrp).X)
    assert np.abs(tr.X[:, 0]).max() > 0.1  # pitching about the raised MRP moves x
    path = write_trajectory(tr, tmp_path / "p.csv")
    np.testing.assert_array_equal(resolve_trajectory(str(path), ws).X, tr.X)
    with pytest.raises(TrajectoryError) as info:
        resolve_trajectory("foo", ws)
    assert str(info.value) == ("trajectory: 'foo' is neither a standard trajectory "
                               "(surge, sway, heave, roll, pitch, yaw) nor an existing CSV file")
    assert os.path.isfile(path)
