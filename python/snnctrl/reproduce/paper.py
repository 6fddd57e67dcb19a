"""The paper's published numbers and the report's discussion, read from package data.

``data/paper.toml`` holds Tables 3-5 and the qualitative claims; ``data/discussion.md``
the structural reasons why our numbers differ (the closing note's bullet list).
"""

import functools
import pathlib

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

_DATA = pathlib.Path(__file__).with_name("data")


@functools.lru_cache(maxsize=1)
def paper():
    """The paper's tables and claims.

    Returns
    -------
    dict
        ``tables`` (key -> ``title``, ``experiment``, ``values`` per method, optional
        ``spike_percent``) and ``claims`` (name -> value).
    """
    return tomllib.loads((_DATA / "paper.toml").read_text(encoding="utf-8"))


def claims():
    """The paper's qualitative claims.

    Returns
    -------
    dict
    """
    return paper()["claims"]


def discussion():
    """The bullets of ``data/discussion.md`` (one string per ``* `` item, lines joined).

    Returns
    -------
    list of str
    """
    items = []
    for line in (_DATA / "discussion.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("* "):
            items.append(line[2:].strip())
        elif line.strip() and items:
            items[-1] += " " + line.strip()
    return items
