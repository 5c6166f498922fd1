#!/usr/bin/env python
"""Calibrate the unpublished values of the FUM Stewart against the paper's published
no-PWCS figures (method section 9).

    python scripts/calibrate_fum.py [--seed 1] [--maxiter 40] [--popsize 10]
        [--out docs/reproduction_fit.json] [--mrp both|origin|com] [--rate 200]
        [--write-toml] [--docs docs/reproduction.md]

What is fitted (all WITHOUT the PWCS, the paper's figures):

- roll is the critical trajectory (largest |actuator force| of the six standard ones),
- roll: maximum actuator force 15.4 kN, minimum -2.9 kN,
- maximum static force 10.1 kN = max at rest over the 3^6 workspace grid incl. corners
  (``run_study(...).results["static_max_force"]["without_pwcs"]``),
- |max| >> |min| in every trajectory (taken as |min| <= 0.5 max),
- every grid pose and every standard-trajectory pose inside the stroke with a margin of
  at least 3 % of the stroke at both ends.

Free values (bounds and a one-line justification each in ``BOUNDS``): the joint circles
rb, rp, the pair chords db, dp, the neutral height zh, the actuator cylinder/piston masses
and centre-of-mass positions, the platform-structure mass, centre-of-mass height and
radius of gyration. Derived from them (not free, see ``derived_values``): the stroke S and
dead length D (the smallest stroke holding the needed leg-length range with a
``DESIGN_MARGIN`` margin at both ends), the leg-body inertias (slender bodies spanning the
retracted length / the rod length) and the platform inertia (flat plate). The motion
reference point (``workspace.mrp``) is a discrete choice: the joint-plane centre
(``origin``) or the payload's centre of mass (``com``, 1 m above it); both are calibrated
and the one meeting the targets best is kept.

Optimizer: ``scipy.optimize.differential_evolution`` (fixed seed, one worker, no built-in
polish), then a bounded Nelder-Mead polish, inside the loop the analytic method at
``--rate`` Hz. The rounded design (mm, kg, 0.1 kg m^2) is re-verified with
``run_study`` at 1 kHz with both formulations (analytic and pinocchio must agree).

Outputs: the fit JSON (atomic), with ``--write-toml`` the values in
``stewart_pin/robots/fum.toml`` (values only; comments and structure kept), and the
generated tables of ``--docs`` between ``<!-- fit:begin -->`` and ``<!-- fit:end -->``.
"""

from __future__ import annotations

import argparse
import copy
import math
import re
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution, minimize

from stewart_pin import analytic, kinematics
from stewart_pin._io import atomic_write_json, atomic_write_text
from stewart_pin.errors import StewartPinError
from stewart_pin.geometry import mechanism
from stewart_pin.joints import electric_base_joints, electric_platform_joints
from stewart_pin.params import DOF_NAMES, default_config_path, load_params, params_from_dict, params_to_dict
from stewart_pin.trajectory import standard_trajectories, workspace_grid

ROOT = Path(__file__).resolve().parents[1]

# ----------------------------------------------------------------------------- targets
TARGETS = {  # method section 9, FUM Stewart without PWCS (N)
    "roll_max": 15400.0,
    "roll_min": -2900.0,
    "static_max": 10100.0,
}
TOLERANCE = 0.03          # each target within 3 %
MIN_RATIO = 0.5           # "|max| >> |min|": |min| <= MIN_RATIO * max in every trajectory
CRITICAL_MARGIN = 0.02    # roll's peak |force| must exceed every other one's by 2 %
STROKE_MARGIN = 0.03      # required margin (fraction of the stroke) at both ends
DESIGN_MARGIN = 0.035     # margin designed for (a little above STROKE_MARGIN, for rounding)
MRP_CHOICES = {"origin": [0.0, 0.0, 0.0], "com": [0.0, 0.0, 1.0]}

# ----------------------------------------------------------------------------- bounds
# name: (low, high, unit, one-line justification)
BOUNDS: dict[str, tuple[float, float, str, str]] = {
    "rb": (1.20, 1.90, "m",
           "base joint circle; the paper's PWCS base joints lie on Rb in [1.20, 1.70] m among "
           "the electric ones, a 2.4 t simulator base is 2.5-4 m across"),
    "rp": (0.70, 1.40, "m",
           "platform joint circle; the paper's PWCS bounds Rp in [0.45, 1.35] m, a platform "
           "carrying a 2.4 t cab is 2-3 m across"),
    "db": (0.15, 0.50, "m",
           "chord of a base joint pair; >= 0.15 m for two U-joint housings side by side, "
           "<= 0.5 m keeps the usual near-3-3 layout"),
    "dp": (0.15, 0.50, "m",
           "chord of a platform joint pair; same reasoning for two spherical-joint housings"),
    "zh": (1.80, 3.60, "m",
           "neutral height between the joint planes; the stroke holding all 64 workspace "
           "corners (~2 m) plus a dead length needs long legs"),
    "cylinder_mass": (60.0, 180.0, "kg",
                      "servo motor + gearbox/belt (20-35 kg) + ball screw and tube of a "
                      "15-20 kN electric actuator with a 1.5-2.5 m stroke (40-140 kg)"),
    "cylinder_com_frac": (0.30, 0.50, "-",
                          "cylinder com from the U joint as a fraction of the retracted "
                          "length; the motor at the base end pulls it below mid-length"),
    "piston_mass": (15.0, 70.0, "kg",
                    "hollow rod (~80 mm, 1.5-2.5 m) + ball nut + rod end / spherical "
                    "joint housing"),
    "piston_com_frac": (0.40, 0.60, "-",
                        "piston com from the spherical joint as a fraction of the rod length "
                        "(S + 0.2 m); the nut at the far end pushes it beyond mid-length"),
    "platform_mass": (400.0, 1500.0, "kg",
                      "welded steel / aluminium frame 2-3.5 m across carrying a 2.4 t cab "
                      "(structure 15-60 % of the payload)"),
    "platform_com_z": (0.05, 0.40, "m",
                       "structure com above the spherical-joint plane (joints hang under the "
                       "frame)"),
    "platform_gyration": (0.60, 1.40, "m",
                          "radius of gyration about z of a frame 2-3.5 m across "
                          "(flat plate: Ixx = Iyy = m k^2 / 2, Izz = m k^2)"),
}
NAMES = list(BOUNDS)
LOWER = np.array([BOUNDS[k][0] for k in NAMES])
UPPER = np.array([BOUNDS[k][1] for k in NAMES])

DEAD_LENGTH_MIN = 0.30    # m: motor/bearing housing, nut, end fittings and both joint offsets
ROD_EXTRA = 0.20          # m: rod length = stroke + nut and rod-end housing
CYLINDER_RADIUS = 0.09    # m: housing radius of the actuator (axial inertia m r^2 / 2)
ROD_RADIUS = 0.04         # m: rod radius
REG_WEIGHT = 1e-4         # weak pull to the middle of the bounds (picks one of many optima)

DERIVED_JUSTIFICATION = {
    "stroke": "smallest stroke holding the leg-length range over the 3^6 grid and the six "
              "standard trajectories with a 3.5 % margin at both ends",
    "dead_length": f"the rest of the minimum length (min = S + D); must be >= {DEAD_LENGTH_MIN} m "
                   "(motor/bearing housing, nut, end fittings, joint offsets)",
    "cylinder_inertia": "slender body spanning the retracted length S + D: "
                        f"m (L^2 / 12 + r^2 / 4), axial m r^2 / 2, r = {CYLINDER_RADIUS} m",
    "piston_inertia": f"slender rod of length S + {ROD_EXTRA} m: m (L^2 / 12 + r^2 / 4), "
                      f"axial m r^2 / 2, r = {ROD_RADIUS} m",
    "platform_inertia": "flat plate of radius of gyration k: [m k^2 / 2, m k^2 / 2, m k^2]",
}


# ----------------------------------------------------------------------------- model
class Problem:
    """The calibration problem for one MRP choice: builds a configuration from the free
    values and evaluates the published figures (analytic method, without PWCS)."""

    def __init__(self, mrp: str, rate: float, base_cfg: dict[str, Any] | None = None):
        self.mrp_name = mrp
        self.rate = rate
        self.base = copy.deepcopy(base_cfg or params_to_dict(load_params(default_config_path())))
        self.base["workspace"]["mrp"] = list(MRP_CHOICES[mrp])
        ws = params_from_dict(self.base).workspace
        self.trajs = standard_trajectories(ws, rate)
        self.grid = workspace_grid(ws, 3)
        self.visited = np.unique(np.concatenate([t.X for t in self.trajs.values()]), axis=0)
        self.n_eval = 0

    # -- configuration ----------------------------------------------------------
    def leg_length_range(self, values: dict[str, float]) -> tuple[float, float]:
        """Smallest and largest leg length over the grid and the trajectory poses."""
        cfg = copy.deepcopy(self.base)
        g = cfg["geometry"]
        g.update({k: values[k] for k in ("rb", "rp", "db", "dp", "zh")})
        # placeholder limits around the home length (the sweep checks no stroke)
        home = np.linalg.norm(np.array([0.0, 0.0, values["zh"]])
                              + electric_platform_joints(values["rp"], values["dp"])
                              - electric_base_joints(values["rb"], values["db"]), axis=1)
        g["stroke"], g["dead_length"] = 0.75 * float(home.min()), 1e-3 * float(home.min())
        mech = mechanism(params_from_dict(cfg), pwcs=False)
        _, lg, _ = kinematics.leg_vectors(mech, self.grid)
        _, lt, _ = kinematics.leg_vectors(mech, self.visited)
        return float(min(lg.min(), lt.min())), float(max(lg.max(), lt.max()))

    def config(self, values: dict[str, float], stroke: float | None = None,
               dead_length: float | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        """The robot description for ``values`` and the derived values. ``stroke`` and
        ``dead_length`` override the derived ones (for the rounded design)."""
        lmin, lmax = self.leg_length_range(values)
        s = (lmax - lmin) / (1.0 - 2.0 * DESIGN_MARGIN) if stroke is None else stroke
        d = lmin - (1.0 + DESIGN_MARGIN) * s if dead_length is None else dead_length
        derived = derived_values(values, s, d)
        derived.update(needed_min_length=lmin, needed_max_length=lmax)
        cfg = copy.deepcopy(self.base)
        g = cfg["geometry"]
        g.update({k: values[k] for k in ("rb", "rp", "db", "dp", "zh")})
        g["stroke"], g["dead_length"] = s, max(d, 0.01)  # the shortfall is penalized
        cfg["legs"].update({k: derived[k] for k in (
            "cylinder_mass", "cylinder_com", "cylinder_inertia",
            "piston_mass", "piston_com", "piston_inertia")})
        cfg["platform"].update(mass=values["platform_mass"],
                               com=[0.0, 0.0, values["platform_com_z"]],
                               inertia=derived["platform_inertia"])
        return cfg, derived

    # -- figures -----------------------------------------------------------------
    def figures(self, cfg: dict[str, Any]) -> dict[str, Any]:
        """Published figures of ``cfg`` (analytic, without PWCS, at ``self.rate``)."""
        params = params_from_dict(cfg)
        mech = mechanism(params, pwcs=False)
        traj = {}
        for name, tr in self.trajs.items():
            kin = kinematics.leg_kinematics(mech, tr.X, tr.Xdot, tr.Xddot, times=tr.times)
            f = analytic.inverse_dynamics(mech, kin).leg_forces
            traj[name] = {"max": float(f.max()), "min": float(f.min())}
        z = np.zeros_like(self.grid)
        kin = kinematics.leg_kinematics(mech, self.grid, z, z)
        static = analytic.inverse_dynamics(mech, kin).leg_forces
        zv = np.zeros_like(self.visited)
        kin = kinematics.leg_kinematics(mech, self.visited, zv, zv)
        static_v = analytic.inverse_dynamics(mech, kin).leg_forces
        _, lg, _ = kinematics.leg_vectors(mech, self.grid)
        _, lt, _ = kinematics.leg_vectors(mech, self.visited)
        g = params.geometry
        margin_lo = (min(lg.min(), lt.min()) - g.min_length) / g.stroke
        margin_hi = (g.max_length - max(lg.max(), lt.max())) / g.stroke
        peak = {n: max(abs(v["max"]), abs(v["min"])) for n, v in traj.items()}
        return {
            "roll_max": traj["roll"]["max"],
            "roll_min": traj["roll"]["min"],
            "static_max": float(static.max()),
            "static_max_trajectory_poses": float(static_v.max()),
            "critical": max(peak, key=peak.get),
            "peak": peak,
            "ratio": {n: (abs(min(v["min"], 0.0)) / v["max"]) if v["max"] > 0 else math.inf
                      for n, v in traj.items()},
            "trajectories": traj,
            "stroke_margin_min": float(margin_lo),
            "stroke_margin_max": float(margin_hi),
        }

    # -- cost ----------------------------------------------------------------------
    def residuals(self, fig: dict[str, Any]) -> dict[str, float]:
        return {k: (fig[k] - t) / abs(t) for k, t in TARGETS.items()}

    def cost_parts(self, x: np.ndarray) -> tuple[float, dict[str, Any] | None]:
        values = dict(zip(NAMES, np.clip(x, LOWER, UPPER)))
        try:
            cfg, derived = self.config(values)
            fig = self.figures(cfg)
        except (StewartPinError, FloatingPointError, ValueError):
            return 1e3, None
        res = self.residuals(fig)
        cost = sum(r * r for r in res.values())
        roll_peak = fig["peak"]["roll"]
        crit = sum(max(0.0, p / roll_peak - (1.0 - CRITICAL_MARGIN)) ** 2
                   for n, p in fig["peak"].items() if n != "roll")
        ratio = sum(max(0.0, r - MIN_RATIO) ** 2 for r in fig["ratio"].values())
        dead = max(0.0, (DEAD_LENGTH_MIN - derived["dead_length"]) / 0.1) ** 2
        u = (x - LOWER) / (UPPER - LOWER) - 0.5
        reg = REG_WEIGHT * float(u @ u)
        cost += 10.0 * crit + 10.0 * ratio + dead + reg
        return float(cost), {"figures": fig, "derived": derived, "residuals": res,
                             "penalties": {"critical": crit, "ratio": ratio, "dead_length": dead,
                                           "regularization": reg}}

    def cost(self, x: np.ndarray) -> float:
        self.n_eval += 1
        return self.cost_parts(x)[0]


def derived_values(values: dict[str, float], stroke: float, dead: float) -> dict[str, Any]:
    """Stroke-dependent leg bodies and the platform inertia (see DERIVED_JUSTIFICATION)."""
    lc = stroke + dead
    lp = stroke + ROD_EXTRA
    mc, mp = values["cylinder_mass"], values["piston_mass"]
    ic = mc * (lc ** 2 / 12.0 + CYLINDER_RADIUS ** 2 / 4.0)
    ip = mp * (lp ** 2 / 12.0 + ROD_RADIUS ** 2 / 4.0)
    mpl, k = values["platform_mass"], values["platform_gyration"]
    return {
        "stroke": stroke,
        "dead_length": dead,
        "cylinder_mass": mc,
        "cylinder_com": values["cylinder_com_frac"] * lc,
        "cylinder_inertia": [ic, ic, mc * CYLINDER_RADIUS ** 2 / 2.0],
        "piston_mass": mp,
        "piston_com": values["piston_com_frac"] * lp,
        "piston_inertia": [ip, ip, mp * ROD_RADIUS ** 2 / 2.0],
        "platform_inertia": [mpl * k * k / 2.0, mpl * k * k / 2.0, mpl * k * k],
    }


# ----------------------------------------------------------------------------- rounding
def rounded_design(problem: "Problem", x: np.ndarray) -> tuple[dict[str, Any], dict[str, Any]]:
    """Free values rounded to engineering precision (mm, kg), stroke rounded up and dead
    length down to mm (margins never shrink below the designed ones by rounding), leg
    and platform bodies recomputed from the rounded values and rounded too."""
    v = dict(zip(NAMES, np.clip(x, LOWER, UPPER)))
    for k in ("rb", "rp", "db", "dp", "zh", "platform_com_z", "platform_gyration"):
        v[k] = round(float(v[k]), 3)
    for k in ("cylinder_mass", "piston_mass", "platform_mass"):
        v[k] = float(round(float(v[k])))
    for k in ("cylinder_com_frac", "piston_com_frac"):
        v[k] = float(v[k])
    lmin, lmax = problem.leg_length_range(v)
    s = math.ceil(1000.0 * (lmax - lmin) / (1.0 - 2.0 * DESIGN_MARGIN)) / 1000.0
    d = math.floor(1000.0 * (lmin - (1.0 + DESIGN_MARGIN) * s)) / 1000.0
    cfg, derived = problem.config(v, stroke=s, dead_length=d)
    legs = cfg["legs"]
    for part in ("cylinder", "piston"):
        legs[f"{part}_com"] = round(legs[f"{part}_com"], 3)
        legs[f"{part}_inertia"] = [round(legs[f"{part}_inertia"][0], 2)] * 2 + \
            [round(legs[f"{part}_inertia"][2], 3)]
    pl = cfg["platform"]
    pl["inertia"] = [float(round(i)) for i in pl["inertia"]]
    derived.update({k: legs[k] for k in legs})
    derived["platform_inertia"] = pl["inertia"]
    return cfg, {"free": v, "derived": derived}


# ----------------------------------------------------------------------------- verification
def verify(cfg: dict[str, Any]) -> dict[str, Any]:
    """The rounded design through the project's own pipeline: run_study at 1 kHz with
    both formulations, stroke margins at 1 kHz, PWCS leg lengths."""
    import stewart_pin
    from stewart_pin.study import run_study

    robot = stewart_pin.load(cfg)
    out: dict[str, Any] = {}
    for method in ("analytic", "pinocchio"):
        t0 = time.perf_counter()
        r = run_study(robot, method, 1000.0).results
        out[method] = {
            "critical_trajectory": r["critical_trajectory"],
            "ranking": r["critical_ranking"],
            "roll_max": max(r["trajectories"]["roll"]["without_pwcs"]["max"]),
            "roll_min": min(r["trajectories"]["roll"]["without_pwcs"]["min"]),
            "static_max": r["static_max_force"]["without_pwcs"],
            "static_max_trajectory_poses": r["static_max_force_trajectory_poses"]["without_pwcs"],
            "unreachable_grid_poses": r["static"]["without_pwcs"]["workspace_grid"]["unreachable_poses"],
            "unreachable_trajectory_poses":
                r["static"]["without_pwcs"]["trajectory_poses"]["unreachable_poses"],
            "worst_static_pose": r["static"]["without_pwcs"]["workspace_grid"]["worst_pose"],
            "trajectories": {n: {"max": max(t["without_pwcs"]["max"]),
                                 "min": min(t["without_pwcs"]["min"])}
                             for n, t in r["trajectories"].items()},
            "with_pwcs": {n: {"max": max(t["with_pwcs"]["max"]), "min": min(t["with_pwcs"]["min"])}
                          for n, t in r["trajectories"].items()},
            "elapsed_s": time.perf_counter() - t0,
        }
    a, b = out["analytic"], out["pinocchio"]
    keys = ("roll_max", "roll_min", "static_max", "static_max_trajectory_poses")
    out["max_relative_difference"] = max(abs(a[k] - b[k]) / abs(a[k]) for k in keys)
    # stroke margins and the symmetry claim at 1 kHz
    p1k = Problem(_mrp_name(cfg), 1000.0, cfg)
    fig = p1k.figures(cfg)
    out["stroke_margin_min"], out["stroke_margin_max"] = fig["stroke_margin_min"], fig["stroke_margin_max"]
    out["ratio"] = fig["ratio"]
    out["extremes"] = roll_extremes(robot, p1k)
    out["pwcs_leg_lengths"] = pwcs_lengths(robot, p1k)
    return out


def _mrp_name(cfg: dict[str, Any]) -> str:
    for name, m in MRP_CHOICES.items():
        if np.allclose(cfg["workspace"]["mrp"], m):
            return name
    raise ValueError(f"unknown mrp {cfg['workspace']['mrp']}")


def roll_extremes(robot, problem: "Problem") -> dict[str, Any]:
    """Where the roll maximum and minimum occur (method section 9: same position, same
    speed and acceleration, opposite directions)."""
    from stewart_pin.forces import actuator_forces

    tr = problem.trajs["roll"]
    f = actuator_forces(robot, tr, "analytic", pwcs=False).actuator_forces
    out = {}
    for name, k in (("max", np.unravel_index(np.argmax(f), f.shape)),
                    ("min", np.unravel_index(np.argmin(f), f.shape))):
        i = k[0]
        out[name] = {"force": float(f[k]), "leg": int(k[1]) + 1, "time": float(tr.times[i]),
                     "roll_deg": float(np.degrees(tr.X[i, 3])),
                     "roll_rate_deg": float(np.degrees(tr.Xdot[i, 3])),
                     "roll_acc_deg": float(np.degrees(tr.Xddot[i, 3]))}
    return out


def pwcs_lengths(robot, problem: "Problem") -> dict[str, float]:
    """Pneumatic leg lengths over the grid and the trajectory poses (no stroke limit is
    configured for them; reported so a designer can size the cylinders)."""
    mech = robot.variant(pwcs=True).mechanism
    _, lg, _ = kinematics.leg_vectors(mech, problem.grid)
    _, lt, _ = kinematics.leg_vectors(mech, problem.visited)
    lengths = np.concatenate([lg[:, 6:].ravel(), lt[:, 6:].ravel()])
    return {"min": float(lengths.min()), "max": float(lengths.max()),
            "range": float(lengths.max() - lengths.min())}


# ----------------------------------------------------------------------------- sensitivity
def sensitivity(problem: "Problem", free: dict[str, float], step: float = 0.05) -> dict[str, Any]:
    """Change of each target (N) for +``step`` of each free value's bound range, stroke
    and dead length re-derived (central differences, analytic, ``problem.rate``)."""
    x0 = np.array([free[k] for k in NAMES])
    table = {}
    for j, name in enumerate(NAMES):
        h = step * (UPPER[j] - LOWER[j])
        figs = []
        for sgn in (1.0, -1.0):
            x = x0.copy()
            x[j] += sgn * h
            cfg, _ = problem.config(dict(zip(NAMES, x)))
            figs.append(problem.figures(cfg))
        row = {k: (figs[0][k] - figs[1][k]) / 2.0 for k in TARGETS}
        row["surge_peak"] = (figs[0]["peak"]["surge"] - figs[1]["peak"]["surge"]) / 2.0
        row["step"] = h
        table[name] = row
    return table


# ----------------------------------------------------------------------------- fitting
def fit(problem: "Problem", seed: int, maxiter: int, popsize: int, log) -> dict[str, Any]:
    t0 = time.perf_counter()
    best = {"cost": math.inf}

    def callback(xk, convergence=None):
        c, info = problem.cost_parts(xk)
        gen = callback.gen = getattr(callback, "gen", 0) + 1
        if info is not None:
            f = info["figures"]
            log(f"  [{problem.mrp_name}] gen {gen:3d}  cost {c:.5f}  roll {f['roll_max'] / 1e3:6.2f}/"
                f"{f['roll_min'] / 1e3:6.2f} kN  static {f['static_max'] / 1e3:6.2f} kN  critical "
                f"{f['critical']}  ({time.perf_counter() - t0:.0f} s, {problem.n_eval} evals)")

    de = differential_evolution(problem.cost, list(zip(LOWER, UPPER)), seed=seed, maxiter=maxiter,
                                popsize=popsize, tol=1e-8, mutation=(0.5, 1.0), recombination=0.7,
                                init="sobol", polish=False, workers=1, updating="immediate",
                                callback=callback)
    log(f"  [{problem.mrp_name}] DE done: cost {de.fun:.6f} after {de.nit} generations; "
        "Nelder-Mead polish ...")
    nm = minimize(problem.cost, de.x, method="Nelder-Mead", bounds=list(zip(LOWER, UPPER)),
                  options={"maxfev": 1500, "xatol": 1e-5, "fatol": 1e-9, "adaptive": True})
    x = nm.x if nm.fun < de.fun else de.x
    cost, info = problem.cost_parts(x)
    log(f"  [{problem.mrp_name}] polished: cost {cost:.6f}")
    best.update(cost=cost, x=x, info=info, de_cost=float(de.fun), de_generations=int(de.nit),
                polish_cost=float(nm.fun), evaluations=problem.n_eval,
                elapsed_s=time.perf_counter() - t0)
    return best


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    return obj
