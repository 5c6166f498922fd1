"""The fused kernel (stewart_pin.fused) against the two routes it must equal: the numpy
Newton-Euler that returns every term (kinematics.leg_kinematics + analytic.inverse_dynamics,
~1e-12) and Pinocchio's RNEA with loop closures (rnea, 1e-9 relative); one mechanism and
population batches of different geometries; its errors are the numpy route's."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import stewart_pin as sp
from stewart_pin import analytic, fused, kinematics, rnea
from stewart_pin.errors import KinematicsError
from stewart_pin._fused_kernel import _solve6
from stewart_pin.geometry import mechanism
from stewart_pin.params import load_params
from stewart_pin.trajectory import standard_trajectories

from .factories import random_config, random_gas, random_mechanism, sines

EXACT = 1e-12  # same equations, another evaluation order
REL = 1e-9  # the independent Pinocchio route


def rel_err(a, b, scale: float = 1e-300) -> float:
    """Largest difference relative to the largest |b| (or ``scale`` when b is ~0)."""
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), scale))


def numpy_route(mech, X, Xd, Xdd, external=None):
    kin = kinematics.leg_kinematics(mech, X, Xd, Xdd)
    return kin, analytic.inverse_dynamics(mech, kin, external)


def assert_equals_numpy_route(mech, X, Xd, Xdd, external=None):
    res = fused.leg_forces(mech, X, Xd, Xdd, external_wrench=external, reactions=True)
    kin, dyn = numpy_route(mech, X, Xd, Xdd, external)
    assert rel_err(res.forces, dyn.leg_forces) < EXACT
    assert rel_err(res.lengths, kin.lengths) < EXACT
    assert rel_err(res.speeds, kin.speeds) < EXACT
    assert rel_err(res.spherical_reactions, dyn.spherical_reactions) < EXACT
    # U-joint moments vanish on some motions: relative to the forces times 1 m
    assert rel_err(res.ujoint_moments, dyn.ujoint_moments, np.max(np.abs(dyn.leg_forces))) < EXACT
    return res


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("pwcs", [True, False])
@pytest.mark.parametrize("external", [False, True])
def test_equals_numpy_route_on_random_mechanisms(seed, pwcs, external):
    mech = random_mechanism(seed, pwcs=pwcs)
    X, Xd, Xdd = sines(np.linspace(0.0, 3.0, 150), seed)
    wrench = np.random.default_rng(seed).normal(0.0, 2000.0, (150, 6)) if external else None
    res = assert_equals_numpy_route(mech, X, Xd, Xdd, wrench)
    assert res.forces.shape == (150, mech.n_legs)
    if external:  # the wrench changes the forces (it is not ignored)
        assert rel_err(fused.leg_forces(mech, X, Xd, Xdd).forces, res.forces) > 1e-3


def test_external_wrench_of_one_row_applies_to_every_sample():
    mech = random_mechanism(3)
    X, Xd, Xdd = sines(np.linspace(0.0, 1.0, 20), 3)
    w = np.array([100.0, -200.0, 300.0, 40.0, -50.0, 60.0])
    a = fused.leg_forces(mech, X, Xd, Xdd, external_wrench=w).forces
    b = fused.leg_forces(mech, X, Xd, Xdd, external_wrench=np.tile(w, (20, 1))).forces
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("pwcs", [True, False])
def test_fum_equals_numpy_and_pinocchio_routes(pwcs):
    robot = sp.load(pwcs=pwcs)
    for name, tr in standard_trajectories(robot, sample_rate=100.0).items():
        res = assert_equals_numpy_route(robot.mechanism, tr.X, tr.Xdot, tr.Xddot)
        ref = rnea.inverse_dynamics(robot, tr.X, tr.Xdot, tr.Xddot)
        assert rel_err(res.forces, ref.leg_forces) < REL, name
        assert rel_err(res.spherical_reactions, ref.spherical_reactions) < REL, name


@pytest.mark.parametrize("seed", [4, 11])
def test_gas_springs_equal_numpy_and_pinocchio_routes(seed):
    """The pneumatic force is the gas law at each sample's length and rate (two passes)."""
    robot = sp.load(random_config(seed, gas=random_gas(seed, friction=True)))
    X, Xd, Xdd = sines(np.linspace(0.0, 2.0, 60), seed, lin=0.1, ang=0.08)
    res = assert_equals_numpy_route(robot.mechanism, X, Xd, Xdd)
    assert np.ptp(res.forces[:, 6:]) > 1.0  # not a constant force
    ref = rnea.inverse_dynamics(robot, X, Xd, Xdd)
    assert rel_err(res.forces, ref.leg_forces) < REL


def _candidates(n: int = 4):
    """FUM geometries with zh and rb changed (the co-design variables that move the
    electric legs), the model built from each description."""
    base = load_params("fum")
    rng = np.random.default_rng(5)
    g = base.geometry
    return [base.with_values({"geometry.zh": g.zh * rng.uniform(0.97, 1.03),
                              "geometry.rb": g.rb * rng.uniform(0.95, 1.05)}) for _ in range(n)]


@pytest.mark.parametrize("pwcs", [True, False])
def test_batch_of_geometries_equals_each_mechanism_and_pinocchio(pwcs):
    params = _candidates()
    trajs = standard_trajectories(params[0], sample_rate=50.0)
    # six trajectories evaluated as one motion: concatenated samples
    X, Xd, Xdd = (np.concatenate([getattr(t, k) for t in trajs.values()]) for k in ("X", "Xdot", "Xddot"))
    mechs = [mechanism(p, pwcs=pwcs) for p in params]
    out = fused.actuator_forces_batch(mechs, X, Xd, Xdd)
    L = 9 if pwcs else 6
    assert out.forces.shape == out.lengths.shape == out.speeds.shape == (len(mechs), len(X), L)
    assert out.actuator_forces.shape == (len(mechs), len(X), 6)
    assert out.valid.all() and out.errors == (None,) * len(mechs)
    for m, (p, mech) in enumerate(zip(params, mechs)):
        one = fused.leg_forces(mech, X, Xd, Xdd)
        np.testing.assert_array_equal(out.forces[m], one.forces)  # the same kernel per row
        np.testing.assert_array_equal(out.lengths[m], one.lengths)
        kin, dyn = numpy_route(mech, X, Xd, Xdd)
        assert rel_err(out.forces[m], dyn.leg_forces) < EXACT
        assert rel_err(out.speeds[m], kin.speeds) < EXACT
        if m < 2:  # each candidate's own Pinocchio model
            ref = rnea.inverse_dynamics(sp.load(p, pwcs=pwcs), X, Xd, Xdd)
            assert rel_err(out.forces[m], ref.leg_forces) < REL
    # the candidates really differ
    assert rel_err(out.forces[1], out.forces[0]) > 1e-3
    # cut back into the six trajectories: each part is that trajectory alone
    parts = out.split([t.n_samples for t in trajs.values()])
    assert [p.forces.shape[1] for p in parts] == [t.n_samples for t in trajs.values()]
    tr = trajs["roll"]
    alone = fused.actuator_forces_batch(mechs, tr.X, tr.Xdot, tr.Xddot)
    np.testing.assert_array_equal(parts[3].forces, alone.forces)
    np.testing.assert_array_equal(parts[3].speeds, alone.speeds)
    assert "add up to" in _message(lambda: out.split([1, 2]))


def test_batch_of_random_mechanisms_with_different_bodies_loads_and_gravity():
    mechs = [random_mechanism(s, gravity=g) for s, g in ((1, [0, 0, -9.81]), (2, [0.3, -0.2, -9.7]), (3, [0, 0, -9.81]))]
    X, Xd, Xdd = sines(np.linspace(0.0, 2.0, 80), 9)
    out = fused.actuator_forces_batch(mechs, X, Xd, Xdd)
    for m, mech in enumerate(mechs):
        _, dyn = numpy_route(mech, X, Xd, Xdd)
        assert rel_err(out.forces[m], dyn.leg_forces) < EXACT


def _singular_mechanism(seed: int = 2):
    """Leg 3's base-fixed U axis along the leg at home: a universal-joint singularity."""
    mech = random_mechanism(seed)
    axes = mech.ujoint_axes.copy()
    home = np.array([0.0, 0.0, mech.zh]) + mech.platform_joints[2] - mech.base_joints[2]
    axes[2] = home / np.linalg.norm(home)
    return replace(mech, ujoint_axes=axes)


def _message(fn) -> str:
    with pytest.raises(KinematicsError) as info:
        fn()
    return str(info.value)


def test_singular_pose_is_reported_as_the_numpy_route_does():
    mech = _singular_mechanism()
    t = np.linspace(0.0, 1.0, 11)
    X = np.zeros((11, 6))
    X[:, 0] = 0.02 * (t - 0.3)  # passes home (the singular pose) at t = 0.3 s
    X[3] = 0.0
    expected = _message(lambda: kinematics.leg_kinematics(mech, X, times=t))
    assert "leg 3 at t=0.300 s" in expected and "universal-joint singularity" in expected
    assert _message(lambda: fused.leg_forces(mech, X, times=t)) == expected


def test_zero_length_leg_is_reported_as_the_numpy_route_does():
    mech = random_mechanism(4)
    base = mech.base_joints.copy()
    base[4] = np.array([0.0, 0.0, mech.zh]) + mech.platform_joints[4]  # leg 5 of length 0 at home
    mech = replace(mech, base_joints=base)
    X = np.zeros((5, 6))
    X[:2, 2] = 0.1
    expected = _message(lambda: kinematics.leg_kinematics(mech, X))
    assert "leg 5 at sample 2 has zero length" in expected
    assert _message(lambda: fused.leg_forces(mech, X)) == expected


def test_batch_marks_or_raises_for_the_candidate_that_fails():
    good = [random_mechanism(1), random_mechanism(5)]
    bad = _singular_mechanism()
    X = np.zeros((4, 6))
    expected = _message(lambda: kinematics.leg_kinematics(bad, X))
    out = fused.actuator_forces_batch([good[0], bad, good[1]], X, on_error="mark")
    assert out.errors == (None, expected, None)
    assert out.valid.tolist() == [True, False, True]
    assert np.all(np.isnan(out.forces[1])) and np.all(np.isnan(out.lengths[1]))
    for m, mech in ((0, good[0]), (2, good[1])):
        np.testing.assert_array_equal(out.forces[m], fused.leg_forces(mech, X).forces)
    assert _message(lambda: fused.actuator_forces_batch([good[0], bad], X)) == f"mechanisms[1]: {expected}"


def test_batch_reports_a_gas_volume_that_reaches_zero():
    params = load_params(random_config(4, gas=random_gas(4)))
    small = params.with_values({"pwcs.gas.volume": 1e-4})  # the piston passes through the gas
    mechs = [mechanism(params), mechanism(small)]
    X = np.zeros((3, 6))
    X[:, 2] = [-0.2, -0.3, -0.35]
    out = fused.actuator_forces_batch(mechs, X, on_error="mark")
    assert out.errors[0] is None and "pwcs.gas.volume: leg 7 at sample 0" in out.errors[1]
    assert np.all(np.isfinite(out.forces[0])) and np.all(np.isnan(out.forces[1]))
    assert "mechanisms[1]: pwcs.gas.volume" in _message(lambda: fused.actuator_forces_batch(mechs, X))


def test_bad_batches_are_rejected():
    X = np.zeros((2, 6))
    assert "same number of legs" in _message(
        lambda: fused.actuator_forces_batch([random_mechanism(1), random_mechanism(1, pwcs=False)], X))
    assert "at least one" in _message(lambda: fused.actuator_forces_batch([], X))
    assert "on_error" in _message(lambda: fused.actuator_forces_batch([random_mechanism(1)], X, on_error="skip"))
    assert "Xdot: must have shape (2, 6)" in _message(
        lambda: fused.actuator_forces_batch([random_mechanism(1)], X, np.zeros((3, 6))))
    assert "X: sample 1 is not finite" in _message(
        lambda: fused.leg_forces(random_mechanism(1), [[0.0] * 6, [np.nan] + [0.0] * 5]))
    assert "external_wrench" in _message(
        lambda: fused.leg_forces(random_mechanism(1), X, external_wrench=np.zeros(5)))


def test_solve6_is_lapack_partial_pivoting_and_flags_exactly_singular_matrices():
    rng = np.random.default_rng(0)
    for _ in range(20):
        A = rng.normal(size=(6, 6))
        b = rng.normal(size=6)
        x = b.copy()
        assert _solve6(A.copy(), x)
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)
    A[:, 3] = 0.0
    assert not _solve6(A.copy(), b.copy())


def test_extremes_of_mirror_legs_do_not_depend_on_round_off():
    """Legs 2 and 5 of the symmetric FUM carry the same roll minimum up to round-off, which
    differs between routes: the reported leg is the lowest of the tie, for either sign."""
    from stewart_pin.calibration import extreme_index

    f = np.array([[1.0, -2.0, 0.5, 0.5, -2.0, 3.0], [1.0, -1.0, 0.5, 0.5, -1.0, 3.0]])
    for eps in (1e-13, -1e-13):
        g = f.copy()
        g[0, 4] += eps
        assert extreme_index(g, "min") == (0, 1)
        g[1, 5] += eps
        assert extreme_index(g, "max") == (0, 5)
    g[0, 4] -= 1e-6  # a real difference is not a tie
    assert extreme_index(g, "min") == (0, 4)


def test_batch_into_given_arrays_equals_new_arrays():
    """fused.actuator_forces_batch(out=...) writes the same numbers into the caller's arrays
    (rows of a larger one here) and returns views of them; a wrong array is refused."""
    params = sp.load_params("fum")
    mechs = [mechanism(params.with_values({"geometry.zh": z}), pwcs=True) for z in (2.2, 2.25)]
    t = standard_trajectories(params.workspace, 20.0)["roll"]
    ref = fused.actuator_forces_batch(mechs, t.X, t.Xdot, t.Xddot)
    whole = [np.full((3, t.n_samples, 9), -1.0) for _ in range(4)]
    got = fused.actuator_forces_batch(mechs, t.X, t.Xdot, t.Xddot, out=[a[1:] for a in whole])
    for name, a in zip(("forces", "lengths", "speeds", "accelerations"), whole):
        np.testing.assert_array_equal(a[1:], getattr(ref, name))
        assert np.shares_memory(getattr(got, name), a) and np.all(a[0] == -1.0)
    bad = [np.empty((2, t.n_samples, 9)) for _ in range(3)] + [np.empty((2, t.n_samples, 9))[:, :, :6]]
    with pytest.raises(KinematicsError, match="out: accelerations must be a writable C-contiguous"):
        fused.actuator_forces_batch(mechs, t.X, t.Xdot, t.Xddot, out=bad)
