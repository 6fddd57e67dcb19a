"""The sub-commands of ``snnctrl``, one module each (see :mod:`snnctrl.cli`)."""


def add_scenario_argument(parser):
    """Add the positional ``SCENARIO_OR_TOML`` argument every scenario command takes.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser.
    """
    parser.add_argument("scenario", metavar="SCENARIO_OR_TOML",
                        help="a preset name (see 'snnctrl scenarios') or a path to a scenario TOML file")
