"""Every Python snippet of the README and docs/ runs as written.

The snippets of one file run in order, in one namespace and one fresh folder, so a
later snippet may use what an earlier one made (the FMU guide exports, then imports).
"""

import os
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def snippets(path):
    return FENCE.findall(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("doc", [d for d in DOCS if snippets(d)], ids=lambda d: d.name)
def test_python_snippets_run_as_written(doc, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__main__"}
    for i, code in enumerate(snippets(doc)):
        try:
            exec(compile(code, f"{doc.name}[python snippet {i + 1}]", "exec"), namespace)
        except Exception as exc:  # noqa: BLE001 - the message names the snippet
            pytest.fail(f"{doc.name}, Python snippet {i + 1} fails: {type(exc).__name__}: {exc}")
    assert os.getcwd() == str(tmp_path)
