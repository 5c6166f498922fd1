"""Command-line interface: ``stewart-pin <command> ...``.

A parser builder plus ``main(argv=None)``; each subcommand calls one library function.
Bad input of any kind exits with code 2 and one line on stderr, no traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Sequence

from .errors import StewartPinError

__all__ = ["main", "build_parser"]

EXIT_BAD_INPUT = 2


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2 (raised to main)
        raise _UsageError(f"{self.prog}: {message}")


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", "-c", default=None,
                   help="robot description (TOML path or built-in name; default: fum)")


def _add_trajectory_opts(p: argparse.ArgumentParser, required: bool = True, many: bool = False) -> None:
    kw = dict(nargs="+") if many else {}
    p.add_argument("--trajectory", "-t", required=required, **kw,
                   help="standard trajectory name (surge, sway, heave, roll, pitch, yaw) or CSV path")
    p.add_argument("--sample-rate", type=float, default=1000.0,
                   help="sample rate of standard trajectories (Hz, default 1000)")


# ------------------------------------------------------------------- subcommands
def _cmd_info(args) -> int:
    from .model import load
    from .report import robot_summary, format_summary

    print(format_summary(robot_summary(load(args.config))))
    return 0


def _cmd_urdf(args) -> int:
    from .model import load, write_robot_files

    robot = load(args.config, pwcs=False if args.no_pwcs else None,
                 platform_joint="euler" if args.euler else "floating")
    for path in write_robot_files(robot, args.out):
        print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="stewart-pin",
                     description="Kinematics, dynamics and weight-compensation design of "
                                 "Stewart platforms (Pinocchio-based).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("info", help="joints, leg lengths and stroke margins at home, masses")
    _add_config(p)
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("urdf", help="write the URDF, its loop-closure file and the MJCF")
    _add_config(p)
    p.add_argument("--out", "-o", required=True, help="URDF path (closures and .xml beside it)")
    p.add_argument("--no-pwcs", action="store_true", help="leave the pneumatic legs out")
    p.add_argument("--euler", action="store_true",
                   help="platform on the 6-joint Euler chain instead of a floating joint")
    p.set_defaults(func=_cmd_urdf)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``stewart-pin`` console script. Returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    warnings.simplefilter("default")
    _one_line_warnings()
    try:
        return int(args.func(args) or 0)
    except StewartPinError as exc:
        print(f"stewart-pin {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"stewart-pin {args.command}: interrupted", file=sys.stderr)
        return 130


def _one_line_warnings() -> None:
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"warning: {message}", file=sys.stderr)

    warnings.showwarning = show


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
