"""Natural-frequency throughput: the check poses of the default robot with leg stiffness.

Times :func:`stewart_pin.modes.natural_modes` (analytic route) over home + the six
standard trajectories at the sample rate given (default 1 kHz: about 19,000 poses, one
compiled rest linearization and one 6x6 eigenproblem each), against the baseline of the
same run: the fused inverse dynamics of those poses alone (one kernel sample each). Prints
the time (target: under 0.5 s), the ratio to the baseline, the share of the rest
linearization (:func:`stewart_pin.modes.rest_dynamics`) and what the 19 fused-kernel
samples per pose of the reference route (``modes.frequencies_batch``) would cost. Best of
several repeats (the machine may be shared).
Run: python benchmarks/bench_modes.py [--sample-rate 1000] [--repeat 7]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from bench_dynamics import best_time  # the same best-of-N timer (benchmarks/ is on the path)

import stewart_pin as sp
from stewart_pin import fused
from stewart_pin.modes import natural_modes, rest_dynamics
from stewart_pin.trajectory import standard_trajectories

TARGET_S = 0.5
CONFIG = Path(__file__).parents[1] / "docs" / "data" / "fum_drive.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sample-rate", type=float, default=1000.0)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    robot = sp.load(CONFIG)
    X = np.vstack([np.zeros((1, 6))] + [t.X for t in standard_trajectories(robot, args.sample_rate).values()])
    zeros = np.zeros_like(X)
    natural_modes(robot, X[:10])  # warm-up (compiles the kernel)
    t_modes = best_time(lambda: natural_modes(robot, X), args.repeat)
    t_base = best_time(lambda: fused.leg_forces(robot.mechanism, X, zeros, zeros), args.repeat)
    t_rest = best_time(lambda: rest_dynamics(robot.mechanism, X), args.repeat)
    X19 = np.tile(X, (19, 1))
    t_kernel = best_time(lambda: fused.leg_forces(robot.mechanism, X19, np.zeros_like(X19),
                                                  np.zeros_like(X19)), args.repeat)
    print(f"{len(X)} poses, {args.sample_rate:g} Hz, best of {args.repeat}")
    print(f"natural_modes: {t_modes:.3f} s, {len(X) / t_modes:.3g} poses/s "
          f"(target < {TARGET_S} s: {'met' if t_modes < TARGET_S else 'MISSED'})")
    print(f"  baseline (static forces of the same poses, one kernel sample each): {t_base:.4f} s; "
          f"ratio {t_modes / t_base:.1f}")
    print(f"  of which the rest linearization (modes.rest_dynamics): {t_rest:.3f} s ({100 * t_rest / t_modes:.0f} %)")
    print(f"  the reference route's 19 kernel samples per pose alone: {t_kernel:.3f} s "
          f"({t_kernel / t_rest:.1f} x the rest linearization)")


if __name__ == "__main__":
    main()
