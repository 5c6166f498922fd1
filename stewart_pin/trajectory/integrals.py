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
    t, V, A = trajectory.times, trajectory.Xdot, trajectory.Xddot
    if len(t) < 3:
        return ()
    dA = np.abs(np.diff(A, axis=0))                       # (N-1, 6) change per interval
    pad = np.zeros((1, 6))
    neighbours = np.maximum(np.vstack([pad, dA[:-1]]), np.vstack([dA[1:], pad]))
    floor = 1e-9 * np.abs(A).max(axis=0)                  # rounding noise is no jump
    jump = (dA > JUMP_RATIO * neighbours) & (dA > floor)
    out = []
    for k in np.flatnonzero(jump.any(axis=1)):
        c = int(np.argmax(np.where(jump[k], dA[k], 0.0)))
        dt = t[k + 1] - t[k]
        left, right = A[k, c], A[k + 1, c]
        frac = ((V[k + 1, c] - V[k, c]) / dt - right) / (left - right)
        out.append(Break(int(k), float(t[k] + np.clip(frac, 0.0, 1.0) * dt)))
    return tuple(out)


def split_integral(times: np.ndarray, values: np.ndarray, breaks: tuple[Break, ...] = (),
                   span: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The time integrals of the positive and of the negative part of ``values``, over
    ``span`` = (start, end) s inside the samples (default: all of them).

    ``times`` (N,) s, increasing; ``values`` (N, L), piecewise smooth between the
    ``breaks`` (:func:`acceleration_breaks` of the trajectory they were sampled on; a
    sample on a break belongs to the piece after it). Each piece is integrated from
    break to break on the not-a-knot cubic spline through its own samples
    (``scipy.interpolate.CubicSpline``; a piece of one sample is constant), split at the
    spline's sign changes (found where the samples, or the break values, change sign;
    ``scipy.optimize.brentq``). Returns ``(positive, negative)`` (L,) each in the unit
    of ``values`` x s: ``positive >= 0 >= negative``, and their sum is the integral.

    ``span`` is how a long signal is integrated in chunks exactly: each chunk integrates
    from its first own sample to the next chunk's first, on splines through its samples
    and some context samples beyond (a cubic spline forgets a change k samples away to
    0.27^k), so the sum over the chunks equals the integral of the whole to rounding.
    """
    from scipy.interpolate import CubicSpline

    t = np.asarray(times, dtype=float)
    y = np.asarray(values, dtype=float)
    n, L = y.shape
    starts = [0] + [b.sample + 1 for b in breaks]
    ends = [b.sample for b in breaks] + [n - 1]
    limits = [t[0]] + [b.time for b in breaks] + [t[-1]]
    lo, hi = (t[0], t[-1]) if span is None else span
    positive, negative = np.zeros(L), np.zeros(L)
    columns = np.arange(L)
    for j, (s, e) in enumerate(zip(starts, ends)):
        a, b = max(limits[j], lo), min(limits[j + 1], hi)
        if b <= a:
            continue
        if e == s:  # one sample: constant over its sliver
            part = y[s] * (b - a)
            positive += np.maximum(part, 0.0)
            negative += np.minimum(part, 0.0)
            continue
        cubic = _Cubics(CubicSpline(t[s:e + 1], y[s:e + 1], axis=0))
        inside = slice(s + int(np.searchsorted(t[s:e + 1], a, "right")),
                       s + int(np.searchsorted(t[s:e + 1], b, "left")))
        pts = np.concatenate([[a], t[inside], [b]])
        vals = np.vstack([cubic.value(np.full(L, a), columns), y[inside], cubic.value(np.full(L, b), columns)])
        k, col = np.nonzero(vals[:-1] * vals[1:] < 0)  # a sign change in (pts[k], pts[k + 1])
        roots = cubic.roots(pts[k], pts[k + 1], col, vals[k, col])
        for c in range(L):
            nodes = np.unique(np.concatenate([[a, b], roots[col == c], pts[vals[:, c] == 0.0]]))
            part = np.diff(cubic.primitive(nodes, np.full(len(nodes), c)))
            positive[c] += part[part > 0].sum()
            negative[c] += part[part < 0].sum()
    return positive, negative


class _Cubics:
    """A piecewise cubic (a ``scipy.interpolate.CubicSpline`` of L columns) evaluated
    column-wise at many points at once: its value, its primitive from the first knot, and
    the roots in brackets; outside the knots the end pieces are extended (as the spline
    extrapolates). Faster than the spline's own calls for the few points the split
    integral needs per column (one numpy pass instead of one call per point)."""

    def __init__(self, spline):
        self.x, self.c = spline.x, spline.c          # (m,), (4, m - 1, L): c[0] d^3 + ... + c[3]
        full = self._integral(self.c, np.diff(self.x)[:, None])  # (m - 1, L) over each interval
        self.before = np.vstack([np.zeros((1, full.shape[1])), np.cumsum(full, axis=0)[:-1]])

    def _piece(self, x):
        i = np.clip(np.searchsorted(self.x, x, "right") - 1, 0, len(self.x) - 2)
        return i, x - self.x[i]

    @staticmethod
    def _integral(c, d):
        """Integral of the cubics of coefficients ``c`` (4, ...) from 0 to ``d``."""
        return (((c[0] / 4.0 * d + c[1] / 3.0) * d + c[2] / 2.0) * d + c[3]) * d

    def value(self, x, col):
        """The cubic at ``x`` (M,), column ``col`` (M,) each."""
        i, d = self._piece(x)
        c = self.c[:, i, col]
        return ((c[0] * d + c[1]) * d + c[2]) * d + c[3]

    def primitive(self, x, col):
        """Its integral from the first knot to ``x`` (M,), column ``col`` (M,)."""
        i, d = self._piece(x)
        return self.before[i, col] + self._integral(self.c[:, i, col], d)

    def roots(self, lo, hi, col, f_lo, steps: int = 50):
        """The root in each bracket [lo, hi] (M,) of column ``col`` (M,), ``f_lo`` (M,) the
        nonzero value at ``lo`` and of the other sign at ``hi``: bisection, ``steps``
        halvings (2^-50 of a sample interval). A bracket never straddles a knot (its ends
        are consecutive samples, or a break or span end and the next sample), so each
        bisects one cubic, picked once at the bracket's middle."""
        lo, hi, f_lo = (np.array(v, dtype=float) for v in (lo, hi, f_lo))
        i, _ = self._piece(0.5 * (lo + hi))
        c0, c1, c2, c3 = self.c[:, i, col]
        lo, hi = lo - self.x[i], hi - self.x[i]             # local coordinates of the piece
        s_lo = np.sign(f_lo)
        for _ in range(steps):
            mid = 0.5 * (lo + hi)
            right = np.sign(((c0 * mid + c1) * mid + c2) * mid + c3) == s_lo  # the root is in (mid, hi)
            lo, hi = np.where(right, mid, lo), np.where(right, hi, mid)
        return 0.5 * (lo + hi) + self.x[i]
