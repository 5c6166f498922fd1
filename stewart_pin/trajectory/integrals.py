r"""Time integrals of quantities sampled along a trajectory whose acceleration jumps.

A standard trajectory (and many others: any rest-to-rest profile with acceleration limits)
is piecewise smooth: inside each phase every pose derivative is smooth, but the
acceleration jumps at the phase boundaries, and with it every force, so the power
``f ldot`` jumps there too. A trapezoid sum over the samples then makes an error of order
``dt x jump`` at each boundary (several tenths of a percent of an actuator's energy in
roll at 1 kHz), and the right-continuous sampling (a sample on a boundary takes the
value of the phase that starts there) keeps it from cancelling.

:func:`acceleration_breaks` finds the jumps in the samples and where they lie between two
samples; :func:`split_integral` integrates each smooth piece separately (a not-a-knot
cubic spline through the piece's own samples, extrapolated to the break by less than one
sample interval) and splits the integral at the zeros of the spline into its positive and
negative parts. On a smooth piece the error is of order ``dt^4``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .record import Trajectory

__all__ = ["Break", "acceleration_breaks", "split_integral"]

JUMP_RATIO = 8.0  # a jump changes the acceleration 8x more than the neighbouring intervals


@dataclass(frozen=True)
class Break:
    """An acceleration jump between samples ``sample`` and ``sample + 1`` at ``time`` (s,
    in ``[times[sample], times[sample + 1]]``)."""

    sample: int
    time: float


def acceleration_breaks(trajectory: Trajectory) -> tuple[Break, ...]:
    """Where the acceleration ``Xddot`` of ``trajectory`` jumps.

    A jump between samples k and k + 1: some coordinate's acceleration changes over that
    interval more than ``JUMP_RATIO`` times its change over each neighbouring
    interval (a smooth acceleration changes by O(dt) per interval, a jump by O(1)).
    Its time: the velocity is continuous and, over one interval, the acceleration is
    the left value before the jump and the right value after it, so
    ``Xdot[k+1] - Xdot[k] = a_k (tau - t_k) + a_(k+1) (t_(k+1) - tau)`` gives ``tau``
    (exact for piecewise-constant accelerations; read on the coordinate that jumps most).
    A jump exactly on a sample (tau = t_(k+1)) is found as such. Spurious breaks are
    harmless (a smooth piece split in two is integrated as accurately).
    """
    from ._integrals_kernel import jump_breaks  # numba loads with the first search

    n = trajectory.n_samples
    samples, times = np.empty(max(n - 1, 0), dtype=np.int64), np.empty(max(n - 1, 0))
    count = jump_breaks(trajectory.times, trajectory.Xdot, trajectory.Xddot, JUMP_RATIO, samples, times)
    return tuple(Break(int(k), float(tau)) for k, tau in zip(samples[:count], times[:count]))


def split_integral(times: np.ndarray, values: np.ndarray, breaks: tuple[Break, ...] = (),
                   span: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The time integrals of the positive and of the negative part of ``values``, over
    ``span`` = (start, end) s inside the samples (default: all of them).

    ``times`` (N,) s, increasing; ``values`` (N, L), piecewise smooth between the
    ``breaks`` (:func:`acceleration_breaks` of the trajectory they were sampled on; a
    sample on a break belongs to the piece after it). Each piece is integrated from
    break to break on the not-a-knot cubic spline through its own samples
    (``scipy.interpolate.CubicSpline``'s, computed by the compiled
    :mod:`stewart_pin.trajectory._integrals_kernel`; a piece of one sample is constant),
    split at the spline's sign changes (found where the samples, or the break values,
    change sign; 50 bisections of the piece). Returns ``(positive, negative)`` (L,) each in the unit
    of ``values`` x s: ``positive >= 0 >= negative``, and their sum is the integral.

    ``span`` is how a long signal is integrated in chunks exactly: each chunk integrates
    from its first own sample to the next chunk's first, on splines through its samples
    and some context samples beyond (a cubic spline forgets a change k samples away to
    0.27^k), so the sum over the chunks equals the integral of the whole to rounding.
    """
    from ._integrals_kernel import split_integrals  # numba loads with the first integral

    # C-contiguous and writable: one compiled signature for every caller
    t = np.require(times, float, ["C", "W"])
    y = np.require(values, float, ["C", "W"])
    lo, hi = (t[0], t[-1]) if span is None else span
    positive, negative = np.zeros(y.shape[1]), np.zeros(y.shape[1])
    samples = np.array([b.sample for b in breaks], dtype=np.int64)
    split_integrals(t, y, samples, np.array([b.time for b in breaks], dtype=float), len(breaks),
                    float(lo), float(hi), positive, negative)
    return positive, negative
