"""Inverse-dynamics throughput on smooth trajectories of the default robot (9 legs).

Prints samples per second of
  A  the paper's Newton-Euler, fused kernel (stewart_pin.fused: kinematics + dynamics in
     one compiled loop; what actuator_forces(method="analytic") runs),
  N  the same equations in vectorized numpy, every detailed term returned
     (kinematics.leg_kinematics + analytic.inverse_dynamics),
  B  Pinocchio: assembled tree motion + batched C++ RNEA + structured closure solve,
  L  a plain per-sample Pinocchio loop (RNEA + closure Jacobians + dense 33x33 solve,
     on the first 400 samples, extrapolated),
all measured in this run, with ratios against L, for each trajectory length. Best of
several repeats (the machine may be shared). Then the first-call cost of the fused kernel
in a fresh process: compiling it (empty numba cache) and loading it from the cache.
Run: python benchmarks/bench_dynamics.py [--samples 2000 19000] [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import stewart_pin as sp
from stewart_pin import analytic, fused, kinematics, rnea
from stewart_pin.trajectory import Trajectory

TARGETS = {"A": 1_000_000, "N": 300_000, "B": 50_000}
NAMES = {"A": "A analytic Newton-Euler (fused kernel)", "N": "N analytic Newton-Euler (numpy)",
         "B": "B Pinocchio batched RNEA + closures", "L": "L Pinocchio per-sample loop"}
FIRST_CALL = """
import time, numpy as np
t0 = time.perf_counter()
from stewart_pin import fused
from stewart_pin.params import load_params
from stewart_pin.geometry import mechanism
mech = mechanism(load_params("fum"))
t1 = time.perf_counter()
fused.leg_forces(mech, np.zeros((2, 6)))
print(time.perf_counter() - t1)
"""


def smooth_trajectory(n: int) -> Trajectory:
    t = np.linspace(0.0, 4.0, n)
    w = np.array([1.1, 1.3, 0.9, 1.7, 1.5, 1.2]) * 2 * np.pi / 4.0
    amp = np.array([0.2, 0.2, 0.2, 0.15, 0.15, 0.25])
    return Trajectory(t, amp * np.sin(w * t[:, None]), amp * w * np.cos(w * t[:, None]),
                      -amp * w ** 2 * np.sin(w * t[:, None]), name="bench")


def best_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def first_call_seconds(cache_dir: str | None) -> float:
    """Seconds of the first fused call in a fresh process (``cache_dir``: an empty numba
    cache, i.e. a compile; None: the cache this checkout already has)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, check=True,
                         capture_output=True, text=True)
    return float(out.stdout.split()[-1])


def bench(robot, n_samples: int, repeat: int) -> None:
    traj = smooth_trajectory(n_samples)
    mech = robot.mechanism
    X, Xd, Xdd = traj.X, traj.Xdot, traj.Xddot
    n_loop = min(n_samples, 400)
    runs = {
        "A": lambda: fused.leg_forces(mech, X, Xd, Xdd),
        "N": lambda: analytic.inverse_dynamics(mech, kinematics.leg_kinematics(mech, X, Xd, Xdd)),
        "B": lambda: rnea.inverse_dynamics(robot, X, Xd, Xdd, batched=True),
        "L": lambda: rnea.inverse_dynamics(robot, X[:n_loop], Xd[:n_loop], Xdd[:n_loop], batched=False),
    }
    fa = fused.leg_forces(mech, X, Xd, Xdd).forces
    fn = analytic.inverse_dynamics(mech, kinematics.leg_kinematics(mech, X, Xd, Xdd)).leg_forces
    fb = rnea.inverse_dynamics(robot, X, Xd, Xdd).leg_forces
    scale = np.max(np.abs(fb))
    rate = {k: n_samples / best_time(fn_, repeat) for k, fn_ in runs.items() if k != "L"}
    rate["L"] = n_loop / best_time(runs["L"], max(2, repeat // 3))
    print(f"\n{n_samples}-sample trajectory, default robot (9 legs); max rel. diff "
          f"A vs N {np.max(np.abs(fa - fn)) / scale:.1e}, A vs B {np.max(np.abs(fa - fb)) / scale:.1e}")
    print(f"{'route':42} {'samples/s':>12} {'x loop':>8} {'target':>12}")
    for key in ("A", "N", "B", "L"):
        target = f"{TARGETS[key]:,}" if key in TARGETS else ""
        print(f"{NAMES[key]:42} {rate[key]:12,.0f} {rate[key] / rate['L']:8.1f} {target:>12}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, nargs="+", default=[2000, 19000])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    robot = sp.load()
    for n in args.samples:
        bench(robot, n, args.repeat)
    with tempfile.TemporaryDirectory() as empty:
        compile_s = first_call_seconds(empty)
    print(f"\nfused kernel, first call in a fresh process: {compile_s:.2f} s compiling (empty numba "
          f"cache), {first_call_seconds(None):.2f} s loading it from the cache")
    print("targets: A >= 1,000,000 samples/s on one core, N >= 300,000, B >= 50,000")


if __name__ == "__main__":
    main()
