"""Leg stiffness and the natural modes (docs/modes.md): two routes that share no code
(the fused Newton-Euler kernel and Pinocchio's closed tree), a closed form, and a
free-vibration simulation of the nonlinear closed machine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import stewart_pin as sp
from stewart_pin.errors import ConfigError, KinematicsError
from stewart_pin.kinematics import jacobian_e, jacobian_x
from stewart_pin.modes import dominant_dofs, free_vibration, natural_modes, pneumatic_stiffness
from stewart_pin.params import load_params, params_from_dict, params_to_dict
from stewart_pin.pneumatics import gas_forces, gas_stiffness

from .factories import random_config

K_LEG = 2.0e8  # N/m


def fum_config(name: str = "fum", **legs) -> dict:
    raw = params_to_dict(load_params(name))
    raw["legs"].update({"axial_stiffness": K_LEG, **legs})
    return raw


@pytest.fixture(scope="module")
def fum():
    return sp.load(fum_config())


@pytest.fixture(scope="module")
def fum_gas():
    return sp.load(fum_config("fum_gas"))


def poses(seed: int, n: int, scale: float = 0.05) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-scale, scale, (n, 6))


def rel(a, b) -> float:
    return float(np.max(np.abs(a - b) / np.abs(b)))


# ----------------------------------------------------------------------------- stiffness
SCREW = {"screw_root_diameter": 0.034, "nut_stiffness": 1.2e9, "bearing_stiffness": 1.5e9,
         "screw_free_length_at_home": 0.9}
DRIVE = {"screw_lead": 0.02, "gear_ratio": 1.0, "efficiency_motoring": 0.9,
         "efficiency_braking": 0.9, "torque_constant": 1.5}


def test_axial_stiffness_is_read_and_constant():
    p = params_from_dict(fum_config())
    assert p.stiffness.source == "legs.axial_stiffness"
    np.testing.assert_array_equal(p.stiffness.at(np.full((2, 6), 2.5), np.full(6, 2.6)), K_LEG)


def test_screw_stiffness_follows_the_formula_and_the_leg_length():
    raw = params_to_dict(load_params())
    raw["drive"] = {**DRIVE, **SCREW}
    p = params_from_dict(raw)
    assert p.stiffness.source == "screw"
    home = np.full(6, 2.6)
    lengths = np.array([[2.6] * 6, [2.9] * 6])
    k = p.stiffness.at(lengths, home)
    for row, s in ((0, 0.9), (1, 1.2)):  # s = free length + (L - L_home)
        k_screw = 210e9 * math.pi * 0.034 ** 2 / 4 / s
        expected = 1 / (1 / k_screw + 1 / 1.2e9 + 1 / 1.5e9)
        assert k[row, 0] == pytest.approx(expected, rel=1e-12)
    assert k[1, 0] < k[0, 0]  # a longer loaded screw is softer
    raw["legs"]["axial_stiffness"] = 3e8  # the whole leg's value wins over the screw's
    assert params_from_dict(raw).stiffness.at(lengths, home)[0, 0] == 3e8


@pytest.mark.parametrize("change, message", [
    ({"legs": {"axial_stiffness": 0.0}}, "legs.axial_stiffness: must be > 0"),
    ({"legs": {"axial_stiffness": -1e8}}, "legs.axial_stiffness: must be > 0"),
    ({"drive": {**DRIVE, "nut_stiffness": 1.2e9}}, "drive.screw_root_diameter: missing"),
    ({"drive": {**DRIVE, **SCREW, "nut_stiffness": -1.0}}, "drive.nut_stiffness: must be > 0"),
])
def test_bad_stiffness_is_named(change, message):
    raw = params_to_dict(load_params())
    for table, values in change.items():
        raw.setdefault(table, {}).update(values)
    with pytest.raises(ConfigError, match=message.replace(".", r"\.")):
        params_from_dict(raw)


def test_gas_stiffness_is_minus_the_derivative_of_the_law():
    mech = sp.load("fum_gas").mechanism
    law = mech.gas
    L = np.array([[2.4, 2.5, 2.6], [2.7, 2.55, 2.45]])
    h = 1e-6
    fd = -(gas_forces(law, L + h, 0 * L) - gas_forces(law, L - h, 0 * L)) / (2 * h)
    assert rel(gas_stiffness(law, L), fd) < 1e-7
    assert np.all(pneumatic_stiffness(sp.load().mechanism, L) == 0.0)  # constant force


# ----------------------------------------------------------------------------- two routes
@pytest.mark.parametrize("name", ["fum", "fum_gas"])
def test_routes_agree_on_the_fum(name, fum, fum_gas):
    robot = fum if name == "fum" else fum_gas
    X = np.vstack([np.zeros(6), poses(1, 4)])
    a = natural_modes(robot, X, "analytic")
    b = natural_modes(robot, X, "pinocchio")
    assert rel(a.frequencies, b.frequencies) < 1e-8
    assert rel(a.static_forces, b.static_forces) < 1e-9
    assert np.all(np.diff(a.frequencies, axis=1) >= 0) and np.all(a.frequencies > 0)
    # the stiffness is the Hessian of a potential: symmetric (every force is conservative)
    K = a.stiffness
    assert np.max(np.abs(K - np.swapaxes(K, 1, 2))) < 1e-9 * np.max(np.abs(K))
    # the same frequencies with the other platform joint (they do not depend on coordinates)
    c = natural_modes(robot.variant(platform_joint="euler"), X, "pinocchio")
    assert rel(c.frequencies, a.frequencies) < 1e-8


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), pwcs=st.booleans(), k=st.sampled_from([3e5, 2e6, 2e8]))
def test_routes_agree_on_random_robots(seed, pwcs, k):
    cfg = random_config(seed, pwcs=pwcs)
    cfg["legs"]["axial_stiffness"] = k  # soft legs: gravity and the preloads' geometric stiffness count
    robot = sp.load(cfg)
    X = poses(seed, 2, 0.03)
    a = natural_modes(robot, X, "analytic")
    b = natural_modes(robot, X, "pinocchio")
    assert rel(a.frequencies, b.frequencies) < 1e-8


def test_mode_shapes_are_unit_twists_and_agree(fum):
    X = poses(3, 2)
    a = natural_modes(fum, X, "analytic")
    b = natural_modes(fum, X, "pinocchio")
    np.testing.assert_allclose(np.linalg.norm(a.shapes, axis=2), 1.0, rtol=1e-12)
    # distinct frequencies away from home: the same twist, same sign convention
    assert np.all(np.diff(a.frequencies, axis=1) > 1e-3)
    np.testing.assert_allclose(a.shapes, b.shapes, atol=1e-7)
    # each shape solves K x = w^2 M x in X coordinates
    for n in range(len(X)):
        for j in range(6):
            x = np.linalg.solve(jacobian_e(X[n:n + 1])[0], a.shapes[n, j])
            w2 = (2 * np.pi * a.frequencies[n, j]) ** 2
            r = a.stiffness[n] @ x - w2 * a.mass[n] @ x
            assert np.linalg.norm(r) < 1e-8 * np.linalg.norm(a.stiffness[n] @ x)


def test_closed_form_for_massless_legs_without_gravity():
    """No gravity, massless legs, no PWCS: no preload, so K = J_L^T k J_L and M is the
    load's rigid-body mass matrix; at home (J_E = I) ``M = [[m I, -m [c]x], [m [c]x, I_c - m [c]x^2]]``."""
    cfg = random_config(5, pwcs=False, massless_legs=True)
    cfg["gravity"] = [0.0, 0.0, 0.0]
    cfg["legs"]["axial_stiffness"] = K_LEG
    robot = sp.load(cfg)
    modes = natural_modes(robot, np.zeros((1, 6)))
    load = robot.params.moving_load
    c = load.com
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M = np.block([[load.mass * np.eye(3), -load.mass * cx],
                  [load.mass * cx, load.inertia - load.mass * cx @ cx]])
    J = jacobian_x(robot.mechanism, np.zeros((1, 6)))[0, :6]
    K = K_LEG * J.T @ J
    expected = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    assert rel(modes.frequencies[0], expected) < 1e-9
    np.testing.assert_allclose(modes.mass[0], M, rtol=0, atol=1e-9 * np.abs(M).max())


def test_reflected_drive_inertia_enters_both_routes():
    """The drive's m_eq: ``reflected_mass`` on the analytic route, ``model.armature`` of
    the six electric sliders on the Pinocchio route (what the drives issue sets)."""
    robot = sp.load(fum_config(), platform_joint="euler")
    X = poses(4, 2)
    before = natural_modes(robot, X, "analytic")
    m_eq = np.array([431.0, 431.0, 300.0, 300.0, 168.0, 168.0])
    model = robot.model
    try:
        for j, m in zip(robot.actuated_joint_ids, m_eq):
            model.armature[model.idx_vs[j]] = m
        b = natural_modes(robot, X, "pinocchio")
    finally:
        model.armature[:] = 0.0
    a = natural_modes(robot, X, "analytic", reflected_mass=m_eq)
    assert rel(a.frequencies, b.frequencies) < 1e-8
    assert np.all(a.frequencies < before.frequencies)  # more inertia, lower frequencies
    # M grows by exactly J_L^T diag(m_eq) J_L
    J = jacobian_x(robot.mechanism, X)[:, :6]
    added = np.swapaxes(J, 1, 2) @ (m_eq[:, None] * J)
    np.testing.assert_allclose(a.mass - before.mass, added, rtol=1e-9, atol=1e-9 * np.abs(added).max())


@pytest.mark.parametrize("name, mode", [("fum", 0), ("fum_gas", 5)])
def test_free_vibration_has_the_predicted_frequency(name, mode):
    """Release the nonlinear closed machine (Pinocchio constraintDynamics, springs for
    the electric legs) from a small displacement along a mode: the modal coordinate
    swings at the predicted frequency (within 0.5 %; measured ~1e-6 here). Seal
    friction is a damping (a velocity term), not in the undamped modes: off here."""
    cfg = fum_config(name)
    if "gas" in cfg["pwcs"]:
        cfg["pwcs"]["gas"].update(coulomb_friction=0.0, breakaway_friction=0.0, viscous_friction=0.0)
    robot = sp.load(cfg, platform_joint="euler")
    X0 = np.array([0.02, -0.01, 0.03, 0.05, -0.03, 0.02])
    m = natural_modes(robot, X0[None], "pinocchio")
    f = m.frequencies[0, mode]
    x = np.linalg.solve(jacobian_e(X0[None])[0], m.shapes[0, mode])
    fv = free_vibration(robot, X0, 1e-5 * x / np.abs(x).max(), duration=3 / f,
                        dt=1 / m.frequencies[0, -1] / 40)
    y = (fv.poses - X0) @ m.mass[0] @ x  # M-weighted: the other modes drop out
    s = np.sign(y)
    i = np.where(s[:-1] * s[1:] < 0)[0]
    crossings = fv.times[i] - y[i] * (fv.times[i + 1] - fv.times[i]) / (y[i + 1] - y[i])
    assert len(crossings) >= 4
    measured = 1.0 / (2.0 * np.mean(np.diff(crossings)))
    assert measured == pytest.approx(f, rel=5e-3)


# ----------------------------------------------------------------------------- bad input
def test_no_stiffness_is_named():
    with pytest.raises(ConfigError, match=r"legs\.axial_stiffness: computing the natural frequencies needs"):
        natural_modes(sp.load(), np.zeros((1, 6)))


def test_pose_outside_the_stroke_names_the_leg(fum):
    with pytest.raises(KinematicsError, match=r"leg \d at sample 1 is .* outside the stroke"):
        natural_modes(fum, [[0.0] * 6, [0, 0, 0.6, 0, 0, 0]])


def test_dominant_dofs_names():
    assert dominant_dofs([0.0, 0.5, 0.0, 0.9, 0.0, 0.1]) == "roll + sway"
    assert dominant_dofs([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]) == "heave"



# ----------------------------------------------------------------------------- commands
DRIVE_CONFIG = str(__import__("pathlib").Path(__file__).parents[1] / "docs" / "data" / "fum_drive.toml")


def test_modes_command_writes_the_contract(tmp_path, capsys):
    from stewart_pin.cli import main

    out = tmp_path / "m"
    assert main(["modes", "-c", DRIVE_CONFIG, "--pose", "0.02,0,0.01,0,0.05,0", "-t", "heave",
                 "--sample-rate", "100", "--out", str(out)]) == 0
    d = __import__("json").loads((out / "modes.json").read_text())
    robot = sp.load(DRIVE_CONFIG)
    expected = natural_modes(robot, [[0.02, 0, 0.01, 0, 0.05, 0]])
    np.testing.assert_allclose(d["frequencies"], expected.frequencies[0], rtol=1e-12)
    assert [s["mode"] for s in d["shapes"]] == [1, 2, 3, 4, 5, 6]
    assert all(abs(np.linalg.norm(s["twist"]) - 1) < 1e-12 for s in d["shapes"])
    assert d["stiffness_source"] == "screw"
    assert [t["name"] for t in d["trajectories"]] == ["home", "heave"]
    assert d["lowest_frequency"] == min(t["lowest_frequency"] for t in d["trajectories"])
    assert d["where"]["poses"] in ("home", "heave")
    assert d["limit"] == {"key": "limits.natural_frequency", "value": 15.0,
                          "margin": d["lowest_frequency"] - 15.0, "ok": True}
    assert (out / "modes.png").stat().st_size > 10_000
    assert "mode 1:" in capsys.readouterr().out


@pytest.mark.parametrize("argv, text", [
    (["modes", "--out", "{out}"], "legs.axial_stiffness: computing the natural frequencies needs"),
    (["modes", "-c", DRIVE_CONFIG, "--pose", "0,0,0.7,0,0,0", "--out", "{out}"],
     "--pose: outside the workspace: stroke ="),
    (["modes", "-c", DRIVE_CONFIG, "--pose", "0,0,0,0,0,0.6", "--out", "{out}"],
     "--pose: outside the workspace: stroke ="),
    (["modes", "-c", DRIVE_CONFIG, "--pose", "0,0,0", "--out", "{out}"], "six finite numbers"),
    (["view", "-c", DRIVE_CONFIG, "--mode", "7", "--html", "{out}.html"], "a mode number 1..6"),
    (["view", "-c", DRIVE_CONFIG, "--mode", "0", "--html", "{out}.html"], "a mode number 1..6"),
])
def test_modes_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, argv, text):
    from stewart_pin.cli import main

    out = tmp_path / "m"
    assert main([a.replace("{out}", str(out)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_check_reports_the_natural_frequency_and_its_limit(tmp_path, capsys):
    from stewart_pin.cli import main

    raw = __import__("tomllib").loads(open(DRIVE_CONFIG).read())
    args = ["check", "-t", "heave", "--sample-rate", "100", "--json", str(tmp_path / "c.json")]
    assert main(args[:1] + ["-c", DRIVE_CONFIG] + args[1:]) == 0
    nf = __import__("json").loads((tmp_path / "c.json").read_text())["natural_frequency"]
    assert nf["ok"] and nf["limit"] == 15.0 and nf["poses"] == 1 + len(
        sp.standard_trajectories(sp.load(DRIVE_CONFIG), 100.0)["heave"].times)
    raw["limits"]["natural_frequency"] = nf["value"] + 0.5  # just above the lowest: violated
    cfg = tmp_path / "high.toml"
    cfg.write_text(__import__("tomli_w").dumps(raw))
    capsys.readouterr()
    assert main(args[:1] + ["-c", str(cfg)] + args[1:]) == 1
    assert "violated: natural_frequency" in capsys.readouterr().out


def test_view_mode_writes_an_animation(tmp_path, capsys):
    from stewart_pin.cli import main

    assert main(["view", "-c", DRIVE_CONFIG, "--mode", "6", "--html", str(tmp_path / "v.html")]) == 0
    assert "animating mode 6" in capsys.readouterr().out
    assert (tmp_path / "v.html").stat().st_size > 10_000


# ----------------------------------------------------------------------------- optimizer
def test_batched_frequencies_are_the_modes_of_each_machine():
    from stewart_pin.geometry import mechanism
    from stewart_pin.modes import frequencies_batch

    p = load_params(DRIVE_CONFIG)
    machines = [p, p.with_values({"pwcs.rb": 1.5, "pwcs.force": 9000.0}), p.with_values({"geometry.zh": 2.2})]
    X = poses(6, 3)
    f = frequencies_batch([(q, mechanism(q, pwcs=True)) for q in machines], X)
    for q, fq in zip(machines, f):
        np.testing.assert_allclose(fq, natural_modes(sp.load(q), X).frequencies, rtol=1e-12)


def test_the_screen_is_close_to_the_lowest_over_every_checked_pose():
    from stewart_pin.design.constraints import checked_pose_sets
    from stewart_pin.design.frequency import FrequencyScreen
    from stewart_pin.vibration import LowestFrequency

    p = load_params(DRIVE_CONFIG)
    sets = checked_pose_sets(p, [], 100.0)
    screen = FrequencyScreen(p, sets)
    designs = [{"pwcs.rb": 1.3}, {"pwcs.rb": 1.8, "pwcs.force": 8000.0}]
    low = screen.lowest_of_designs(p, designs)
    for design, value in zip(designs, low):
        full = LowestFrequency(sp.load(p.with_values(design)))
        for s in sets:
            full.add(s.name, s.X, s.times)
        # a subset: never below (to rounding: the screen's spectra are the compiled pass's), here within 0.5 %
        assert full.value * (1 - 1e-12) <= value <= full.value * 1.005


def test_optimize_takes_the_natural_frequency_as_a_constraint():
    """With [limits] natural_frequency the optimizer's candidates are held to it; the
    optimum's report gives the value over every checked pose; an unreachable limit is
    named in the error."""
    from stewart_pin.design import optimize, run_settings
    from stewart_pin.errors import OptimizationError

    raw = __import__("tomllib").loads(open(DRIVE_CONFIG).read())
    raw["limits"]["natural_frequency"] = 26.0
    res = optimize(sp.load(raw), **run_settings(trajectories=["roll"], sample_rate=100.0, pop_size=6, generations=2, report=False))
    row = next(c for c in res.constraints if c["name"] == "natural_frequency")
    assert row["enforced"] and row["ok"] and row["unit"] == "Hz"
    from stewart_pin.design.constraints import checked_pose_sets
    from stewart_pin.vibration import LowestFrequency

    full = LowestFrequency(sp.load(res.params))  # the optimum over every checked pose, afresh
    for s in checked_pose_sets(res.params, [sp.standard_trajectories(res.params, 100.0)["roll"]], 100.0):
        full.add(s.name, s.X, s.times)
    assert row["value"] == pytest.approx(full.value, rel=1e-12) and row["value"] >= 26.0
    assert row["margin"] == pytest.approx(row["value"] - 26.0)
    raw["limits"]["natural_frequency"] = 40.0
    with pytest.raises(OptimizationError, match="violates natural_frequency"):
        optimize(sp.load(raw), **run_settings(trajectories=["roll"], sample_rate=100.0, pop_size=6, generations=1, report=False))


# ----------------------------------------------------------------------------- the rest linearization
def _by_differences(mech, X):
    """(f0, A, G, lengths) by the fused kernel on the 19 rest-dynamics samples per pose
    (``G`` by central differences): the reference of the compiled rest linearization."""
    from stewart_pin import fused
    from stewart_pin.modes import _rest_motion, _rest_terms

    Xs, Xdd = _rest_motion(X, True)
    res = fused.leg_forces(mech, Xs, None, Xdd)
    return (*_rest_terms(res.forces[:, :6], len(X), True), res.lengths[:len(X)])


def _with_drive(mech):
    from dataclasses import replace

    from stewart_pin.drives import DriveLoad

    return replace(mech, drive=DriveLoad(120.0, 300.0, 800.0, 0.01))  # m_eq; friction is zero at rest


REST_POSES = np.array([np.zeros(6), [0.03, -0.02, 0.04, 0.01, -0.02, 0.03], [-0.05, 0.04, -0.06, 0.12, -0.1, 0.2],
                       [0.02, -0.03, 0.05, 0.2, -0.15, 0.3]])  # home, small, rotated by 0.1-0.3 rad


@pytest.mark.parametrize("name", ["fum", "fum_gas", "fum_drive"])
def test_rest_linearization_is_the_kernel_at_rest(name, fum, fum_gas):
    """f0, A (exact: linear in Xddot) and G (analytic) of the compiled pass equal the fused
    kernel's rest-dynamics samples (G by central differences: ~1e-10), for constant
    pneumatic forces, gas springs (their stiffness in G) and docs/data/fum_drive.toml's
    bodies with a drive's reflected mass (in A; the file's drive has none of its own)."""
    from stewart_pin.modes import rest_linearization

    plain = {"fum": fum, "fum_gas": fum_gas}.get(name) or sp.load(DRIVE_CONFIG)
    mech = _with_drive(plain.mechanism) if name == "fum_drive" else plain.mechanism
    f0, A, G, lengths = _by_differences(mech, REST_POSES)
    got = rest_linearization([mech], REST_POSES)
    assert got[5] == (None,)
    assert np.max(np.abs(got[0][0] - f0)) < 1e-12 * np.max(np.abs(f0))
    assert np.max(np.abs(got[1][0] - A)) < 1e-12 * np.max(np.abs(A))
    for n in range(len(REST_POSES)):
        assert np.max(np.abs(got[2][0, n] - G[n])) < 1e-8 * np.max(np.abs(G[n]))
    assert np.max(np.abs(got[4][0] - lengths)) < 1e-14
    np.testing.assert_allclose(got[3][0], jacobian_x(mech, REST_POSES)[:, :6], rtol=1e-12, atol=1e-14)
    if name == "fum_drive":  # m_eq lddot: A grows by diag(m_eq) J_L
        without = rest_linearization([plain.mechanism], REST_POSES)[1][0]
        np.testing.assert_allclose(got[1][0] - without, 120.0 * got[3][0], rtol=1e-9, atol=1e-9 * np.abs(A).max())


def test_rest_linearization_marks_a_machine_it_cannot_evaluate(fum):
    """A universal-joint singularity at a pose: that machine's rows NaN and its reason, the
    others evaluated; rest_dynamics raises the numpy route's named error."""
    from dataclasses import replace

    from stewart_pin.modes import rest_dynamics, rest_linearization

    mech = fum.mechanism
    axes = mech.ujoint_axes.copy()
    home = np.array([0.0, 0.0, mech.zh]) + mech.platform_joints[2] - mech.base_joints[2]
    axes[2] = home / np.linalg.norm(home)
    bad = replace(mech, ujoint_axes=axes)
    f0, A, G, JL, lengths, errors = rest_linearization([mech, bad], REST_POSES[:2])
    assert errors[0] is None and "leg 3: universal-joint singularity at sample 0" in errors[1]
    assert np.all(np.isnan(G[1])) and np.all(np.isfinite(G[0]))
    with pytest.raises(KinematicsError, match="leg 3"):
        rest_dynamics(bad, REST_POSES[:2])


def test_lowest_eigenvalue_is_numpys():
    """The pencil's lowest eigenvalue (Householder + Sturm bisection) equals the lowest of
    numpy's eigh of C^-1 K C^-T to 1e-12 relative, stable and buckled (one negative)
    pencils with eigenvalues over two decades (a machine's frequencies over one); NaN when
    M is not positive definite."""
    from stewart_pin._rest_kernel import lowest_eigenvalue

    rng = np.random.default_rng(3)
    work = [np.empty((6, 6)), np.empty((6, 6)), np.empty(6), np.empty(6), np.empty(6)]
    for trial in range(40):
        B = rng.normal(size=(6, 6))
        M = B @ B.T + 0.1 * np.eye(6)
        Q = np.linalg.qr(rng.normal(size=(6, 6)))[0]
        lam = 10.0 ** rng.uniform(2, 4, 6) * (np.where(np.arange(6) == 0, -1, 1) if trial % 4 == 0 else 1)
        C = np.linalg.cholesky(M)
        K = C @ Q @ np.diag(lam) @ Q.T @ C.T
        K = 0.5 * (K + K.T)
        Ci = np.linalg.inv(C)
        ref = np.linalg.eigh(Ci @ K @ Ci.T)[0][0]
        assert abs(lowest_eigenvalue(M.copy(), K.copy(), *work) / ref - 1) < 1e-12
    assert np.isnan(lowest_eigenvalue(-np.eye(6), np.eye(6), *work))
