"""Print the requirements of one optional-dependency extra of pyproject.toml, one a line.

``python scripts/extra_requirements.py docs`` lets a script install an extra's tools
(sphinx, ruff) without reinstalling the package itself.
"""

import pathlib
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main(argv):
    """Print the extra's requirements.

    Parameters
    ----------
    argv : list of str
        One extra's name.

    Returns
    -------
    int
        Exit status: 2 for an unknown extra.
    """
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["optional-dependencies"]
    if len(argv) != 1 or argv[0] not in extras:
        print(f"usage: extra_requirements.py EXTRA (one of {', '.join(extras)})", file=sys.stderr)
        return 2
    print("\n".join(extras[argv[0]]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
