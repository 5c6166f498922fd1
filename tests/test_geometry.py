"""Tests of the geometry layer: joint layouts (joints.py) and Mechanism/U axes (geometry.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stewart_pin.geometry import home_leg_vectors, mechanism, ujoint_axes
from stewart_pin.joints import (
    circle_points,
    electric_base_angles,
    electric_base_joints,
    electric_platform_angles,
    electric_platform_joints,
    pneumatic_joints,
)
from stewart_pin.params import UJointAxis, load_params

# a few geometries: the default and some others (radius, chord)
CIRCLES = [(1.6, 0.35), (1.2, 0.30), (1.0, 1.9), (0.5, 0.01), (2.0, 2.0)]


@pytest.fixture(scope="module")
def params():
    from .conftest import REFERENCE_ROBOT

    return load_params(REFERENCE_ROBOT)


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# ------------------------------------------------------------------ joints.py
def test_circle_points_angle_convention():
    # angles from +y, counter-clockwise about +z
    pts = circle_points(2.0, np.radians([0.0, 90.0, 180.0, 270.0]))
    np.testing.assert_allclose(pts, [[0, 2, 0], [-2, 0, 0], [0, -2, 0], [2, 0, 0]], atol=1e-15)


@pytest.mark.parametrize("r,d", CIRCLES)
def test_pair_chords_and_radii(r, d):
    for joints in (electric_base_joints(r, d), electric_platform_joints(r, d)):
        np.testing.assert_allclose(np.linalg.norm(joints, axis=1), r, rtol=1e-14)
        np.testing.assert_array_equal(joints[:, 2], 0.0)
    base = electric_base_joints(r, d)
    plat = electric_platform_joints(r, d)
    # base pairs: legs (1,2), (3,4), (5,6); platform pairs: legs (6,1), (2,3), (4,5)
    for i, j in ((0, 1), (2, 3), (4, 5)):
        assert np.linalg.norm(base[i] - base[j]) == pytest.approx(d, rel=1e-13)
    for i, j in ((5, 0), (1, 2), (3, 4)):
        assert np.linalg.norm(plat[i] - plat[j]) == pytest.approx(d, rel=1e-13)


def test_default_chords_and_radii(params):
    g = params.geometry
    np.testing.assert_allclose(np.linalg.norm(g.base_joints, axis=1), g.rb, rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(g.platform_joints, axis=1), g.rp, rtol=1e-14)
    for i, j in ((0, 1), (2, 3), (4, 5)):
        assert np.linalg.norm(g.base_joints[i] - g.base_joints[j]) == pytest.approx(g.db, rel=1e-13)
    for i, j in ((5, 0), (1, 2), (3, 4)):
        assert np.linalg.norm(g.platform_joints[i] - g.platform_joints[j]) == pytest.approx(g.dp, rel=1e-13)


def test_pairing_table_angles():
    rb, db, rp, dp = 1.6, 0.35, 1.2, 0.30
    hb, hp = math.asin(db / (2 * rb)), math.asin(dp / (2 * rp))
    base = np.degrees(electric_base_angles(rb, db))
    plat = np.degrees(electric_platform_angles(rp, dp))
    hb, hp = math.degrees(hb), math.degrees(hp)
    np.testing.assert_allclose(base, [60 - hb, 60 + hb, 180 - hb, 180 + hb, 300 - hb, 300 + hb])
    np.testing.assert_allclose(plat, [hp, 120 - hp, 120 + hp, 240 - hp, 240 + hp, 360 - hp])


@pytest.mark.parametrize("r,d", CIRCLES[:3])
def test_three_fold_symmetry(r, d):
    """Rotating by 120 deg maps joints of leg i onto those of leg i + 2 (mod 6)."""
    rot = _rz(2 * math.pi / 3)
    for joints in (electric_base_joints(r, d), electric_platform_joints(r, d)):
        rotated = joints @ rot.T
        np.testing.assert_allclose(rotated, np.roll(joints, -2, axis=0), atol=1e-12)
    # and the pneumatic layout I onto itself: joint k -> joint k + 1
    pw = pneumatic_joints(r, np.radians([0.0, 120.0, 240.0]))
    np.testing.assert_allclose(pw @ rot.T, np.roll(pw, -1, axis=0), atol=1e-12)


def test_home_leg_lengths_equal_by_symmetry(params):
    g = params.geometry
    lengths = np.linalg.norm(home_leg_vectors(g.base_joints, g.platform_joints, g.zh), axis=1)
    np.testing.assert_allclose(lengths, lengths[0], rtol=1e-13)


@pytest.mark.parametrize("theta_deg", [0.0, 17.0, 60.0, 120.0])
def test_pneumatic_joints_at_alpha_plus_theta(theta_deg):
    alpha = np.radians([0.0, 120.0, 240.0])
    theta = math.radians(theta_deg)
    pts = pneumatic_joints(1.45, alpha, theta)
    a = alpha + theta
    np.testing.assert_allclose(pts, np.stack([-1.45 * np.sin(a), 1.45 * np.cos(a), 0 * a], 1), atol=1e-15)
    # same as rotating the theta = 0 layout about z
    np.testing.assert_allclose(pts, pneumatic_joints(1.45, alpha) @ _rz(theta).T, atol=1e-12)


def test_layout_two_is_layout_one_rotated():
    one = pneumatic_joints(0.9, np.radians([0.0, 120.0, 240.0]), math.radians(60.0))
    two = pneumatic_joints(0.9, np.radians([60.0, 180.0, 300.0]))
    np.testing.assert_allclose(one, two, atol=1e-12)


def test_params_pwcs_theta(params):
    rotated = params.with_pwcs(theta_deg=60.0).pwcs
    assert rotated.theta == pytest.approx(math.pi / 3)
    np.testing.assert_allclose(rotated.base_joints, pneumatic_joints(1.45, rotated.alpha + rotated.theta))
    np.testing.assert_allclose(rotated.platform_joints, pneumatic_joints(0.90, rotated.beta + rotated.theta))
    # layout II on the base: 60, 180, 300 deg
    np.testing.assert_allclose(rotated.base_joints,
                               circle_points(1.45, np.radians([60.0, 180.0, 300.0])), atol=1e-12)


# ------------------------------------------------------------------ geometry.py
@pytest.mark.parametrize("convention", list(UJointAxis))
def test_ujoint_axes_unit_and_horizontal(params, convention):
    mech = mechanism(params)
    axes = ujoint_axes(mech.base_joints, mech.platform_joints, mech.zh, convention)
    assert axes.shape == (9, 3)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(axes[:, 2], 0.0, atol=1e-15)


def test_ujoint_axes_perpendicular_to_home_leg(params):
    mech = mechanism(params)
    axes = ujoint_axes(mech.base_joints, mech.platform_joints, mech.zh, "perpendicular")
    legs = home_leg_vectors(mech.base_joints, mech.platform_joints, mech.zh)
    np.testing.assert_allclose(np.einsum("ij,ij->i", axes, legs), 0.0, atol=1e-13)
    # the default robot uses this convention
    np.testing.assert_allclose(mech.ujoint_axes, axes)


def test_ujoint_axes_tangential_and_radial(params):
    base = mechanism(params).base_joints
    plat = mechanism(params).platform_joints
    radial = ujoint_axes(base, plat, 2.0, UJointAxis.RADIAL)
    tangential = ujoint_axes(base, plat, 2.0, UJointAxis.TANGENTIAL)
    unit = base / np.linalg.norm(base, axis=1)[:, None]
    np.testing.assert_allclose(radial, unit, atol=1e-15)
    # tangential = z x radial: counter-clockwise along the circle
    np.testing.assert_allclose(tangential, np.cross([0.0, 0.0, 1.0], unit), atol=1e-15)
    np.testing.assert_allclose(np.einsum("ij,ij->i", radial, tangential), 0.0, atol=1e-15)


def test_ujoint_axes_degenerate_cases():
    base = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    plat = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # both legs vertical
    for convention in UJointAxis:
        axes = ujoint_axes(base, plat, 1.0, convention)
        np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0)
        np.testing.assert_allclose(axes[:, 2], 0.0)
    # a vertical leg under 'perpendicular' falls back to the tangent
    perp = ujoint_axes(base, plat, 1.0, "perpendicular")
    np.testing.assert_allclose(perp[1], [0.0, 1.0, 0.0])


def test_mechanism_with_and_without_pwcs(params):
    full = mechanism(params)
    assert full.n_legs == 9 and full.has_pwcs
    assert full.pneumatic_force == params.pwcs.force
    np.testing.assert_array_equal(full.base_joints[6:], params.pwcs.base_joints)
    np.testing.assert_array_equal(full.platform_joints[:6], params.geometry.platform_joints)
    # pneumatic legs without a configured stroke have no length limits
    np.testing.assert_array_equal(full.min_length[6:], 0.0)
    assert np.all(np.isinf(full.max_length[6:]))
    np.testing.assert_array_equal(full.cylinder_mass, [60.0] * 6 + [25.0] * 3)

    bare = mechanism(params, pwcs=False)
    assert bare.n_legs == 6 and not bare.has_pwcs
    assert bare.pneumatic_force == 0.0
    for name in ("base_joints", "platform_joints", "ujoint_axes", "cylinder_inertia", "piston_inertia"):
        assert getattr(bare, name).shape == (6, 3), name
    for name in ("min_length", "max_length", "cylinder_mass", "piston_mass", "cylinder_com", "piston_com"):
        assert getattr(bare, name).shape == (6,), name
    np.testing.assert_array_equal(bare.min_length, params.geometry.min_length)
    np.testing.assert_array_equal(bare.max_length, params.geometry.max_length)
    assert bare.load.mass == pytest.approx(3300.0)

    # a disabled PWCS in the description gives the same 6-leg mechanism by default
    off = mechanism(params.with_pwcs(enabled=False))
    assert off.n_legs == 6 and off.pneumatic_force == 0.0
    # pwcs=True overrides a disabled description
    assert mechanism(params.with_pwcs(enabled=False), pwcs=True).n_legs == 9


def test_mechanism_pwcs_limits_when_configured(params):
    raw = dict(params.raw)
    p = params.with_pwcs(stroke=0.6, dead_length=1.2)
    mech = mechanism(p)
    np.testing.assert_allclose(mech.min_length[6:], 1.8)
    np.testing.assert_allclose(mech.max_length[6:], 2.4)
    assert raw == params.raw  # with_pwcs does not touch the original


def test_shape_rows_equal_leg_shapes_of_each_machine():
    """geometry.shape_rows (the candidates' shapes at once, grouped by their leg bodies)
    gives each machine's leg_shapes rows exactly, defaults and given keys alike."""
    from stewart_pin.geometry import leg_shapes, mechanism, shape_rows
    from stewart_pin.params import SHAPE_KEYS

    base = load_params("fum")
    given = base.with_values({"pwcs.legs.rod_radius": 0.05, "legs.tube_length": 1.2})
    params = [base.with_values({"geometry.zh": 2.2, "geometry.rb": 1.9}), base.with_values({"pwcs.rp": 0.8}),
              given, given.with_values({"geometry.zh": 2.25}), base.with_values({"geometry.stroke": 0.7})]
    machines = [(p, mechanism(p, pwcs=True)) for p in params]
    ref = np.concatenate([np.column_stack([getattr(leg_shapes(p, True), k) for k in SHAPE_KEYS]) for p in params])
    np.testing.assert_array_equal(shape_rows(machines), ref)
