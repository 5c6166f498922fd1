"""Random but valid robot descriptions (dicts for ``stewart_pin.load``) and smooth
trajectories, for the cross-formulation tests. Seeded: same seed, same robot."""

from __future__ import annotations

import copy

import numpy as np

from stewart_pin.params import default_config_path, load_params, params_to_dict
from stewart_pin.trajectory import Trajectory


def _random_rotation(rng) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def _random_inertia(rng, scale: float, full: bool) -> list:
    a, b = rng.uniform(0.3, 1.0, 2) * scale
    c = rng.uniform(abs(a - b), a + b) if full else rng.uniform(0.05, 0.3) * scale
    p = np.array([a, b, c])
    if not full:
        return p.tolist()
    R = _random_rotation(rng)
    return (R @ np.diag(p) @ R.T).tolist()


def _leg_bodies(rng, massless: bool) -> dict:
    k = 0.0 if massless else 1.0
    return {
        "cylinder_mass": k * rng.uniform(5, 80),
        "cylinder_com": rng.uniform(0.1, 0.7),
        "cylinder_inertia": (k * rng.uniform(0.05, 1.0, 3) * [8, 6, 0.3]).tolist() if not massless else [0.0, 0.0, 0.0],
        "piston_mass": k * rng.uniform(2, 30),
        "piston_com": rng.uniform(0.1, 0.7),
        "piston_inertia": (k * rng.uniform(0.05, 1.0, 3) * [3, 2, 0.05]).tolist() if not massless else [0.0, 0.0, 0.0],
    }


def _fix_triangle(inertia: list) -> list:
    a, b, c = inertia
    return [a, b, float(np.clip(c, abs(a - b), a + b))] if a + b > 0 else [0.0, 0.0, 0.0]


def random_config(seed: int, *, pwcs: bool = True, massless_legs: bool = False) -> dict:
    """An irregular robot: explicit joint coordinates (perturbed 6-6 + random pneumatic
    joints), random ujoint convention, off-centre load with full 3x3 inertias, legs
    with unequal transverse inertias (or massless), slightly tilted gravity."""
    rng = np.random.default_rng(seed)
    cfg = copy.deepcopy(params_to_dict(load_params(default_config_path())))
    base_angles = np.radians([60, 60, 180, 180, 300, 300]) + rng.uniform(0.1, 0.25) * np.array([-1, 1] * 3)
    plat_angles = np.radians([0, 120, 120, 240, 240, 360]) + rng.uniform(0.1, 0.3) * np.array([1, -1] * 3)
    rb, rp = rng.uniform(1.0, 1.8), rng.uniform(0.5, 1.3)
    base_angles += rng.normal(0, 0.04, 6)
    plat_angles += rng.normal(0, 0.04, 6)
    base = np.stack([-rb * np.sin(base_angles), rb * np.cos(base_angles), rng.normal(0, 0.03, 6)], 1)
    plat = np.stack([-rp * np.sin(plat_angles), rp * np.cos(plat_angles), rng.normal(0, 0.03, 6)], 1)
    zh = rng.uniform(1.4, 2.4)
    lengths = np.linalg.norm(np.array([0, 0, zh]) + plat - base, axis=1)
    stroke = float(lengths.max() - lengths.min()) + 0.8
    dead = float(lengths.min()) - 0.4 - stroke
    if dead <= 0.05:  # keep a positive dead length: lift the platform
        zh += 0.05 - dead + 0.4
        lengths = np.linalg.norm(np.array([0, 0, zh]) + plat - base, axis=1)
        stroke = float(lengths.max() - lengths.min()) + 0.8
        dead = float(lengths.min()) - 0.4 - stroke
    cfg["name"] = f"random{seed}"
    cfg["gravity"] = [float(v) for v in rng.normal(0, 0.3, 3) + [0, 0, -9.81]]
    cfg["geometry"] = {
        "base_joints": base.tolist(), "platform_joints": plat.tolist(), "zh": zh,
        "stroke": stroke, "dead_length": dead,
        "ujoint_axis": str(rng.choice(["perpendicular", "tangential", "radial"])),
    }
    legs = _leg_bodies(rng, massless_legs)
    for part in ("cylinder_inertia", "piston_inertia"):
        legs[part] = _fix_triangle(legs[part])
    cfg["legs"] = legs
    cfg["payload"] = {"mass": rng.uniform(200, 3000),
                      "com": rng.normal(0, [0.2, 0.2, 0.4]).tolist() ,
                      "inertia": _random_inertia(rng, 1500, full=True)}
    cfg["platform"] = {"mass": rng.uniform(0, 1000),
                       "com": rng.normal(0, 0.1, 3).tolist(),
                       "inertia": _random_inertia(rng, 400, full=True)}
    pw_angles = np.radians([0, 120, 240]) + rng.normal(0, 0.2, 3)
    Rb, Rp = rng.uniform(1.1, 1.7), rng.uniform(0.45, 1.2)
    pw_legs = _leg_bodies(rng, massless_legs)
    for part in ("cylinder_inertia", "piston_inertia"):
        pw_legs[part] = _fix_triangle(pw_legs[part])
    cfg["pwcs"] = {
        "enabled": pwcs,
        "force": rng.uniform(0, 15000),
        "base_joints": np.stack([-Rb * np.sin(pw_angles), Rb * np.cos(pw_angles), np.zeros(3)], 1).tolist(),
        "platform_joints": np.stack([-Rp * np.sin(pw_angles + 0.1), Rp * np.cos(pw_angles + 0.1), np.zeros(3)], 1).tolist(),
        "legs": pw_legs,
    }
    return cfg


def sines(seed: int, times: np.ndarray, scale: float = 1.0):
    """(X, Xdot, Xddot) (N, 6) of a sum of three sines per DoF (exact derivatives), small
    enough to stay in stroke; the same motion for the same seed at any times."""
    rng = np.random.default_rng(seed)
    amp = rng.uniform(0.3, 1.0, (3, 6)) * np.array([0.04, 0.04, 0.04, 0.04, 0.04, 0.06]) * scale
    w = rng.uniform(1.0, 6.0, (3, 6))
    ph = rng.uniform(0, 2 * np.pi, (3, 6))
    arg = w[None] * np.asarray(times)[:, None, None] + ph[None]
    return ((amp * np.sin(arg)).sum(1), (amp * w * np.cos(arg)).sum(1),
            (-amp * w ** 2 * np.sin(arg)).sum(1))


def smooth_trajectory(seed: int, n: int = 40, duration: float = 2.0, scale: float = 1.0) -> Trajectory:
    """:func:`sines` sampled at n points over [0, duration]."""
    t = np.linspace(0.0, duration, n)
    return Trajectory(t, *sines(seed, t, scale), name=f"sines{seed}")
