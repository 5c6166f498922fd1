"""Tests of the robot description reader (stewart_pin.params)."""

from __future__ import annotations

import copy
import math
import tomllib

import numpy as np
import pytest

from stewart_pin.errors import ConfigError, FileError
from stewart_pin.params import (
    DOF_NAMES,
    RobotParams,
    UJointAxis,
    default_config_path,
    load_params,
    params_from_dict,
    params_to_dict,
)


from .conftest import REFERENCE_ROBOT

# Mutations start from a fixed reference description (tests/data/reference_robot.toml)
# so that their expected messages do not depend on the calibrated default robot.


@pytest.fixture(scope="module")
def default_dict() -> dict:
    return tomllib.loads(REFERENCE_ROBOT.read_text())


@pytest.fixture(scope="module")
def default_params() -> RobotParams:
    return load_params(REFERENCE_ROBOT)


def mutated(base: dict, path: str, value=..., delete: bool = False) -> dict:
    """Deep copy of ``base`` with the dotted ``path`` set to ``value`` (or deleted)."""
    data = copy.deepcopy(base)
    *parents, last = path.split(".")
    node = data
    for key in parents:
        node = node[key]
    if delete:
        del node[last]
    else:
        node[last] = value
    return data


# ------------------------------------------------------------------ the default robot
@pytest.fixture(scope="module")
def fum_params() -> RobotParams:
    """The built-in default: its published values must be exact whatever the calibration."""
    return load_params()


def test_default_name_and_gravity(fum_params):
    assert fum_params.name == "fum"
    np.testing.assert_array_equal(fum_params.gravity, [0.0, 0.0, -9.81])


def test_default_published_payload(fum_params):
    pl = fum_params.payload
    assert pl.mass == 2400.0
    np.testing.assert_array_equal(pl.com, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(pl.inertia, np.diag([2890.0, 2890.0, 2380.0]))


def test_default_workspace_table_in_si(fum_params):
    # method section 6, Table 2: linear rows in m, m/s, m/s^2; angular rows in deg.
    table = {
        "surge": (0.35, 0.6, 4.0),
        "sway": (0.35, 0.6, 4.0),
        "heave": (0.35, 0.5, 3.4),
        "roll": (16.0, 25.0, 200.0),
        "pitch": (15.0, 25.0, 200.0),
        "yaw": (25.0, 32.0, 220.0),
    }
    ws = fum_params.workspace
    for dof in DOF_NAMES:
        expected = table[dof]
        if dof in ("roll", "pitch", "yaw"):
            expected = tuple(v * math.pi / 180.0 for v in expected)
        row = ws.limits(dof)
        assert (row.range, row.max_velocity, row.max_acceleration) == expected, dof
    assert ws.mrp.shape == (3,)  # estimated (docs/reproduction.md)


def test_default_pwcs_layout_one(fum_params):
    pw = fum_params.pwcs
    assert pw.enabled
    np.testing.assert_array_equal(pw.alpha, np.radians([0.0, 120.0, 240.0]))
    np.testing.assert_array_equal(pw.beta, np.radians([0.0, 120.0, 240.0]))
    assert pw.theta == 0.0
    assert pw.base_joints.shape == (3, 3) and pw.platform_joints.shape == (3, 3)
    # alpha = 0 puts pneumatic base joint 7 on the +y axis
    np.testing.assert_allclose(pw.base_joints[0], [0.0, pw.rb, 0.0], atol=1e-15)
    np.testing.assert_allclose(pw.platform_joints[0], [0.0, pw.rp, 0.0], atol=1e-15)


def test_default_geometry_and_limits(default_params):
    g = default_params.geometry
    assert g.ujoint_axis is UJointAxis.PERPENDICULAR
    assert g.base_joints.shape == (6, 3) and g.platform_joints.shape == (6, 3)
    assert g.min_length == g.dead_length + g.stroke
    assert g.max_length == g.dead_length + 2 * g.stroke
    lengths = np.linalg.norm([0, 0, g.zh] + g.platform_joints - g.base_joints, axis=1)
    assert np.all((lengths >= g.min_length) & (lengths <= g.max_length))


def test_load_by_name_path_dict_and_params(fum_params):
    fum_dict = tomllib.loads(default_config_path().read_text())
    by_name = load_params("fum")
    by_path = load_params(default_config_path())
    by_dict = load_params(fum_dict)
    assert load_params(fum_params) is fum_params
    for p in (by_name, by_path, by_dict):
        np.testing.assert_array_equal(p.geometry.base_joints, fum_params.geometry.base_joints)
        assert p.payload.mass == 2400.0
    # the raw description round-trips
    assert params_to_dict(by_dict) == fum_dict


def test_moving_load_combines_platform_and_payload(default_params):
    load = default_params.moving_load
    pl, pf = default_params.payload, default_params.platform
    assert load.mass == pytest.approx(pl.mass + pf.mass)
    np.testing.assert_allclose(load.com, (pl.mass * pl.com + pf.mass * pf.com) / load.mass)
    # parallel-axis theorem about z: no offset in x, y, so Izz adds up
    assert load.inertia[2, 2] == pytest.approx(pl.inertia[2, 2] + pf.inertia[2, 2])


# ------------------------------------------------------------------ bad descriptions
def _explicit_geometry(base_dict: dict, base_rows, plat_rows) -> dict:
    data = copy.deepcopy(base_dict)
    geo = data["geometry"]
    for k in ("rb", "db", "rp", "dp"):
        del geo[k]
    geo["base_joints"] = [list(r) for r in base_rows]
    geo["platform_joints"] = [list(r) for r in plat_rows]
    return data


BAD_CASES = [
    # (id, path, value or DELETE, expected message regex)
    ("unknown-top", "colour", "red", r"colour: unknown key in top level; allowed: .*geometry"),
    ("unknown-legs", "legs.cylinder_length", 1.0,
     r"legs\.cylinder_length: unknown key in legs; allowed: .*cylinder_mass"),
    ("unknown-pwcs", "pwcs.pressure", 6.0, r"pwcs\.pressure: unknown key in pwcs; allowed: .*dead_length"),
    ("missing-zh", "geometry.zh", "DELETE", r"geometry\.zh: missing required key"),
    ("missing-table", "payload", "DELETE", r"payload: missing required table"),
    ("missing-name", "name", "DELETE", r"name: missing required key"),
    ("string-number", "geometry.stroke", "0.9", r"geometry\.stroke: must be a number, got '0\.9'"),
    ("bool-number", "payload.mass", True, r"payload\.mass: must be a number, got True"),
    ("bool-in-array", "payload.com", [0.0, 0.0, True], r"payload\.com: must be numbers \(not true/false\)"),
    ("com-shape", "payload.com", [0.0, 1.0], r"payload\.com: must have shape \[3\], got \[2\]"),
    ("stroke-zero", "geometry.stroke", 0.0, r"geometry\.stroke: must be > 0, got 0"),
    ("rp-negative", "geometry.rp", -1.2, r"geometry\.rp: must be > 0, got -1\.2"),
    ("pwcs-rb-negative", "pwcs.rb", -1.0, r"pwcs\.rb: must be > 0, got -1"),
    ("platform-mass-negative", "platform.mass", -5.0, r"platform\.mass: must be >= 0, got -5"),
    ("leg-mass-negative", "legs.piston_mass", -1.0, r"legs\.piston_mass: must be >= 0, got -1"),
    ("payload-mass-zero", "payload.mass", 0.0, r"payload\.mass: must be > 0, got 0"),
    ("force-negative", "pwcs.force", -1.0, r"pwcs\.force: must be >= 0, got -1"),
    ("triangle-principal", "payload.inertia", [100.0, 100.0, 300.0],
     r"payload\.inertia: violates the triangle inequality \(I1 \+ I2 >= I3\)"),
    ("triangle-leg", "legs.cylinder_inertia", [6.0, 0.1, 0.15],
     r"legs\.cylinder_inertia: violates the triangle inequality \(I2 \+ I3 >= I1\)"),
    ("triangle-full", "platform.inertia", [[100.0, 0.0, 0.0], [0.0, 100.0, 0.0], [0.0, 0.0, 300.0]],
     r"platform\.inertia: violates the triangle inequality"),
    ("negative-principal-full", "platform.inertia",
     [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
     r"platform\.inertia: principal moments must be >= 0"),
    ("non-symmetric", "platform.inertia", [[450.0, 1.0, 0.0], [0.0, 450.0, 0.0], [0.0, 0.0, 800.0]],
     r"platform\.inertia: a 3x3 inertia must be symmetric, got \[0\]\[1\] = 1 but \[1\]\[0\] = 0"),
    ("inertia-shape", "payload.inertia", [1.0, 2.0], r"payload\.inertia: must have shape \[3\], got \[2\]"),
    ("db-too-big", "geometry.db", 3.2, r"geometry\.db: must be < 2 \* rb = 3\.2 m .*got 3\.2 m"),
    ("dp-too-big", "geometry.dp", 5.0, r"geometry\.dp: must be < 2 \* rp = 2\.4 m .*got 5 m"),
    ("home-too-long", "geometry.zh", 3.0,
     r"geometry: leg 1 is \d\.\d+ m long at home, outside \[dead_length \+ stroke, "
     r"dead_length \+ 2 stroke\] = \[1\.9500, 2\.8500\] m"),
    ("home-too-short", "geometry.dead_length", 2.0, r"geometry: leg 1 is 2\.3149 m long at home, outside"),
    ("bad-ujoint-axis", "geometry.ujoint_axis", "diagonal",
     r"geometry\.ujoint_axis: must be one of perpendicular, tangential, radial, got 'diagonal'"),
    ("nan", "geometry.zh", float("nan"), r"geometry\.zh: must be finite, got nan"),
    ("inf", "pwcs.force", float("inf"), r"pwcs\.force: must be finite, got inf"),
    ("nan-array", "payload.com", [0.0, float("nan"), 1.0], r"payload\.com: must be finite"),
    ("missing-workspace-row", "workspace.pitch", "DELETE", r"workspace\.pitch: missing required table"),
    ("missing-workspace-field", "workspace.roll.range_deg", "DELETE",
     r"workspace\.roll\.range_deg: missing required key"),
    ("workspace-unit", "workspace.roll", {"range": 0.28, "max_velocity": 0.43, "max_acceleration": 3.5},
     r"workspace\.roll\.range_deg: missing required key"),
    ("mrp-shape", "workspace.mrp", [0.0, 1.0], r"workspace\.mrp: must have shape \[3\], got \[2\]"),
    ("table-not-table", "legs", 3.0, r"legs: must be a table, got float"),
    ("enabled-not-bool", "pwcs.enabled", "yes", r"pwcs\.enabled: must be true or false, got 'yes'"),
    ("name-empty", "name", " ", r"name: must be a non-empty string"),
    ("gravity-shape", "gravity", [0.0, -9.81], r"gravity: must have shape \[3\], got \[2\]"),
    ("alpha-shape", "pwcs.alpha_deg", [0.0, 120.0], r"pwcs\.alpha_deg: must have shape \[3\], got \[2\]"),
    ("pwcs-stroke-alone", "pwcs.stroke", 0.5, r"pwcs\.dead_length: missing; give both pwcs\.stroke"),
    ("pwcs-coincident-alpha", "pwcs.alpha_deg", [0.0, 0.0, 240.0],
     r"pwcs\.base_joints: joints of leg 7 and leg 8 coincide"),
    ("pwcs-legs-missing", "pwcs.legs", "DELETE", r"pwcs\.legs: missing required table"),
]


@pytest.mark.parametrize("case", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_description(default_dict, case):
    _, path, value, pattern = case
    if value == "DELETE":
        data = mutated(default_dict, path, delete=True)
    else:
        data = mutated(default_dict, path, value)
    with pytest.raises(ConfigError, match=pattern):
        params_from_dict(data)


def test_bad_descriptions_do_not_touch_the_default(default_dict):
    # mutations work on deep copies: the parsed default is still valid afterwards
    assert params_from_dict(default_dict).payload.mass == 2400.0


def test_base_joints_five_rows(default_dict, default_params):
    g = default_params.geometry
    data = _explicit_geometry(default_dict, g.base_joints[:5], g.platform_joints)
    with pytest.raises(ConfigError, match=r"geometry\.base_joints: must have shape \[6, 3\], got \[5, 3\]"):
        params_from_dict(data)


def test_base_joints_ragged(default_dict, default_params):
    g = default_params.geometry
    rows = [list(r) for r in g.base_joints]
    rows[2] = rows[2][:2]
    data = _explicit_geometry(default_dict, rows, g.platform_joints)
    with pytest.raises(ConfigError, match=r"geometry\.base_joints: must be numbers of shape \[6, 3\]"):
        params_from_dict(data)


def test_explicit_base_joints_coincide(default_dict, default_params):
    g = default_params.geometry
    rows = g.base_joints.copy()
    rows[3] = rows[1]
    data = _explicit_geometry(default_dict, rows, g.platform_joints)
    with pytest.raises(ConfigError, match=r"geometry\.base_joints: joints of leg 2 and leg 4 coincide "
                                          r"\(distance 0 m, must be >= 1e-06 m\)"):
        params_from_dict(data)


def test_explicit_platform_joints_coincide(default_dict, default_params):
    g = default_params.geometry
    rows = g.platform_joints.copy()
    rows[5] = rows[0]
    data = _explicit_geometry(default_dict, g.base_joints, rows)
    with pytest.raises(ConfigError, match=r"geometry\.platform_joints: joints of leg 1 and leg 6 coincide"):
        params_from_dict(data)


def test_pwcs_joint_coincides_with_electric(default_dict, default_params):
    # pneumatic base joint 8 placed exactly on electric base joint 3
    data = copy.deepcopy(default_dict)
    pw = data["pwcs"]
    for k in ("rb", "rp", "alpha_deg", "beta_deg"):
        del pw[k]
    base = default_params.pwcs.base_joints.copy()
    base[1] = default_params.geometry.base_joints[2]
    pw["base_joints"] = base.tolist()
    pw["platform_joints"] = default_params.pwcs.platform_joints.tolist()
    with pytest.raises(ConfigError, match=r"pwcs\.base_joints: joints of leg 3 and leg 8 coincide"):
        params_from_dict(data)


def test_pwcs_circle_joint_coincides_with_electric(default_dict, default_params):
    # same, through the circle parameters: Rb = rb and alpha at electric joint 1's angle
    from stewart_pin.joints import electric_base_angles

    a1 = math.degrees(electric_base_angles(1.6, 0.35)[0])
    data = mutated(default_dict, "pwcs.rb", 1.6)
    data["pwcs"]["alpha_deg"] = [a1, 120.0, 240.0]
    with pytest.raises(ConfigError, match=r"pwcs\.base_joints: joints of leg 1 and leg 7 coincide"):
        params_from_dict(data)


def test_circle_and_explicit_both_given(default_dict, default_params):
    data = mutated(default_dict, "geometry.base_joints", default_params.geometry.base_joints.tolist())
    data["geometry"]["platform_joints"] = default_params.geometry.platform_joints.tolist()
    with pytest.raises(ConfigError, match=r"geometry\.rb: give either rb, db, rp, dp or explicit "
                                          r"base_joints and platform_joints, not both"):
        params_from_dict(data)


def test_pwcs_circle_and_explicit_both_given(default_dict, default_params):
    data = mutated(default_dict, "pwcs.base_joints", default_params.pwcs.base_joints.tolist())
    with pytest.raises(ConfigError, match=r"pwcs\.rb: give either rb, rp, alpha_deg, beta_deg or explicit"):
        params_from_dict(data)


def test_explicit_geometry_missing_platform_joints(default_dict, default_params):
    data = _explicit_geometry(default_dict, default_params.geometry.base_joints,
                              default_params.geometry.platform_joints)
    del data["geometry"]["platform_joints"]
    with pytest.raises(ConfigError, match=r"geometry\.platform_joints: missing required key"):
        params_from_dict(data)


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileError, match=r"config '.*nope\.toml': file not found"):
        load_params(missing)


def test_invalid_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[geometry\nrb = 1.6\n")
    with pytest.raises(ConfigError, match=r"config '.*bad\.toml': not valid TOML"):
        load_params(bad)


def test_nan_from_toml_file(tmp_path):
    text = REFERENCE_ROBOT.read_text().replace("zh = 2.0", "zh = nan", 1)
    assert "zh = nan" in text
    path = tmp_path / "nan.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"geometry\.zh: must be finite, got nan"):
        load_params(path)


def test_config_error_is_value_error():
    assert issubclass(ConfigError, ValueError)


# ------------------------------------------------------------------ valid alternatives
def test_explicit_irregular_joints_load(default_dict):
    base = [
        [-1.30, 0.95, 0.00],
        [-1.47, 0.62, 0.01],
        [-0.16, -1.60, 0.00],
        [0.19, -1.58, -0.02],
        [1.45, 0.66, 0.00],
        [1.27, 0.97, 0.03],
    ]
    plat = [
        [-0.14, 1.20, 0.00],
        [-1.11, -0.45, 0.00],
        [-0.94, -0.74, 0.02],
        [0.97, -0.71, 0.00],
        [1.09, -0.48, -0.01],
        [0.16, 1.18, 0.00],
    ]
    p = params_from_dict(_explicit_geometry(default_dict, base, plat))
    np.testing.assert_array_equal(p.geometry.base_joints, base)
    np.testing.assert_array_equal(p.geometry.platform_joints, plat)
    assert p.geometry.rb is None and p.geometry.dp is None


def test_explicit_pwcs_joints_load_and_rotate_with_theta(default_dict, default_params):
    data = copy.deepcopy(default_dict)
    pw = data["pwcs"]
    for k in ("rb", "rp", "alpha_deg", "beta_deg"):
        del pw[k]
    pw["base_joints"] = default_params.pwcs.base_joints.tolist()
    pw["platform_joints"] = default_params.pwcs.platform_joints.tolist()
    p = params_from_dict(data)
    np.testing.assert_array_equal(p.pwcs.base_joints, default_params.pwcs.base_joints)
    # theta_deg rotates explicit coordinates like it rotates the circle layout
    pw["theta_deg"] = 30.0
    rotated = params_from_dict(data)
    circle = default_params.with_pwcs(theta_deg=30.0)
    np.testing.assert_allclose(rotated.pwcs.base_joints, circle.pwcs.base_joints, atol=1e-12)
    np.testing.assert_allclose(rotated.pwcs.platform_joints, circle.pwcs.platform_joints, atol=1e-12)


def test_full_inertia_loads(default_dict):
    full = [[450.0, 12.0, -3.0], [12.0, 460.0, 5.0], [-3.0, 5.0, 800.0]]
    p = params_from_dict(mutated(default_dict, "platform.inertia", full))
    np.testing.assert_array_equal(p.platform.inertia, full)


def test_pwcs_stroke_and_dead_length_load(default_dict):
    data = mutated(default_dict, "pwcs.stroke", 0.6)
    data["pwcs"]["dead_length"] = 1.2
    p = params_from_dict(data)
    assert (p.pwcs.stroke, p.pwcs.dead_length) == (0.6, 1.2)


def test_other_ujoint_conventions_load(default_dict):
    for axis in ("tangential", "radial"):
        p = params_from_dict(mutated(default_dict, "geometry.ujoint_axis", axis))
        assert p.geometry.ujoint_axis is UJointAxis(axis)


def test_with_pwcs_changes_pneumatic_joints(default_params):
    changed = default_params.with_pwcs(rb=1.3, rp=0.8, force=11000.0)
    pw = changed.pwcs
    assert (pw.rb, pw.rp, pw.force) == (1.3, 0.8, 11000.0)
    np.testing.assert_allclose(np.linalg.norm(pw.base_joints[:, :2], axis=1), 1.3)
    np.testing.assert_allclose(np.linalg.norm(pw.platform_joints[:, :2], axis=1), 0.8)
    np.testing.assert_allclose(pw.base_joints * (1.45 / 1.3), default_params.pwcs.base_joints,
                               atol=1e-12)
    np.testing.assert_allclose(pw.platform_joints * (0.90 / 0.8), default_params.pwcs.platform_joints,
                               atol=1e-12)
    # the electric side and the original are untouched
    np.testing.assert_array_equal(changed.geometry.base_joints, default_params.geometry.base_joints)
    assert default_params.pwcs.rb == 1.45 and default_params.pwcs.force == 12500.0
    assert changed.raw["pwcs"]["rb"] == 1.3


def test_with_pwcs_revalidates(default_params):
    with pytest.raises(ConfigError, match=r"pwcs\.force: must be >= 0"):
        default_params.with_pwcs(force=-1.0)
    off = default_params.with_pwcs(enabled=False)
    assert not off.pwcs.enabled


# ----------------------------------------------------------------------------- optional tables
def test_pwcs_and_workspace_are_optional(default_dict):
    from stewart_pin.geometry import leg_shapes, mechanism

    data = copy.deepcopy(default_dict)
    del data["pwcs"], data["workspace"], data["limits"]
    p = params_from_dict(data)
    assert p.pwcs is None and p.workspace is None
    assert not p.uses_pwcs() and not p.uses_pwcs(False)
    assert mechanism(p).n_legs == 6 and leg_shapes(p).n_legs == 6
    with pytest.raises(ConfigError, match=r"^\[pwcs\]: a machine with the pneumatic legs \(PWCS\) needs \[pwcs\] "
                                          r"\(the pneumatic legs\), which robot 'reference' does not have"):
        mechanism(p, pwcs=True)
    with pytest.raises(ConfigError, match=r"^\[pwcs\]: changing the PWCS needs \[pwcs\]"):
        p.with_pwcs(rb=1.3)
    with pytest.raises(ConfigError, match=r"^\[workspace\]: X needs \[workspace\] \(the ranges, velocities and "
                                          r"accelerations of the standard trajectories\) and \[pwcs\] \(the "
                                          r"pneumatic legs\), which robot 'reference' does not have; add them"):
        p.require("workspace", "pwcs", purpose="X")
    p.require("geometry", purpose="X")  # present: nothing raised
    # a limit on the pneumatic stroke needs the pneumatic legs
    data["limits"] = {"pneumatic_stroke": 0.0}
    with pytest.raises(ConfigError, match=r"limits\.pneumatic_stroke: needs pwcs\.stroke"):
        params_from_dict(data)


def test_standard_trajectories_need_the_workspace(default_dict):
    from stewart_pin.trajectory import resolve_trajectory, standard_trajectories

    data = copy.deepcopy(default_dict)
    del data["workspace"]
    p = params_from_dict(data)
    with pytest.raises(ConfigError, match=r"^\[workspace\]: the standard trajectory 'roll' needs \[workspace\]"):
        resolve_trajectory("roll", p)
    with pytest.raises(ConfigError, match=r"^\[workspace\]: a standard trajectory needs \[workspace\]"):
        standard_trajectories(p)


def _whole_route(params, values):
    """The description with ``values`` set by dotted key, validated by params_from_dict
    from a deep copy (what with_values did before it re-read only the changed tables)."""
    raw = copy.deepcopy(dict(params.raw))
    for key, value in values.items():
        *path, leaf = key.split(".")
        table = raw
        for part in path:
            table = table.setdefault(part, {})
        if leaf in {"geometry": ("rb", "db", "rp", "dp"), "pwcs": ("rb", "rp", "alpha_deg", "beta_deg")}.get(
                ".".join(path), ()):
            table.pop("base_joints", None)
            table.pop("platform_joints", None)
        table[leaf] = value
    return params_from_dict(raw)


def _outcome(fn):
    try:
        p = fn()
    except ConfigError as exc:
        return "error", str(exc)
    return "ok", p


@pytest.mark.parametrize("values, valid", [
    ({"pwcs.enabled": True, "geometry.zh": 2.2, "geometry.rb": 1.9, "pwcs.rp": 0.8, "pwcs.force": 12000.0}, True),
    ({"legs.cylinder_mass": 40.0, "payload.mass": 900.0}, True),
    ({"limits.clearance": 0.02, "workspace.surge.range": 0.3}, True),
    ({"limits.natural_frequency": 10.0, "drive.screw_lead": 0.02}, True),
    ({"drive": {"screw_lead": 0.02, "gear_ratio": 1.0, "efficiency_motoring": 0.9, "efficiency_braking": 0.9,
                "torque_constant": 1.2}, "drive.gear_ratio": 2.0}, True),    # a whole table, then a key of it
    ({"drive": {"screw_lead": 0.02}}, False),                       # a whole table missing keys
    ({"name": "other", "geometry.zh": 2.2}, True),                  # a top-level key: the whole route
    ({"geometry.zh": 0.5}, False),                                  # legs too short at home (the assembly check)
    ({"geometry.zh": 2.2, "pwcs.force": -1.0}, False),              # the pwcs reader's error
    ({"geometry.stroke": -1.0, "pwcs.force": -1.0}, False),         # the first table's error, as the whole route
    ({"payload.mass": -5.0, "limits.clearance": -1.0}, False),     # a body's error before the limits'
    ({"geometry.foo": 1.0}, False),                                 # unknown key in a table
    ({"foo.bar": 1.0}, False),                                      # unknown table: the whole route
])
def test_with_values_equals_the_whole_route(default_params, values, valid):
    """with_values re-reads only the tables a change feeds; the result (every part, its
    raw description, its mechanism) or the error is params_from_dict's of the whole."""
    from stewart_pin.geometry import mechanism
    from stewart_pin.params import params_to_dict

    base = default_params if not any(k.startswith("drive") for k in values) else load_params(
        str(__import__("pathlib").Path(__file__).parents[1] / "docs" / "data" / "fum_drive.toml"))
    before = copy.deepcopy(params_to_dict(base))
    got, ref = _outcome(lambda: base.with_values(values)), _outcome(lambda: _whole_route(base, values))
    assert got[0] == ref[0] == ("ok" if valid else "error"), (got, ref)
    assert params_to_dict(base) == before  # the base description is untouched
    if got[0] == "ok":  # and the values set are copies: changing them later changes neither
        for value in values.values():
            if isinstance(value, dict):
                value.clear()
        assert params_to_dict(got[1]) == params_to_dict(ref[1])
    if got[0] == "error":
        assert got[1] == ref[1]
        return
    new, old = got[1], ref[1]
    assert params_to_dict(new) == params_to_dict(old)
    for part in ("geometry", "legs", "payload", "platform", "pwcs", "workspace", "limits", "cueing", "drive",
                 "control", "stiffness"):
        assert repr(getattr(new, part)) == repr(getattr(old, part)), part
    np.testing.assert_array_equal(new.gravity, old.gravity)
    if new.pwcs is not None:
        a, b = mechanism(new, pwcs=True), mechanism(old, pwcs=True)
        for f in ("base_joints", "platform_joints", "ujoint_axes", "min_length", "max_length"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
