"""Whole-machine candidates (geometry + PWCS co-design): every candidate is its own machine.

When a design variable is not a PWCS key (:data:`~stewart_pin.design.variables.FAST_KEYS`),
e.g. ``geometry.zh`` or ``geometry.rb``, the electric legs change with the candidate and
nothing of :class:`~stewart_pin.design.evaluator.PwcsEvaluator`'s cache holds. Each
candidate is then evaluated from its validated description: the design applied
(:func:`~stewart_pin.design.variables.design_params`), its
:func:`~stewart_pin.geometry.mechanism` with the PWCS, and the paper's inverse dynamics
(:func:`stewart_pin.analytic.inverse_dynamics` of
:func:`stewart_pin.kinematics.leg_kinematics`, Eq. 1-25) along each trajectory: the
electric forces and leg speeds (N, 6) per trajectory. The dynamics of one candidate is
one small function, :func:`candidate_dynamics`, so that a population-major kernel can
replace it.

A candidate whose description does not validate (``ConfigError``) or whose motion is
singular or unreachable (``KinematicsError``: a zero-length leg, a universal-joint or
Jacobian singularity; non-finite forces) is *invalid*: it is kept, with zero forces and
``valid`` False; the optimizer gives it :data:`INVALID_OBJECTIVE` and
:data:`INVALID_G` (infeasible, finite), never a crash or a NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..analytic import inverse_dynamics
from ..errors import StewartPinError
from ..geometry import Mechanism, mechanism
from ..kinematics import leg_kinematics
from ..params import RobotParams
from ..trajectory import Trajectory
from .variables import design_params

__all__ = ["INVALID_OBJECTIVE", "INVALID_G", "candidate_dynamics", "MachinePopulation", "MachineEvaluator"]

INVALID_OBJECTIVE = 1e9
"""The objective values (to minimize) of an invalid candidate: worse than any machine's."""
INVALID_G = 1e6
"""Each constraint value G of an invalid candidate (infeasible, finite)."""


def candidate_dynamics(mech: Mechanism, trajectories: Sequence[Trajectory]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per trajectory (electric forces (N, 6) N, + pushing; electric leg speeds (N, 6)
    m/s) of the machine ``mech`` (Eq. 1-25, the analytic route). Raises
    StewartPinError (KinematicsError) at singular or unreachable poses."""
    out = []
    for tr in trajectories:
        kin = leg_kinematics(mech, tr.X, tr.Xdot, tr.Xddot, times=tr.times)
        out.append((inverse_dynamics(mech, kin).actuator_forces, kin.speeds[:, :6]))
    return out


@dataclass(frozen=True, eq=False)
class MachinePopulation:
    """M evaluated candidates: per trajectory ``forces`` and ``speeds`` (M, N_k, 6) (zero
    for an invalid candidate), ``valid`` (M,), ``machines`` (validated description,
    mechanism) of the valid ones in order, ``reasons`` (M,) why a candidate is invalid
    (None when valid)."""

    forces: list[np.ndarray]
    speeds: list[np.ndarray]
    valid: np.ndarray
    machines: list[tuple[RobotParams, Mechanism]]
    reasons: list[str | None]


class MachineEvaluator:
    """Electric forces of whole-machine candidates along fixed trajectories (module
    docstring). ``params``: the base description (keys a design does not set keep its
    values); ``trajectories``: platform-origin motions."""

    def __init__(self, params: RobotParams, trajectories: Sequence[Trajectory]):
        self.params = params
        self.trajectories = list(trajectories)

    def machine(self, design: Mapping[str, float]) -> tuple[RobotParams, Mechanism]:
        """The validated description of ``design`` and its mechanism (nine legs).
        Raises ConfigError naming the key at fault."""
        cand = design_params(self.params, design)
        return cand, mechanism(cand, pwcs=True)

    def population(self, designs: Sequence[Mapping[str, float]]) -> MachinePopulation:
        """Forces and speeds of the candidates ``designs`` (``{key: value}`` each)."""
        m = len(designs)
        forces = [np.zeros((m, t.n_samples, 6)) for t in self.trajectories]
        speeds = [np.zeros((m, t.n_samples, 6)) for t in self.trajectories]
        valid = np.zeros(m, dtype=bool)
        machines, reasons = [], []
        for i, design in enumerate(designs):
            try:
                machine = self.machine(design)
                with np.errstate(all="ignore"):
                    result = candidate_dynamics(machine[1], self.trajectories)
                if not all(np.isfinite(f).all() for f, _ in result):
                    raise StewartPinError("forces: non-finite (a singular pose)")
            except StewartPinError as exc:
                reasons.append(str(exc))
                continue
            for k, (f, v) in enumerate(result):
                forces[k][i], speeds[k][i] = f, v
            valid[i] = True
            machines.append(machine)
            reasons.append(None)
        return MachinePopulation(forces, speeds, valid, machines, reasons)
