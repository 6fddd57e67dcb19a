"""docs/scenarios.md is what docs/gen_scenarios.py writes from the core's field table."""

import importlib.util
import pathlib

DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs"


def test_scenarios_doc_matches_the_generator():
    spec = importlib.util.spec_from_file_location("gen_scenarios", DOCS / "gen_scenarios.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (DOCS / "scenarios.md").read_text(encoding="utf-8") == gen.render(), "run python docs/gen_scenarios.py"
