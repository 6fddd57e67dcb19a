"""Sphinx configuration of the snnctrl documentation (build: bash scripts/build-docs.sh)."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "_ext"))

import snnctrl  # noqa: E402  (the installed package: autodoc and the registries read it)

project = "snnctrl"
author = "the snnctrl authors"
copyright = "the snnctrl authors"  # noqa: A001
release = version = snnctrl.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "snnctrl_docs",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# docs/notes/ (the developers' lab notebook) is built as its own section, after the user
# pages; docs/figures/ holds images only.
exclude_patterns = ["_build", "figures/**", "_ext/**"]

myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3

autosummary_generate = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

html_theme = "furo"
html_title = f"snnctrl {release}"
