"""Whole-machine co-design (geometry + PWCS): the MachineEvaluator equals the physics
(Pinocchio from a new model) and the PWCS fast path, its constraints agree with the full
check, invalid machines are infeasible (finite), the objectives follow their definitions,
and optimize/check/cost agree through the CLI; a co-design resumes to the same result."""

from __future__ import annotations

import json

import numpy as np
import pytest

import stewart_pin as sp
from stewart_pin.cli import main
from stewart_pin.design import design_params, optimize, run_settings
from stewart_pin.design.constraints import MachineConstraints, checked_pose_sets
from stewart_pin.design.cost import constraint_g
from stewart_pin.design.evaluator import PwcsEvaluator
from stewart_pin.design.executors import CandidateEvaluator, batch_objectives, build_evaluator
from stewart_pin.design.machine import INVALID_G, INVALID_OBJECTIVE, MachineEvaluator
from stewart_pin.design.objectives import knee, objective_values, pick_index
from stewart_pin.design.constraints import constraint_report
from stewart_pin.feasibility import check, feasibility_model
from stewart_pin.forces import actuator_forces
from stewart_pin.params import params_to_dict
from stewart_pin.study import trajectory_statistics
from stewart_pin.trajectory import standard_trajectories

RATE = 50.0  # Hz: a low sample rate keeps the file fast
GEOMETRY = [{"geometry.zh": 2.18, "geometry.rb": 1.83, "pwcs.rb": 1.5, "pwcs.rp": 0.7, "pwcs.force": 11000.0},
            {"geometry.zh": 2.26, "geometry.rp": 1.05, "geometry.dp": 0.30, "legs.piston_mass": 30.0},
            {"geometry.db": 0.36, "geometry.stroke": 0.66, "pwcs.rp": 1.1, "pwcs.force": 12500.0}]
BOUNDS = ["--bounds", "geometry.zh=2.15:2.3", "--bounds", "geometry.rb=1.8:1.95", "--bounds", "pwcs.rb=1.2:1.7",
          "--bounds", "pwcs.rp=0.45:1.35", "--bounds", "pwcs.force=10000:15000"]
BOX = {"geometry.zh": (2.15, 2.3), "geometry.rb": (1.8, 1.95), "pwcs.rb": (1.2, 1.7), "pwcs.rp": (0.45, 1.35),
       "pwcs.force": (1e4, 1.5e4)}
SMALL = dict(sample_rate=RATE, pop_size=10, generations=4, report=False, bounds=BOX, seed=4)


@pytest.fixture(scope="module")
def robot():
    return sp.load()


@pytest.fixture(scope="module")
def trajs(robot):
    t = standard_trajectories(robot.params.workspace, RATE)
    return [t["roll"], t["heave"]]


def test_machine_forces_equal_pinocchio_from_a_new_model(robot, trajs):
    ev = MachineEvaluator(robot.params, trajs)
    pop = ev.population(GEOMETRY)
    assert pop.valid.all() and pop.reasons == [None] * 3
    for i, design in enumerate(GEOMETRY):
        fresh = sp.load(design_params(robot.params, design))
        for k, traj in enumerate(trajs):
            ref = actuator_forces(fresh, traj, "pinocchio", check_stroke=False)  # the dynamics, feasible or not
            scale = np.abs(ref.actuator_forces).max()
            assert np.abs(pop.forces[k][i] - ref.actuator_forces).max() <= 1e-9 * scale, (i, traj.name)
            assert np.abs(pop.speeds[k][i] - ref.leg_speeds[:, :6]).max() <= 1e-9 * np.abs(ref.leg_speeds).max()


def test_machine_equals_the_pwcs_fast_path_on_pwcs_keys(robot, trajs):
    keys = ("pwcs.rb", "pwcs.rp", "pwcs.force", "pwcs.theta_deg")
    X = np.array([[1.3, 0.6, 10500.0, 0.0], [1.65, 1.2, 14000.0, 35.0]])
    fast = PwcsEvaluator(robot, trajs).electric_forces(dict(zip(keys, X.T)))
    pop = MachineEvaluator(robot.params, trajs).population([dict(zip(keys, x)) for x in X])
    for k in range(len(trajs)):
        assert np.abs(pop.forces[k] - fast[k]).max() <= 1e-9 * np.abs(fast[k]).max()


def test_machine_constraints_agree_with_the_full_check(robot, trajs):
    """Feasible here exactly when the full check says so; a violated constraint's worst
    value is exact, a holding one's is on the safe side."""
    sets = checked_pose_sets(robot.params, trajs, RATE)
    mc = MachineConstraints(robot.params, sets)
    rng = np.random.default_rng(3)
    designs = [{"geometry.zh": z, "geometry.rb": rb, "geometry.dp": dp, "pwcs.rb": prb, "pwcs.rp": prp}
               for z, rb, dp, prb, prp in zip(rng.uniform(2.14, 2.32, 6), rng.uniform(1.75, 1.95, 6),
                                              rng.uniform(0.2, 0.3, 6), rng.uniform(1.2, 1.7, 6),
                                              rng.uniform(0.45, 1.35, 6))]
    pop = MachineEvaluator(robot.params, trajs).population(designs)
    assert pop.valid.all()
    values = mc.values(mc.batch(pop.machines))
    G = mc.G(mc.batch(pop.machines))
    seen = set()
    for i, (params, _) in enumerate(pop.machines):
        rep = check(feasibility_model(params), sets)
        for k, name in enumerate(mc.names):
            c = rep.constraint(name)
            seen.add(c.ok)
            assert (G[i, k] <= 0) == c.ok, (i, name)
            if c.ok:  # a bound: never on the unsafe side
                assert (values[i, k] <= c.value + 1e-12) if mc.lower[k] else (values[i, k] >= c.value - 1e-12)
            else:
                assert values[i, k] == pytest.approx(c.value, rel=1e-9, abs=1e-12), (i, name)
    assert seen == {True, False}  # both cases were exercised
    # with tolerance 0 the smallest normalized margin is exact (branch and bound)
    exact = MachineConstraints(robot.params, sets, tolerance=0.0)
    margin = -exact.G(exact.batch(pop.machines)).max(axis=1)
    ref = [-constraint_g(constraint_report(params, sets)).max() for params, _ in pop.machines]
    assert np.allclose(margin, ref, rtol=1e-9, atol=1e-12) and np.all(-G.max(axis=1) <= np.array(ref) + 1e-12)


def test_pwcs_margin_is_exact_with_tolerance_zero(robot, trajs):
    from stewart_pin.design.constraints import ConstraintEvaluator

    sets = checked_pose_sets(robot.params, trajs, RATE)
    keys = ("pwcs.rb", "pwcs.rp", "pwcs.force")
    X = np.array([[1.3, 0.6, 10500.0], [1.65, 1.25, 14000.0], [1.2, 1.35, 12000.0]])
    cand = PwcsEvaluator(robot, trajs).candidates(dict(zip(keys, X.T)))
    margin = -ConstraintEvaluator(robot.params, sets, tolerance=0.0).G(cand).max(axis=1)
    ref = [-constraint_g(constraint_report(design_params(robot.params, dict(zip(keys, x))), sets)).max() for x in X]
    assert np.allclose(margin, ref, rtol=1e-9, atol=1e-12)


def test_invalid_machines_are_infeasible_and_finite(robot, trajs):
    spec = {"params": params_to_dict(robot.params), "trajectories": trajs, "machine": True,
            "pose_sets": checked_pose_sets(robot.params, trajs, RATE)}
    ev = build_evaluator(spec)
    assert isinstance(ev, CandidateEvaluator) and ev.machine
    X = np.array([[2.2, 1.85], [0.5, 1.85], [2.2, 40.0]])  # ok; home legs shorter than the stroke; huge base
    out = batch_objectives(ev, X, ("geometry.zh", "geometry.rb"), ("cost", "margin"), 23544.0, 0.5, 0.5,
                           "critical_leg")
    assert np.all(np.isfinite(out))
    assert np.all(out[1:, :2] == INVALID_OBJECTIVE) and np.all(out[1:, 2:] == INVALID_G)
    assert out[0, 0] < 1.0 and np.all(out[0, 2:] < INVALID_G)
    pop = ev.forces.population([{"geometry.zh": 0.5}])
    assert not pop.valid[0] and "geometry" in pop.reasons[0]


def test_objectives_follow_their_definitions(robot, trajs):
    """peak, rms by hand; energy is the study's motoring energy (summed over the legs,
    worst trajectory); margin = -max G; cost = Eq. 26."""
    res = [actuator_forces(robot, t) for t in trajs]
    forces = [r.actuator_forces[None] for r in res]
    speeds = [r.leg_speeds[None, :, :6] for r in res]
    G = np.array([[-0.5, -2.0, 0.25]])
    names = ("cost", "peak", "rms", "energy", "margin")
    v = objective_values(names, forces, speeds, trajs, 23544.0, 0.5, 0.5, "critical_leg", G)[0]
    assert v[1] == max(np.abs(r.actuator_forces).max() for r in res)
    assert v[2] == pytest.approx(max(np.sqrt((r.actuator_forces ** 2).mean(axis=0)).max() for r in res), rel=1e-12)
    energy = max(sum(trajectory_statistics(r, t).motoring_energy) for r, t in zip(res, trajs))
    assert v[3] == pytest.approx(energy, rel=1e-12) and v[3] > 0
    assert v[4] == -0.25
    terms = sp.design.cost_terms([r.actuator_forces for r in res], 23544.0)
    assert v[0] == pytest.approx(terms.cost, rel=1e-12)


def test_knee_and_pick():
    F = np.array([[0.0, 10.0], [1.0, 3.0], [2.0, 2.0], [10.0, 0.0]])  # minimize both
    assert knee(F) == 2  # scaled: (0.2, 0.2) is nearest the ideal (0, 0)
    assert pick_index("min:b", ("a", "b"), F) == 3 and pick_index("knee", ("a", "b"), F) == 2
    assert knee(np.array([[1.0, 5.0], [1.0, 4.0]])) == 1  # a constant objective does not count


def test_codesign_cli_check_and_cost_agree(tmp_path, capsys):
    """The issue's acceptance at small scale: optimize geometry + PWCS on the FUM, then
    check --config optimized.toml exits 0 and cost --config optimized.toml reproduces
    every objective to 1e-9."""
    out = tmp_path / "run"
    assert main(["optimize", "--pop", "10", "--generations", "4", "--sample-rate", str(RATE), "--workers", "1",
                 "--seed", "2", *BOUNDS, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    doc = json.loads((out / "result.json").read_text())
    assert doc["optimization_trajectories"] == ["surge", "sway", "heave", "roll", "pitch", "yaw"]
    assert doc["settings"]["machine"] is True and set(doc["best"]) == set(BOX)
    assert main(["check", "--config", str(out / "optimized.toml")]) == 0
    capsys.readouterr()
    reproduce = printed.split("reproduce: stewart-pin ")[1].splitlines()[0].split()
    assert main(reproduce) == 0
    cost = json.loads(capsys.readouterr().out)
    assert cost["feasible"] is True and set(cost["objectives"]) == set(doc["objectives"])
    for name, value in doc["objectives"].items():
        assert cost["objectives"][name] == pytest.approx(value, rel=1e-9), name
    assert doc["cost"] == pytest.approx(cost["cost"], rel=1e-9)


def test_cost_defaults_to_the_six_trajectories_for_geometry_keys(capsys):
    assert main(["cost", "--sample-rate", str(RATE), "--set", "geometry.zh=2.24"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["trajectory"] for p in doc["per_trajectory"]] == ["surge", "sway", "heave", "roll", "pitch", "yaw"]
    assert main(["cost", "--sample-rate", str(RATE), "--set", "pwcs.rb=1.5"]) == 0
    assert len(json.loads(capsys.readouterr().out)["per_trajectory"]) == 1  # the critical one


def test_two_objective_codesign_front_is_non_dominated_and_feasible(robot):
    res = optimize(robot, **run_settings(objectives=("peak", "margin"), pick="min:margin", **SMALL))
    fr = res.front
    assert fr.objectives == ("peak", "margin") and fr.feasible.all() and len(fr.F) >= 2
    F = fr.F * [1.0, -1.0]  # F is as reported: margin is maximized, the front non-dominated in (peak, -margin)
    for i in range(len(F)):
        assert not np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1))
    assert fr.picked == int(np.argmax(fr.F[:, 1])) and res.best == dict(zip(fr.keys, fr.X[fr.picked]))
    for j, name in enumerate(fr.objectives):  # margin too: exact (branch and bound) == the full check
        assert res.objectives[name] == pytest.approx(fr.F[fr.picked, j], rel=1e-9), name
    rows = constraint_report(res.params, checked_pose_sets(res.params, [], RATE))
    assert all(c["ok"] for c in rows if c["enforced"]) and np.all(constraint_g(rows) <= 0)


def test_interrupted_codesign_resumes_to_the_same_result(robot, tmp_path):
    full = optimize(robot, **run_settings(objectives=("cost", "margin"), **SMALL))

    def stop_at_2(stage, generation, record):
        if generation == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimize(robot, **run_settings(objectives=("cost", "margin"), checkpoint_dir=tmp_path, **SMALL), callback=stop_at_2)
    resumed = sp.design.resume_optimize(tmp_path)
    assert resumed.best == full.best and resumed.history == full.history
    assert resumed.front.to_dict() == full.front.to_dict() and resumed.objectives == full.objectives


def test_gas_spring_codesign_constraints_and_margin_equal_the_full_check():
    params = sp.load_params("fum_gas")
    trajs = [standard_trajectories(params.workspace, 25.0)["roll"]]
    sets = checked_pose_sets(params, trajs, 25.0)
    mc = MachineConstraints(params, sets, tolerance=0.0)
    assert {"gas_pressure_max", "gas_pressure_min", "gas_tank_volume", "pneumatic_stroke"} <= set(mc.names)
    rng = np.random.default_rng(1)
    designs = [{"geometry.zh": z, "pwcs.gas.pressure": p, "pwcs.gas.volume": v}
               for z, p, v in zip(rng.uniform(2.2, 2.26, 5), rng.uniform(3e5, 9e5, 5), rng.uniform(0.01, 0.3, 5))]
    pop = MachineEvaluator(params, trajs).population(designs)
    G = mc.G(mc.batch(pop.machines))
    feasible = []
    for i, (cand, _) in enumerate(pop.machines):
        ref = constraint_g(constraint_report(cand, sets))
        assert np.array_equal(G[i] <= 0, ref <= 0), i
        assert G[i].max() == pytest.approx(ref.max(), rel=1e-9, abs=1e-12)
        feasible.append(bool((ref <= 0).all()))
    assert set(feasible) == {True, False}


def test_a_design_leaving_the_stroke_is_reported_infeasible_not_raised(capsys):
    """`cost` of a design whose poses leave the electric stroke (zh raised 1 % from the
    co-designed FUM's active stroke: here zh + 4 cm on the stock FUM) reports it as a
    violated stroke constraint; the local-optimum check relies on it."""
    from stewart_pin.errors import KinematicsError

    params = sp.load().params
    zh = params.geometry.zh + 0.04
    res = sp.design.design_cost(params, {"geometry.zh": zh}, ["heave"], sample_rate=RATE)
    stroke = next(c for c in res.constraints if c["name"] == "stroke")
    assert res.feasible is False and not stroke["ok"] and stroke["margin"] < 0
    with pytest.raises(KinematicsError, match="outside the stroke"):
        sp.design.design_cost(params, {"geometry.zh": zh}, ["heave"], sample_rate=RATE, feasibility=False)
    assert main(["cost", "--sample-rate", str(RATE), "-t", "heave", "--set", f"geometry.zh={zh!r}"]) == 0
    assert json.loads(capsys.readouterr().out)["feasible"] is False


def test_pinocchio_method_gives_the_same_codesign(robot):
    """optimize --method pinocchio (each candidate's own Pinocchio model from the xacro
    URDF, RNEA with the loop closures) finds the same designs as the fused kernel, same
    seed: the two routes share no dynamics code."""
    box = {"geometry.zh": (2.15, 2.3), "pwcs.force": (1e4, 1.5e4)}
    kw = dict(trajectories=["heave"], sample_rate=20.0, pop_size=4, generations=2, report=False, bounds=box, seed=2)
    kernel = optimize(robot, **run_settings(**kw))
    own = optimize(robot, **run_settings(method="pinocchio", **kw))
    assert own.settings["method"] == "pinocchio" and kernel.settings["method"] == "analytic"
    for a, b in zip(kernel.history, own.history):
        np.testing.assert_allclose(b["x"], a["x"], rtol=1e-9)
        assert b["best"] == pytest.approx(a["best"], rel=1e-9)
    np.testing.assert_allclose(own.X, kernel.X, rtol=1e-9)
    for name, value in kernel.objectives.items():
        assert own.objectives[name] == pytest.approx(value, rel=1e-9, abs=1e-9), name
    from stewart_pin.design.machine import MachineEvaluator

    trajs = list(sp.standard_trajectories(robot.params, sample_rate=20.0).values())[:2]
    designs = [{"geometry.zh": 2.2, "pwcs.force": 12000.0}, {"geometry.zh": 2.28, "pwcs.force": 11000.0}]
    a = MachineEvaluator(robot.params, trajs).population(designs)
    b = MachineEvaluator(robot.params, trajs, "pinocchio").population(designs)
    assert a.valid.all() and b.valid.all()
    for fa, fb in zip(a.forces + a.speeds, b.forces + b.speeds):
        np.testing.assert_allclose(fb, fa, rtol=0, atol=1e-9 * np.abs(fa).max())
    with pytest.raises(sp.errors.OptimizationError, match="method: must be one of analytic, pinocchio"):
        MachineEvaluator(robot.params, trajs, "rnea")


def test_pinocchio_method_budget():
    """--method pinocchio is budgeted at its own cost per candidate (model + RNEA), so
    --max-hours refuses a run the kernel would do in time."""
    from stewart_pin.design.budget import (MACHINE_SAMPLE_SECONDS, PINOCCHIO_MODEL_SECONDS,
                                           PINOCCHIO_SAMPLE_SECONDS, estimate_run)

    kernel = estimate_run(50, 100, 1910, 1, 25, machine=True)
    own = estimate_run(50, 100, 1910, 1, 25, machine=True, method="pinocchio")
    pairs = 100 * 50.0 ** 2 * 2e-7
    assert kernel.seconds - pairs == pytest.approx(100 * 50 * 1910 * MACHINE_SAMPLE_SECONDS)
    assert own.seconds - pairs == pytest.approx(100 * 50 * (1910 * PINOCCHIO_SAMPLE_SECONDS + PINOCCHIO_MODEL_SECONDS))
    assert "by --method pinocchio" in own.time_rule() and "per candidate's model" in own.time_rule()


def test_population_written_in_place_equals_the_batch_of_each_candidate(robot, trajs, monkeypatch):
    """MachineEvaluator.population: the kernel's chunks write into the population's arrays
    (chunks of 2 here, so they split the candidates); each valid candidate's forces, speeds
    and accelerations equal its own actuator_forces_batch bit for bit, an invalid one's
    are zero, and its reason is the validation's."""
    from stewart_pin.design import machine
    from stewart_pin.fused import actuator_forces_batch

    monkeypatch.setattr(machine, "KERNEL_CHUNK", 2)
    designs = [GEOMETRY[0], {"geometry.zh": 0.5}, GEOMETRY[1], GEOMETRY[2], {"geometry.zh": 2.2}]
    ev = MachineEvaluator(robot.params, trajs)
    pop = ev.population(designs)
    assert pop.valid.tolist() == [True, False, True, True, True]
    assert "geometry" in pop.reasons[1] and pop.reasons[0] is None
    edges = np.cumsum([0] + [t.n_samples for t in trajs])
    for i, design in enumerate(designs):
        for k in range(len(trajs)):
            got = (pop.forces[k][i], pop.speeds[k][i], pop.accelerations[k][i])
            if not pop.valid[i]:
                assert all(np.all(a == 0.0) for a in got)
                continue
            ref = actuator_forces_batch([ev.machine(design)[1]], *ev._motion)
            a, b = edges[k], edges[k + 1]
            for g, r in zip(got, (ref.forces, ref.speeds, ref.accelerations)):
                np.testing.assert_array_equal(g, r[0, a:b, :6])
