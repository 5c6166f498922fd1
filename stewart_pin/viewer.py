"""See it: the assembled machine in meshcat, legs coloured by their force.

Interfaces layer: no physics of its own. Poses come from :func:`stewart_pin.assembly.tree_motion`
(the assembled tree configuration), every placement (leg tubes, platform joints, U joints)
from Pinocchio forward kinematics of that configuration, forces from
:func:`stewart_pin.forces.actuator_forces`.

- :func:`show` - one pose, optionally coloured by a force vector (9,) with force arrows.
- :func:`animate` - a meshcat Animation along a trajectory (optionally WITH and WITHOUT the
  PWCS side by side); the leg colours change by keyframed visibility of colour-binned copies
  (keyframed material colour has no effect in meshcat 0.3.2).
- :func:`export_html` - a self-contained offline HTML page with a colour-scale legend,
  a default camera, optionally the controls hidden or the animation frozen at a time.
- :func:`render_png` - that page to PNG with headless Chromium (SwiftShader WebGL).

Colours: a diverging map symmetric about zero (``coolwarm``: blue = pull, red = push;
force positive = the leg pushes the platform away from the base). Arrows start at the
platform joints and point along the force the leg exerts on the platform.

Scene layout: everything lives under ``/meshcat/stewart``, shifted down so that the
machine's centre is the world origin (meshcat's orbit target); the grid is shifted with it
so it stays under the base. meshcat is imported lazily; without it the functions raise
:class:`ViewerError` with an install hint.
"""

from __future__ import annotations

import io
import math
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin

from .errors import StewartPinError
from .model import StewartRobot, leg_names

__all__ = [
    "ViewerError",
    "ForceScale",
    "show",
    "animate",
    "close",
    "export_html",
    "render_png",
    "chromium_path",
    "force_scale",
    "scale_text",
    "DEFAULT_CMAP",
]

DEFAULT_CMAP = "coolwarm"
N_BINS = 21                      # colour bins of the animation (odd: one bin centred on 0)
ARROW_MAX_LENGTH = 0.8           # m, arrow length at the top of the colour scale
ARROW_RADIUS = 0.025             # m
ARROW_HEAD = (0.14, 0.065)       # m, cone height and radius
ARROW_COLOR = 0x1A7A2E
JOINT_RADIUS = 0.075             # m, spheres drawn at the platform and base joints
JOINT_COLOR = (0.2, 0.2, 0.22, 1.0)
TUBE_OVERLAY = 1.06              # radius factor of the coloured leg copies
_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
_CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--hide-scrollbars",
)


class ViewerError(StewartPinError):
    """The viewer cannot do what was asked (meshcat or Chromium missing, bad input)."""


def _meshcat():
    import warnings

    try:
        with warnings.catch_warnings():  # pyzmq's ioloop deprecation, on import
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            import meshcat.animation  # noqa: F401
            import meshcat.geometry  # noqa: F401
    except ImportError:
        raise ViewerError("viewer: meshcat is not installed; install it with "
                          "`pip install 'meshcat>=0.3.2,<0.4'`") from None
    return meshcat


def _pin_meshcat_visualizer():
    _meshcat()
    from pinocchio.visualize import MeshcatVisualizer
    return MeshcatVisualizer


# ------------------------------------------------------------------------ colour scale
@dataclass(frozen=True)
class ForceScale:
    """The colour scale: ``-vmax .. +vmax`` N on ``cmap`` (blue = pull, red = push)."""

    vmax: float
    cmap: str = DEFAULT_CMAP
    n_bins: int = N_BINS

    def rgba(self, force) -> np.ndarray:
        """Colour(s) (..., 4) of force(s) in N."""
        import matplotlib

        cmap = matplotlib.colormaps[self.cmap]
        x = 0.5 + 0.5 * np.clip(np.asarray(force, dtype=float) / self.vmax, -1.0, 1.0)
        return np.asarray(cmap(x))

    def bin(self, force) -> np.ndarray:
        """Colour-bin index (int, 0 .. n_bins - 1) of force(s)."""
        x = 0.5 + 0.5 * np.clip(np.asarray(force, dtype=float) / self.vmax, -1.0, 1.0)
        return np.rint(x * (self.n_bins - 1)).astype(int)

    def bin_rgba(self, index: int) -> np.ndarray:
        return self.rgba((2.0 * index / (self.n_bins - 1) - 1.0) * self.vmax)

    def ticks(self, n: int = 5) -> np.ndarray:
        return np.linspace(-self.vmax, self.vmax, n)


def _nice_ceil(value: float) -> float:
    if not np.isfinite(value) or value <= 0:
        return 1.0
    exp = math.floor(math.log10(value))
    for m in (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        if m * 10 ** exp >= value * (1 - 1e-12):
            return m * 10 ** exp
    return 10.0 ** (exp + 1)  # pragma: no cover


def force_scale(*forces, cmap: str = DEFAULT_CMAP) -> ForceScale:
    """A scale symmetric about zero covering every force given (arrays in N), its
    limit rounded up to a readable number."""
    peak = max((float(np.max(np.abs(f))) for f in forces if np.size(f)), default=0.0)
    return ForceScale(_nice_ceil(peak), cmap)


def _to_int_color(rgba) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r << 16) + (g << 8) + b


def scale_text(scale: ForceScale, n: int = 5) -> str:
    """One line describing the colour scale (for a terminal)."""
    ticks = ", ".join(f"{t / 1000:+.3g}" for t in scale.ticks(n))
    return (f"leg colour scale ({scale.cmap}): blue = pull -{scale.vmax / 1000:.3g} kN ... "
            f"white = 0 ... red = push +{scale.vmax / 1000:.3g} kN (ticks {ticks} kN)")


# ------------------------------------------------------------------------- the machine
@dataclass
class _Scene:
    """What export_html needs to know about a scene (kept on the meshcat window)."""

    scale: ForceScale | None = None
    title: str = ""
    labels: list[str] = field(default_factory=list)
    duration: float | None = None
    pwcs_note: str = ""
    animation: Any = None        # the meshcat Animation of animate()
    fps: float | None = None


def _scene_of(vis) -> _Scene | None:
    return getattr(vis.window, "_stewart_scene", None)


class _Machine:
    """One robot in the viewer under ``root``: Pinocchio's MeshcatVisualizer of a copy of
    its visual model plus spheres at the joints, and per-frame placements read from
    Pinocchio forward kinematics."""

    def __init__(self, vis, robot: StewartRobot, root: str):
        MeshcatVisualizer = _pin_meshcat_visualizer()
        import coal

        self.robot, self.root, self.vis = robot, root, vis
        model = robot.model
        visual = robot.visual_model.copy()
        self.names = leg_names(robot.n_legs)
        self.anchor_fids = [model.getFrameId(f"{n}_anchor") for n in self.names]
        for n, fid in zip(self.names, self.anchor_fids):
            fr = model.frames[fid]
            go = pin.GeometryObject(f"{n}_spherical", fr.parentJoint, fr.placement,
                                    coal.Sphere(JOINT_RADIUS))
            go.meshColor = np.array(JOINT_COLOR)
            visual.addGeometryObject(go)
            j1 = model.getJointId(f"{n}_u1")
            go = pin.GeometryObject(f"{n}_universal", 0, model.jointPlacements[j1],
                                    coal.Sphere(JOINT_RADIUS))
            go.meshColor = np.array(JOINT_COLOR)
            visual.addGeometryObject(go)
        self.viz = MeshcatVisualizer(model, None, visual)
        self.viz.initViewer(viewer=vis)
        self.viz.loadViewerModel(rootNodeName=root)
        self.tube_ids = [visual.getGeometryId(f"{n}_cylinder_0") for n in self.names]
        self.tubes = [visual.geometryObjects[i] for i in self.tube_ids]

    def tube_path(self, i: int) -> str:
        return f"{self.root}/visuals/{self.tubes[i].name}"

    def placements(self, qs: np.ndarray):
        """Per configuration: tube placements (N, L, 4, 4), platform-joint points (N, L, 3)
        and U-joint centres (N, L, 3), all from Pinocchio forward kinematics."""
        viz = self.viz
        model, data, gm, gd = viz.model, viz.data, viz.visual_model, viz.visual_data
        u_ids = [model.getJointId(f"{n}_u1") for n in self.names]
        tubes = np.empty((len(qs), len(self.names), 4, 4))
        anchors = np.empty((len(qs), len(self.names), 3))
        ujoints = np.empty_like(anchors)
        for k, q in enumerate(qs):
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.updateGeometryPlacements(model, data, gm, gd)
            for i in range(len(self.names)):
                tubes[k, i] = gd.oMg[self.tube_ids[i]].homogeneous
                anchors[k, i] = data.oMf[self.anchor_fids[i]].translation
                ujoints[k, i] = data.oMi[u_ids[i]].translation
        return tubes, anchors, ujoints

    def display(self, q, viewer=None) -> None:
        """Place every body at q (on ``viewer``, e.g. an animation frame)."""
        orig = self.viz.viewer
        if viewer is not None:
            self.viz.viewer = viewer
        try:
            self.viz.display(q)
        finally:
            self.viz.viewer = orig


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _rotation_y_to(d: np.ndarray) -> np.ndarray:
    """Rotation taking +Y onto the unit vector d."""
    y = np.array([0.0, 1.0, 0.0])
    c = float(np.dot(y, d))
    if c < -1 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(y, d)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def _arrow_geometry(force_vec: np.ndarray, vmax: float):
    """(group rotation 3x3, shaft length, head scale) of the arrow of a force vector."""
    mag = float(np.linalg.norm(force_vec))
    length = ARROW_MAX_LENGTH * min(mag / vmax, 1.5) if vmax > 0 else 0.0
    d = force_vec / mag if mag > 1e-9 else np.array([0.0, 0.0, 1.0])
    h = ARROW_HEAD[0]
    s = min(1.0, length / h) if length > 0 else 1e-3
    s = max(s, 1e-3)
    shaft = max(length - h * s, 1e-4)
    return _rotation_y_to(d), shaft, s


def _add_arrow_objects(node) -> None:
    import meshcat.geometry as mg

    mat = mg.MeshLambertMaterial(color=ARROW_COLOR)
    node["shaft"].set_object(mg.Cylinder(1.0, ARROW_RADIUS), mat)
    h, r = ARROW_HEAD
    node["head"].set_object(mg.Cylinder(h, radiusTop=0.0, radiusBottom=r), mat)


def _arrow_parts(anchor, force_vec, vmax):
    R, shaft, s = _arrow_geometry(force_vec, vmax)
    G = _translation(anchor)
    G[:3, :3] = R
    h = ARROW_HEAD[0]
    return G, [0.0, shaft / 2, 0.0], [1.0, shaft, 1.0], [0.0, shaft + h * s / 2, 0.0], [s, s, s]


def _label_object(text: str, width: float, facing: np.ndarray):
    """A thin textured box showing ``text`` (height = width / 6), facing ``facing``."""
    import meshcat.geometry as mg
    from PIL import Image, ImageDraw, ImageFont

    w_px, h_px = 768, 128
    img = Image.new("RGBA", (w_px, h_px), (255, 255, 255, 0))
    draw = ImageDraw.Draw(img)
    try:
        import matplotlib.font_manager as fm

        font = ImageFont.truetype(fm.findfont("DejaVu Sans:bold"), 72)
    except Exception:  # pragma: no cover - any PIL build
        font = ImageFont.load_default()
    draw.rounded_rectangle([4, 4, w_px - 4, h_px - 4], radius=24, fill=(255, 255, 255, 215))
    box = draw.textbbox((0, 0), text, font=font)
    draw.text(((w_px - box[2] - box[0]) / 2, (h_px - box[3] - box[1]) / 2), text,
              font=font, fill=(20, 20, 30, 255))
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    tex = mg.ImageTexture(image=mg.PngImage(buf.getvalue()))
    mat = mg.MeshBasicMaterial(map=tex, transparent=True, side=0)  # front side only
    geom = mg.Box([0.005, width * h_px / w_px, width])
    n = np.array([facing[0], facing[1], 0.0])
    n /= np.linalg.norm(n)
    R = np.eye(4)
    R[:3, 0] = n
    R[:3, 1] = [0.0, 0.0, 1.0]
    R[:3, 2] = [n[1], -n[0], 0.0]
    return mg.Mesh(geom, mat), R


# ------------------------------------------------------------------------- scene setup
_AZIMUTH = math.radians(-28.0)
_ELEVATION = math.radians(18.0)


def _view_direction(azimuth=_AZIMUTH, elevation=_ELEVATION) -> np.ndarray:
    return np.array([math.cos(elevation) * math.cos(azimuth),
                     math.cos(elevation) * math.sin(azimuth), math.sin(elevation)])


def _machine_extent(robot: StewartRobot) -> tuple[float, float, float]:
    """(z_min, z_max, horizontal radius) of the visual geometry at home (m)."""
    model, gm = robot.model, robot.visual_model
    data, gd = model.createData(), gm.createData()
    pin.forwardKinematics(model, data, robot.q_home)
    pin.updateGeometryPlacements(model, data, gm, gd)
    zs, rs = [0.0], [0.0]
    for i, go in enumerate(gm.geometryObjects):
        M = gd.oMg[i]
        g = go.geometry
        if hasattr(g, "halfSide"):
            half = np.asarray(g.halfSide)
        elif hasattr(g, "halfLength"):
            half = np.array([g.radius, g.radius, g.halfLength])
        else:
            continue
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        pts = corners @ M.rotation.T + M.translation
        zs += [pts[:, 2].min(), pts[:, 2].max()]
        rs.append(np.linalg.norm(pts[:, :2], axis=1).max())
    return float(min(zs)), float(max(zs)), float(max(rs))


def _setup_scene(vis, robot: StewartRobot, offsets: Sequence[float]) -> float:
    """Background, grid, camera; returns the z shift applied to the machines."""
    z0, z1, r = _machine_extent(robot)
    zc = 0.5 * (z0 + z1)
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.80, 0.83, 0.88])
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_transform(_translation([0.0, 0.0, -zc]))
    vis["stewart"].set_transform(_translation([0.0, 0.0, -zc]))
    # camera: orbit target = world origin = machine centre; distance from the bounding box
    half_w = r + max(abs(o) for o in offsets)
    half_h = 0.5 * (z1 - z0)
    fov = math.radians(75.0) / 2
    aspect = 4.0 / 3.0
    dist = (1.0 if len(offsets) == 1 else 1.12) * max(
        half_h / math.tan(fov), half_w / (aspect * math.tan(fov))) + 0.85 * r
    az = _AZIMUTH if len(offsets) == 1 else math.radians(-12.0)
    off = dist * _view_direction(az)
    vis["/Cameras/default"].set_transform(np.eye(4))
    # the camera lives in meshcat's Y-up "rotated" frame: (x, y, z) world -> (x, z, -y)
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(off[0]), float(off[2]), float(-off[1])])
    return zc


def _new_viewer(viewer):
    meshcat = _meshcat()
    if viewer is not None:
        return viewer
    import contextlib

    try:
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
            return meshcat.Visualizer()
    except Exception as exc:  # zmq server failed to start
        raise ViewerError(f"viewer: cannot start the meshcat server: {exc}") from None


def close(vis) -> None:
    """Stop the meshcat server ``vis`` started (if it started one) and close its socket."""
    window = vis.window
    sock = getattr(window, "zmq_socket", None)
    if sock is not None:
        sock.close(linger=0)
    proc = getattr(window, "server_proc", None)
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.wait()
    if proc is not None:
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()


def _reset(vis) -> None:
    import meshcat.animation as ma

    vis["stewart"].delete()
    vis.set_animation(ma.Animation(), play=False)


def _check_pose(pose) -> np.ndarray:
    X = np.zeros(6) if pose is None else np.asarray(pose, dtype=float)
    if X.shape != (6,) or not np.all(np.isfinite(X)):
        raise ViewerError(f"pose: must be 6 finite numbers [x, y, z, roll, pitch, yaw], "
                          f"got shape {list(np.shape(pose))}")
    return X


def _check_forces(forces, n_legs: int) -> np.ndarray:
    f = np.asarray(forces, dtype=float)
    if f.ndim != 1 or f.shape[0] not in (n_legs, 9) or not np.all(np.isfinite(f)):
        raise ViewerError(f"forces: must be {n_legs} or 9 finite leg forces (N), "
                          f"got shape {list(f.shape)}")
    return f[:n_legs]


# ------------------------------------------------------------------------------- show
def _pose_text(X: np.ndarray) -> str:
    if not np.any(X):
        return "home"
    lin = ", ".join(f"{n} {v:+.3g} m" for n, v in zip("xyz", X[:3]) if v)
    ang = ", ".join(f"{n} {math.degrees(v):+.3g} deg"
                    for n, v in zip(("roll", "pitch", "yaw"), X[3:]) if v)
    return ", ".join(p for p in (lin, ang) if p)


def show(robot: StewartRobot, pose=None, forces=None, *, viewer=None, arrows: bool = True,
         reactions=None, scale: ForceScale | None = None, cmap: str = DEFAULT_CMAP,
         title: str | None = None):
    """The whole machine assembled at ``pose`` (6,) (default home) in meshcat.

    ``forces`` (9,) N (or one per leg): colour each leg tube on a diverging map symmetric
    about zero (blue pull, red push; ``scale`` fixes the range) and, with ``arrows``, draw
    an arrow at each platform joint along the force the leg exerts on the platform:
    ``reactions`` (L, 3) N (base frame, e.g. ``ForceResult.spherical_reactions[k]``), or
    by default the axial force along the leg (U joint -> platform joint). ``viewer``:
    an existing ``meshcat.Visualizer`` (its scene is replaced), else a new server starts.
    Returns the ``meshcat.Visualizer``. Raises KinematicsError for a singular pose.
    """
    from .assembly import tree_motion

    X = _check_pose(pose)
    f = None if forces is None else _check_forces(forces, robot.n_legs)
    vis = _new_viewer(viewer)
    _reset(vis)
    _setup_scene(vis, robot, [0.0])
    m = _Machine(vis, robot, "stewart/machine")
    q = tree_motion(robot, X[None])[0][0]
    m.display(q)
    tubes, anchors, ujoints = m.placements(q[None])
    scene = _Scene(title=title or f"{robot.params.name} at {_pose_text(X)}",
                   pwcs_note="with PWCS" if robot.has_pwcs else "without PWCS")
    if f is not None:
        scale = scale or force_scale(f, cmap=cmap)
        scene.scale = scale
        for i in range(robot.n_legs):
            vis[m.tube_path(i)].set_property("color", [float(c) for c in scale.rgba(f[i])])
        if arrows:
            if reactions is not None:
                R = np.asarray(reactions, dtype=float)
                if R.shape[0] < robot.n_legs or R.shape[1:] != (3,):
                    raise ViewerError(f"reactions: must have shape ({robot.n_legs}, 3), "
                                      f"got {list(R.shape)}")
                R = R[:robot.n_legs]
            else:
                axis = anchors[0] - ujoints[0]
                R = f[:, None] * axis / np.linalg.norm(axis, axis=1)[:, None]
            for i in range(robot.n_legs):
                node = vis[f"{m.root}/arrows/{m.names[i]}"]
                _add_arrow_objects(node)
                G, sp, ss, hp, hs = _arrow_parts(anchors[0, i], R[i], scale.vmax)
                node.set_transform(G)
                S = _translation(sp)
                S[1, 1] = ss[1]
                node["shaft"].set_transform(S)
                H = _translation(hp)
                H[:3, :3] *= hs[0]
                node["head"].set_transform(H)
    vis.window._stewart_scene = scene
    return vis


# ---------------------------------------------------------------------------- animate
def _frame_indices(times: np.ndarray, fps: float) -> np.ndarray:
    """Sample indices nearest to t0, t0 + 1/fps, ..., always including the last sample."""
    t0, t1 = float(times[0]), float(times[-1])
    n = int(math.floor((t1 - t0) * fps + 1e-9)) + 1
    targets = t0 + np.arange(n) / fps
    idx = np.clip(np.searchsorted(times, targets), 0, len(times) - 1)
    prev = np.clip(idx - 1, 0, len(times) - 1)
    idx = np.where(np.abs(times[prev] - targets) <= np.abs(times[idx] - targets), prev, idx)
    idx = np.unique(np.append(idx, len(times) - 1))
    return idx


def animate(robot: StewartRobot, trajectory, forces=None, *, fps: float = 30,
            compare_pwcs: bool = False, method: str = "analytic", arrows: bool = True,
            viewer=None, loop: bool = True, cmap: str = DEFAULT_CMAP):
    """A meshcat Animation of ``trajectory`` (subsampled to ``fps``), legs coloured by
    their force along it (colour-binned copies, keyframed visibility) and, with
    ``arrows``, the force arrows at the platform joints changing with it.

    ``forces``: a ForceResult for ``trajectory`` (default: computed with ``method``, with
    the robot's PWCS setting; a ForceResult computed without PWCS shows the 6-leg
    machine). ``compare_pwcs=True`` shows the machine WITH (left) and WITHOUT (right)
    the PWCS side by side, labelled, on one colour scale. ``loop`` repeats the animation.
    Returns the ``meshcat.Visualizer``; the animation lasts the trajectory's duration.
    """
    import meshcat.animation as ma
    import meshcat.geometry as mg

    from .assembly import tree_motion
    from .forces import ForceResult, actuator_forces

    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise ViewerError(f"fps: must be a finite number > 0, got {fps!r}")
    times = np.asarray(trajectory.times, dtype=float)
    if compare_pwcs:
        if forces is not None:
            raise ViewerError("forces: not accepted with compare_pwcs (both machines' "
                              "forces are computed)")
        variants = [(robot.variant(pwcs=True), "with PWCS"),
                    (robot.variant(pwcs=False), "without PWCS")]
        results = [actuator_forces(r, trajectory, method, pwcs=r.has_pwcs) for r, _ in variants]
    else:
        if forces is None:
            forces = actuator_forces(robot, trajectory, method, pwcs=robot.has_pwcs)
        if not isinstance(forces, ForceResult):
            raise ViewerError("forces: must be a ForceResult of actuator_forces()")
        if forces.times.shape != times.shape or not np.allclose(forces.times, times):
            raise ViewerError(f"forces: {len(forces.times)} samples do not match the "
                              f"trajectory's {len(times)}")
        r = robot.variant(pwcs=forces.pwcs)
        variants = [(r, "with PWCS" if r.has_pwcs else "without PWCS")]
        results = [forces]
    idx = _frame_indices(times, float(fps))
    key = (times[idx] - times[0]) * fps          # keyframe "frames" at the exact sample times
    scale = force_scale(*[res.forces[idx] for res in results], cmap=cmap)

    vis = _new_viewer(viewer)
    _reset(vis)
    z0, z1, rad = _machine_extent(robot)
    spacing = 2.0 * rad + 0.8 if compare_pwcs else 0.0
    offsets = [-spacing / 2, spacing / 2] if compare_pwcs else [0.0]
    _setup_scene(vis, robot, offsets)
    anim = ma.Animation(default_framerate=fps)
    labels = []
    for (r, label), res, dy in zip(variants, results, offsets):
        slug = "with_pwcs" if r.has_pwcs else "without_pwcs"
        root = f"stewart/{slug}"
        vis[root].set_transform(_translation([0.0, dy, 0.0]))
        m = _Machine(vis, r, f"{root}/machine")
        X = trajectory.X[idx]
        qs = tree_motion(r, X, trajectory.Xdot[idx], trajectory.Xddot[idx])[0]
        tubes, anchors, _ = m.placements(qs)
        f = res.forces[idx][:, :r.n_legs]
        bins = scale.bin(f)                      # (F, L)
        for k, q in enumerate(qs):
            with anim.at_frame(vis, key[k]) as frame:
                m.display(q, frame)
        for i, name in enumerate(m.names):
            vis[m.tube_path(i)].set_property("visible", False)
            tube = m.tubes[i].geometry
            leg = vis[f"{root}/forces/{name}"]
            for k in range(len(idx)):
                with anim.at_frame(vis, key[k]) as frame:
                    frame[f"{root}/forces/{name}"].set_transform(tubes[k, i])
            for b in np.unique(bins[:, i]):
                node = leg[f"bin{b:02d}"]
                node.set_object(mg.Cylinder(2 * tube.halfLength, TUBE_OVERLAY * tube.radius),
                                mg.MeshLambertMaterial(color=_to_int_color(scale.bin_rgba(b))))
                node.set_transform(_Y_TO_Z)
                on = bins[:, i] == b
                # no static "visible" here: three.js only writes a keyframed value when it
                # differs from the previous one, starting from the state at activation
                # (visible; the static page activates the animation before any property)
                change = np.flatnonzero(np.diff(on.astype(int))) + 1
                for k in sorted({0, len(idx) - 1, *change.tolist()}):
                    with anim.at_frame(vis, key[k]) as frame:
                        frame[f"{root}/forces/{name}/bin{b:02d}"].set_property(
                            "visible", "boolean", bool(on[k]))
        if arrows:
            reac = res.spherical_reactions[idx][:, :r.n_legs]
            for i, name in enumerate(m.names):
                path = f"{root}/arrows/{name}"
                _add_arrow_objects(vis[path])
                for k in range(len(idx)):
                    G, sp, ss, hp, hs = _arrow_parts(anchors[k, i], reac[k, i], scale.vmax)
                    with anim.at_frame(vis, key[k]) as frame:
                        frame[path].set_transform(G)
                        frame[f"{path}/shaft"].set_property("position", "vector3", sp)
                        frame[f"{path}/shaft"].set_property("scale", "vector3", ss)
                        frame[f"{path}/head"].set_property("position", "vector3", hp)
                        frame[f"{path}/head"].set_property("scale", "vector3", hs)
        if compare_pwcs:
            obj, Rl = _label_object(label, 2.6, _view_direction(math.radians(-12.0)))
            Rl[:3, 3] = [0.0, 0.0, z1 + 0.35]
            vis[f"{root}/label"].set_object(obj)
            vis[f"{root}/label"].set_transform(Rl)
        labels.append(label)
    vis.set_animation(anim, play=True, repetitions=10 ** 6 if loop else 1)
    title = f"{robot.params.name}: {trajectory.name}, {trajectory.duration:.3g} s"
    if compare_pwcs:
        note = "left: with PWCS | right: without PWCS"
    else:
        note = labels[0]
    vis.window._stewart_scene = _Scene(scale, title, labels, float(times[-1] - times[0]), note,
                                       anim, float(fps))
    return vis


# --------------------------------------------------------------------------- HTML export
_CMD_RE = re.compile(
    r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)\s*'
    r'\.then\(res => res\.arrayBuffer\(\)\)\s*'
    r'\.then\(buffer => viewer\.handle_command_bytearray\(new Uint8Array\(buffer\)\)\);')

_B64_HELPER = """
function __stewartB64(s) {
  var bin = atob(s), n = bin.length, out = new Uint8Array(n);
  for (var i = 0; i < n; i++) out[i] = bin.charCodeAt(i);
  return out;
}
"""


def _legend_html(scene: _Scene, n_ticks: int = 5) -> str:
    parts = ['<div id="stewart-legend" style="position:absolute;left:14px;top:14px;'
             'z-index:10;background:rgba(255,255,255,0.9);border:1px solid #bbb;'
             'border-radius:6px;padding:8px 22px;font:15px/1.35 sans-serif;color:#222;">']
    if scene.title:
        parts.append(f'<div style="font-weight:600">{_esc(scene.title)}</div>')
    if scene.pwcs_note:
        parts.append(f'<div>{_esc(scene.pwcs_note)}</div>')
    if scene.scale is not None:
        s = scene.scale
        stops = ", ".join(
            "rgb({},{},{}) {:.1f}%".format(*(int(round(255 * c)) for c in s.rgba(v)[:3]),
                                           100 * (0.5 + 0.5 * v / s.vmax))
            for v in np.linspace(-s.vmax, s.vmax, 17))
        parts.append('<div style="margin-top:4px">leg force [kN], + = push</div>')
        parts.append('<div style="display:flex;justify-content:space-between;width:300px;'
                     'font-size:13px"><span>&#8592; pull</span><span>push &#8594;</span></div>')
        parts.append(f'<div style="width:300px;height:16px;border:1px solid #888;'
                     f'background:linear-gradient(to right, {stops})"></div>')
        parts.append('<div style="position:relative;width:300px;height:18px;font-size:13px">')
        for t in s.ticks(n_ticks):
            pct = 100 * (0.5 + 0.5 * t / s.vmax)
            parts.append(f'<span style="position:absolute;left:{pct:.1f}%;'
                         f'transform:translateX(-50%)">{t / 1000:+.3g}</span>')
        parts.append("</div>")
    if scene.duration is not None:
        parts.append('<div>t = <span id="stewart-time">0.00</span> s '
                     f'/ {scene.duration:.2f} s</div>')
    parts.append("</div>")
    return "".join(parts)


def _esc(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def export_html(vis, path, *, hide_controls: bool = False, legend: bool = True,
                animation_time: float | None = None) -> Path:
    """Write ``vis``'s scene as one self-contained offline HTML page (atomic).

    Adds a colour-scale legend (push/pull, ticks in kN) for scenes built by :func:`show`
    / :func:`animate`, and for animations a time readout. ``hide_controls`` hides
    meshcat's controls bar; ``animation_time`` (s) freezes the animation at that time
    (for screenshots). The camera is the one :func:`show` / :func:`animate` set (the
    ``/Cameras/default`` node and its camera position). Returns the path.
    """
    from ._io import atomic_write_text

    try:
        html = vis.static_html()
    except Exception as exc:
        raise ViewerError(f"viewer: cannot get the scene from the meshcat server: {exc}") from None
    # replay the drawing commands synchronously and in order (meshcat 0.3.2 uses
    # asynchronous fetch() of data: URLs), so that scripts after them see the full scene
    html, n = _CMD_RE.subn(lambda m: f'viewer.handle_command_bytearray(__stewartB64("{m.group(1)}"));',
                           html)
    if n:
        html = html.replace("var viewer = new MeshCat.Viewer(",
                            _B64_HELPER + "var viewer = new MeshCat.Viewer(", 1)
    scene = _scene_of(vis)
    extra = []
    if hide_controls:
        extra.append("<style>.dg.main{display:none}</style>")
    if legend and scene is not None:
        extra.append(_legend_html(scene))
    script = []
    if animation_time is not None:
        t = float(animation_time)
        if not math.isfinite(t) or t < 0:
            raise ViewerError(f"animation_time: must be a finite time >= 0 (s), got {animation_time!r}")
        script.append(
            "function __stewartFreeze(){var a=viewer.animator;"
            "if(!a.actions.length){setTimeout(__stewartFreeze,20);return;}"
            f"a.pause();a.seek({t!r});a.display_progress({t!r});"
            "var e=document.getElementById('stewart-time');"
            f"if(e)e.textContent=({t!r}).toFixed(2);}}"
            "__stewartFreeze();")
    elif scene is not None and scene.duration is not None:
        script.append(
            "setInterval(function(){var e=document.getElementById('stewart-time');"
            "if(e&&viewer.animator)e.textContent=Number(viewer.animator.time).toFixed(2);},100);")
    if script:
        extra.append("<script>" + "".join(script) + "</script>")
    block = "\n".join(extra)
    if "</body>" in html:
        i = html.rindex("</body>")
        html = html[:i] + block + "\n" + html[i:]
    else:  # pragma: no cover - meshcat always writes </body>
        html += block
    return atomic_write_text(path, html)


# ------------------------------------------------------------------------ PNG rendering
def _kill_group(proc) -> None:
    """End the process group of a Chromium this module started (by its id)."""
    import signal

    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:  # pragma: no cover
        pass


def chromium_path() -> str | None:
    """The headless-capable Chromium on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def render_png(html_path, png_path, size: tuple[int, int] = (1024, 768),
               time_budget_ms: int = 3000, timeout: float = 90.0) -> Path:
    """Screenshot ``html_path`` to ``png_path`` with headless Chromium (SwiftShader WebGL),
    after ``time_budget_ms`` of virtual time. Raises ViewerError when Chromium is absent,
    fails, times out or writes no image."""
    exe = chromium_path()
    if exe is None:
        raise ViewerError("render_png: chromium is not installed (apt-get install chromium)")
    html_path, png_path = Path(html_path).resolve(), Path(png_path).resolve()
    if not html_path.is_file():
        raise ViewerError(f"render_png: {str(html_path)!r} does not exist")
    png_path.parent.mkdir(parents=True, exist_ok=True)
    w, h = (int(v) for v in size)
    with tempfile.TemporaryDirectory(prefix="stewart-chromium-") as profile:
        tmp_png = Path(profile) / "shot.png"
        cmd = [exe, *_CHROMIUM_FLAGS, f"--user-data-dir={profile}/data",
               f"--window-size={w},{h}", f"--virtual-time-budget={int(time_budget_ms)}",
               f"--screenshot={tmp_png}", html_path.as_uri()]
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                start_new_session=True)
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            raise ViewerError(f"render_png: chromium did not finish within {timeout:g} s") from None
        _kill_group(proc)  # helpers Chromium may leave behind in its own session
        if not tmp_png.is_file() or tmp_png.stat().st_size == 0:
            tail = err.decode(errors="replace").strip().splitlines()[-1:] or [""]
            raise ViewerError(f"render_png: chromium wrote no screenshot (exit {proc.returncode}): "
                              f"{tail[0][:200]}")
        shutil.move(str(tmp_png), str(png_path))
    return png_path
