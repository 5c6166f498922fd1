"""The natural-frequency constraint of the optimization (``[limits] natural_frequency``).

The lowest natural frequency (:mod:`stewart_pin.modes`) of every candidate, a whole
population in one compiled call (:mod:`stewart_pin._rest_kernel`: per machine and pose the
rest linearization from one pass of the kinematics and one LU, ``G`` analytic, then the
lowest eigenvalue where it could be the lowest), on a screen of the checked poses: per
pose set, evenly spaced poses (at most :data:`SCREEN_POSES`) and the :data:`SCREEN_LOWEST` poses of lowest frequency of the description as given; a pose set
that is the same motion as another one at a different sample rate (the standard
trajectories at 1 kHz and at the co-design rate, :func:`~stewart_pin.design.constraints.checked_pose_sets`:
the same name and duration, poses within :data:`SAME_MOTION_TOLERANCE` of each other)
is screened once, at the finer rate (the
frequencies are properties of the pose: the coarser set adds no pose of its own). Unlike the
feasibility constraints this is not a bound: a candidate's lowest frequency between the
screened poses could be lower (the frequencies vary slowly along a trajectory: by
0.1 Hz between screened poses of the FUM's standard trajectories). The optimum is checked
over every pose by :func:`stewart_pin.design.constraints.constraint_report`, and an optimum
that fails that check is an error, never a result.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..geometry import Mechanism
from ..modes import frequencies_batch
from ..params import RobotParams

__all__ = ["FrequencyScreen", "SCREEN_POSES", "SCREEN_LOWEST", "SAME_MOTION_TOLERANCE"]

SCREEN_POSES = 64
SCREEN_LOWEST = 4

SAME_MOTION_TOLERANCE = 1e-5
"""m, rad: two pose sets of one name and duration are one motion when the finer one,
interpolated linearly at the coarser one's times, is this close to it at every pose (a
1 kHz standard trajectory interpolates itself to ~5e-7)."""


def _same_motion(a, b) -> bool:
    """Whether pose sets ``a`` and ``b`` are one motion sampled at two rates: the same
    name and duration, and the finer one interpolated at the coarser one's times within
    :data:`SAME_MOTION_TOLERANCE` of it."""
    if a.name != b.name or a.times is None or b.times is None or len(a.times) < 2 or len(b.times) < 2:
        return False
    fine, coarse = (a, b) if len(a.X) >= len(b.X) else (b, a)
    tf, tc = (np.asarray(p.times, dtype=float) for p in (fine, coarse))
    if abs((tf[-1] - tf[0]) - (tc[-1] - tc[0])) > 1e-9 or abs(tf[0] - tc[0]) > 1e-9:
        return False
    Xf, Xc = (np.asarray(p.X, dtype=float).reshape(-1, 6) for p in (fine, coarse))
    return all(np.max(np.abs(np.interp(tc, tf, Xf[:, j]) - Xc[:, j])) <= SAME_MOTION_TOLERANCE for j in range(6))


def _distinct_motions(pose_sets: Sequence) -> list:
    """The pose sets in order, each motion once: of sets that are :func:`_same_motion`, the
    one with the most poses (the first on ties), at the place of the first."""
    kept: list = []
    for ps in pose_sets:
        same = next((i for i, k in enumerate(kept) if _same_motion(k, ps)), None)
        if same is None:
            kept.append(ps)
        elif len(ps.X) > len(kept[same].X):
            kept[same] = ps
    return kept


class FrequencyScreen:
    """The lowest natural frequency of candidates over a screen of the checked poses
    (module docstring). ``params``: the description; ``pose_sets``: the checked poses
    (``name``, ``X`` (N, 6), ``times``); ``compiled``: see :meth:`lowest`."""

    def __init__(self, params: RobotParams, pose_sets: Sequence, compiled: bool = True):
        from ..model import load
        from ..vibration import frequency_trace

        robot = load(params)
        picks, values = [], []
        for ps in _distinct_motions(pose_sets):
            X = np.asarray(ps.X, dtype=float).reshape(-1, 6)
            even = np.unique(np.linspace(0, len(X) - 1, min(len(X), SCREEN_POSES)).round().astype(int))
            f = frequency_trace(robot, ps.name, X, check_stroke=False).frequencies[:, 0]
            chosen = np.union1d(even, np.argsort(f)[:SCREEN_LOWEST])
            picks.append(X[chosen])
            values.append(f[chosen])
        picks, values = np.concatenate(picks), np.concatenate(values)
        first = np.sort(np.unique(picks, axis=0, return_index=True)[1])  # a pose met twice (home) once: the same value
        self.poses = np.ascontiguousarray(picks[first])
        self.compiled = bool(compiled)
        # the compiled pass's pose order: the description's lowest first (most poses then
        # need no spectrum, see _rest_kernel.lowest_frequencies)
        self._order = np.argsort(values[first], kind="stable").astype(np.int64)

    def lowest(self, machines: Sequence[tuple[RobotParams, Mechanism | None]]) -> np.ndarray:
        """(M,) the lowest natural frequency (Hz) of each machine (validated description,
        its mechanism with the PWCS; None for a candidate that is not a valid machine:
        ``-inf``) over the screened poses, a whole population in one call: (``compiled``)
        the numba rest linearization and spectra of :mod:`stewart_pin._rest_kernel`, else
        :func:`stewart_pin.modes.frequencies_batch` (the reference: the full kernel on 19
        rest-dynamics samples per pose, ``G`` by central differences; the same values to
        ~1e-10). A machine that cannot be evaluated at some pose (a zero-length leg, a
        universal-joint singularity, a gas volume <= 0) gets ``-inf``; KinematicsError when
        a mass matrix is not positive definite (a singular pose)."""
        out = np.full(len(machines), -np.inf)
        ok = [m for m, (_, mech) in enumerate(machines) if mech is not None]
        if ok and not self.compiled:
            out[ok] = frequencies_batch([machines[m] for m in ok], self.poses)[..., 0].min(axis=1)
        elif ok:
            out[ok] = self._compiled_lowest([machines[m] for m in ok])
        return out

    def _compiled_lowest(self, machines: Sequence[tuple[RobotParams, Mechanism]]) -> np.ndarray:
        """(M,) :meth:`lowest` of valid machines by the numba pass (one call for all)."""
        from .._rest_kernel import lowest_frequencies
        from ..errors import KinematicsError
        from ..modes import _rest_inputs, electric_stiffness

        mechs = [mech for _, mech in machines]
        s, lengths, fpn, kpn, errors = _rest_inputs(mechs, self.poses)
        M, N = len(mechs), len(self.poses)
        k = np.zeros((M, N, 6))
        for m, (params, mech) in enumerate(machines):
            if m not in errors:
                k[m] = electric_stiffness(params, mech, lengths[m, :, :6])
        out = np.full(M, -np.inf)
        status = np.zeros((M, 3), dtype=np.int64)
        lowest_frequencies(self.poses, self._order, s.base, s.plat, s.xax, s.zh, s.mc, s.cc, s.mp, s.cpis,
                           s.inertia, s.load_m, s.load_c, s.load_I, s.grav, s.fp_const, fpn, kpn, s.drive,
                           1e-6, k, out, status)
        out[list(errors)] = -np.inf
        out[status[:, 0] != 0] = -np.inf
        if np.isnan(out).any():
            raise KinematicsError("natural modes: the mass matrix is not positive definite at some "
                                  "pose (a singular pose?)")
        return out

    def lowest_of_designs(self, params: RobotParams, designs: Sequence[dict]) -> np.ndarray:
        """:meth:`lowest` of PWCS designs ``{key: value}`` applied to ``params``."""
        from ..errors import StewartPinError
        from ..geometry import mechanism
        from .variables import design_params

        machines = []
        for design in designs:
            try:
                p = design_params(params, design)
                machines.append((p, mechanism(p, pwcs=True)))
            except StewartPinError:  # not a valid machine: infeasible
                machines.append((params, None))
        return self.lowest(machines)
