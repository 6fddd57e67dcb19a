"""Command-line interface: ``snnctrl <command> ...``.

Each sub-command lives in its own module under :mod:`snnctrl.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``func``.
"""

import argparse
import importlib
import sys

from .errors import ScenarioError, SimulationDiverged

#: Sub-command modules, in the order ``snnctrl --help`` lists them.
COMMANDS = ("run", "scenarios", "export_fmu", "reproduce")


def build_parser():
    """The ``argparse.ArgumentParser`` with every sub-command."""
    parser = argparse.ArgumentParser(
        prog="snnctrl",
        description="Concurrent estimation and control with spiking neural networks (SNN-LQR-MSIF).",
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"snnctrl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f".commands.{name}", __package__).register(sub)
    return parser


def main(argv=None):
    """Entry point of the ``snnctrl`` script.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ScenarioError, ValueError) as exc:
        print(f"snnctrl: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"snnctrl: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("snnctrl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
