"""Joint layouts on circles: the standard 6-6 Stewart layout and the pneumatic layout.

Pure numpy, the bottom layer (``params`` validates with it, ``geometry`` builds on it).
Angles are measured from the +y axis of the frame, counter-clockwise about +z, so a
joint at angle ``a`` on a circle of radius ``r`` sits at ``r (-sin a, cos a, 0)``.

Standard 6-6 layout (see ``docs/geometry.md``): the base joints come in three pairs
centred at 60, 180 and 300 deg; the platform joints in three pairs centred at 0, 120 and
240 deg. The two joints of a pair are a chord ``d`` apart, i.e. at the pair centre
+- ``asin(d / 2r)``. Leg i joins base joint i to the nearer joint of the neighbouring
platform pair, so the legs cross in the familiar zig-zag:

    base angles      60-hb, 60+hb, 180-hb, 180+hb, 300-hb, 300+hb
    platform angles   0+hp, 120-hp, 120+hp, 240-hp, 240+hp, 360-hp
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "circle_points",
    "electric_base_angles",
    "electric_platform_angles",
    "electric_base_joints",
    "electric_platform_joints",
    "pneumatic_joints",
]


def circle_points(radius: float, angles: np.ndarray) -> np.ndarray:
    """Points ``(n, 3)`` at ``angles`` (rad, from +y, counter-clockwise) on a circle of
    ``radius`` (m) in the z = 0 plane."""
    a = np.asarray(angles, dtype=float)
    return np.stack([-radius * np.sin(a), radius * np.cos(a), np.zeros_like(a)], axis=-1)


def _half_angle(radius: float, chord: float) -> float:
    return float(np.arcsin(chord / (2.0 * radius)))


def electric_base_angles(rb: float, db: float) -> np.ndarray:
    """Angles (6,) of the base joints of legs 1-6 (rad), pairs centred at 60/180/300 deg."""
    hb = _half_angle(rb, db)
    centres = np.radians([60.0, 60.0, 180.0, 180.0, 300.0, 300.0])
    return centres + hb * np.array([-1, 1, -1, 1, -1, 1])


def electric_platform_angles(rp: float, dp: float) -> np.ndarray:
    """Angles (6,) of the platform joints of legs 1-6 (rad), pairs centred at 0/120/240."""
    hp = _half_angle(rp, dp)
    centres = np.radians([0.0, 120.0, 120.0, 240.0, 240.0, 360.0])
    return centres + hp * np.array([1, -1, 1, -1, 1, -1])


def electric_base_joints(rb: float, db: float) -> np.ndarray:
    """Base universal-joint centres (6, 3) of legs 1-6 in the base frame (m)."""
    return circle_points(rb, electric_base_angles(rb, db))


def electric_platform_joints(rp: float, dp: float) -> np.ndarray:
    """Platform spherical-joint centres (6, 3) of legs 1-6 in the moving frame (m)."""
    return circle_points(rp, electric_platform_angles(rp, dp))


def pneumatic_joints(radius: float, angles: np.ndarray, theta: float = 0.0) -> np.ndarray:
    """Joint centres (3, 3) of the pneumatic legs 7-9 at ``angles + theta`` (rad) on a
    circle of ``radius`` (m): alpha/Rb for the base, beta/Rp for the platform."""
    return circle_points(radius, np.asarray(angles, dtype=float) + theta)
