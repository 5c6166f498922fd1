"""Exceptions of stewart-pin.

Every error a user can cause derives from :class:`StewartPinError`; its message is one
line that names the field, leg, sample or limit at fault and what is allowed. The CLI
prints that line and exits with code 2.
"""

from __future__ import annotations

__all__ = [
    "StewartPinError",
    "ConfigError",
    "TrajectoryError",
    "KinematicsError",
    "ModelError",
    "OptimizationError",
]


class StewartPinError(Exception):
    """Base class of all errors caused by bad input."""


class ConfigError(StewartPinError, ValueError):
    """A robot description (TOML file or dict) is invalid."""


class TrajectoryError(StewartPinError, ValueError):
    """A trajectory (CSV file, name or arrays) is invalid."""


class KinematicsError(StewartPinError, ValueError):
    """A pose is outside the stroke, singular, or forward kinematics did not converge."""


class ModelError(StewartPinError, RuntimeError):
    """The generated Pinocchio model failed its post-load verification."""


class OptimizationError(StewartPinError, ValueError):
    """Bad optimizer settings, or a corrupt or mismatched checkpoint."""
