"""Whole-machine candidates (geometry + PWCS co-design): every candidate is its own machine.

When a design variable is not a PWCS key (:data:`~stewart_pin.design.variables.FAST_KEYS`),
e.g. ``geometry.zh`` or ``geometry.rb``, the electric legs change with the candidate and
nothing of :class:`~stewart_pin.design.evaluator.PwcsEvaluator`'s cache holds. Each
candidate is then evaluated from its validated description: the design applied
(:func:`~stewart_pin.design.variables.design_params`), its
:func:`~stewart_pin.geometry.mechanism` with the PWCS, and the paper's inverse dynamics
(Eq. 1-25) of the whole population at once, along all trajectories (their samples
concatenated into one motion), by the fused kernel
(:func:`stewart_pin.fused.actuator_forces_batch`, held to the numpy route of
:mod:`stewart_pin.analytic` to ~1e-12 and to Pinocchio to 1e-9 by the tests): the
electric forces and leg speeds (N, 6) per trajectory.

``method="pinocchio"`` (``optimize --method pinocchio``) is the design card's own route
instead: each candidate's Pinocchio model regenerated from the xacro URDF
(:func:`stewart_pin.model.load`) and the batched RNEA with the nine loop closures
(:mod:`stewart_pin.rnea`, :func:`stewart_pin.forces.actuator_forces`), one candidate
after the other; it shares no dynamics code with the kernel and agrees with it to ~1e-12
relative, so a run gives the same designs by both.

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

from ..errors import OptimizationError, StewartPinError
from ..forces import actuator_forces
from ..fused import actuator_forces_batch
from ..geometry import Mechanism, mechanism
from ..model import load
from ..params import RobotParams
from ..trajectory import Trajectory
from .variables import design_params

__all__ = ["INVALID_OBJECTIVE", "INVALID_G", "MachinePopulation", "MachineEvaluator", "METHODS"]

METHODS = ("analytic", "pinocchio")
"""The candidates' dynamics routes: the fused Newton-Euler kernel, or each candidate's
Pinocchio model with the RNEA and the loop closures."""

INVALID_OBJECTIVE = 1e9
"""The objective values (to minimize) of an invalid candidate: worse than any machine's."""
INVALID_G = 1e6
"""Each constraint value G of an invalid candidate (infeasible, finite)."""
KERNEL_CHUNK = 16
"""Candidates per call of the fused kernel (results do not depend on it)."""


@dataclass(frozen=True, eq=False)
class MachinePopulation:
    """M evaluated candidates: per trajectory ``forces``, ``speeds`` and ``accelerations``
    (M, N_k, 6) (zero for an invalid candidate; the analytic route's are views of (M, N, 9)
    arrays), ``valid`` (M,), ``machines`` (validated description,
    mechanism) of the valid ones in order, ``reasons`` (M,) why a candidate is invalid
    (None when valid)."""

    forces: list[np.ndarray]
    speeds: list[np.ndarray]
    accelerations: list[np.ndarray]
    valid: np.ndarray
    machines: list[tuple[RobotParams, Mechanism]]
    reasons: list[str | None]


class MachineEvaluator:
    """Electric forces of whole-machine candidates along fixed trajectories (module
    docstring). ``params``: the base description (keys a design does not set keep its
    values); ``trajectories``: platform-origin motions; ``method``: one of
    :data:`METHODS`."""

    def __init__(self, params: RobotParams, trajectories: Sequence[Trajectory], method: str = "analytic"):
        if method not in METHODS:
            raise OptimizationError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
        self.params = params
        self.method = method
        self.trajectories = list(trajectories)
        # one motion: the trajectories' samples concatenated (rows are independent)
        self._motion = tuple(np.concatenate([getattr(t, k) for t in self.trajectories])
                             for k in ("X", "Xdot", "Xddot"))
        self._counts = [t.n_samples for t in self.trajectories]

    def machine(self, design: Mapping[str, float]) -> tuple[RobotParams, Mechanism]:
        """The validated description of ``design`` and its mechanism (nine legs).
        Raises ConfigError naming the key at fault."""
        cand = design_params(self.params, design)
        return cand, mechanism(cand, pwcs=True)

    def population(self, designs: Sequence[Mapping[str, float]]) -> MachinePopulation:
        """Forces and speeds of the candidates ``designs`` (``{key: value}`` each), the
        valid ones in one batch of the fused kernel (its chunks write into the
        population's (M, N, 9) arrays; each trajectory's (M, N_k, 6) are views of them)."""
        m = len(designs)
        valid = np.zeros(m, dtype=bool)
        reasons: list[str | None] = [None] * m
        built: list[tuple[int, tuple[RobotParams, Mechanism]]] = []
        for i, design in enumerate(designs):
            try:
                built.append((i, self.machine(design)))
            except StewartPinError as exc:
                reasons[i] = str(exc)
        machines = []
        if self.method == "pinocchio":
            forces, speeds, accels = ([np.zeros((m, n, 6)) for n in self._counts] for _ in range(3))
            for i, machine in built:
                try:
                    parts = self._pinocchio(machine[0])
                except StewartPinError as exc:
                    reasons[i] = str(exc)
                    continue
                valid[i] = True
                machines.append(machine)
                for k, (f, v, a) in enumerate(parts):
                    forces[k][i], speeds[k][i], accels[k][i] = f, v, a
            return MachinePopulation(forces, speeds, accels, valid, machines, reasons)
        n, legs = len(self._motion[0]), 9
        # the built candidates' rows; all M rows (zero for the others) when some did not build
        F, V, A = (np.empty((len(built), n, legs)) for _ in range(3))
        scratch = np.empty((min(KERNEL_CHUNK, len(built)), n, legs))  # the lengths, not kept
        for start in range(0, len(built), KERNEL_CHUNK):  # the kernel's outputs stay small, in cache
            chunk = built[start:start + KERNEL_CHUNK]
            rows = slice(start, start + len(chunk))
            with np.errstate(all="ignore"):
                batch = actuator_forces_batch([mech for _, (_, mech) in chunk], *self._motion, on_error="mark",
                                              out=(F[rows], scratch[:len(chunk)], V[rows], A[rows]))
            for (i, machine), err in zip(chunk, batch.errors):
                if err is None:
                    valid[i] = True
                    machines.append(machine)
                else:
                    reasons[i] = err
        ok = valid[[i for i, _ in built]]
        for a in (F, V, A):
            a[~ok] = 0.0  # NaN rows of the kernel's failures
        if len(built) < m:
            index = [i for i, _ in built]
            F, V, A = (_rows(a, index, m) for a in (F, V, A))
        edges = np.cumsum([0, *self._counts])
        forces, speeds, accels = ([a[:, p:q, :6] for p, q in zip(edges[:-1], edges[1:])] for a in (F, V, A))
        return MachinePopulation(forces, speeds, accels, valid, machines, reasons)

    def _pinocchio(self, cand: RobotParams) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per trajectory the electric forces, leg speeds and accelerations (N, 6) of one
        candidate by its own Pinocchio model (xacro URDF, RNEA with the loop closures); a
        pose out of the stroke is a constraint, not an error here. KinematicsError at a
        singular pose."""
        robot = load(cand, pwcs=True)
        out = []
        for tr in self.trajectories:
            res = actuator_forces(robot, tr, "pinocchio", check_stroke=False)
            out.append((res.actuator_forces, res.leg_speeds[:, :6], res.leg_accelerations[:, :6]))
        return out


def _rows(a: np.ndarray, index: Sequence[int], m: int) -> np.ndarray:
    """(m, ...) zeros with the rows of ``a`` at ``index``."""
    out = np.zeros((m, *a.shape[1:]))
    out[index] = a
    return out
