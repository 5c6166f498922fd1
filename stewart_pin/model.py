"""Model layer: the robot as URDF (via xacro), MJCF and a Pinocchio model with loop closures.

Built in named steps, each a plain function:

1. :func:`leg_frames` - the universal-joint frame of each leg at home (from the geometry).
2. :func:`urdf_parameters` - every number the xacro templates need, as strings.
3. :func:`generate_urdf` - the templates in ``stewart_pin/urdf/`` processed by ``xacro``.
4. :func:`closures_yaml` / :func:`generate_mjcf` - the loop closures beside the URDF, and
   the closed-loop machine as MJCF (``<equality><connect>``).
5. :func:`build_model` - Pinocchio model + geometry models from the URDF text.
6. :func:`closure_constraints` - nine ``PointAnchorConstraintModel`` (leg tip = platform
   spherical-joint point) and the legacy ``RigidConstraintModel`` list.
7. :func:`verify_model` - total mass, joint count, closure residual at home.
8. :func:`load` - all of the above, returning a :class:`StewartRobot`.

The tree: ``world`` -> platform (floating joint, or the chain PX PY PZ RZ RY RX whose
q equals X), and for each leg ``world`` -> ``legK_u1`` (revolute about the base-fixed U
axis) -> ``legK_u2`` (revolute about the second U axis; cylinder body) -> ``legK_slider``
(prismatic along the leg, q = leg length; piston body). At home every U angle is zero and
each slider equals the home leg length.
"""

from __future__ import annotations

import functools
import re
import tempfile
import threading
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pinocchio as pin
import xacro
import yaml

from .errors import ConfigError, ModelError
from .geometry import Mechanism, home_leg_vectors, mechanism
from .params import RobotParams, load_params

__all__ = [
    "StewartRobot",
    "PlatformJoint",
    "leg_names",
    "leg_frames",
    "urdf_parameters",
    "generate_urdf",
    "closures_yaml",
    "generate_mjcf",
    "build_model",
    "closure_constraints",
    "verify_model",
    "home_configuration",
    "load",
    "write_robot_files",
]

PlatformJoint = str  # "floating" or "euler"
_PLATFORM_JOINTS = ("floating", "euler")
EULER_JOINTS = ("platform_x", "platform_y", "platform_z", "platform_roll", "platform_pitch", "platform_yaw")


def _f(value: float) -> str:
    """Shortest round-trip text of a float (the URDF reproduces the numbers exactly)."""
    return repr(float(value))


def _v(values) -> str:
    return " ".join(_f(v) for v in np.ravel(values))


def leg_names(n_legs: int) -> list[str]:
    """``leg1`` .. ``legN``."""
    return [f"leg{k + 1}" for k in range(n_legs)]


def leg_frames(mech: Mechanism) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Universal-joint frames at home.

    Returns ``(F1, beta0, lengths)``: ``F1`` (L, 3, 3) rotation of the first U frame in B
    (columns x_i = base-fixed axis, y_i = normalize(n0 x x_i) = second axis at home,
    z_i = x_i x y_i), ``beta0`` (L,) rotation about y_i taking z_i onto the home leg
    direction n0, and the home leg lengths (L,). Raises ConfigError when a leg is
    (nearly) parallel to its base-fixed axis, a singular universal joint.
    """
    vec = home_leg_vectors(mech.base_joints, mech.platform_joints, mech.zh)
    lengths = np.linalg.norm(vec, axis=1)
    n0 = vec / lengths[:, None]
    x = mech.ujoint_axes
    y = np.cross(n0, x)
    ny = np.linalg.norm(y, axis=1)
    for i in np.flatnonzero(ny < 1e-3):
        raise ConfigError(
            f"geometry.ujoint_axis: leg {i + 1} is parallel to its base-fixed universal-joint "
            f"axis at home (sin angle = {ny[i]:.2g}); choose another convention"
        )
    y /= ny[:, None]
    z = np.cross(x, y)
    F1 = np.stack([x, y, z], axis=-1)
    beta0 = np.arctan2(np.einsum("ij,ij->i", n0, x), np.einsum("ij,ij->i", n0, z))
    return F1, beta0, lengths


def _inertia_fields(prefix: str, mass: float, com: float, inertia: np.ndarray) -> dict[str, str]:
    return {
        f"{prefix}_mass": _f(mass),
        f"{prefix}_com": _f(com),
        f"{prefix}_ixx": _f(inertia[0]),
        f"{prefix}_iyy": _f(inertia[1]),
        f"{prefix}_izz": _f(inertia[2]),
    }


def _body_fields(mass: float, com: np.ndarray, inertia: np.ndarray) -> dict[str, str]:
    i = inertia
    return {
        "mass": _f(mass), "com": _v(com),
        "ixx": _f(i[0, 0]), "ixy": _f(i[0, 1]), "ixz": _f(i[0, 2]),
        "iyy": _f(i[1, 1]), "iyz": _f(i[1, 2]), "izz": _f(i[2, 2]),
    }


def _equivalent_box(mass: float, inertia: np.ndarray) -> np.ndarray:
    """Edges (m) of the uniform box with the body's principal moments (visual only)."""
    p = np.diag(inertia) if mass > 0 else np.ones(3)
    m = max(mass, 1e-9)
    sq = 6.0 / m * np.array([p[1] + p[2] - p[0], p[0] + p[2] - p[1], p[0] + p[1] - p[2]])
    return np.sqrt(np.clip(sq, 0.01, None))


def urdf_parameters(params: RobotParams, *, pwcs: bool | None = None,
                    euler_chain: bool = False) -> dict[str, Any]:
    """Every number of the xacro templates (strings), for ``params``.

    ``pwcs`` overrides ``params.pwcs.enabled`` (False: the pneumatic legs are left out).
    """
    mech = mechanism(params, pwcs)
    F1, beta0, home = leg_frames(mech)
    g = params.geometry
    legs = []
    for i, name in enumerate(leg_names(mech.n_legs)):
        electric = i < 6
        lo, hi = mech.min_length[i], mech.max_length[i]
        if np.isfinite(hi):
            tube = lo - 0.05
            rod = hi - lo + 0.10
        else:  # pneumatic leg without a configured stroke: visuals from the home length
            lo, hi = 1e-3, 100.0
            tube = rod = 0.55 * home[i]
        leg = {
            "name": name,
            "material": "electric" if electric else "pneumatic",
            "u_xyz": _v(mech.base_joints[i]),
            "u_rpy": _v(pin.rpy.matrixToRpy(F1[i])),
            "u2_rpy": _v([0.0, beta0[i], 0.0]),
            "s_xyz": _v(mech.platform_joints[i]),
            "lower": _f(lo),
            "upper": _f(hi),
            "effort": _f(1e6 if electric else max(params.pwcs.force, 1.0)),
            "tube_radius": _f(0.09 if electric else 0.07),
            "tube_length": _f(tube),
            "tube_offset": _f(tube / 2),
            "rod_radius": _f(0.045 if electric else 0.03),
            "rod_length": _f(rod),
            "rod_offset": _f(-rod / 2),
        }
        leg.update(_inertia_fields("cyl", mech.cylinder_mass[i], mech.cylinder_com[i],
                                   mech.cylinder_inertia[i]))
        leg.update(_inertia_fields("pis", mech.piston_mass[i], -mech.piston_com[i],
                                   mech.piston_inertia[i]))
        legs.append(leg)
    base_r = float(np.max(np.linalg.norm(mech.base_joints[:, :2], axis=1))) + 0.15
    plat_r = float(np.max(np.linalg.norm(mech.platform_joints[:, :2], axis=1))) + 0.10
    payload = _body_fields(params.payload.mass, params.payload.com, params.payload.inertia)
    payload["box"] = _v(_equivalent_box(params.payload.mass, params.payload.inertia))
    return {
        "name": params.name,
        "zh": _f(g.zh),
        "euler_chain": bool(euler_chain),
        "pwcs": mech.has_pwcs,
        "legs": legs,
        "platform": _body_fields(params.platform.mass, params.platform.com,
                                 params.platform.inertia),
        "payload": payload,
        "plate": {
            "thickness": "0.04",
            "base_offset": "-0.02",
            "offset": "-0.02",
            "base_radius": _f(base_r),
            "platform_radius": _f(plat_r),
        },
    }


_XACRO_LOCK = threading.Lock()


def _template_dir() -> Path:
    return Path(str(resources.files("stewart_pin") / "urdf"))


_XACRO_BANNER = re.compile(r"<!-- =+ -->\s*<!-- \|.*?-->\s*<!-- \|.*?-->\s*<!-- =+ -->\s*", re.S)


def generate_urdf(params: RobotParams, *, pwcs: bool | None = None,
                  euler_chain: bool = False) -> str:
    """URDF text of the tree, from ``stewart_pin/urdf/stewart.urdf.xacro`` via xacro."""
    values = urdf_parameters(params, pwcs=pwcs, euler_chain=euler_chain)
    with tempfile.TemporaryDirectory() as tmp, _XACRO_LOCK:  # xacro keeps global state
        path = Path(tmp) / "params.yaml"
        path.write_text(yaml.safe_dump(values, sort_keys=True))
        doc = xacro.process_file(str(_template_dir() / "stewart.urdf.xacro"),
                                 mappings={"params": str(path)})
    text = doc.toprettyxml(indent="  ")
    text = _XACRO_BANNER.sub("", text, count=1)
    text = text.replace('<robot name="stewart">', f'<robot name="{params.name}">', 1)
    banner = (
        f"<!-- {params.name}: generated by stewart-pin from stewart_pin/urdf/stewart.urdf.xacro;"
        " regenerate with `stewart-pin urdf`, do not edit. Loop closures: see the"
        " .closures.yaml file beside this one. -->\n"
    )
    return text.replace("?>\n", "?>\n" + banner, 1)


def closures_yaml(params: RobotParams, *, pwcs: bool | None = None) -> str:
    """The loop-closure file that goes beside the URDF (closure-frame pairs)."""
    mech = mechanism(params, pwcs)
    names = leg_names(mech.n_legs)
    doc = {
        "robot": params.name,
        "closures": [
            {"name": n, "type": "3D", "frame_a": f"{n}_tip", "frame_b": f"{n}_anchor"}
            for n in names
        ],
        "actuated": [f"{n}_slider" for n in names[:6]],
        "passive_force": {f"{n}_slider": float(mech.pneumatic_force) for n in names[6:]},
    }
    header = (
        "# Loop closures of the URDF beside this file (stewart-pin).\n"
        "# The URDF is a tree rooted at `world`. Each spherical joint is a 3-D point closure:\n"
        "# frame_a (on the leg's piston, at the spherical-joint centre) and frame_b (on the\n"
        "# platform, at the joint's point s'_i) must coincide; rotations stay free.\n"
        "# actuated: prismatic joints driven by the electric actuators.\n"
        "# passive_force: prismatic joints under a known constant force (N, + extends the leg).\n"
    )
    return header + yaml.safe_dump(doc, sort_keys=False)


def generate_mjcf(params: RobotParams, *, pwcs: bool | None = None) -> str:
    """The closed-loop machine as MJCF: the platform on six joints (x, y, z, yaw, pitch,
    roll), each leg's U joint as two hinges in the cylinder body, the spherical joints
    as ``<equality><connect>``. Everything hangs under one fixed ``root`` body (Pinocchio
    4.1's MJCF parser reads only the first world body). qpos = 0 is the home pose."""
    mech = mechanism(params, pwcs)
    F1, beta0, home = leg_frames(mech)
    gx = _v(params.gravity)

    def quat(R: np.ndarray) -> str:
        q = pin.Quaternion(R)
        return _v([q.w, q.x, q.y, q.z])

    def inertial(mass: float, pos, diag) -> str:
        diag = np.maximum(np.asarray(diag, dtype=float), 1e-9)
        return (f'<inertial pos="{_v(pos)}" mass="{_f(max(mass, 1e-9))}" '
                f'diaginertia="{_v(diag)}"/>')

    load = params.moving_load
    evals, evecs = np.linalg.eigh(load.inertia)
    if np.linalg.det(evecs) < 0:
        evecs[:, 0] *= -1
    lines = [
        f'<mujoco model="{params.name}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option gravity="{gx}"/>',
        "  <worldbody>",
        '    <body name="root">',
        f'      <body name="platform" pos="0 0 {_f(mech.zh)}">',
        '        <joint name="platform_x" type="slide" axis="1 0 0"/>',
        '        <joint name="platform_y" type="slide" axis="0 1 0"/>',
        '        <joint name="platform_z" type="slide" axis="0 0 1"/>',
        '        <joint name="platform_yaw" type="hinge" axis="0 0 1"/>',
        '        <joint name="platform_pitch" type="hinge" axis="0 1 0"/>',
        '        <joint name="platform_roll" type="hinge" axis="1 0 0"/>',
        f'        <inertial pos="{_v(load.com)}" quat="{quat(evecs)}" mass="{_f(load.mass)}" '
        f'diaginertia="{_v(evals)}"/>',
        '        <geom type="cylinder" size="0.5 0.02" rgba="0.55 0.6 0.68 1" contype="0" conaffinity="0"/>',
        "      </body>",
    ]
    for i, name in enumerate(leg_names(mech.n_legs)):
        R = F1[i] @ pin.rpy.rpyToMatrix(0.0, beta0[i], 0.0)
        axis1 = pin.rpy.rpyToMatrix(0.0, beta0[i], 0.0).T @ np.array([1.0, 0.0, 0.0])
        lo, hi = mech.min_length[i], mech.max_length[i]
        rng = f' range="{_f(lo - home[i])} {_f(hi - home[i])}"' if np.isfinite(hi) else ""
        lines += [
            f'      <body name="{name}_cylinder" pos="{_v(mech.base_joints[i])}" quat="{quat(R)}">',
            f'        <joint name="{name}_u1" type="hinge" axis="{_v(axis1)}"/>',
            f'        <joint name="{name}_u2" type="hinge" axis="0 1 0"/>',
            "        " + inertial(mech.cylinder_mass[i], [0, 0, mech.cylinder_com[i]],
                                  mech.cylinder_inertia[i]),
            f'        <geom type="capsule" fromto="0 0 0 0 0 {_f(0.5 * home[i])}" size="0.08" contype="0" conaffinity="0"/>',
            f'        <body name="{name}_piston" pos="0 0 {_f(home[i])}">',
            f'          <joint name="{name}_slider" type="slide" axis="0 0 1"{rng}/>',
            "          " + inertial(mech.piston_mass[i], [0, 0, -mech.piston_com[i]],
                                    mech.piston_inertia[i]),
            f'          <geom type="capsule" fromto="0 0 0 0 0 {_f(-0.5 * home[i])}" size="0.04" contype="0" conaffinity="0"/>',
            "        </body>",
            "      </body>",
        ]
    lines += ["    </body>", "  </worldbody>", "  <equality>"]
    for name in leg_names(mech.n_legs):
        lines.append(f'    <connect name="{name}_spherical" body1="{name}_piston" body2="platform" anchor="0 0 0"/>')
    lines += ["  </equality>", "</mujoco>", ""]
    return "\n".join(lines)


def build_model(urdf: str) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    """Pinocchio model, visual and collision geometry models from URDF text (no root
    joint argument: the URDF's ``world`` is the universe, its floating joint is the
    platform's)."""
    model = pin.buildModelFromXML(urdf)
    visual = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.VISUAL)
    collision = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.COLLISION)
    return model, visual, collision


def _platform_joint_id(model: pin.Model) -> int:
    name = "platform_joint" if model.existJointName("platform_joint") else "platform_roll"
    return model.getJointId(name)


def closure_constraints(model: pin.Model, n_legs: int) -> tuple[list, list]:
    """``(point_anchors, rigid)``: for each leg a ``PointAnchorConstraintModel`` between
    the piston's tip frame and the platform's anchor frame, and the equivalent legacy
    ``RigidConstraintModel`` (CONTACT_3D, LOCAL) for ``constraintDynamics``."""
    anchors, rigid = [], []
    for name in leg_names(n_legs):
        fa = model.frames[model.getFrameId(f"{name}_tip")]
        fb = model.frames[model.getFrameId(f"{name}_anchor")]
        cm = pin.PointAnchorConstraintModel(model, fa.parentJoint, fa.placement,
                                            fb.parentJoint, fb.placement)
        cm.name = name
        anchors.append(cm)
        rc = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, fa.parentJoint,
                                      fa.placement, fb.parentJoint, fb.placement,
                                      pin.ReferenceFrame.LOCAL)
        rc.name = name
        rigid.append(rc)
    return anchors, rigid


def home_configuration(model: pin.Model, params: RobotParams, n_legs: int) -> np.ndarray:
    """Assembled configuration at home: platform at (0, 0, zh), U angles 0, sliders at
    the home leg lengths."""
    q = pin.neutral(model)
    jid = _platform_joint_id(model)
    if model.joints[jid].shortname() == "JointModelFreeFlyer":
        q[model.idx_qs[jid]: model.idx_qs[jid] + 7] = [0, 0, params.geometry.zh, 0, 0, 0, 1]
    mech = mechanism(params, n_legs == 9)
    _, _, lengths = leg_frames(mech)
    for name, length in zip(leg_names(n_legs), lengths):
        q[model.idx_qs[model.getJointId(f"{name}_slider")]] = length
    return q


def closure_residuals(model: pin.Model, data: pin.Data, constraints: list, q: np.ndarray) -> np.ndarray:
    """Position error (L, 3) of each point closure at ``q`` (m, world frame)."""
    pin.forwardKinematics(model, data, q)
    out = []
    for cm in constraints:
        pa = data.oMi[cm.joint1_id] * cm.joint1_placement
        pb = data.oMi[cm.joint2_id] * cm.joint2_placement
        out.append(pa.translation - pb.translation)
    return np.array(out)


def verify_model(model: pin.Model, params: RobotParams, n_legs: int, euler_chain: bool,
                 constraints: list, q_home: np.ndarray) -> None:
    """Fail loudly (ModelError) when urdfdom dropped something: total mass, joint count,
    every leg joint present, closure residual at home < 1e-12 m."""
    mech = mechanism(params, n_legs == 9)
    expected_mass = (mech.load.mass + mech.cylinder_mass.sum() + mech.piston_mass.sum())
    mass = sum(model.inertias[j].mass for j in range(model.njoints))
    if abs(mass - expected_mass) > 1e-9 * max(1.0, expected_mass):
        raise ModelError(f"model: total mass {mass:.9g} kg differs from the description's "
                         f"{expected_mass:.9g} kg (the URDF parser dropped an inertial)")
    expected_joints = 1 + (6 if euler_chain else 1) + 3 * n_legs
    if model.njoints != expected_joints:
        raise ModelError(f"model: {model.njoints - 1} joints parsed, expected "
                         f"{expected_joints - 1} (the URDF parser dropped a joint)")
    for name in leg_names(n_legs):
        for j in ("u1", "u2", "slider"):
            if not model.existJointName(f"{name}_{j}"):
                raise ModelError(f"model: joint {name}_{j} missing after parsing")
    res = closure_residuals(model, model.createData(), constraints, q_home)
    worst = float(np.max(np.abs(res)))
    if worst > 1e-12:
        leg = int(np.argmax(np.max(np.abs(res), axis=1))) + 1
        raise ModelError(f"model: loop closure of leg {leg} open by {worst:.3g} m at home "
                         "(must be < 1e-12 m)")


@dataclass
class StewartRobot:
    """A ready-to-use closed-loop Stewart platform, in the spirit of
    ``example_robot_data.load``.

    Attributes:
        params: the validated description. ``mechanism``: its arrays.
        model, data: Pinocchio model of the tree and a data for it.
        visual_model, collision_model: primitive geometry (for MeshcatVisualizer).
        constraint_models: one ``PointAnchorConstraintModel`` per leg (leg tip = platform
            point), ``constraint_datas`` their datas.
        rigid_constraint_models: the same as legacy ``RigidConstraintModel`` (CONTACT_3D,
            LOCAL), for ``initConstraintDynamics`` / ``constraintDynamics``.
        actuated_joint_ids: the six electric sliders; ``passive_joint_ids``: the three
            pneumatic sliders (empty without the PWCS); ``ujoint_ids``: (L, 2) U joints.
        platform_joint_id, q_home, urdf, closures, has_pwcs, euler_chain.
    """

    params: RobotParams
    mechanism: Mechanism
    model: pin.Model
    data: pin.Data
    visual_model: pin.GeometryModel
    collision_model: pin.GeometryModel
    constraint_models: list
    constraint_datas: list
    rigid_constraint_models: list
    actuated_joint_ids: list[int]
    passive_joint_ids: list[int]
    ujoint_ids: np.ndarray
    platform_joint_id: int
    q_home: np.ndarray
    urdf: str
    closures: str
    euler_chain: bool
    _variants: dict = field(default_factory=dict, repr=False)

    @property
    def has_pwcs(self) -> bool:
        return self.mechanism.has_pwcs

    @property
    def n_legs(self) -> int:
        return self.mechanism.n_legs

    def wrapper(self) -> pin.RobotWrapper:
        """A ``pinocchio.RobotWrapper`` over this model and its geometry models (for
        tools that expect one, e.g. ``MeshcatVisualizer`` via ``initViewer``)."""
        return pin.RobotWrapper(self.model, self.collision_model, self.visual_model)

    def rigid_constraint_datas(self) -> list:
        """Fresh datas for :attr:`rigid_constraint_models`."""
        return [cm.createData() for cm in self.rigid_constraint_models]

    def constraint_dynamics_setup(self):
        """``(data, models, datas)`` ready for ``pin.constraintDynamics``: a fresh data, the
        nine closures as the std-vectors Pinocchio takes, ``initConstraintDynamics`` done."""
        data = self.model.createData()
        models = pin.StdVec_RigidConstraintModel()
        datas = pin.StdVec_RigidConstraintData()
        for cm in self.rigid_constraint_models:
            models.append(cm)
            datas.append(cm.createData())
        pin.initConstraintDynamics(self.model, data, models, datas)
        return data, models, datas

    @property
    def slider_joint_ids(self) -> list[int]:
        """The prismatic joints of all legs, in leg order 1..L."""
        return list(self.actuated_joint_ids) + list(self.passive_joint_ids)

    def leg_forces_to_tau(self, forces: np.ndarray) -> np.ndarray:
        """Generalized forces (nv,) of the leg forces (L,) (N, + extends the leg, leg
        order 1..L) on the prismatic joints; every other joint gets zero."""
        tau = np.zeros(self.model.nv)
        for j, f in zip(self.slider_joint_ids, forces):
            tau[self.model.idx_vs[j]] = f
        return tau

    def variant(self, *, pwcs: bool | None = None, euler_chain: bool | None = None) -> "StewartRobot":
        """The same robot with or without the pneumatic legs, or with the other platform
        joint; built once and cached."""
        pwcs = self.has_pwcs if pwcs is None else bool(pwcs)
        euler = self.euler_chain if euler_chain is None else bool(euler_chain)
        if pwcs == self.has_pwcs and euler == self.euler_chain:
            return self
        key = (pwcs, euler)
        if key not in self._variants:
            self._variants[key] = _build(self.params, pwcs, euler)
        return self._variants[key]


def _build(params: RobotParams, pwcs: bool, euler_chain: bool) -> StewartRobot:
    urdf = generate_urdf(params, pwcs=pwcs, euler_chain=euler_chain)
    model, visual, collision = build_model(urdf)
    model.gravity = pin.Motion(np.concatenate([params.gravity, np.zeros(3)]))  # URDF has none
    mech = mechanism(params, pwcs)
    n = mech.n_legs
    anchors, rigid = closure_constraints(model, n)
    q_home = home_configuration(model, params, n)
    verify_model(model, params, n, euler_chain, anchors, q_home)
    names = leg_names(n)
    return StewartRobot(
        params=params,
        mechanism=mech,
        model=model,
        data=model.createData(),
        visual_model=visual,
        collision_model=collision,
        constraint_models=anchors,
        constraint_datas=[cm.createData() for cm in anchors],
        rigid_constraint_models=rigid,
        actuated_joint_ids=[model.getJointId(f"{k}_slider") for k in names[:6]],
        passive_joint_ids=[model.getJointId(f"{k}_slider") for k in names[6:]],
        ujoint_ids=np.array([[model.getJointId(f"{k}_u1"), model.getJointId(f"{k}_u2")]
                             for k in names]),
        platform_joint_id=_platform_joint_id(model),
        q_home=q_home,
        urdf=urdf,
        closures=closures_yaml(params, pwcs=pwcs),
        euler_chain=euler_chain,
    )


def load(config: str | Path | Mapping[str, Any] | RobotParams | None = None, *,
         pwcs: bool | None = None, platform_joint: PlatformJoint = "floating") -> StewartRobot:
    """Load a robot: ``None`` for the built-in ``fum``, a built-in name, a TOML path, a
    dict or a :class:`RobotParams`.

    ``pwcs`` overrides the description's ``pwcs.enabled``; ``platform_joint`` is
    ``"floating"`` (a free-flyer) or ``"euler"`` (PX PY PZ RZ RY RX, q = X).
    Raises ConfigError for a bad description, ModelError if the parsed model is wrong.
    """
    if platform_joint not in _PLATFORM_JOINTS:
        raise ConfigError(f"platform_joint: must be one of {', '.join(_PLATFORM_JOINTS)}, "
                          f"got {platform_joint!r}")
    params = load_params(config)
    use_pwcs = params.pwcs.enabled if pwcs is None else bool(pwcs)
    return _build(params, use_pwcs, platform_joint == "euler")


def write_robot_files(robot: StewartRobot, out: str | Path) -> list[Path]:
    """Write ``out`` (URDF), ``out.closures.yaml`` beside it and the MJCF ``out.xml``
    (atomic: each file appears complete or not at all). Returns the paths."""
    from ._io import atomic_write_text

    out = Path(out)
    stem = out.with_suffix("")
    files = {
        out: robot.urdf,
        stem.with_name(stem.name + ".closures.yaml"): robot.closures,
        stem.with_suffix(".xml"): generate_mjcf(robot.params, pwcs=robot.has_pwcs),
    }
    for path, text in files.items():
        atomic_write_text(path, text)
    return list(files)
