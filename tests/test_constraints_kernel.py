"""The numba pass of the whole-machine constraints (design/_constraints_kernel.py) equals
the numpy route it replaces: the same values to 1e-12 and the same verdicts on a random
population with feasible and infeasible machines, with and without the branch and bound
of the margin; a co-design gives the same result by both."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import stewart_pin as sp
from stewart_pin.design import optimize, run_settings
from stewart_pin.design import executors
from stewart_pin.design.constraints import MachineConstraints, checked_pose_sets
from stewart_pin.design.machine import MachineEvaluator
from stewart_pin.trajectory import standard_trajectories

RATE = 50.0
BOX = {"geometry.zh": (2.15, 2.3), "geometry.rb": (1.8, 1.95), "geometry.rp": (0.95, 1.05),
       "geometry.db": (0.28, 0.36), "geometry.dp": (0.22, 0.30), "pwcs.rb": (1.2, 1.7),
       "pwcs.rp": (0.45, 1.35), "pwcs.force": (1e4, 1.5e4)}


def _population(params, trajs, n, seed, box=BOX):
    rng = np.random.default_rng(seed)
    designs = [{k: float(rng.uniform(lo, hi)) for k, (lo, hi) in box.items()} for _ in range(n)]
    pop = MachineEvaluator(params, trajs).population(designs)
    assert pop.valid.all()
    return pop


def _same(params, sets, pop, tolerance):
    compiled = MachineConstraints(params, sets, tolerance=tolerance)
    numpy_route = MachineConstraints(params, sets, tolerance=tolerance, compiled=False)
    assert compiled.compiled and not numpy_route.compiled
    cand = compiled.batch(pop.machines)
    G_ref, v_ref = numpy_route.G(cand), numpy_route.values(cand)
    G, v = compiled.G(cand), compiled.values(cand)
    assert np.array_equal(G <= 0, G_ref <= 0)
    np.testing.assert_array_equal(np.isfinite(v), np.isfinite(v_ref))
    finite = np.isfinite(v_ref)
    np.testing.assert_allclose(v[finite], v_ref[finite], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(G, G_ref, rtol=1e-12, atol=1e-12)
    return G_ref, compiled.names


@pytest.fixture(scope="module")
def fum():
    params = sp.load_params("fum")
    trajs = list(standard_trajectories(params.workspace, RATE).values())
    return params, trajs, checked_pose_sets(params, trajs, RATE)


@pytest.mark.parametrize("tolerance", [None, 0.0])
def test_compiled_constraints_equal_the_numpy_route(fum, tolerance):
    params, trajs, sets = fum
    G, names = _same(params, sets, _population(params, trajs, 24, seed=5), tolerance)
    feasible = (G <= 0).all(axis=1)
    assert feasible.any() and not feasible.all()  # both verdicts exercised
    assert {"stroke", "ujoint_angle", "spherical_angle", "clearance_ee", "clearance_ep", "clearance_pp",
            "condition_number"} <= set(names)


def test_compiled_constraints_near_their_limits(fum):
    """A tight description (limits just above the FUM's worst values): every constraint
    refines, some candidates violate joint angles, clearances and the condition number."""
    params, trajs, _ = fum
    tight = params.with_values({"limits.ujoint_angle_deg": 8.8, "limits.spherical_angle_deg": 8.85,
                                "limits.clearance": 0.12, "limits.condition_number": 2.62})
    sets = checked_pose_sets(tight, trajs, RATE)[:4]  # home, surge, sway, heave at 1 kHz
    for tolerance in (None, 0.0):
        G, names = _same(tight, sets, _population(tight, trajs, 6, seed=2), tolerance)
        violated = {n for n, v in zip(names, (G > 0).any(axis=0)) if v}
        assert set(names) - {"clearance_pp"} <= violated


def test_compiled_gas_spring_constraints_equal_the_numpy_route():
    params = sp.load_params("fum_gas")
    trajs = [standard_trajectories(params.workspace, 25.0)["roll"]]
    sets = checked_pose_sets(params, trajs, 25.0)
    rng = np.random.default_rng(1)
    designs = [{"geometry.zh": z, "pwcs.gas.pressure": p, "pwcs.gas.volume": v}
               for z, p, v in zip(rng.uniform(2.2, 2.26, 5), rng.uniform(3e5, 9e5, 5), rng.uniform(0.01, 0.3, 5))]
    pop = MachineEvaluator(params, trajs).population(designs)
    G, names = _same(params, sets, pop, 0.0)
    assert "pneumatic_stroke" in names


def test_a_codesign_gives_the_same_result_by_both_routes(monkeypatch):
    robot = sp.load()
    kw = dict(sample_rate=RATE, pop_size=8, generations=3, report=False, seed=4, trajectories=["roll", "heave"],
              bounds={k: BOX[k] for k in ("geometry.zh", "geometry.rb", "pwcs.rb", "pwcs.force")})
    compiled = optimize(robot, **run_settings(objectives=("cost", "margin"), **kw))
    monkeypatch.setattr(executors, "MachineConstraints", functools.partial(MachineConstraints, compiled=False))
    reference = optimize(robot, **run_settings(objectives=("cost", "margin"), **kw))
    assert compiled.best == reference.best
    np.testing.assert_array_equal(compiled.front.X, reference.front.X)
    np.testing.assert_allclose(compiled.front.F, reference.front.F, rtol=1e-12)
    assert [h["best"] for h in compiled.history] == [h["best"] for h in reference.history]


def test_compiled_frequency_screen_equals_frequencies_batch():
    """The screen's compiled pass (rest linearization, analytic G, lowest eigenvalue only)
    equals modes.frequencies_batch (the fused kernel on the rest-dynamics samples, G by
    central differences, eigh) to 1e-9, for the screw stiffness of docs/data/fum_drive.toml,
    a constant axial stiffness and gas springs; a machine that is not valid or that meets a
    universal-joint singularity gets -inf by both; a mass matrix that is not positive
    definite raises the same KinematicsError by both."""
    from dataclasses import replace
    from pathlib import Path

    from stewart_pin.design.frequency import FrequencyScreen
    from stewart_pin.errors import KinematicsError
    from stewart_pin.geometry import mechanism

    base = sp.load_params(str(Path(__file__).parents[1] / "docs" / "data" / "fum_drive.toml"))
    gas = sp.load_params("fum_gas").with_values({"legs.axial_stiffness": 2e8})
    gas_box = {k: BOX[k] for k in ("geometry.zh", "geometry.rb", "geometry.rp", "pwcs.rb")}
    for params, box in ((base, BOX), (base.with_values({"legs.axial_stiffness": 3e7}), BOX), (gas, gas_box)):
        sets = checked_pose_sets(params, [], RATE)[:3]  # home, surge and sway at 1 kHz
        rng = np.random.default_rng(7)
        machines = []
        for _ in range(4):
            p = params.with_values({k: float(rng.uniform(lo, hi)) for k, (lo, hi) in box.items()})
            machines.append((p, mechanism(p, pwcs=True)))
        mech = machines[0][1]
        axes = mech.ujoint_axes.copy()
        axes[2] = mech.platform_joints[2] + np.array([0.0, 0.0, mech.zh]) - mech.base_joints[2]
        machines.append((machines[0][0], replace(mech, ujoint_axes=axes / np.linalg.norm(axes, axis=1)[:, None])))
        machines.append((params, None))  # not a valid machine
        compiled, reference = FrequencyScreen(params, sets), FrequencyScreen(params, sets, compiled=False)
        low, ref = compiled.lowest(machines), reference.lowest(machines)
        assert np.all(ref[-2:] == -np.inf) and np.all(low[-2:] == -np.inf) and np.all(np.isfinite(ref[:-2]))
        np.testing.assert_allclose(low[:-2], ref[:-2], rtol=1e-9)
        assert len(np.unique(ref[:-2])) == len(ref) - 2  # the designs differ
    massless = replace(mech, load=replace(mech.load, mass=0.0, inertia=np.zeros((3, 3))),
                       **{f: 0.0 * getattr(mech, f) for f in ("cylinder_mass", "piston_mass", "cylinder_inertia",
                                                              "piston_inertia")})
    for screen in (compiled, reference):
        with pytest.raises(KinematicsError, match="mass matrix is not positive definite"):
            screen.lowest([machines[0], (machines[0][0], massless)])


def test_the_frequency_screen_takes_each_motion_once():
    """The standard trajectories at the co-design rate are the 1 kHz ones resampled: the
    screen takes the finer set once; a different motion of the same name is kept."""
    from stewart_pin.design.frequency import _distinct_motions
    from stewart_pin.trajectory import Trajectory

    params = sp.load_params("fum")
    sets = checked_pose_sets(params, [], 100.0)
    assert len(sets) == 13
    kept = _distinct_motions(sets)
    assert [(k.name, len(k.X)) for k in kept] == [(s.name, len(s.X)) for s in sets[:7]]
    assert _distinct_motions(sets[7:] + sets[1:7]) == sets[1:7]  # the finer one, at the first's place
    roll = standard_trajectories(params.workspace, 100.0)["roll"]
    half = Trajectory(name="roll", times=roll.times, X=0.5 * roll.X, Xdot=0.5 * roll.Xdot, Xddot=0.5 * roll.Xddot)
    assert len(_distinct_motions(sets + [half])) == 8
