"""The whole description: :class:`RobotParams`, read from TOML or a dict and checked as a
whole (coincident joints, home leg lengths, gas volumes)."""

from __future__ import annotations

import copy
import functools
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .._io import read_text
from ..errors import ConfigError, FileError
from ._section import Section
from .control import Control, read_control
from .cueing import Cueing, read_cueing
from .drive import Drive, read_drive
from .geometry import Geometry, read_geometry
from .legs import LegBodies, RigidBody, combine_bodies, read_leg_bodies, read_rigid_body
from .limits import Limits, read_limits
from .pwcs import Pwcs, read_pwcs
from .stiffness import LegStiffness, read_leg_stiffness
from .workspace import Workspace, read_workspace

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_SECTION_GIVES = {  # what an optional table gives, for the message of RobotParams.require
    "pwcs": "the pneumatic legs",
    "workspace": "the ranges, velocities and accelerations of the standard trajectories",
}
_CIRCLE_KEYS = {"geometry": ("rb", "db", "rp", "dp"), "pwcs": ("rb", "rp", "alpha_deg", "beta_deg")}
_MIN_JOINT_SEPARATION = 1e-6  # m; closer joints are "coincident"


@dataclass(frozen=True)
class RobotParams:
    """A complete, validated robot description.

    ``pwcs`` is None for a plain 6-UPS machine (no ``[pwcs]`` table); ``workspace`` is None
    when the description has no ``[workspace]`` table (no standard trajectories). What
    needs a missing one asks for it with :meth:`require`.
    """

    name: str
    gravity: np.ndarray
    geometry: Geometry
    legs: LegBodies
    payload: RigidBody
    platform: RigidBody
    pwcs: Pwcs | None
    workspace: Workspace | None
    limits: Limits = field(default_factory=Limits)
    cueing: Cueing = field(default_factory=Cueing)
    drive: Drive | None = None
    control: Control = field(default_factory=Control)
    raw: Mapping[str, Any] = field(repr=False, compare=False, default_factory=dict)
    stiffness: LegStiffness | None = None  # the electric legs' (params/stiffness.py)

    def require(self, *sections: str, purpose: str) -> None:
        """Raise ConfigError naming the optional tables of ``sections`` (``"workspace"``,
        ``"pwcs"``) this description lacks, what they give and what needs them
        (``purpose``, e.g. ``"the study"``)."""
        missing = [name for name in sections if getattr(self, name) is None]
        if missing:
            needs = " and ".join(f"[{name}] ({_SECTION_GIVES[name]})" for name in missing)
            raise ConfigError(f"[{missing[0]}]: {purpose} needs {needs}, which robot {self.name!r} "
                              f"does not have; add {'them' if len(missing) > 1 else 'it'} to its "
                              "description (docs/config.md)")

    def uses_pwcs(self, override: bool | None = None) -> bool:
        """Whether the machine has its pneumatic legs: ``override`` if given, else
        ``pwcs.enabled`` (False without ``[pwcs]``; True without it raises ConfigError)."""
        if override is None:
            return self.pwcs is not None and self.pwcs.enabled
        if override:
            self.require("pwcs", purpose="a machine with the pneumatic legs (PWCS)")
        return bool(override)

    @property
    def moving_load(self) -> RigidBody:
        """Platform structure + payload as one body (mass, com and inertia in M)."""
        return combine_bodies(self.platform, self.payload)

    def with_pwcs(self, **changes: Any) -> "RobotParams":
        """A copy with PWCS fields changed (``rb``, ``rp``, ``force``, ``theta_deg``,
        ``enabled``, ...), re-validated from the raw description (:meth:`with_values`). Needs ``[pwcs]``."""
        self.require("pwcs", purpose="changing the PWCS")
        return self.with_values({f"pwcs.{key}": value for key, value in changes.items()})

    def with_values(self, values: Mapping[str, Any]) -> "RobotParams":
        """A copy with description values changed by dotted key (``"pwcs.rb"``,
        ``"pwcs.gas.pressure"``, ``"geometry.zh"``, ...; the keys of ``docs/config.md``),
        re-validated from the raw description: a bad key or value raises
        :class:`~stewart_pin.errors.ConfigError` naming it. Setting a circle parameter of ``[geometry]`` or
        ``[pwcs]`` (``rb``, ``rp``, ...) drops that section's explicit joints.

        Only what the changed tables feed is read again (``_SECTION_INPUTS``; the
        whole-description checks when ``[geometry]`` or ``[pwcs]`` changed), in the order
        of :func:`params_from_dict`, so the result and the first error are its own (the
        tests compare both); the other sections are this description's. The new ``raw``
        copies the changed tables and shares the others with this one's (never changed
        in place; a value set is copied). A key outside the known tables, or a top-level key
        that is not one of them, takes the whole :func:`params_from_dict`."""
        raw = dict(self.raw)
        copied: set[int] = {id(raw)}
        changed: set[str] = set()
        for key, value in values.items():
            *path, leaf = str(key).split(".")
            table = raw
            for depth, part in enumerate(path):
                child = table.setdefault(part, {})
                if isinstance(child, dict) and id(child) not in copied:  # copy on write
                    child = table[part] = dict(child)
                    copied.add(id(child))
                table = child
                if not isinstance(table, dict):
                    raise ConfigError(f"{'.'.join(path[:depth + 1])}: is not a table, cannot set {key}")
            if not leaf or not all(path):
                raise ConfigError(f"{key}: not a dotted key of the description (e.g. pwcs.rb)")
            if leaf in _CIRCLE_KEYS.get(".".join(path), ()):
                table.pop("base_joints", None)
                table.pop("platform_joints", None)
            table[leaf] = value if isinstance(value, (bool, int, float, str)) else copy.deepcopy(value)
            changed.add(path[0] if path else leaf)  # a whole table at the top level: that table
        if changed <= set(_SECTIONS):
            return _read_description(raw, self, changed)
        return params_from_dict(copy.deepcopy(raw))


_SECTIONS = ("geometry", "legs", "drive", "payload", "platform", "pwcs", "workspace", "limits", "cueing", "control")
"""The tables :meth:`RobotParams.with_values` re-reads on their own."""
_SECTION_INPUTS = {"geometry": {"geometry"}, "stiffness": {"legs", "drive", "geometry"}, "legs": {"legs"},
                   "payload": {"payload"}, "platform": {"platform"}, "pwcs": {"pwcs"}, "workspace": {"workspace"},
                   "limits": {"limits", "pwcs"}, "cueing": {"cueing"}, "drive": {"drive", "geometry"},
                   "control": {"control"}, "assembly": {"geometry", "pwcs"}}
"""What each part of :class:`RobotParams` is read from (the stiffness also whenever the
drive is read again: their tables share keys that the first reader marks as used)."""


def params_from_dict(data: Mapping[str, Any]) -> RobotParams:
    """Validate a description given as nested dicts (the parsed TOML) into RobotParams.

    Raises :class:`~stewart_pin.errors.ConfigError` naming the first offending field.
    """
    return _read_description(copy.deepcopy(dict(data)))


def _read_description(data: dict[str, Any], base: RobotParams | None = None,
                      changed: set[str] | frozenset = frozenset()) -> RobotParams:
    """:func:`params_from_dict` of ``data`` (kept as ``raw``, not copied); with ``base``
    the parts of :data:`_SECTION_INPUTS` whose tables are not in ``changed`` are base's
    (``data`` is base's raw description with the tables ``changed`` changed)."""
    def again(part: str) -> bool:
        return base is None or bool(_SECTION_INPUTS[part] & changed)

    top = Section(data, "")
    name = top.raw("name")
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"name: must be a non-empty string, got {name!r}")
    gravity = top.array("gravity", (3,), default=[0.0, 0.0, -9.81])
    geometry = read_geometry(top.table("geometry")) if again("geometry") else base.geometry
    legs_sec = top.table("legs")
    drive_sec = top.table("drive") if top.has("drive") else None
    stiffness = read_leg_stiffness(legs_sec, drive_sec) if again("stiffness") else base.stiffness
    legs = read_leg_bodies(legs_sec) if again("legs") else base.legs
    payload = read_rigid_body(top.table("payload"), positive_mass=True) if again("payload") else base.payload
    platform = read_rigid_body(top.table("platform"), positive_mass=False) if again("platform") else base.platform
    top.allow("pwcs", "workspace", "limits")
    pwcs = (read_pwcs(top.table("pwcs")) if top.has("pwcs") else None) if again("pwcs") else base.pwcs
    workspace = ((read_workspace(top.table("workspace")) if top.has("workspace") else None)
                 if again("workspace") else base.workspace)
    limits = ((read_limits(top.table("limits"), pwcs) if top.has("limits") else Limits())
              if again("limits") else base.limits)
    top.allow("cueing")
    cueing = (read_cueing(top.table("cueing")) if top.has("cueing") else Cueing()) if again("cueing") else base.cueing
    top.allow("drive")
    drive = ((read_drive(drive_sec, geometry.stroke + geometry.dead_length) if drive_sec is not None else None)
             if again("drive") else base.drive)
    top.allow("control")
    control = ((read_control(top.table("control")) if top.has("control") else Control())
               if again("control") else base.control)
    if base is not None:
        top.used.update(data)  # every table was read once already (base), unknown keys take the whole route
    top.finish()
    params = RobotParams(
        name, gravity, geometry, legs, payload, platform, pwcs, workspace, limits, cueing,
        drive=drive, control=control, raw=data, stiffness=stiffness,
    )
    if again("assembly"):
        _check_assembly(params)
    return params


def _norm(v: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis that does not overflow for huge coordinates."""
    return np.hypot(np.hypot(v[..., 0], v[..., 1]), v[..., 2])


def _metres(x: float) -> str:
    return f"{x:.4f}" if abs(x) < 1e9 else f"{x:.4g}"


@functools.lru_cache(maxsize=None)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.triu_indices(n, 1)``, once per n."""
    return np.triu_indices(n, 1)


def _check_assembly(p: RobotParams) -> None:
    """Checks that need the whole description: coincident joints, home leg lengths."""
    with np.errstate(over="ignore", invalid="ignore"):  # absurd sizes fail the checks, quietly
        _check_joints_and_lengths(p)


def _check_joints_and_lengths(p: RobotParams) -> None:
    g = p.geometry
    pneumatic = [] if p.pwcs is None else [p.pwcs]
    base = np.vstack([g.base_joints, *(pw.base_joints for pw in pneumatic)])
    plat = np.vstack([g.platform_joints, *(pw.platform_joints for pw in pneumatic)])
    for pts, what in ((base, "base_joints"), (plat, "platform_joints")):
        d = _norm(pts[:, None, :] - pts[None, :, :])
        i, j = _pairs(len(pts))
        close = d[i, j] < _MIN_JOINT_SEPARATION
        if np.any(close):
            a, b = i[close][0], j[close][0]
            sec = lambda k: "geometry" if k < 6 else "pwcs"  # noqa: E731
            raise ConfigError(
                f"{sec(b)}.{what}: joints of leg {a + 1} and leg {b + 1} coincide "
                f"(distance {d[a, b]:.3g} m, must be >= {_MIN_JOINT_SEPARATION:g} m)"
            )
    home = np.array([0.0, 0.0, g.zh])
    lengths = _norm(home + g.platform_joints - g.base_joints)
    for i, length in enumerate(lengths):
        if not (g.min_length - 1e-12 <= length <= g.max_length + 1e-12):
            raise ConfigError(
                f"geometry: leg {i + 1} is {_metres(length)} m long at home, outside "
                f"[dead_length + stroke, dead_length + 2 stroke] = "
                f"[{_metres(g.min_length)}, {_metres(g.max_length)}] m"
            )
    for pw in pneumatic:
        pw_lengths = _norm(home + pw.platform_joints - pw.base_joints)
        for i, length in enumerate(pw_lengths):
            if length < 1e-3:
                raise ConfigError(f"pwcs: leg {i + 7} has zero length at home ({length:.3g} m)")
        gas = pw.gas
        if gas is not None and pw.stroke is not None:
            # the shortest length the leg can reach: V(l) = volume + A (l - l_home) must stay > 0
            shortest = pw.dead_length + pw.stroke
            for i, length in enumerate(pw_lengths):
                v = gas.volume + gas.area * (shortest - length)
                if v <= 0.0:
                    raise ConfigError(
                        f"pwcs.gas.volume: the gas volume of leg {i + 7} would be {v:.4g} m^3 <= 0 at its "
                        f"shortest length {shortest:.4f} m (pwcs.dead_length + pwcs.stroke; "
                        f"V(l) = volume + A (l - l_home), l_home {length:.4f} m); must be > "
                        f"{gas.area * (length - shortest):.4g} m^3, got {gas.volume:g} m^3")


def default_config_path() -> Path:
    """Path of the built-in default robot ``fum``."""
    return Path(str(resources.files("stewart_pin") / "robots" / "fum.toml"))


def load_params(config: str | Path | Mapping[str, Any] | RobotParams | None = None) -> RobotParams:
    """Read and validate a robot description.

    ``config``: ``None`` (the built-in ``fum``), a built-in robot name, a TOML path, a
    dict with the same structure, or an already validated :class:`RobotParams`.
    """
    if isinstance(config, RobotParams):
        return config
    if isinstance(config, Mapping):
        return params_from_dict(config)
    if config is None:
        path = default_config_path()
    else:
        path = Path(config)
        builtins = sorted(p.stem for p in default_config_path().parent.glob("*.toml"))
        if not path.exists() and str(config) in builtins:
            path = default_config_path().parent / f"{config}.toml"
        elif not path.exists():
            raise FileError(f"config {str(path)!r}: file not found (nor a built-in robot: "
                            f"{', '.join(builtins)})")
    text = read_text(path, "config")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config {str(path)!r}: not valid TOML: {exc}") from None
    return params_from_dict(data)


def params_to_dict(params: RobotParams) -> dict[str, Any]:
    """The raw description of ``params`` (what :func:`params_from_dict` accepts)."""
    return copy.deepcopy(dict(params.raw))
