"""``snnctrl scenarios``: list, print or copy the embedded preset scenarios."""

import sys

from .destinations import writable_file
from ..files import write_text
from ..presets import load_scenario, preset_names, preset_text


def register(sub):
    """Add the ``scenarios`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The CLI's sub-parsers.
    """
    p = sub.add_parser("scenarios", help="list, print or copy the preset scenarios",
                       description="List the embedded preset scenarios, print one, or copy one to a file "
                                   "to edit it and pass it to 'snnctrl run'.")
    p.add_argument("name", nargs="?", help="preset to print (omit to list them all)")
    p.add_argument("--copy", metavar="FILE", help="write the preset's TOML to FILE instead of printing it")
    p.add_argument("--force", action="store_true", help="with --copy: overwrite FILE if it exists")
    p.set_defaults(func=run)


def run(args):
    """Execute ``snnctrl scenarios``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        Exit status.
    """
    if args.name is None:
        for name in preset_names():
            sc = load_scenario(name)
            print(f"{name:24s} {sc.config['description']}  (dt={sc.dt}, steps={sc.steps}, N={sc.N})")
        return 0
    text = preset_text(args.name)
    if args.copy:
        path = writable_file(args.copy, "--copy", overwrite=args.force)
        write_text(path, text)
        print(f"wrote {path}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0
