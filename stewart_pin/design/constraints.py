"""Feasibility limits as constraints of the PWCS optimization (pymoo ``G <= 0`` feasible).

Each constraint of :mod:`stewart_pin.feasibility` whose limit the description gives (the
``[limits]`` table, the electric stroke always, the gas pressure limits of a gas spring)
is a constraint of the optimization over fixed pose sets (home, the six standard
trajectories and the optimization trajectories: what ``stewart-pin check`` checks), plus,
for gas springs with a pneumatic stroke, the design constraint ``gas_tank_volume``
(tank + lines = ``volume - A (l_home - l_min) >= 0``, else the description is invalid).
``G = -margin / scale`` per constraint (scales :data:`SCALES`, so that the constraint
violation pymoo sums is in comparable units).

What is reused, what is computed per candidate. The values of the electric legs alone
(their stroke and joint angles, electric-electric clearances, the condition number) do
not depend on the PWCS: computed once. Per candidate only the values that involve legs
7-9 (their stroke, joint angles and gas pressure; clearances of the 21 pairs with a
pneumatic leg), vectorized over candidates, without a loss of exactness:

1. the poses are cut into blocks of about :data:`BLOCK_DURATION` of consecutive samples,
   each block into 4 sub-blocks, and so on down to single samples; the values are
   computed at each block's middle sample (its representative);
2. every block has a bound on how far a pneumatic leg can move from its representative
   pose, from quantities that do not depend on the candidate: a platform point ``s'``
   (moving frame) moves by ``dP_k + dR_k s'`` (``dP_k = P_k - P_rep``, ``dR_k = R_k -
   R_rep``); with a centre ``c`` of the block (the least-squares centre of its rotation,
   zero without rotation), ``dP`` the largest ``|dP_k + dR_k c|`` and ``dR`` the largest
   ``||dR_k||_2`` over the block, a spherical joint ``s'`` moves at most
   ``ds = dP + dR |s' - c|``. Along the straight path of the leg vector ``d = s - u`` (its
   length stays above ``m = l_rep - ds``) the direction ``d / |d|`` (Jacobian norm
   ``1 / |d|``) turns by at most ``dn = ds / m`` rad, a tube point ``u + sigma n`` moves
   at most ``tube_length dn`` and a rod point ``s - sigma n`` (Jacobian
   ``I - sigma (I - n n^T) / |d|``, norm 1 for ``sigma <= 2 |d|``) at most ``ds`` (else
   ``ds + rod_length dn``); the electric legs' own displacements are measured exactly,
   once. Over the block a length then stays within ``l_rep +- ds``, the universal-joint
   angle below its value + ``dn``, the spherical one below its value + ``dn +
   2 asin(dR / 2)`` (the rotation angle of ``R R_rep^T``) and a clearance above its value
   minus the two bodies' displacements: a bound per (candidate, leg or pair, block);
3. only the blocks whose bound could cross the limit are evaluated on their sub-blocks,
   recursively; at a single sample the bound is the value itself. For the clearances the
   first screen at each block uses the two legs' whole axes (one distance for all four
   body pairs).

So a candidate is feasible here exactly when it is feasible for the full check, and the
worst value of a violated constraint is exact (a feasible candidate's value is a bound on
the safe side: pymoo only needs ``G <= 0`` there). The tests compare with
:func:`stewart_pin.feasibility.check` of each candidate's validated description.

Whole machines (:class:`MachineConstraints`, geometry co-design): nothing is fixed but
the platform motion, so the same blocks and bounds apply to all nine legs of each
candidate (its own joints, bodies, home directions and stroke), and the condition number
is bounded over a block by Weyl's inequality (the class docstring). With ``tolerance``
the smallest normalized margin is resolved too (a branch and bound; 0: exact), for the
``margin`` objective. There the bounds run in one compiled pass for the whole population
(``stewart_pin.design._constraints_kernel``: the same blocks, bounds and refinement,
walked item by item, a block refined only while it could also still be worse than the
worst value found so far, which leaves the result the same; the numpy code here stays as
the reference it is tested equal to, ``MachineConstraints(compiled=False)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from types import SimpleNamespace
from typing import Sequence

import numpy as np

from ..errors import OptimizationError
from ..feasibility import (CONSTRAINTS, Bound, Poses, angle_between, check, feasibility_model, home_poses,
                           interval_distance, pose_values, pressure_values)
from ..geometry import Mechanism, home_leg_vectors, leg_shapes, mechanism, shape_rows
from ..kinematics import leg_vectors, rotation_matrices
from ..params import SHAPE_KEYS, RobotParams
from ..pneumatics import GasLaw
from ..trajectory import Trajectory, standard_trajectories
from .evaluator import Candidates
from .frequency import FrequencyScreen

__all__ = ["BLOCK_DURATION", "SCALES", "ACTIVE_FRACTION", "DESIGN_CONSTRAINTS", "ConstraintEvaluator",
           "MachineConstraints", "MachineBatch", "CHECK_SAMPLE_RATE",
           "enforced_constraints", "constraint_report", "checked_pose_sets", "is_active"]

BLOCK_DURATION = 1.024
"""s: length of the blocks of consecutive samples evaluated at one representative."""

SCALES = {"m": 0.01, "rad": math.radians(1.0), "-": 1.0, "Pa": 1e5, "m^3": 1e-3, "Hz": 1.0}
"""The unit of each constraint's G: ``G = -margin / scale`` (1 cm, 1 deg, 1, 1 bar, 1 L, 1 Hz)."""

ACTIVE_FRACTION = 0.05
"""A constraint is *active* at an optimum when its margin is below this fraction of its
scale (:data:`SCALES`: 0.5 mm, 0.05 deg, 0.05 bar, 0.05 L, 0.05 of a condition number)."""

DESIGN_CONSTRAINTS = {"gas_tank_volume": ("m^3", Bound.LOWER, "pwcs.gas.volume",
                                          "smallest tank + lines volume volume - A (l_home - l_min) of a "
                                          "pneumatic leg (>= 0, gas springs with a pneumatic stroke)"),
                      "natural_frequency": ("Hz", Bound.LOWER, "limits.natural_frequency",
                                            "lowest natural frequency of the loaded platform (docs/modes.md); "
                                            "in the optimizer over a screen of the checked poses "
                                            "(design/frequency.py), at the optimum over all of them")}
"""Constraints of the design itself, not of a pose: name -> (unit, bound, key, meaning)."""

def is_active(margin: float | None, unit: str) -> bool:
    """Whether a constraint with this margin (same unit) is active (:data:`ACTIVE_FRACTION`)."""
    return margin is not None and margin < ACTIVE_FRACTION * SCALES[unit]


def enforced_constraints(params: RobotParams) -> tuple[str, ...]:
    """The constraints of the optimization of ``params``' PWCS, in order: those of
    :mod:`stewart_pin.feasibility` whose limit is given (the electric stroke always), then
    :data:`DESIGN_CONSTRAINTS` that apply (``gas_tank_volume`` for a gas spring with a
    pneumatic stroke)."""
    fm = feasibility_model(params, pwcs=True)
    names = [c for c in fm.constraints if fm.limit(c) is not None]
    if params.pwcs.gas is not None and fm.pneumatic_range:
        names.append("gas_tank_volume")
    if params.limits.natural_frequency is not None:
        names.append("natural_frequency")
    return tuple(names)


def _limit(params: RobotParams, fm, name: str) -> float:
    """The limit of constraint ``name`` (a design constraint's: 0, or the frequency's)."""
    if name in CONSTRAINTS:
        return fm.limit(name)
    return params.limits.natural_frequency if name == "natural_frequency" else 0.0


def constraint_report(params: RobotParams, pose_sets: Sequence[Poses]) -> list[dict]:
    """Every constraint of the full feasibility check of ``params`` over ``pose_sets``
    (:func:`stewart_pin.feasibility.check`, ``Constraint.to_dict()`` each) and the design
    constraints, each with ``enforced`` (a constraint of the optimization) and ``active``
    (:func:`is_active`)."""
    enforced = enforced_constraints(params)
    rows = []
    for c in check(feasibility_model(params), pose_sets).constraints:
        rows.append({**c.to_dict(), "enforced": c.name in enforced,
                     "active": bool(c.name in enforced and is_active(c.margin, c.spec.unit))})
    if "gas_tank_volume" in enforced:
        gas, pw = params.pwcs.gas, params.pwcs
        home = mechanism(params, pwcs=True).gas.home_length
        tank = float(np.min(gas.volume - gas.area * (home - (pw.dead_length + pw.stroke))))
        unit, bound, key, meaning = DESIGN_CONSTRAINTS["gas_tank_volume"]
        rows.append({"name": "gas_tank_volume", "meaning": meaning, "unit": unit, "bound": bound.value,
                     "limit_key": key, "value": tank, "limit": 0.0, "margin": tank, "ok": tank >= 0.0,
                     "violating_poses": 0, "where": None, "enforced": True, "active": is_active(tank, unit)})
    if "natural_frequency" in enforced:  # over every pose (the optimizer screens a subset)
        from ..model import load
        from ..vibration import LowestFrequency

        low = LowestFrequency(load(params))
        for ps in pose_sets:
            low.add(ps.name, ps.X, ps.times)
        d = low.to_dict()
        unit, bound, key, meaning = DESIGN_CONSTRAINTS["natural_frequency"]
        where = {"poses": d["where"]["poses"], "sample": d["where"]["sample"], "time": d["where"]["time"],
                 "legs": [], "bodies": []}
        rows.append({"name": "natural_frequency", "meaning": meaning, "unit": unit, "bound": bound.value,
                     "limit_key": key, "value": d["value"], "limit": d["limit"], "margin": d["margin"],
                     "ok": d["ok"], "violating_poses": 0, "where": where, "enforced": True,
                     "active": is_active(d["margin"], unit)})
    return rows


CHECK_SAMPLE_RATE = 1000.0
"""Hz: the sample rate of the standard trajectories ``stewart-pin check`` checks by
default, so the optimizer's constraints hold on those very poses whatever rate the
forces are computed at."""


def checked_pose_sets(params: RobotParams, trajectories: Sequence[Trajectory],
                      sample_rate: float = CHECK_SAMPLE_RATE) -> list:
    """The poses the optimizer's constraints hold on: home, the six standard trajectories
    at :data:`CHECK_SAMPLE_RATE` (what ``stewart-pin check`` checks by default; and at
    ``sample_rate`` too when it differs, the poses the forces are computed at) and any
    of ``trajectories`` that is not one of them (by content)."""
    from .checkpoint import trajectory_digest

    rates = [CHECK_SAMPLE_RATE] + ([float(sample_rate)] if float(sample_rate) != CHECK_SAMPLE_RATE else [])
    standard = [t for rate in rates for t in standard_trajectories(params.workspace, rate).values()]
    known = {trajectory_digest(t) for t in standard}
    return [home_poses(), *standard, *(t for t in trajectories if trajectory_digest(t) not in known)]


_PER_LEG = ("pneumatic_stroke", "ujoint_angle", "spherical_angle", "gas_pressure_max", "gas_pressure_min")
_ELECTRIC = ("stroke", "clearance_ee", "condition_number")
_SPLIT = 4  # sub-blocks per block


@dataclass(frozen=True)
class _Level:
    """Blocks of consecutive samples at one level of the hierarchy: ``start``, ``stop``,
    ``rep`` (Nb,) sample indices, ``centre`` (Nb, 3), ``dP``, ``dR`` (Nb,) the
    candidate-independent motion bounds of the module docstring, ``e_moves`` (Nb, 6, 2)
    the electric legs' largest body displacements (tube, rod), ``first`` (Nb,) the first
    sub-block in the next level and ``count`` (Nb,) how many."""

    start: np.ndarray
    stop: np.ndarray
    rep: np.ndarray
    centre: np.ndarray
    dP: np.ndarray
    dR: np.ndarray
    e_moves: np.ndarray
    first: np.ndarray | None = None
    count: np.ndarray | None = None

    def children(self, b: np.ndarray) -> np.ndarray:
        """(I, c) sub-block indices of the blocks ``b`` (I,) (padded by repeating the last)."""
        k = self.first[b][:, None] + np.arange(int(self.count.max()))[None, :]
        return np.minimum(k, (self.first[b] + self.count[b] - 1)[:, None])


def _split(start: np.ndarray, stop: np.ndarray, size: np.ndarray):
    """Each block [start, stop) cut into pieces of ``size`` samples: (starts, stops, first, count)."""
    count = -(-(stop - start) // size)
    first = np.concatenate([[0], np.cumsum(count)[:-1]])
    owner = np.repeat(np.arange(len(start)), count)
    offset = np.arange(count.sum()) - first[owner]
    s = start[owner] + offset * size[owner]
    return s, np.minimum(s + size[owner], stop[owner]), first, count


class _Motion:
    """Per-sample platform data the levels are built from: ``P`` (N, 3), ``R`` (N, 3, 3)
    and, when the electric legs are fixed (the PWCS design), their base joints ``e_u``
    (6, 3), lengths ``e_l`` (N, 6), directions ``e_n`` (N, 6, 3) and body shapes
    ``e_shapes`` (6, 4); without them every leg is a candidate's (whole-machine design)."""

    def __init__(self, P, R, e_u=None, e_l=None, e_n=None, e_shapes=None):
        self.P, self.R, self.e_u, self.e_l, self.e_n, self.e_shapes = P, R, e_u, e_l, e_n, e_shapes
        self.e_s = None if e_u is None else e_u[None] + e_l[..., None] * e_n   # spherical joints (N, 6, 3)

    def level(self, start: np.ndarray, stop: np.ndarray) -> _Level:
        rep = (start + stop - 1) // 2
        owner = np.repeat(np.arange(len(start)), stop - start)
        r = rep[owner]
        dPk, dRk = self.P - self.P[r], self.R - self.R[r]
        # the block's centre c: least squares of dP_k + dR_k c over its samples (0 without rotation)
        A = np.add.reduceat(np.einsum("nji,njk->nik", dRk, dRk), start, axis=0)
        rhs = -np.add.reduceat(np.einsum("nji,nj->ni", dRk, dPk), start, axis=0)
        scale = np.trace(A, axis1=1, axis2=2)[:, None, None]
        rotating = scale[:, 0, 0] > 1e-24
        centre = np.zeros((len(start), 3))
        centre[rotating] = np.linalg.solve(A[rotating] + 1e-12 * scale[rotating] * np.eye(3),
                                           rhs[rotating][..., None])[..., 0]
        dP = np.maximum.reduceat(np.linalg.norm(dPk + np.einsum("nij,nj->ni", dRk, centre[owner]), axis=1), start)
        dR = np.maximum.reduceat(np.linalg.norm(dRk, ord=2, axis=(1, 2)), start)
        if self.e_u is None:
            return _Level(start, stop, rep, centre, dP, dR, np.zeros((len(start), 0, 2)))
        dn = self.e_n - self.e_n[r]
        dsv = self.e_s - self.e_s[r]
        rod_end = np.linalg.norm(dsv - self.e_shapes[:, 3, None] * dn, axis=-1)
        tube = np.maximum.reduceat(self.e_shapes[:, 1] * np.linalg.norm(dn, axis=-1), start, axis=0)
        rod = np.maximum.reduceat(np.maximum(np.linalg.norm(dsv, axis=-1), rod_end), start, axis=0)
        return _Level(start, stop, rep, centre, dP, dR, np.stack([tube, rod], axis=-1))


def _levels(pose_sets: Sequence[Poses], motion: _Motion, duration: float) -> list[_Level]:
    """The hierarchy: blocks of about ``duration`` per pose set, split by :data:`_SPLIT`
    down to single samples (the last level)."""
    start, stop, offset = [], [], 0
    for ps in pose_sets:
        n = len(ps.X)
        size = 1
        if ps.times is not None and n > 1:
            dt = float(np.median(np.diff(np.asarray(ps.times, dtype=float))))
            size = max(1, int(round(duration / dt))) if dt > 0 else 1
        edges = np.arange(0, n, size)
        start.append(offset + edges)
        stop.append(offset + np.minimum(edges + size, n))
        offset += n
    start, stop = np.concatenate(start), np.concatenate(stop)
    levels = [motion.level(start, stop)]
    while np.any(stop - start > 1):
        size = np.maximum(1, -(-(stop - start) // _SPLIT))
        start, stop, first, count = _split(start, stop, size)
        levels[-1] = replace(levels[-1], first=first, count=count)
        levels.append(motion.level(start, stop))
    return levels


def _growth(c: np.ndarray) -> np.ndarray:
    """Largest angle between unit vectors a chord ``c`` apart: ``2 asin(min(1, c / 2))``."""
    return 2.0 * np.arcsin(np.minimum(1.0, 0.5 * c))


def _moves(shapes: np.ndarray, length, ds, dn) -> np.ndarray:
    """(..., 2) displacement bounds of a pneumatic leg's tube and rod over a block
    (module docstring): ``tube_length dn`` and ``ds`` (``ds + rod_length dn`` for a rod
    longer than twice the shortest leg vector)."""
    rod = np.where(shapes[..., 3] <= 2.0 * (length - ds), ds, ds + shapes[..., 3] * dn)
    return np.stack([shapes[..., 1] * dn, rod], axis=-1)


def _comp(v) -> np.ndarray:
    return np.moveaxis(np.asarray(v, dtype=float), -1, 0)


def _body_distances(ui, ni, li, si, uj, nj, lj, sj) -> np.ndarray:
    """Surface distances (S..., 2, 2) of the bodies (tube, rod) of two legs: bases ``u``,
    directions ``n`` (S..., 3), lengths ``l`` (S...), shapes ``s`` (S..., 4) (tube radius,
    tube length, rod radius, rod length), all broadcast together; the kernel of
    :func:`stewart_pin.feasibility.interval_distance`."""
    comp = lambda v: _comp(v)[..., None, None]  # noqa: E731
    li, lj = np.asarray(li, dtype=float), np.asarray(lj, dtype=float)
    si, sj = np.asarray(si, dtype=float), np.asarray(sj, dtype=float)
    a0 = np.stack(np.broadcast_arrays(0.0 * li, li - si[..., 3]), axis=-1)[..., :, None]
    a1 = np.stack(np.broadcast_arrays(si[..., 1] + 0.0 * li, li), axis=-1)[..., :, None]
    b0 = np.stack(np.broadcast_arrays(0.0 * lj, lj - sj[..., 3]), axis=-1)[..., None, :]
    b1 = np.stack(np.broadcast_arrays(sj[..., 1] + 0.0 * lj, lj), axis=-1)[..., None, :]
    radii = si[..., [0, 2]][..., :, None] + sj[..., [0, 2]][..., None, :]
    return interval_distance(comp(np.asarray(ui) - np.asarray(uj)), comp(ni), comp(nj), a0, a1, b0, b1) - radii


def _body_pair_distance(ui, ni, li, si, bi, uj, nj, lj, sj, bj) -> np.ndarray:
    """Surface distance (I,) of one body of each of two legs per item: body ``bi`` (I,)
    (0 tube, 1 rod) of leg i and ``bj`` of leg j; bases and directions (I, 3), lengths
    (I,), shapes (I, 4) as in :func:`_body_distances`."""
    def interval(l_, s_, k):  # the body's segment on the axis and its radius
        tube = k == 0
        return np.where(tube, 0.0, l_ - s_[:, 3]), np.where(tube, s_[:, 1], l_), np.where(tube, s_[:, 0], s_[:, 2])
    (a0, a1, ri), (b0, b1, rj) = interval(li, si, bi), interval(lj, sj, bj)
    return interval_distance(_comp(np.asarray(ui) - np.asarray(uj)), _comp(ni), _comp(nj), a0, a1, b0, b1) - ri - rj


def _axis_bound(ui, ni, li, si, ri, uj, nj, lj, sj, rj) -> np.ndarray:
    """A lower bound of the four body-pair clearances of two legs: the distance of their
    whole axes ``[min(0, l - rod_length), max(l, tube_length)]`` (which hold both bodies)
    minus each leg's larger radius and largest body displacement ``r``."""
    si, sj = np.asarray(si, dtype=float), np.asarray(sj, dtype=float)
    a0, a1 = np.minimum(0.0, li - si[..., 3]), np.maximum(li, si[..., 1])
    b0, b1 = np.minimum(0.0, lj - sj[..., 3]), np.maximum(lj, sj[..., 1])
    axis = interval_distance(_comp(np.asarray(ui) - np.asarray(uj)), _comp(ni), _comp(nj), a0, a1, b0, b1)
    return axis - np.maximum(si[..., 0], si[..., 2]) - np.maximum(sj[..., 0], sj[..., 2]) - ri - rj


def _law_view(law: GasLaw, index: np.ndarray) -> GasLaw:
    """The law's per-leg fields gathered at ``index`` (any shape): broadcasts like it."""
    return GasLaw(**{f.name: getattr(law, f.name)[index] for f in fields(law)})


_COMPILED = ("stroke", "pneumatic_stroke", "ujoint_angle", "spherical_angle", "clearance_ee", "clearance_ep",
             "clearance_pp", "condition_number")
"""The whole-machine constraints the numba pass evaluates (:class:`MachineConstraints`)."""


_KEPT_LEVELS = 3
"""The coarse levels whose nodes' leg states the compiled clearance pass keeps per candidate."""


def _flat_levels(levels: list[_Level], motion: _Motion) -> SimpleNamespace:
    """The hierarchy as the numba pass walks it: every level's blocks end to end (global
    node index), ``rep``, ``centre``, ``dP``, ``dR`` per node, ``child`` (global index of
    the first sub-block) and ``count`` (0 at single samples); the roots ``top`` (the first
    level) and ``reps`` (the single-sample nodes of the top blocks' representatives);
    ``stack``, the most nodes the walk holds pending; ``cached``, the nodes of the first
    :data:`_KEPT_LEVELS` levels; the motion's ``P``, ``R``."""
    sizes = [len(lv.rep) for lv in levels]
    offset = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    last = levels[-1]
    if not np.array_equal(last.start, np.arange(len(last.start))) or np.any(last.stop - last.start != 1):
        raise AssertionError("the last level must be the single samples in order")
    child = [offset[i + 1] + lv.first if lv.first is not None else np.zeros(len(lv.rep), dtype=np.int64)
             for i, lv in enumerate(levels)]
    count = [lv.count if lv.count is not None else np.zeros(len(lv.rep), dtype=np.int64) for lv in levels]
    cat = lambda arrays, dtype=float: np.ascontiguousarray(np.concatenate(arrays), dtype=dtype)  # noqa: E731
    return SimpleNamespace(rep=cat([lv.rep for lv in levels], np.int64), centre=cat([lv.centre for lv in levels]),
                           dP=cat([lv.dP for lv in levels]), dR=cat([lv.dR for lv in levels]),
                           child=cat(child, np.int64), count=cat(count, np.int64),
                           top=np.arange(sizes[0], dtype=np.int64), reps=offset[-2] + levels[0].rep.astype(np.int64),
                           stack=int(max(int(c.max(initial=1)) for c in count) * len(levels) + 4),
                           cached=int(offset[min(_KEPT_LEVELS, len(levels))]),
                           P=np.ascontiguousarray(motion.P, dtype=float), R=np.ascontiguousarray(motion.R, dtype=float))


class _BlockBounds:
    """The hierarchy of blocks and the bounds over them (module docstring), shared by the
    PWCS design (:class:`ConstraintEvaluator`) and the whole-machine design
    (:class:`MachineConstraints`). A candidate batch ``cand`` gives ``n`` candidates of
    ``per`` designed legs each (flat leg ``per m + slot``): ``legs`` (``base_joints`` in
    the frame of ``motion.P``, ``platform_joints``, ``min_length``, ``max_length``),
    ``home_directions``, ``shapes`` (:func:`~stewart_pin.geometry.body_shapes` columns),
    ``law`` (the gas legs, :meth:`gas_index`) and :meth:`tank_volumes`. ``tolerance``
    (None, or >= 0 in units of the scales): the smallest normalized margin is also
    resolved to within it (:meth:`values`; 0: exact, for the ``margin`` objective)."""

    names: tuple[str, ...]
    levels: list[_Level]
    motion: _Motion
    tolerance: float | None = None

    def _setup(self, params: RobotParams) -> None:
        fm = feasibility_model(params, pwcs=True)
        self.names = enforced_constraints(params)
        self.limits = np.array([_limit(params, fm, c) for c in self.names])
        self.units = tuple(CONSTRAINTS[c].unit if c in CONSTRAINTS else DESIGN_CONSTRAINTS[c][0] for c in self.names)
        self.lower = np.array([(CONSTRAINTS[c].bound if c in CONSTRAINTS else DESIGN_CONSTRAINTS[c][1])
                               is Bound.LOWER for c in self.names])
        self.scales = np.array([SCALES[u] for u in self.units])

    def _margin(self, k: int, value):
        return value - self.limits[k] if self.lower[k] else self.limits[k] - value

    def _crosses(self, k: int, bound: np.ndarray, m: np.ndarray) -> np.ndarray:
        """Where ``bound`` of items of candidates ``m`` could cross constraint ``k``'s
        threshold: its limit or, with ``tolerance``, the value at which its normalized
        margin is the smallest one found at the representatives less the tolerance
        (:meth:`values`)."""
        limit = self._thr[m, k]
        tol = 1e-9 * np.maximum(1.0, np.abs(limit))
        return bound < limit + tol if self.lower[k] else bound > limit - tol

    def _legs_at(self, cand, lv: _Level, b, leg):
        """Designed legs ``leg`` (flat index) at the representatives of blocks ``b``
        (broadcast together): length, direction, platform-frame direction ``R^T n`` and
        the bounds ``ds``, ``dn``, ``dR`` of the module docstring."""
        m = self.motion
        k = lv.rep[b]
        R = m.R[k]
        d = m.P[k] + np.matmul(R, cand.legs.platform_joints[leg][..., None])[..., 0] - cand.legs.base_joints[leg]
        length = np.sqrt(np.einsum("...i,...i->...", d, d))
        n = d / length[..., None]
        ds = lv.dP[b] + lv.dR[b] * np.linalg.norm(cand.legs.platform_joints[leg] - lv.centre[b], axis=-1)
        dn = np.minimum(np.pi, ds / np.maximum(length - ds, 1e-12))
        return length, n, np.matmul(n[..., None, :], R)[..., 0, :], ds, dn, lv.dR[b]

    def _leg_bound(self, cand, name: str, leg, length, n, nt, ds, dn, dR) -> np.ndarray:
        """The bound over a block of per-leg constraint ``name`` from its representative
        (the value itself where ``ds = dn = dR = 0``)."""
        if name in ("stroke", "pneumatic_stroke"):
            return np.minimum(length - cand.legs.min_length[leg], cand.legs.max_length[leg] - length) - ds
        if name in ("ujoint_angle", "spherical_angle"):
            home = _comp(cand.home_directions[leg])
            if name == "ujoint_angle":
                return angle_between(home, _comp(n)) + dn
            return angle_between(home, _comp(nt)) + dn + _growth(dR)
        law = _law_view(cand.law, cand.gas_index(leg))
        return pressure_values(law, length - ds if name == "gas_pressure_max" else length + ds)

    def _per_leg(self, cand, k: int, slots: np.ndarray, reps: bool = False) -> np.ndarray:
        """(M,) worst bound of per-leg constraint ``k`` over the designed legs ``slots``
        (``reps``: the worst exact value at the top level's representatives)."""
        name, top, M = self.names[k], self.levels[0], cand.n
        Nb = len(top.rep)
        b0, m0, j0 = (g.ravel() for g in np.meshgrid(np.arange(Nb), np.arange(M), slots, indexing="ij"))
        leg0 = cand.per * m0 + j0
        fn = lambda lv, b, m, leg: self._leg_bound(cand, name, leg, *self._legs_at(cand, lv, b, leg))  # noqa: E731
        bound = fn(self.levels[-1], top.rep[b0], m0, leg0) if reps else \
            self._refine(k, 0, b0, fn(top, b0, m0, leg0), fn, m0, leg0)
        reduce = np.min if self.lower[k] else np.max
        return reduce(bound.reshape(Nb, M, len(slots)), axis=(0, 2))

    def _pair_legs(self, cand, spec, lv: _Level, b, m, q):
        """Both legs of pairs ``q`` of the pair list ``spec`` = (first slots, second slots,
        whether the first legs are the fixed electric legs) of candidates ``m`` at the
        representatives of blocks ``b``: two tuples (u, n, l, shape, moves (..., 2))."""
        I, J, fixed = spec
        out = []
        for slots, is_fixed in ((I, fixed), (J, False)):
            if is_fixed:
                i, k, mo = slots[q], lv.rep[b], self.motion
                out.append((mo.e_u[i], mo.e_n[k, i], mo.e_l[k, i], mo.e_shapes[i], lv.e_moves[b, i]))
            else:
                leg = cand.per * m + slots[q]
                length, n, _, ds, dn, _ = self._legs_at(cand, lv, b, leg)
                sh = cand.shapes[leg]
                out.append((cand.legs.base_joints[leg], n, length, sh, _moves(sh, length, ds, dn)))
        return out

    def _pair_bound(self, cand, spec, lv: _Level, b, m, q, body) -> np.ndarray:
        """The bound over blocks ``b`` of the clearance of one body pair ``body`` (``2 k_i +
        k_j``, k = 0 tube, 1 rod) of pairs ``q`` of candidates ``m`` (flat (I,)): its
        distance at the representative minus both bodies' displacement bounds (exact at a
        single sample)."""
        (ui, ni, li, si, mi), (uj, nj, lj, sj, mj) = self._pair_legs(cand, spec, lv, b, m, q)
        bi, bj = body // 2, body % 2
        pick = lambda v, k: np.take_along_axis(v, k[:, None], axis=-1)[:, 0]  # noqa: E731
        d = _body_pair_distance(ui, ni, li, si, bi, uj, nj, lj, sj, bj)
        return d - pick(mi, bi) - pick(mj, bj)

    def _refine(self, k: int, level: int, b: np.ndarray, bound: np.ndarray, bound_fn, *index) -> np.ndarray:
        """``bound`` (I,) of the items ``index`` (I,) each (the first: their candidates)
        over the blocks ``b`` (I,) of ``level``, with those that could cross the limit
        replaced by the worst over their sub-blocks, recursively (exact at single samples)."""
        if level + 1 == len(self.levels):
            return bound
        flagged = np.nonzero(self._crosses(k, bound, index[0]))[0]
        if len(flagged):
            sub = self.levels[level].children(b[flagged])                             # (F, c)
            rows = [np.repeat(v[flagged], sub.shape[1]) for v in index]
            fine = sub.ravel()
            worst = self._refine(k, level + 1, fine, bound_fn(self.levels[level + 1], fine, *rows), bound_fn,
                                 *rows).reshape(sub.shape)
            bound[flagged] = worst.min(axis=1) if self.lower[k] else worst.max(axis=1)
        return bound

    def _clearance(self, cand, k: int, reps: bool = False) -> np.ndarray:
        """Per candidate (M,) smallest clearance of the pairs of constraint ``k``'s kind:
        at the top level the two legs' whole axes (one bound for the four body pairs),
        where that could cross the limit the four body pairs, and each body pair that
        could cross refined on its own (:meth:`_pair_bound`, :meth:`_refine`)."""
        spec = self._pair_spec(self.names[k])
        top, M = self.levels[0], cand.n
        Nb, Q = len(top.rep), len(spec[1])
        b, m, q = (g.ravel() for g in np.meshgrid(np.arange(Nb), np.arange(M), np.arange(Q), indexing="ij"))
        if reps:
            (ui, ni, li, si, _), (uj, nj, lj, sj, _) = self._pair_legs(cand, spec, self.levels[-1], top.rep[b], m, q)
            d = _body_distances(ui, ni, li, si, uj, nj, lj, sj).reshape(-1, 4).min(axis=1)
            return d.reshape(Nb, M, Q).min(axis=(0, 2))
        (ui, ni, li, si, mi), (uj, nj, lj, sj, mj) = self._pair_legs(cand, spec, top, b, m, q)
        bound = _axis_bound(ui, ni, li, si, mi.max(axis=-1), uj, nj, lj, sj, mj.max(axis=-1))
        near = np.nonzero(self._crosses(k, bound, m))[0]
        if len(near):
            d = _body_distances(ui[near], ni[near], li[near], si[near], uj[near], nj[near], lj[near], sj[near])
            bodies = (d - mi[near][..., :, None] - mj[near][..., None, :]).reshape(-1, 4)   # (n, 4)
            item, body = np.nonzero(self._crosses(k, bodies, m[near][:, None]))
            if len(item):
                fn = lambda lv, b_, m_, q_, body_: self._pair_bound(cand, spec, lv, b_, m_, q_, body_)  # noqa: E731
                rows = near[item]
                bodies[item, body] = self._refine(k, 0, b[rows], bodies[item, body], fn, m[rows], q[rows], body)
            bound[near] = bodies.min(axis=1)
        return bound.reshape(Nb, M, Q).min(axis=(0, 2))

    def values(self, cand) -> np.ndarray:
        """(M, C) the worst value of each constraint per candidate: exact for a violated
        constraint, a bound on the safe side otherwise (module docstring).

        With ``tolerance`` (in units of the constraints' scales, :data:`SCALES`) the
        smallest normalized margin ``min_c margin_c / scale_c`` of the result is also
        within ``tolerance`` of the exact one (a branch and bound): the smallest
        normalized margin ``U`` at the top level's representatives (exact sample values)
        is found first, and every block whose bound could give a normalized margin below
        ``U - tolerance`` is refined, of whichever constraint."""
        self._lim = self.limits_of(cand)
        self._thr = self._lim.copy()
        if self.tolerance is not None:
            reps = np.column_stack([self._worst(cand, k, name, reps=True) for k, name in enumerate(self.names)])
            margin = np.where(self.lower, reps - self._lim, self._lim - reps) / self.scales
            u = (margin.min(axis=1) - self.tolerance)[:, None] * self.scales
            self._thr = np.where(self.lower, np.maximum(self._lim, self._lim + u), np.minimum(self._lim, self._lim - u))
        out = np.empty((cand.n, len(self.names)))
        for k, name in enumerate(self.names):
            out[:, k] = self._worst(cand, k, name)
        return out

    def G(self, cand) -> np.ndarray:
        """(M, C) pymoo constraint values, ``<= 0`` feasible: ``-margin / scale`` (a
        non-finite value, e.g. of a degenerate machine, is ``1e12``)."""
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            v = self.values(cand)
            margin = np.where(self.lower, v - self._lim, self._lim - v)
            g = -margin / self.scales
        return np.where(np.isfinite(g), g, 1e12)


class ConstraintEvaluator(_BlockBounds):
    """The constraint values of many PWCS candidates (:class:`~stewart_pin.design.evaluator.Candidates`)
    over fixed pose sets (see the module docstring). ``params``: the description (its
    PWCS gives the pneumatic legs' bodies, layout angles and model); ``pose_sets``:
    ``name``, ``X`` (N, 6), ``times`` each; ``tolerance``: see :class:`_BlockBounds`.

    ``names``, ``limits``, ``units``, ``lower`` describe the enforced
    constraints in order; :meth:`G` gives ``(M, C)``. Raises OptimizationError when a
    constraint that no PWCS changes is violated (nothing the optimizer could fix)."""

    def __init__(self, params: RobotParams, pose_sets: Sequence[Poses], block_duration: float = BLOCK_DURATION,
                 tolerance: float | None = None):
        self._setup(params)
        self.params, self.tolerance = params, tolerance
        fm = feasibility_model(params, pwcs=True)
        X = np.concatenate([np.asarray(ps.X, dtype=float).reshape(-1, 6) for ps in pose_sets])
        self.n_poses = len(X)
        # the electric legs alone: once
        ve = pose_values(feasibility_model(params, pwcs=False), X)
        self.electric = {"stroke": float(ve.stroke_margin.min()), "clearance_ee": float(ve.clearance.min()),
                         "condition_number": float(ve.condition_number.max()),
                         "ujoint_angle": float(ve.ujoint_angle.max()),
                         "spherical_angle": float(ve.spherical_angle.max())}
        for c in set(self.names) & set(_ELECTRIC):
            k = self.names.index(c)
            if self._margin(k, self.electric[c]) < -1e-9 * max(1.0, abs(self.limits[k])):
                raise OptimizationError(f"{c}: the electric legs alone violate {CONSTRAINTS[c].key} "
                                        f"(worst {self.electric[c]:.6g} {self.units[k]}, limit {self.limits[k]:.6g}) "
                                        "on the checked poses; no PWCS design can be feasible")
        P = X[:, :3] + np.array([0.0, 0.0, params.geometry.zh])
        _, le, ne = leg_vectors(fm.electric, X)                     # (N, 6), (N, 6, 3)
        shapes = leg_shapes(params, False)
        e_shapes = _shape_columns(shapes)  # (6, 4)
        self.motion = _Motion(P, rotation_matrices(X[:, 3:]), fm.electric.base_joints, le, ne, e_shapes)
        self.levels = _levels(pose_sets, self.motion, block_duration)
        self.screen = FrequencyScreen(params, pose_sets) if "natural_frequency" in self.names else None
        ep = [(i, j) for i in range(6) for j in range(3)]
        pp = [(0, 1), (0, 2), (1, 2)]
        self._pairs = {"clearance_ep": (np.array([i for i, _ in ep]), np.array([j for _, j in ep]), True),
                       "clearance_pp": (np.array([i for i, _ in pp]), np.array([j for _, j in pp]), False)}

    def _pair_spec(self, name: str):
        return self._pairs[name]

    def limits_of(self, cand: Candidates) -> np.ndarray:
        """(M, C) the limits per candidate: the description's, except the gas pressure
        limits when ``pwcs.gas.max_pressure`` / ``min_pressure`` are design variables."""
        lim = np.tile(self.limits, (cand.n, 1))
        for k, name in enumerate(self.names):
            if name.startswith("gas_pressure"):
                lim[:, k] = cand.values[CONSTRAINTS[name].key]
        return lim

    def _worst(self, cand: Candidates, k: int, name: str, reps: bool = False) -> np.ndarray:
        if name in _PER_LEG:
            worst = self._per_leg(cand, k, np.arange(3), reps)
            if name in self.electric:
                worst = np.maximum(worst, self.electric[name])
            return worst
        if name in self._pairs:
            return self._clearance(cand, k, reps)
        if name == "gas_tank_volume":
            return cand.tank_volumes()
        if name == "natural_frequency":
            keys = list(cand.values)
            return self.screen.lowest_of_designs(self.params, [{k: float(cand.values[k][m]) for k in keys}
                                                               for m in range(cand.n)])
        return np.full(cand.n, self.electric[name])


class MachineConstraints(_BlockBounds):
    """The constraint values of whole-machine candidates (:class:`MachineBatch`: every leg
    of each candidate is its own, from its validated description) over fixed pose sets:
    the same constraints, blocks and bounds as :class:`ConstraintEvaluator` for all nine
    legs, plus the condition number of the electric legs' homogeneous Jacobian bounded
    over a block by Weyl's inequality: with ``delta >= ||J_k - J_rep||_2`` (rows ``[n_i,
    (R s'_i x n_i) / Lc]`` change by at most ``dn_i`` and ``|s'_i| (dR + dn_i) / Lc``),
    ``cond <= (s_max + delta) / (s_min - delta)`` (inf when ``s_min <= delta``). The
    platform motion bounds of the blocks do not depend on the candidate: computed once.
    ``params``: the base description (which constraints are enforced); ``tolerance``:
    see :class:`_BlockBounds`; ``compiled``: the stroke, joint-angle, clearance and
    condition-number values by the numba pass of ``design._constraints_kernel`` (the same
    blocks, bounds and refinement, item by item; equal to the numpy route to rounding),
    else by the numpy route (the reference); the gas pressures always by numpy."""

    def __init__(self, params: RobotParams, pose_sets: Sequence[Poses], block_duration: float = BLOCK_DURATION,
                 tolerance: float | None = None, compiled: bool = True):
        self._setup(params)
        self.params, self.tolerance, self.compiled = params, tolerance, bool(compiled)
        X = np.concatenate([np.asarray(ps.X, dtype=float).reshape(-1, 6) for ps in pose_sets])
        self.n_poses = len(X)
        # platform positions without zh: each candidate's base joints are lowered by its own zh
        self.motion = _Motion(X[:, :3].copy(), rotation_matrices(X[:, 3:]))
        self.levels = _levels(pose_sets, self.motion, block_duration)
        self._nodes = _flat_levels(self.levels, self.motion)
        pairs = np.array([(i, j) for i in range(9) for j in range(i + 1, 9)])
        kind = np.array(["clearance_ee", "clearance_ep", "clearance_pp"])[(pairs >= 6).sum(axis=1)]
        self._pairs = {name: (pairs[kind == name, 0], pairs[kind == name, 1], False) for name in set(kind)}
        self.screen = FrequencyScreen(params, pose_sets) if "natural_frequency" in self.names else None

    def _pair_spec(self, name: str):
        return self._pairs[name]

    def limits_of(self, cand: "MachineBatch") -> np.ndarray:
        return cand.limits

    def _worst(self, cand: "MachineBatch", k: int, name: str, reps: bool = False) -> np.ndarray:
        slots = {"stroke": np.arange(6), "ujoint_angle": np.arange(9), "spherical_angle": np.arange(9)}
        if self.compiled and name in _COMPILED:
            return self._compiled_worst(cand, k, name, slots.get(name, np.arange(6, 9)), reps)
        if name in _PER_LEG or name in slots:
            return self._per_leg(cand, k, slots.get(name, np.arange(6, 9)), reps)
        if name in self._pairs:
            return self._clearance(cand, k, reps)
        if name == "gas_tank_volume":
            return cand.tank_volumes()
        if name == "natural_frequency":
            return self.screen.lowest(cand.machines)
        return self._condition(cand, k, reps)

    def _compiled_worst(self, cand: "MachineBatch", k: int, name: str, slots: np.ndarray, reps: bool) -> np.ndarray:
        """:meth:`_worst` of constraint ``k`` by the numba pass (``design._constraints_kernel``):
        from the top-level blocks down, or (``reps``) the exact values at their representatives."""
        from . import _constraints_kernel as ck

        nd = self._nodes
        roots = nd.reps if reps else nd.top
        thr = np.ascontiguousarray(self._thr[:, k])
        walk = (roots, nd.stack, nd.rep, nd.centre, nd.dP, nd.dR, nd.child, nd.count, nd.P, nd.R)
        legs = cand.flat
        if name in self._pairs:
            first, second, _ = self._pairs[name]
            return ck.clearance_worst(bool(self.lower[k]), not reps, thr, first, second, cand.per, walk[0], walk[1],
                                      nd.cached, *walk[2:], legs.base_joints, legs.platform_joints, legs.shapes)
        kind = {"ujoint_angle": ck.UJOINT, "spherical_angle": ck.SPHERICAL,
                "condition_number": ck.CONDITION}.get(name, ck.STROKE)
        if kind == ck.CONDITION:  # one item per candidate: its electric legs
            slots = np.zeros(1, dtype=np.int64)
        return ck.block_worst(kind, bool(self.lower[k]), thr, slots.astype(np.int64), cand.per, *walk,
                              legs.base_joints, legs.platform_joints, legs.min_length, legs.max_length,
                              legs.home_directions, legs.lc)

    def _cond_bound(self, cand: "MachineBatch", lv: _Level, b, m) -> np.ndarray:
        """Bound (I,) of the condition number over blocks ``b`` of candidates ``m`` (class docstring)."""
        leg = cand.per * m[:, None] + np.arange(6)                      # (I, 6)
        _, n, _, _, dn, dR = self._legs_at(cand, lv, b[:, None], leg)
        s = cand.legs.platform_joints[leg]
        rs = np.matmul(self.motion.R[lv.rep[b]][:, None], s[..., None])[..., 0]
        lc = cand.lc[m][:, None, None]
        J = np.concatenate([n, np.cross(rs, n) / lc], axis=-1)          # (I, 6, 6)
        sv = np.linalg.svd(J, compute_uv=False)
        rho = np.linalg.norm(s, axis=-1)
        delta = np.sqrt((dn ** 2 + (rho * (dR + dn) / lc[..., 0]) ** 2).sum(axis=1))
        with np.errstate(divide="ignore", invalid="ignore"):
            cond = (sv[:, 0] + delta) / (sv[:, -1] - delta)
        return np.where((sv[:, -1] > delta) & np.isfinite(cond), cond, np.inf)

    def _condition(self, cand: "MachineBatch", k: int, reps: bool = False) -> np.ndarray:
        top, M = self.levels[0], cand.n
        Nb = len(top.rep)
        b0, m0 = (g.ravel() for g in np.meshgrid(np.arange(Nb), np.arange(M), indexing="ij"))
        fn = lambda lv, b, m: self._cond_bound(cand, lv, b, m)  # noqa: E731
        bound = fn(self.levels[-1], top.rep[b0], m0) if reps else self._refine(k, 0, b0, fn(top, b0, m0), fn, m0)
        return bound.reshape(Nb, M).max(axis=0)

    def batch(self, machines: Sequence[tuple[RobotParams, Mechanism]]) -> "MachineBatch":
        """The :class:`MachineBatch` of candidates given as (validated description, its
        :func:`~stewart_pin.geometry.mechanism` with the PWCS)."""
        return MachineBatch(machines, self.names)


def _shape_columns(shapes) -> np.ndarray:
    """(L, 4) the body shapes of :func:`~stewart_pin.geometry.leg_shapes` as columns :data:`SHAPE_KEYS`."""
    return np.column_stack([getattr(shapes, k) for k in SHAPE_KEYS])


class MachineBatch:
    """M whole-machine candidates as flat arrays of their nine legs each (``per = 9``,
    leg ``9 m + j``): ``legs`` (base joints lowered by the candidate's ``zh``, so that the
    platform motion is shared), ``home_directions`` (9 M, 3), ``shapes`` (9 M, 4), ``lc``
    (M,) the Jacobian's characteristic length, ``limits`` (M, C) of the constraints
    ``names`` and, for gas springs, ``law`` (3 M legs)."""

    per = 9

    def __init__(self, machines: Sequence[tuple[RobotParams, Mechanism]], names: Sequence[str]):
        self.n = len(machines)
        self.machines = list(machines)
        cat = lambda f: np.concatenate([f(p, mech) for p, mech in machines])  # noqa: E731
        lower = lambda p, mech: mech.base_joints - np.array([0.0, 0.0, mech.zh])  # noqa: E731
        self.legs = SimpleNamespace(base_joints=cat(lower), platform_joints=cat(lambda p, m: m.platform_joints),
                                    min_length=cat(lambda p, m: m.min_length), max_length=cat(lambda p, m: m.max_length))
        home = cat(lambda p, m: home_leg_vectors(m.base_joints, m.platform_joints, m.zh))
        self.home_directions = home / np.linalg.norm(home, axis=1)[:, None]
        self.shapes = shape_rows(machines)
        self.lc = np.array([np.linalg.norm(mech.platform_joints[:6], axis=1).max() for _, mech in machines])
        c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731  (the numba pass's inputs)
        self.flat = SimpleNamespace(base_joints=c(self.legs.base_joints), platform_joints=c(self.legs.platform_joints),
                                    min_length=c(self.legs.min_length), max_length=c(self.legs.max_length),
                                    home_directions=c(self.home_directions), shapes=c(self.shapes), lc=c(self.lc))
        limits, known = [], {}
        for p, _ in machines:  # the limits change only with limits.* or the gas pressure limits
            gas = p.pwcs.gas
            key = (p.limits, None if gas is None else (gas.max_pressure, gas.min_pressure))
            if key not in known:
                fm = feasibility_model(p, pwcs=True)
                known[key] = [_limit(p, fm, c) for c in names]
            limits.append(known[key])
        self.limits = np.array(limits, dtype=float).reshape(self.n, len(names))
        laws = [mech.gas for _, mech in machines]
        self.law = None if laws[0] is None else GasLaw(**{f.name: np.concatenate([getattr(g, f.name) for g in laws])
                                                           for f in fields(GasLaw)})

    def gas_index(self, leg):
        """Index in ``law`` of flat legs ``leg`` (pneumatic legs only)."""
        return 3 * (leg // 9) + leg % 9 - 6

    def tank_volumes(self) -> np.ndarray:
        """(M,) smallest tank + lines volume ``volume - A (l_home - l_min)`` of a pneumatic leg."""
        law = self.law
        lmin = self.legs.min_length.reshape(self.n, 9)[:, 6:].ravel()
        return (law.volume - law.area * (law.home_length - lmin)).reshape(self.n, 3).min(axis=1)
