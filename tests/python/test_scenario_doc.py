"""docs/scenarios.md is what scripts/gen_scenarios.py writes from the core's field table."""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def test_scenarios_doc_matches_the_generator():
    spec = importlib.util.spec_from_file_location("gen_scenarios", ROOT / "scripts" / "gen_scenarios.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (DOCS / "scenarios.md").read_text(encoding="utf-8") == gen.render(), "run python scripts/gen_scenarios.py"
