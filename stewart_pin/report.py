"""Human-readable summaries of a robot (interfaces layer)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .model import StewartRobot, leg_frames, leg_names

__all__ = ["robot_summary", "format_summary"]


def robot_summary(robot: StewartRobot) -> dict[str, Any]:
    """Joints, home leg lengths, stroke margins and masses of ``robot`` (SI)."""
    mech = robot.mechanism
    _, _, home = leg_frames(mech)
    legs = []
    for i, name in enumerate(leg_names(mech.n_legs)):
        lo, hi = mech.min_length[i], mech.max_length[i]
        legs.append({
            "leg": name,
            "kind": "electric" if i < 6 else "pneumatic",
            "base_joint": mech.base_joints[i].tolist(),
            "platform_joint": mech.platform_joints[i].tolist(),
            "home_length": float(home[i]),
            "margin_to_min": float(home[i] - lo) if np.isfinite(hi) else None,
            "margin_to_max": float(hi - home[i]) if np.isfinite(hi) else None,
        })
    p = robot.params
    leg_mass = float(mech.cylinder_mass.sum() + mech.piston_mass.sum())
    return {
        "name": p.name,
        "joints": robot.model.njoints - 1,
        "nq": robot.model.nq,
        "nv": robot.model.nv,
        "constraints": len(robot.constraint_models),
        "zh": p.geometry.zh,
        "leg_length_limits": [p.geometry.min_length, p.geometry.max_length],
        "legs": legs,
        "masses": {
            "payload": p.payload.mass,
            "platform": p.platform.mass,
            "legs": leg_mass,
            "total": float(mech.load.mass + leg_mass),
        },
        "pwcs": {
            "enabled": robot.has_pwcs,
            "force": p.pwcs.force,
            "rb": p.pwcs.rb,
            "rp": p.pwcs.rp,
            "theta_deg": float(np.degrees(p.pwcs.theta)),
        },
    }


def format_summary(s: dict[str, Any]) -> str:
    lines = [
        f"robot {s['name']}: {s['joints']} joints (nq={s['nq']}, nv={s['nv']}), "
        f"{s['constraints']} loop closures",
        f"home height zh = {s['zh']:.4f} m; electric leg length limits "
        f"[{s['leg_length_limits'][0]:.4f}, {s['leg_length_limits'][1]:.4f}] m",
        "",
        f"{'leg':6} {'kind':9} {'base joint (m)':>26} {'platform joint (m)':>26} "
        f"{'home (m)':>9} {'to min':>8} {'to max':>8}",
    ]
    for leg in s["legs"]:
        b = " ".join(f"{v:8.4f}" for v in leg["base_joint"])
        q = " ".join(f"{v:8.4f}" for v in leg["platform_joint"])
        lo = "-" if leg["margin_to_min"] is None else f"{leg['margin_to_min']:.4f}"
        hi = "-" if leg["margin_to_max"] is None else f"{leg['margin_to_max']:.4f}"
        lines.append(f"{leg['leg']:6} {leg['kind']:9} {b:>26} {q:>26} "
                     f"{leg['home_length']:9.4f} {lo:>8} {hi:>8}")
    m = s["masses"]
    lines += [
        "",
        f"masses: payload {m['payload']:.1f} kg, platform {m['platform']:.1f} kg, "
        f"legs {m['legs']:.1f} kg, total {m['total']:.1f} kg",
    ]
    pw = s["pwcs"]
    if pw["enabled"]:
        rb = "-" if pw["rb"] is None else f"{pw['rb']:.4f} m"
        rp = "-" if pw["rp"] is None else f"{pw['rp']:.4f} m"
        lines.append(f"PWCS: on, Fp = {pw['force']:.1f} N per leg, Rb = {rb}, Rp = {rp}, "
                     f"theta = {pw['theta_deg']:.1f} deg")
    else:
        lines.append("PWCS: off")
    return "\n".join(lines)
