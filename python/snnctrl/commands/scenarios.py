"""``snnctrl scenarios``: list, print or copy the presets, the example plants and the templates."""

import importlib.resources
import sys

from .destinations import writable_file
from ..errors import ScenarioError
from ..files import write_text
from ..presets import example_names, example_path, load_scenario, preset_names, preset_text

#: Templates ``--template`` writes (files of ``snnctrl/templates``).
TEMPLATES = ("custom",)


def register(sub):
    """Add the ``scenarios`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The CLI's sub-parsers.
    """
    p = sub.add_parser("scenarios", help="list, print or copy the preset scenarios, example plants and templates",
                       description="List the embedded preset scenarios (or with --plants the example plants), "
                                   "print one, or copy one to a file to edit it and pass it to 'snnctrl run'. "
                                   "'--template custom' writes a commented template for a plant of your own.")
    p.add_argument("name", nargs="?",
                   help="preset or example plant (plant:NAME, zoo:NAME) to print (omit to list them)")
    p.add_argument("--plants", action="store_true",
                   help="list the example plants (examples/plants and examples/zoo), loadable as plant:NAME, zoo:NAME")
    p.add_argument("--template", choices=TEMPLATES,
                   help="print (or --copy) a commented scenario template: 'custom' is a plant of your own")
    p.add_argument("--copy", metavar="FILE", help="write the TOML to FILE instead of printing it")
    p.add_argument("--force", action="store_true", help="with --copy: overwrite FILE if it exists")
    p.set_defaults(func=run)


def template_text(name):
    """The TOML text of a scenario template.

    Parameters
    ----------
    name : str
        One of :data:`TEMPLATES`.

    Returns
    -------
    str
    """
    if name not in TEMPLATES:
        raise ScenarioError(f"--template: unknown template {name!r} (known: {', '.join(TEMPLATES)})")
    return importlib.resources.files("snnctrl").joinpath("templates", f"{name}.toml").read_text(encoding="utf-8")


def _line(name, sc):
    return f"{name:26s} {sc.config['description']}  (nx={sc.nx}, nu={sc.nu}, nz={sc.nz}, dt={sc.dt}, steps={sc.steps})"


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
    if args.template and args.name:
        raise ValueError("--template: give either a scenario name or --template, not both")
    if args.name is None and not args.template:
        if args.copy:
            raise ValueError("--copy: give the scenario to copy (a preset, plant:NAME, zoo:NAME) or --template")
        if args.plants:
            for name in example_names():
                try:
                    print(_line(name, load_scenario(name)))
                except ScenarioError as exc:  # listed, with the reason the core refuses it
                    print(f"{name:26s} refused: {str(exc).split(': ', 1)[-1]}")
            return 0
        for name in preset_names():
            sc = load_scenario(name)
            print(f"{name:24s} {sc.config['description']}  (dt={sc.dt}, steps={sc.steps}, N={sc.N})")
        return 0
    if args.template:
        text = template_text(args.template)
    elif ":" in args.name:
        text = example_path(args.name).read_text(encoding="utf-8")
    else:
        text = preset_text(args.name)
    if args.copy:
        path = writable_file(args.copy, "--copy", overwrite=args.force)
        write_text(path, text)
        print(f"wrote {path}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0
