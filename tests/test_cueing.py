"""Motion cueing: each washout channel against its transfer function evaluated by
scipy.signal (continuous-time lsim), the steady tilt of a sustained specific force, the
rate limit, the cue error vanishing as the high-pass cut-offs drop, and the CLI on the
shipped vehicle log (a trajectory `check` accepts)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

import stewart_pin
from stewart_pin.cli import main
from stewart_pin.cueing import (G0, VehicleMotion, cue, felt_motion, read_vehicle, rotational_filter,
                                tilt_filter, translational_filter, washout)
from stewart_pin.errors import TrajectoryError
from stewart_pin.params import Cueing

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT / "docs" / "data" / "car_lane_change_brake_turn.csv"
DT = 0.01
T = np.arange(0.0, 20.0 + DT / 2, DT)
C = Cueing(translational_limit=1e3)  # a limit far above the inputs: the channels are linear


def _vehicle(f=None, w=None) -> VehicleMotion:
    f0 = np.tile([0.0, 0.0, G0], (len(T), 1)) if f is None else f
    return VehicleMotion(T, f0, np.zeros((len(T), 3)) if w is None else w)


def _lsim(tf, u, order=0):
    """Continuous-time response of s^order num/den to u (linear between samples)."""
    num, den = tf
    return signal.lsim((np.polymul(num, [1.0] + [0.0] * order), den), u, T)[1]


def _ramp_step(amplitude, t0=1.0):
    return amplitude * np.clip((T - t0) / 0.5, 0.0, 1.0)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("kind", ["step", "sine"])
def test_translational_channel_is_its_transfer_function(axis, kind):
    u = _ramp_step(0.3) if kind == "step" else 0.3 * np.sin(2.0 * T)
    f = np.tile([0.0, 0.0, G0], (len(T), 1))
    f[:, axis] += u
    X, Xd, Xdd = washout(_vehicle(f), replace(C, tilt_cutoff=1e-6))  # no tilt: the channel alone
    s = C.translational_scale
    for order, got in enumerate((X, Xd, Xdd)):
        ref = _lsim(translational_filter(C), s * u, order)
        np.testing.assert_allclose(got[:, axis], ref, atol=1e-9 * max(1.0, np.abs(ref).max()))


@pytest.mark.parametrize("kind", ["step", "sine"])
def test_rotational_channel_is_its_transfer_function(kind):
    w = np.zeros((len(T), 3))
    w[:, 2] = _ramp_step(0.2) if kind == "step" else 0.2 * np.sin(1.5 * T)
    X, Xd, Xdd = washout(_vehicle(w=w), C)
    ref = [_lsim(rotational_filter(C), C.rotational_scale * w[:, 2], k) for k in (0, 1)]
    np.testing.assert_allclose(X[:, 5], ref[0], atol=1e-10)
    np.testing.assert_allclose(Xd[:, 5], ref[1], atol=1e-10)
    # the angular acceleration is the central difference of the exact rate: O(dt^2)
    exact = np.gradient(ref[1], DT)
    assert np.abs(Xdd[2:-2, 5] - exact[2:-2]).max() < 1e-9 + 1e-3 * np.abs(exact).max()


def test_tilt_channel_is_its_low_pass_below_the_rate_limit():
    u = _ramp_step(0.4)  # small: the tilt rate stays below 3 deg/s
    f = np.tile([0.0, 0.0, G0], (len(T), 1))
    f[:, 0] += u
    X, _, _ = washout(_vehicle(f), C)
    lp = _lsim(tilt_filter(C), C.translational_scale * u)
    np.testing.assert_allclose(X[:, 4], -np.arcsin(lp / G0), atol=1e-10)
    assert np.abs(np.diff(X[:, 4])).max() < C.tilt_rate_limit * DT


def test_sustained_specific_force_ends_as_a_steady_tilt():
    """1 m/s^2 forward for 20 s: the translation washes out, the platform pitches
    nose-up so gravity presses the occupant back with the scaled 0.5 m/s^2, the rate
    never above the limit."""
    f = np.tile([0.0, 0.0, G0], (len(T), 1))
    f[:, 0] += _ramp_step(1.0)
    X, Xd, Xdd = washout(_vehicle(f), C)
    assert X[-1, 4] == pytest.approx(-math.asin(0.5 / G0), rel=1e-3)
    assert abs(X[-1, 0]) < 0.01 and abs(Xd[-1, 0]) < 0.01
    assert np.abs(np.diff(X[:, 4])).max() <= C.tilt_rate_limit * DT * (1 + 1e-12)
    felt, _ = felt_motion(X, Xd, Xdd)
    assert felt[-1, 0] == pytest.approx(0.5, rel=1e-2)


def test_cue_error_of_a_sine_vanishes_as_the_high_pass_cutoffs_drop():
    """Scale 1, no tilt: a 1 Hz surge cue is felt ever more exactly as the
    translational high-pass cut-offs drop (measured over the last 5 s)."""
    a = 0.5 * np.cos(2 * math.pi * T) * np.clip(T / 2.0, 0, 1)
    f = np.tile([0.0, 0.0, G0], (len(T), 1))
    f[:, 0] += a
    errors = []
    for cut in (2.5, 0.5, 0.1, 0.02):
        c = replace(C, translational_scale=1.0, translational_cutoff=cut, translational_washout=cut / 10,
                    tilt_cutoff=1e-6)
        X, Xd, Xdd = washout(_vehicle(f), c)
        felt, _ = felt_motion(X, Xd, Xdd)
        errors.append(np.sqrt(np.mean((felt[-500:, 0] - f[-500:, 0]) ** 2)))
        assert np.abs(X[:, 0]).max() < 0.35  # inside the FUM's surge range
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 0.02 * errors[0]


def test_cue_keeps_the_motion_inside_the_workspace():
    """A violent log: the scales are reduced until every pose is in range and stroke."""
    f = np.tile([0.0, 0.0, G0], (len(T), 1))
    f[:, 1] += 6.0 * np.sin(0.8 * T)
    params = stewart_pin.load_params()
    res = cue(_vehicle(f), params)
    assert 0 < res.scale_factor < 1
    head = res.head[0]
    assert np.abs(head[:, 1]).max() <= params.workspace.sway.range * (1 + 1e-9)
    assert res.cueing.translational_scale == pytest.approx(res.scale_factor * params.cueing.translational_scale)


def test_vehicle_input_is_checked(tmp_path):
    with pytest.raises(TrajectoryError, match="uniformly sampled"):
        VehicleMotion(np.array([0.0, 0.1, 0.3]), np.zeros((3, 3)), np.zeros((3, 3)))
    bad = tmp_path / "v.csv"
    bad.write_text("t,fx,fy,fz,wx,wy\n0,0,0,9.81,0,0\n")
    with pytest.raises(TrajectoryError, match="missing wz"):
        read_vehicle(bad)


def test_shipped_vehicle_log_is_current(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "log.csv"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_vehicle_log.py"), "--out", str(out)],
                   check=True, capture_output=True)
    new, shipped = out.read_text().splitlines(), LOG.read_text().splitlines()
    assert new[0] == shipped[0] and len(new) == len(shipped)
    # equal to the printed digits; the integration's last bits differ between CPUs (values
    # of ~1e-16 m/s^2 that are zero in exact arithmetic)
    np.testing.assert_allclose(np.loadtxt(out, delimiter=",", skiprows=1),
                               np.loadtxt(LOG, delimiter=",", skiprows=1), rtol=1e-8, atol=1e-12)


def test_cli_cue_then_check_and_forces(tmp_path, capsys):
    traj = tmp_path / "cued.csv"
    assert main(["cue", "--vehicle", str(LOG), "--out", str(traj), "--plot", str(tmp_path / "c.png")]) == 0
    assert "cue error RMS" in capsys.readouterr().out
    assert (tmp_path / "c.png").stat().st_size > 20_000
    assert main(["check", "-t", str(traj)]) == 0
    assert main(["forces", "-t", str(traj), "--out", str(tmp_path / "f.csv")]) == 0
    assert main(["cue", "--vehicle", str(tmp_path / "none.csv"), "--out", str(traj)]) == 2


def test_the_ga_designs_on_a_cued_trajectory(tmp_path):
    """A cued drive cycle is a design trajectory like any other (a CSV with all columns)."""
    traj = tmp_path / "cued.csv"
    assert main(["cue", "--vehicle", str(LOG), "--out", str(traj)]) == 0
    res = stewart_pin.optimize(stewart_pin.load(), **stewart_pin.design.run_settings(trajectories=[str(traj)], seed=2, pop_size=8, generations=2, report=False))
    assert res.optimization_trajectories == ["cued"]  # the CSV file's name
    assert np.isfinite(res.cost) and res.cost > 0 and res.critical_ranking is None
