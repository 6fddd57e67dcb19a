"""Sphinx extension of the snnctrl docs: pages that come from the core's registries.

* ``{snnctrl-methods}``: the table of closed-loop methods, from ``snnctrl.methods()`` and
  ``snnctrl.method_info()``, with the CLI's default run and the FMU export's choices, so
  the documented ``--methods`` / ``--method`` lists are the registry's.
* A link from a page to a Markdown file of the repository outside docs/ (an example's
  README) becomes a download of that file, as MyST already does for every other file
  type, instead of a reference to a document that is not in the site.
* At ``builder-inited``, docs/scenarios.md is compared with what scripts/gen_scenarios.py
  renders from the core's field table; a difference is a warning (an error under ``-W``).
"""

import importlib.util
import os
import pathlib

from docutils import nodes
from docutils.statemachine import StringList
from sphinx import addnodes
from sphinx.transforms import SphinxTransform
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

ROOT = pathlib.Path(__file__).resolve().parents[2]
logger = logging.getLogger(__name__)


def _cell(text):
    return str(text).replace("|", "\\|")


def methods_table():
    """Markdown lines of the methods table, from the core's registry.

    Returns
    -------
    list of str
        A MyST (GitHub-flavoured) table, one row per method in registry order.
    """
    import snnctrl
    from snnctrl.fmu_export import FMU_METHODS
    from snnctrl.runner import CUSTOM_DEFAULT_METHODS, DEFAULT_METHODS

    lines = ["| method | label | what | estimator | architecture | spiking | `snnctrl run` default (presets) "
             "| `snnctrl run` default (custom plant) | FMU |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in snnctrl.methods():
        info = snnctrl.method_info(name)
        lines.append("| " + " | ".join([
            f"`{name}`", _cell(info.label), _cell(info.description), f"`{info.estimator}`",
            f"`{info.architecture}`", "yes" if info.spiking else "no",
            "yes" if name in DEFAULT_METHODS else "no", "yes" if name in CUSTOM_DEFAULT_METHODS else "no",
            "yes" if name in FMU_METHODS else "no"]) + " |")
    return lines


class MethodsTable(SphinxDirective):
    """``{snnctrl-methods}``: the registry's methods as a table (no arguments)."""

    has_content = False

    def run(self):
        container = nodes.container(classes=["snnctrl-methods"])
        self.state.nested_parse(StringList(methods_table(), source="snnctrl.methods()"), self.content_offset,
                                container)
        return container.children


class RepositoryFileLinks(SphinxTransform):
    """Links to Markdown files outside the source folder: downloads of the file."""

    default_priority = 100

    def apply(self, **kwargs):
        srcdir = pathlib.Path(self.env.srcdir).resolve()
        docdir = (srcdir / self.env.docname).parent
        for ref in list(self.document.findall(addnodes.pending_xref)):
            target = ref.get("reftarget", "")
            if ref.get("reftype") != "myst" or ref.get("refdomain") != "doc" or not os.path.isabs(target):
                continue
            path = pathlib.Path(target + ".md")
            if not path.is_file() or srcdir in path.resolve().parents:
                continue
            download = addnodes.download_reference(
                "", "", *ref.children, refdomain=None, reftype="myst", refdoc=self.env.docname,
                refexplicit=ref.get("refexplicit", False), reftarget=os.path.relpath(path, docdir),
                classes=ref.get("classes", []))
            ref.replace_self(download)


def check_scenarios_page(app):
    """Warn when docs/scenarios.md is not what scripts/gen_scenarios.py renders.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The running application.
    """
    spec = importlib.util.spec_from_file_location("gen_scenarios", ROOT / "scripts" / "gen_scenarios.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    page = pathlib.Path(app.srcdir) / "scenarios.md"
    if page.read_text(encoding="utf-8") != gen.render():
        logger.warning("docs/scenarios.md differs from the core's field table: run python scripts/gen_scenarios.py")


def setup(app):
    """Register the directive and the scenario-page check.

    Parameters
    ----------
    app : sphinx.application.Sphinx
        The running application.

    Returns
    -------
    dict
        Extension metadata.
    """
    app.add_directive("snnctrl-methods", MethodsTable)
    app.add_transform(RepositoryFileLinks)
    app.connect("builder-inited", check_scenarios_page)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
