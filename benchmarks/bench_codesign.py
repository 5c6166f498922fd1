"""Full-machine co-design candidates per second on one core.

A candidate is a whole machine: the FUM (built-in ``fum``, with its paper PWCS) with its
geometry changed (``geometry.zh`` and ``geometry.rb`` drawn within +-2 %), evaluated
along the six standard trajectories at the co-design sample rate (docs/codesign.md,
"## Sample rate"). Per candidate, measured in this run:

  build   the candidate's validated description and mechanism
          (``params.with_values(...)``, ``geometry.mechanism(params, pwcs=True)``),
  batch   :func:`stewart_pin.fused.actuator_forces_batch` of the whole population along
          the six trajectories (concatenated: one call),
  fused   one :func:`stewart_pin.fused.leg_forces` call per candidate and trajectory,
  numpy   the per-candidate numpy route (``analytic.inverse_dynamics`` of
          ``kinematics.leg_kinematics`` per trajectory),
  loop    the per-sample Pinocchio loop (``rnea.inverse_dynamics(..., batched=False)``)
          on a subset of the samples, extrapolated, plus building the candidate's
          Pinocchio model (``stewart_pin.load``),
  method  the optimizer's candidate forces by each ``optimize --method``
          (:class:`stewart_pin.design.machine.MachineEvaluator`): ``analytic`` (the
          fused kernel) and ``pinocchio`` (each candidate's model from the xacro URDF,
          batched RNEA with the loop closures) on a subset of the candidates,

printed as ms per candidate and candidates/s per core with ratios against the loop.

Then the whole candidate as the optimizer evaluates it (:func:`stewart_pin.design.executors.batch_objectives`)
with every constraint: ``docs/data/fum_drive.toml`` (the FUM with a drive, leg stiffness
and ``[limits] natural_frequency``), the eight variables of docs/codesign.md drawn at
random in their box (feasible and infeasible machines), the checked poses of ``stewart-pin
check`` (home and the six trajectories at 1 kHz and at the co-design rate); its parts
(forces: ``MachineEvaluator.population``; the same candidate without ``[limits]
natural_frequency``; the feasibility constraints by the compiled pass
and by the numpy route; the frequency screen by the compiled rest linearization and by
``modes.frequencies_batch``;
the drive figures ``motor``, ``electric_energy``, ``rms_torque``; the objectives) and
the ratio of the whole candidate to the kernel-only one (build + batch above), with the
load average; then the whole candidate and the kernel as the evaluator calls it (chunks
of 16 machines) alternated, their ratio (the median of the pairs) against the goal's: 3 ms
at the kernel speed of the machine where issue 23 set it (1.66 M samples/s). Best of several
repeats (the machine may be shared); BLAS limited to one thread.
Run: python benchmarks/bench_codesign.py [--rate 100] [--candidates 100] [--repeat 5] [--whole 100]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core (before numpy is imported)

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import stewart_pin as sp  # noqa: E402
from stewart_pin import analytic, fused, kinematics, rnea  # noqa: E402
from stewart_pin.geometry import mechanism  # noqa: E402
from stewart_pin.params import load_params  # noqa: E402

from bench_dynamics import best_time  # noqa: E402  (a sibling script)

RATE = 100.0  # Hz, the co-design sample rate chosen in docs/codesign.md
TARGET_MS = 10.0
WHOLE_TARGET_MS = 3.0  # issue 23: a whole candidate with every constraint
ISSUE_KERNEL_RATE = 1.66e6  # samples/s: the kernel alone on the machine where issue 23 set the goal
DRIVE_CONFIG = Path(__file__).resolve().parents[1] / "docs" / "data" / "fum_drive.toml"
BOX = {"geometry.zh": (2.15, 2.3), "geometry.rb": (1.8, 1.95), "geometry.rp": (0.95, 1.05),
       "geometry.db": (0.28, 0.36), "geometry.dp": (0.22, 0.30), "pwcs.rb": (1.2, 1.7),
       "pwcs.rp": (0.45, 1.35), "pwcs.force": (10000.0, 15000.0)}  # the co-design of docs/codesign.md
WHOLE_OBJECTIVES = ("cost", "motor", "electric_energy", "rms_torque")


def whole_candidate(rate: float, n: int, repeat: int, kernel_ms: float, batch_ms: float) -> dict[str, float]:
    """ms per candidate of the whole candidate (module docstring) and of its parts,
    printed with the ratio to ``kernel_ms`` (the kernel-only candidate of this run: build
    + kernel batch) and to ``batch_ms`` (the kernel batch alone)."""
    from stewart_pin._io import jsonable
    from stewart_pin.design.constraints import MachineConstraints, checked_pose_sets
    from stewart_pin.design.cost import payload_weight
    from stewart_pin.design.executors import batch_objectives, build_evaluator
    from stewart_pin.design.frequency import FrequencyScreen
    from stewart_pin.design.objectives import objective_values
    from stewart_pin.params import params_to_dict
    from stewart_pin.sizing import drive_objectives

    params = load_params(str(DRIVE_CONFIG))
    trajs = list(sp.standard_trajectories(params, sample_rate=rate).values())
    sets = checked_pose_sets(params, trajs, rate)
    ev = build_evaluator({"key": "bench", "params": jsonable(params_to_dict(params)), "trajectories": trajs,
                          "pose_sets": sets, "machine": True, "method": "analytic"})
    rng = np.random.default_rng(1)
    keys = list(BOX)
    X = np.column_stack([rng.uniform(*BOX[k], n) for k in keys])
    cost_args = (keys, WHOLE_OBJECTIVES, payload_weight(params), 0.5, 0.5, "critical_leg")
    batch_objectives(ev, X[:2], *cost_args)  # compile or load the kernels outside the timings
    pop = ev.forces.population([dict(zip(keys, map(float, row))) for row in X])
    mc, screen = ev.constraints, ev.constraints.screen
    numpy_mc = MachineConstraints(params, sets, compiled=False)
    numpy_screen = FrequencyScreen(params, sets, compiled=False)
    feasibility = [c for c in mc.names if c != "natural_frequency"]

    def constraints(m):
        cand = m.batch(pop.machines)
        m._lim = m.limits_of(cand)
        m._thr = m._lim.copy()
        return [m._worst(cand, k, c) for k, c in enumerate(m.names) if c in feasibility]

    candidates = [p for p, _ in pop.machines]
    few = max(1, repeat // 2)
    # the same candidate without the frequency screen: the description without [limits] natural_frequency
    raw = jsonable(params_to_dict(params))
    raw["limits"].pop("natural_frequency")
    ev_nf = build_evaluator({"key": "bench-nf", "params": raw, "trajectories": trajs, "pose_sets": sets,
                             "machine": True, "method": "analytic"})
    ms = {"whole": best_time(lambda: batch_objectives(ev, X, *cost_args), repeat),
          "whole nf": best_time(lambda: batch_objectives(ev_nf, X, *cost_args), repeat),
          "forces": best_time(lambda: ev.forces.population([dict(zip(keys, map(float, r))) for r in X]), repeat),
          "constraints": best_time(lambda: constraints(mc), repeat),
          "constraints numpy": best_time(lambda: constraints(numpy_mc), few),
          "frequency": best_time(lambda: screen.lowest(pop.machines), repeat),
          "frequency numpy": best_time(lambda: numpy_screen.lowest(pop.machines), few),
          "drive": best_time(lambda: drive_objectives(WHOLE_OBJECTIVES[1:], candidates, pop.forces, pop.speeds,
                                                      pop.accelerations, trajs), repeat),
          "objectives": best_time(lambda: objective_values(("cost",), pop.forces, pop.speeds, trajs,
                                                           *cost_args[2:], None), repeat)}
    ms["batch"] = best_time(lambda: mc.batch(pop.machines), repeat)
    cand = mc.batch(pop.machines)
    for m in (mc, numpy_mc):
        m._lim = m.limits_of(cand)
        m._thr = m._lim.copy()
    for k, c in enumerate(mc.names):  # each constraint alone, the candidate batch built
        if c in feasibility:
            ms[c] = best_time(lambda k=k, c=c: mc._worst(cand, k, c), repeat)
            ms[c + " numpy"] = best_time(lambda k=k, c=c: numpy_mc._worst(cand, k, c), few)
    ms = {k: 1e3 * v / n for k, v in ms.items()}
    # the whole candidate against the kernel as the evaluator calls it (chunks of 16 of this
    # population's machines along the six trajectories), alternated: a slow phase of the
    # machine (they last seconds on this VM) slows both of a pair
    mechs = [mech for _, mech in pop.machines if mech is not None]
    Xs, Xd, Xdd = (np.concatenate([getattr(t, k) for t in trajs]) for k in ("X", "Xdot", "Xddot"))

    def kernel_chunks():
        for i in range(0, len(mechs), 16):
            fused.actuator_forces_batch(mechs[i:i + 16], Xs, Xd, Xdd, on_error="mark")

    pairs = np.array([(best_time(kernel_chunks, 1) / len(mechs), best_time(lambda: batch_objectives(ev, X, *cost_args), 1) / n)
                      for _ in range(max(3, 2 * repeat))]) * 1e3
    ms["pair kernel"], ms["pair whole"] = pairs.min(axis=0)
    ms["pair ratio"] = float(np.median(pairs[:, 1] / pairs[:, 0]))
    goal_ratio = WHOLE_TARGET_MS / (len(Xs) / ISSUE_KERNEL_RATE * 1e3)
    G = batch_objectives(ev, X, *cost_args)[:, len(WHOLE_OBJECTIVES):]
    load = os.getloadavg()
    print(f"\nwhole candidate, every constraint ({DRIVE_CONFIG.name}: the eight variables of docs/codesign.md "
          f"at random, {n} candidates, {int((G <= 0).all(axis=1).sum())} feasible; load average "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f})")
    print(f"constraints: {', '.join(mc.names)} over {mc.n_poses} checked poses; natural frequency over "
          f"{len(screen.poses)} screened poses per candidate (compiled: one rest linearization per pose, "
          f"the lowest eigenvalue where it could be the lowest; numpy: 19 rest-dynamics kernel samples per "
          f"pose and eigh); objectives {', '.join(WHOLE_OBJECTIVES)}")
    rows = [("whole   batch_objectives, every constraint", "whole"),
            ("  the same without the natural frequency", "whole nf"),
            ("  forces  MachineEvaluator.population (build + kernel)", "forces"),
            ("  feasibility constraints, compiled pass", "constraints"),
            ("  feasibility constraints, numpy route", "constraints numpy"),
            ("  natural frequency screen, compiled rest pass", "frequency"),
            ("  natural frequency screen, modes.frequencies_batch", "frequency numpy"),
            ("  drive figures (sizing.drive_objectives)", "drive"),
            ("  objective cost", "objectives")]
    print(f"{'part':56} {'ms/cand':>8} {'x kernel':>9}")
    for label, key in rows:
        print(f"{label:56} {ms[key]:8.3f} {ms[key] / kernel_ms:9.2f}")
    print(f"\n{'feasibility constraints, ms/cand':48} {'compiled':>9} {'numpy':>9} {'x':>6}")
    print(f"{'  candidate batch (MachineBatch, shared)':48} {ms['batch']:9.3f}")
    for c in feasibility:
        print(f"{'  ' + c:48} {ms[c]:9.3f} {ms[c + ' numpy']:9.3f} {ms[c + ' numpy'] / ms[c]:6.1f}")
    print(f"kernel-only candidate (build + batch above): {kernel_ms:.3f} ms; whole candidate {ms['whole']:.3f} ms "
          f"= {ms['whole'] / kernel_ms:.2f} x; target <= {WHOLE_TARGET_MS:g} ms per candidate")
    print(f"kernel batch alone (dynamics of the batch row): {batch_ms:.3f} ms; whole candidate {ms['whole'] / batch_ms:.2f} x, "
          f"without the natural frequency {ms['whole nf']:.3f} ms = {ms['whole nf'] / batch_ms:.2f} x")
    print(f"alternated, {len(pairs)} pairs: the kernel in the evaluator's chunks {ms['pair kernel']:.3f} ms "
          f"({len(Xs) / ms['pair kernel'] * 1e3:,.0f} samples/s), batch_objectives {ms['pair whole']:.3f} ms; "
          f"ratio {ms['pair ratio']:.2f} x (median of the pairs); the goal, {WHOLE_TARGET_MS:g} ms at the "
          f"issue's kernel ({ISSUE_KERNEL_RATE / 1e6:.2f} M samples/s), is {goal_ratio:.2f} x")
    return ms


def designs(params, n: int, seed: int = 0) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    g = params.geometry
    return [{"geometry.zh": g.zh * rng.uniform(0.98, 1.02), "geometry.rb": g.rb * rng.uniform(0.98, 1.02)}
            for _ in range(n)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=RATE, help="sample rate of the trajectories, Hz")
    ap.add_argument("--candidates", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--loop-samples", type=int, default=300, help="samples of the Pinocchio loop (extrapolated)")
    ap.add_argument("--pinocchio-candidates", type=int, default=10,
                    help="candidates of the --method pinocchio timing")
    ap.add_argument("--whole", type=int, default=None,
                    help="candidates of the whole-candidate timing (default --candidates; 0: skip it)")
    args = ap.parse_args(argv)
    params = load_params("fum")
    trajs = list(sp.standard_trajectories(params, sample_rate=args.rate).values())
    X, Xd, Xdd = (np.concatenate([getattr(t, k) for t in trajs]) for k in ("X", "Xdot", "Xddot"))
    n = len(X)
    cands = designs(params, args.candidates)

    def build():
        return [mechanism(params.with_values(d), pwcs=True) for d in cands]

    mechs = build()
    fused.leg_forces(mechs[0], X[:2])  # load (or compile) the kernel outside the timings

    def per_candidate(fn):
        def run():
            for mech in mechs:
                for t in trajs:
                    fn(mech, t)
        return run

    ms = {
        "build": best_time(build, args.repeat),
        "batch": best_time(lambda: fused.actuator_forces_batch(mechs, X, Xd, Xdd), args.repeat),
        "fused": best_time(per_candidate(lambda m, t: fused.leg_forces(m, t.X, t.Xdot, t.Xddot)), args.repeat),
        "numpy": best_time(per_candidate(lambda m, t: analytic.inverse_dynamics(
            m, kinematics.leg_kinematics(m, t.X, t.Xdot, t.Xddot))), max(1, args.repeat // 2)),
    }
    ms = {k: 1e3 * v / len(cands) for k, v in ms.items()}
    # the per-sample loop: one candidate's model, a subset of its samples
    cand = params.with_values(cands[0])
    ms["model"] = 1e3 * best_time(lambda: sp.load(cand), max(1, args.repeat // 2))
    robot = sp.load(cand)
    k = min(args.loop_samples, n)
    ms["loop"] = 1e3 * best_time(lambda: rnea.inverse_dynamics(robot, X[:k], Xd[:k], Xdd[:k], batched=False),
                                 max(1, args.repeat // 2)) * n / k

    # the optimizer's candidate forces by each --method (MachineEvaluator.population)
    from stewart_pin.design.machine import MachineEvaluator

    few = cands[:args.pinocchio_candidates]
    by_method = {m: MachineEvaluator(params, trajs, m) for m in ("analytic", "pinocchio")}
    ms["method analytic"] = 1e3 * best_time(lambda: by_method["analytic"].population(cands), args.repeat) / len(cands)
    ms["method pinocchio"] = 1e3 * best_time(lambda: by_method["pinocchio"].population(few),
                                             max(1, args.repeat // 2)) / len(few)

    # the routes agree (candidate 0): batch = numpy (same equations), = Pinocchio (independent)
    out = fused.actuator_forces_batch(mechs, X, Xd, Xdd)
    ref = analytic.inverse_dynamics(mechs[0], kinematics.leg_kinematics(mechs[0], X, Xd, Xdd)).leg_forces
    pin_ref = rnea.inverse_dynamics(robot, X[:k], Xd[:k], Xdd[:k]).leg_forces
    scale = np.max(np.abs(ref))
    print(f"FUM + paper PWCS, geometry.zh and geometry.rb within +-2 % ({len(cands)} candidates); six standard "
          f"trajectories at {args.rate:g} Hz = {n} samples per candidate, 9 legs")
    print(f"max rel. diff of candidate 0: batch vs numpy {np.max(np.abs(out.forces[0] - ref)) / scale:.1e}, "
          f"batch vs Pinocchio {np.max(np.abs(out.forces[0, :k] - pin_ref)) / scale:.1e}")
    rows = [("batch  fused kernel, whole population, one call", ms["batch"], ms["build"]),
            ("fused  fused kernel, one call per trajectory", ms["fused"], ms["build"]),
            ("numpy  per-candidate numpy Newton-Euler", ms["numpy"], ms["build"]),
            ("loop   per-sample Pinocchio loop", ms["loop"], ms["model"])]
    loop_total = ms["loop"] + ms["model"]
    print(f"\n{'route':50} {'dynamics':>9} {'build':>7} {'total':>8} {'cand/s':>8} {'x loop':>7}")
    print(f"{'':50} {'ms/cand':>9} {'ms/cand':>7} {'ms/cand':>8} {'per core':>8}")
    for name, dyn, b in rows:
        total = dyn + b
        print(f"{name:50} {dyn:9.3f} {b:7.3f} {total:8.3f} {1e3 / total:8.1f} {loop_total / total:7.1f}")
    print(f"\nbuild: description + mechanism {ms['build']:.3f} ms (analytic routes); description + "
          f"Pinocchio model {ms['model']:.1f} ms (loop)")
    print(f"dynamics samples/s per core: batch {n / ms['batch'] * 1e3:,.0f}, fused {n / ms['fused'] * 1e3:,.0f}, "
          f"numpy {n / ms['numpy'] * 1e3:,.0f}, loop {n / ms['loop'] * 1e3:,.0f}")
    kernel = ms["batch"] + ms["build"]
    print(f"optimize --method, candidate forces per candidate: analytic {ms['method analytic']:.3f} ms "
          f"({ms['method analytic'] / kernel:.2f} x the kernel batch + build), pinocchio "
          f"{ms['method pinocchio']:.1f} ms ({ms['method pinocchio'] / kernel:.0f} x)")
    print(f"target: batch route (build + dynamics) <= {TARGET_MS:g} ms per candidate on one core at the "
          f"co-design rate ({RATE:g} Hz)")
    whole = args.candidates if args.whole is None else args.whole
    if whole > 0:
        whole_candidate(args.rate, whole, args.repeat, kernel, ms["batch"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
