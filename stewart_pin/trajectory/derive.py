r"""Velocities and accelerations of recorded poses, honestly.

A pose log without derivative columns needs its velocity and acceleration derived.
Differentiating amplifies measurement noise by ``(2 pi f)^2`` at frequency ``f``: a 500 Hz
log with 0.1 mm of noise gets accelerations of tens of m/s^2 from an interpolating spline.
Three ways, chosen by the user (:func:`derive`):

- ``"spline"``: the interpolating quintic B-spline (``scipy.interpolate.make_interp_spline``,
  k = 5, not-a-knot), its first and second derivatives. Exact for smooth data; for smooth
  motion sampled at step ``h`` the error is O(h^5) in velocity and O(h^4) in acceleration.
  It does not smooth: noise goes straight through, amplified.
- ``"smooth"`` with ``cutoff`` (Hz): a zero-phase Butterworth low-pass of order 4 run
  forwards and backwards (``scipy.signal.butter`` + ``filtfilt``), then the spline's derivatives of the smoothed positions. The combined
  magnitude response is ``1 / (1 + (f / cutoff)^8)``: -6 dB at ``cutoff``, 0.4 % down at
  half of it, no phase lag; the ends are extended by odd reflection over ten cutoff
  periods. Needs uniform sampling.
- ``"auto"`` (the default): ``"spline"`` when the log is clean; otherwise refuse
  (:class:`NoisyDerivativesError`) with the noise level, the motion's bandwidth and the
  ``cutoff`` to use. (A log with non-uniform times or fewer than 16 samples cannot be
  judged: the spline, as ``"spline"``.)

Noise estimate (:func:`noise_report`), per column: white measurement noise of standard
deviation ``sigma`` gives k-th differences of standard deviation ``sqrt(C(2k, k)) sigma``
(``sqrt(20) sigma`` for k = 3): the same ``sigma`` at every order, while a smooth
motion's k-th differences are ``h^k X^(k)``, smaller at every order when it is well
sampled. ``sigma`` is the smallest of the robust (median absolute deviation) estimates
from the 3rd to the 6th differences.
The log is noisy when that noise, differentiated twice at the motion's own bandwidth,
is not negligible: the spline's acceleration noise ``sigma (2 pi f_N)^2 / ...`` at the
Nyquist frequency ``f_N`` exceeds ``noise_tolerance`` (5 %) of the motion's acceleration
scale (the accelerations of the smoothed motion). The motion's bandwidth ``f_m`` is the
highest frequency at which the positions' amplitude spectrum stands 10x above the noise
floor; the suggested cutoff is ``2 f_m``, rounded up to two significant digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from ..errors import TrajectoryError

__all__ = ["Derive", "NoisyDerivativesError", "NoiseReport", "noise_report", "derive_spline",
           "derive_smooth", "derive", "overlap"]

Derive = Literal["auto", "spline", "smooth"]
SPLINE_DEGREE = 5
SPLINE_OVERLAP = 64  # samples; see overlap()
FILTER_ORDER = 4
NOISE_TOLERANCE = 0.05


class NoisyDerivativesError(TrajectoryError):
    """The derived accelerations would be mostly noise; the message says what to do."""


@dataclass(frozen=True)
class NoiseReport:
    """Per position column (6,): ``sigma`` the estimated white-noise standard deviation
    (m or rad); ``bandwidth`` (Hz) the motion's; ``acceleration_noise`` the noise an
    interpolating spline puts into the acceleration (m/s^2 or rad/s^2, estimate);
    ``acceleration_scale`` the motion's own (RMS of the smoothed acceleration);
    ``noisy`` (6,) bool; ``cutoff`` (Hz) the suggested ``--cutoff``."""

    sigma: np.ndarray
    bandwidth: np.ndarray
    acceleration_noise: np.ndarray
    acceleration_scale: np.ndarray
    noisy: np.ndarray
    cutoff: float


def _is_uniform(times: np.ndarray) -> bool:
    dt = np.diff(times)
    return bool(np.max(np.abs(dt - dt.mean())) <= 1e-6 * dt.mean())


def _uniform_step(times: np.ndarray, what: str) -> float:
    dt = np.diff(times)
    h = float(dt.mean())
    if not _is_uniform(times):
        raise TrajectoryError(f"{what}: needs uniformly sampled times (dt varies from "
                              f"{dt.min():.6g} to {dt.max():.6g} s)")
    return h


def derive_spline(times, X) -> tuple[np.ndarray, np.ndarray]:
    """(Xdot, Xddot) of the interpolating quintic spline of ``X`` (N, k), N >= 6."""
    from scipy.interpolate import make_interp_spline

    spline = make_interp_spline(np.asarray(times, dtype=float), np.asarray(X, dtype=float),
                                k=SPLINE_DEGREE, axis=0)
    return spline.derivative(1)(times), spline.derivative(2)(times)


def _butter(cutoff: float, h: float):
    """(b, a) of the Butterworth low-pass at ``cutoff`` Hz for sample step ``h`` s;
    TrajectoryError for a cutoff outside (0, Nyquist)."""
    from scipy import signal

    nyquist = 0.5 / h
    if not (isinstance(cutoff, (int, float)) and math.isfinite(cutoff) and 0 < cutoff < nyquist):
        raise TrajectoryError(f"cutoff: must be a frequency in (0, {nyquist:g}) Hz (below the "
                              f"Nyquist frequency of this log), got {cutoff!r}")
    return signal.butter(FILTER_ORDER, cutoff / nyquist)


def overlap(how: Derive, cutoff: float | None = None, step: float | None = None) -> int:
    """Samples of overlap on each side of a window of a log that make the derivatives
    derived on the window (by ``how``, ``cutoff`` Hz, sample step ``step`` s) equal those
    derived on the whole log to rounding, at the window's samples farther than that from
    its edges (what streaming a long log in chunks uses, :mod:`stewart_pin.trajectory.files`).

    Both derivations are global, but what happens at one sample fades with the distance:
    the interpolating quintic spline's response to a change at one knot decays by the
    root of largest modulus of the degree-5 Euler-Frobenius polynomial, 0.43 per sample
    (``SPLINE_OVERLAP`` = 64 samples: 0.43^64 ~ 1e-23); the low-pass's transient by the
    modulus ``r`` of its slowest pole per sample, so ``ln(1e-17) / ln(r)`` samples
    (about 16 / cutoff seconds), each pass; the spline then works on the smoothed values.
    """
    if how != "smooth":
        return SPLINE_OVERLAP
    _, a = _butter(cutoff, step)
    r = float(np.max(np.abs(np.roots(a))))
    return int(math.ceil(math.log(1e-17) / math.log(r))) + SPLINE_OVERLAP


def smooth(times, X, cutoff: float) -> np.ndarray:
    """``X`` (N, k) through the zero-phase Butterworth low-pass at ``cutoff`` Hz."""
    from scipy import signal

    h = _uniform_step(np.asarray(times, dtype=float), "derive smooth")
    b, a = _butter(cutoff, h)
    X = np.asarray(X, dtype=float)
    # odd extension over ten cutoff periods settles the filter before the data begins
    # (measured: 5x smaller end errors than Gustafsson's end conditions)
    padlen = min(len(X) - 1, int(10.0 / (cutoff * h)))
    return signal.filtfilt(b, a, X, axis=0, padtype="odd", padlen=padlen)


def derive_smooth(times, X, cutoff: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(X smoothed, Xdot, Xddot): the spline derivatives of the low-passed positions."""
    Xs = smooth(times, X, cutoff)
    return (Xs, *derive_spline(times, Xs))


def _nice_up(value: float) -> float:
    """``value`` rounded up to two significant digits."""
    e = math.floor(math.log10(value)) - 1
    return math.ceil(value / 10 ** e) * 10 ** e


def noise_report(times, X, tolerance: float = NOISE_TOLERANCE) -> NoiseReport:
    """How noisy the positions ``X`` (N, 6) are (module docstring). Uniform sampling."""
    t = np.asarray(times, dtype=float)
    X = np.asarray(X, dtype=float)
    h = _uniform_step(t, "noise estimate")
    n = len(t)
    sigma = np.full(X.shape[1], np.inf)
    for k in range(3, 7):  # white noise: the same estimate at every order; a motion: vanishing
        dk = np.diff(X, n=k, axis=0)
        mad = 1.4826 * np.median(np.abs(dk - np.median(dk, axis=0)), axis=0)
        sigma = np.minimum(sigma, mad / math.sqrt(math.comb(2 * k, k)))
    # amplitude spectrum of the detrended positions against the white-noise floor
    detrended = X - np.linspace(X[0], X[-1], n)
    spec = np.abs(np.fft.rfft(detrended * np.hanning(n)[:, None], axis=0)) / math.sqrt(np.sum(np.hanning(n) ** 2))
    freqs = np.fft.rfftfreq(n, h)
    floor = sigma  # white noise: its amplitude spectrum is sigma per bin (with this normalisation)
    above = spec > 10.0 * np.maximum(floor, 1e-15)
    bandwidth = np.array([freqs[np.flatnonzero(above[:, j])[-1]] if above[:, j].any() else freqs[1]
                          for j in range(X.shape[1])])
    cutoff = _nice_up(2.0 * max(float(bandwidth.max()), freqs[1]))
    cutoff = min(cutoff, 0.45 / h)
    _, _, acc = derive_smooth(t, X, cutoff)
    scale = np.sqrt(np.mean(acc ** 2, axis=0))
    # an interpolating spline passes the noise: its second derivative of white noise of
    # sigma at step h has a standard deviation of about sqrt(6 / 5) * ... ~ 2 sqrt(6) sigma / h^2
    acc_noise = 2.0 * math.sqrt(6.0) * sigma / h ** 2
    noisy = acc_noise > tolerance * np.maximum(scale, 1e-9)
    return NoiseReport(sigma, bandwidth, acc_noise, scale, noisy, float(cutoff))


_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")


def derive(times, X, how: Derive = "auto", cutoff: float | None = None, *, where: str = "trajectory"):
    """``(X, Xdot, Xddot)`` of recorded poses ``X`` (N, 6), by ``how`` (module docstring):
    ``"smooth"`` needs ``cutoff`` (Hz) and returns the smoothed poses; ``"auto"`` raises
    :class:`NoisyDerivativesError` naming the noisy columns, the noise and the cutoff to
    try when the log is noisy."""
    if how not in get_args(Derive):
        raise TrajectoryError(f"derive: must be one of {', '.join(get_args(Derive))}, got {how!r}")
    X = np.asarray(X, dtype=float)
    if how == "smooth":
        if cutoff is None:
            raise TrajectoryError(f"{where}: derive smooth needs a cutoff (Hz)")
        return derive_smooth(times, X, cutoff)
    if cutoff is not None:
        raise TrajectoryError(f"{where}: a cutoff goes with derive smooth, not {how}")
    if how == "auto" and len(X) >= 16 and _is_uniform(np.asarray(times, dtype=float)):  # the noise estimate needs a uniform step
        rep = noise_report(times, X)
        if rep.noisy.any():
            cols = [j for j in range(6) if rep.noisy[j]]
            unit = lambda j: "m" if j < 3 else "rad"  # noqa: E731
            noise = ", ".join(f"{_COLUMNS[j]} {rep.sigma[j]:.2g} {unit(j)}" for j in cols)
            raise NoisyDerivativesError(
                f"{where}: the positions are noisy ({noise}): derived accelerations would carry "
                f"~{max(rep.acceleration_noise[j] / max(rep.acceleration_scale[j], 1e-12) for j in cols):.0f}x "
                f"the motion's own; the motion's bandwidth is ~{rep.bandwidth.max():.2g} Hz: use "
                f"--derive smooth --cutoff {rep.cutoff:g} (or give the *_dot and *_ddot columns)")
    return (X, *derive_spline(times, X))
