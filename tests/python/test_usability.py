"""Issue 32: scenarios that round-trip through TOML, the example plants by name, the custom
template, [names] with units, the defaults for custom plants and the "did you mean" messages."""

import json
import pathlib
import zipfile

import numpy as np
import pytest

import snnctrl
from snnctrl import _core
from snnctrl.cli import main
from snnctrl.errors import ScenarioError
from snnctrl.runner import format_table, parse_methods

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples" / "plants").glob("*.toml")) + sorted((ROOT / "examples" / "zoo").glob("*.toml"))


def pendulum(**extra):
    control = pytest.importorskip("control")
    sys = control.ss([[0.0, 1.0], [9.81, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0)
    return snnctrl.Scenario.from_system(sys, dt=0.01, t_final=1.0, t_avg=0.5, x0=[0.1, 0.0], P0=[1e-3, 1e-3],
                                        Q=[1e-6, 1e-3], R=[1e-4], Qc=[10.0, 1.0], Rc=[1.0], name="pendulum",
                                        overrides={"network.N": 60, **extra})


# --- 2. round trip -------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(snnctrl.preset_names()) + [str(p) for p in EXAMPLES])
def test_save_and_load_give_the_same_scenario_bit_for_bit(name, tmp_path):
    try:
        sc = snnctrl.load_scenario(name)
    except ScenarioError as exc:  # a zoo plant the core refuses today (test_zoo.py lists them)
        pytest.skip(f"refused by the core: {exc}")
    back = snnctrl.load_scenario(sc.save(tmp_path / "p.toml"))
    assert back.to_text() == sc.to_text()
    assert back.config == sc.config
    full = snnctrl.Scenario.from_toml(sc.to_toml(defaults=True))
    assert full.to_text() == sc.to_text()
    a, b = snnctrl.simulate(sc, "lqg", seed=1), snnctrl.simulate(back, "lqg", seed=1)
    for key in ("x", "x_hat", "u", "z"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))


def test_to_toml_keeps_awkward_floats_strings_and_lists_of_tables(tmp_path):
    sc = snnctrl.load_scenario("workbench").with_overrides({
        "name": 'a "quoted" \\ name', "simulation.x0": [0.1 + 0.2, -0.0], "network.lambda": 1e-300,
        "faults.outliers": [{"t": 1.0, "factor": 1 / 3}], "faults.silencing": [{"t": 2.0, "neurons": [0, 5]}],
        "network.state_scale": "auto", "names.states": ["x, position (m)", "v (m/s)"]})
    back = snnctrl.load_scenario(sc.save(tmp_path / "odd.toml"))
    assert back.to_text() == sc.to_text() and back.name == 'a "quoted" \\ name'
    assert repr(back.config["simulation"]["x0"][1]) == "-0.0"
    with pytest.raises(ScenarioError, match="path: must end in .toml"):
        sc.save(tmp_path / "odd.txt")


def test_from_system_saved_runs_and_exports_through_the_cli(tmp_path, capsys):
    path = pendulum().save(tmp_path / "p.toml")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-figures", "--quiet"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert list(summary["methods"]) == ["lqg", "snn-lqg", "snn-kf+lqr"]  # the custom-plant default
    fmu = tmp_path / "x.fmu"
    assert main(["export-fmu", str(path), "-o", str(fmu)]) == 0
    with zipfile.ZipFile(fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
        assert snnctrl.Scenario.from_toml(str(path)).to_text() == zf.read("resources/scenario.txt").decode()
    assert "snn-lqg controller" in xml  # export-fmu's default for a custom plant


def test_template_custom_is_a_commented_custom_plant_that_runs(tmp_path, capsys):
    assert main(["scenarios", "--template", "custom"]) == 0
    text = capsys.readouterr().out
    assert 'kind = "custom"' in text and text.count("#") > 10
    path = tmp_path / "mine.toml"
    assert main(["scenarios", "--template", "custom", "--copy", str(path)]) == 0
    sc = snnctrl.load_scenario(path)
    assert sc.kind == "custom" and sc.nx == 2 and sc.state_names == ["angle (rad)", "rate (rad/s)"]
    assert main(["scenarios", "--template", "custom", "--copy", str(path)]) == 2  # exists, no --force


def test_example_plants_load_by_name_and_are_listed(capsys):
    names = snnctrl.example_names()
    assert "plant:cartpole" in names and "zoo:mass_chain12" in names
    assert len(names) == len(EXAMPLES)
    sc = snnctrl.load_scenario("plant:cartpole")
    assert sc.to_text() == snnctrl.load_scenario(ROOT / "examples" / "plants" / "cartpole.toml").to_text()
    assert snnctrl.load_scenario("zoo:mass_chain12").nx == 12
    assert main(["scenarios", "--plants"]) == 0
    out = capsys.readouterr().out
    assert "plant:cartpole" in out and "zoo:mass_chain12" in out
    assert main(["scenarios", "zoo:maglev_ball"]) == 0
    assert 'kind = "custom"' in capsys.readouterr().out
    with pytest.raises(ScenarioError, match="did you mean 'plant:cartpole'"):
        snnctrl.load_scenario("plant:cartpol")


def test_example_plants_are_installed_with_the_package():
    """The build installs examples/ next to the extension (CMake install(DIRECTORY)), every file."""
    installed = pathlib.Path(_core.__file__).resolve().parent / "examples"
    assert sorted(p.name for p in installed.glob("*/*.toml")) == sorted(p.name for p in EXAMPLES)
    assert snnctrl.presets.examples_dir() in (installed, ROOT / "examples")


# --- 3. names and units -------------------------------------------------------------------

def test_names_are_validated_kept_in_the_text_and_used(tmp_path):
    sc = pendulum(**{"names.states": ["angle (rad)", "rate (rad/s)"], "names.inputs": ["torque (N m)"],
                     "names.outputs": ["angle sensor (rad)"]})
    assert 'names.states 2 "angle (rad)" "rate (rad/s)"' in sc.to_text()
    assert _core.Scenario.from_text(sc.to_text()).state_names == ["angle (rad)", "rate (rad/s)"]
    assert "names." not in snnctrl.load_scenario("workbench").to_text()  # unchanged without names
    with pytest.raises(ScenarioError, match=r"names\.states: expected 2 names \(one per state\), got 1"):
        sc.with_overrides({"names.states": ["angle"]})
    with pytest.raises(ScenarioError, match=r"names\.inputs: expected a string"):
        sc.with_overrides({"names.inputs": [1.0]})
    with pytest.raises(ScenarioError, match=r"names\.outputs: contains a control character"):
        sc.with_overrides({"names.outputs": ["a\nb"]})
    results = {"lqg": snnctrl.simulate(sc, "lqg", seed=0)}
    table = format_table(sc, results)
    assert "angle (rad)" in table and "rate (rad/s)" in table and "control effort" in table
    assert "delta-v" not in table
    snnctrl.runner.save_outputs(tmp_path, sc, 0, results, figures=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["names"] == {"states": ["angle (rad)", "rate (rad/s)"], "inputs": ["torque (N m)"],
                                "outputs": ["angle sensor (rad)"]}
    assert "control_effort_total" in summary["methods"]["lqg"] and "delta_v" not in summary["methods"]["lqg"]
    assert snnctrl.labels.state_axis_labels(sc) == ["angle (rad)", "rate (rad/s)"]
    xml = _core.fmu_model_description("controller", sc._core, "snn-lqg", 0, "{0}", 2, "0")
    assert "element 2: rate (rad/s)" in xml and "element 1: torque (N m)" in xml
    xml3 = _core.fmu_model_description("controller", sc._core, "snn-lqg", 0, "{0}", 3, "0")
    assert "elements: angle (rad), rate (rad/s)" in xml3


def test_the_orbit_model_keeps_delta_v(short_rendezvous, tmp_path):
    results = {"lqg": snnctrl.simulate(short_rendezvous, "lqg", seed=0)}
    assert "delta-v" in format_table(short_rendezvous, results)
    snnctrl.runner.save_outputs(tmp_path, short_rendezvous, 0, results, figures=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "delta_v_total" in summary["methods"]["lqg"]
    assert summary["names"]["states"][0] == "x (m)"


# --- 5. defaults ---------------------------------------------------------------------------

def test_default_methods_per_model_kind():
    assert parse_methods(None, snnctrl.load_scenario("plant:cartpole")) == ["lqg", "snn-lqg", "snn-kf+lqr"]
    assert parse_methods(None, snnctrl.load_scenario("workbench")) == list(snnctrl.runner.DEFAULT_METHODS)
    assert snnctrl.runner.default_fmu_method(snnctrl.load_scenario("plant:cartpole")) == "snn-lqg"
    assert snnctrl.runner.default_fmu_method(snnctrl.load_scenario("rendezvous")) == "snn-lqr-msif"


# --- 7. errors -----------------------------------------------------------------------------

def test_did_you_mean_for_keys_choices_presets_and_methods():
    wb = snnctrl.load_scenario("workbench")
    with pytest.raises(ScenarioError, match=r"simulation\.N: did you mean 'network\.N' \(in \[network\]\)\?") as e:
        snnctrl.Scenario({**wb.config, "simulation": {**wb.config["simulation"], "N": 5}})
    assert "spike_mode" not in str(e.value) and "docs/scenarios.md" in str(e.value)  # the section's keys only
    with pytest.raises(ScenarioError, match=r"network\.spike_mode: did you mean 'impulse'\? 'Impulse' is not one of"):
        wb.with_overrides({"network.spike_mode": "Impulse"})
    with pytest.raises(ScenarioError, match=r"faults\.outliers\[0\]\.facter: did you mean 'factor'\?"):
        wb.with_overrides({"faults.outliers": [{"t": 1.0, "facter": 2.0}]})
    with pytest.raises(ScenarioError, match=r"override 'network\.n': did you mean 'network\.N'\?") as e:
        wb.with_overrides({"network.n": 5})
    assert "simulation.dt" not in str(e.value)  # no dump of every key
    with pytest.raises(ScenarioError, match=r"override 'simulaton\.dt': did you mean 'simulation\.dt'\?"):
        wb.with_overrides({"simulaton.dt": 0.1})
    with pytest.raises(ScenarioError, match=r"workbnech: did you mean 'workbench'\?"):
        snnctrl.load_scenario("workbnech")
    with pytest.raises(ScenarioError, match=r"name: did you mean 'rendezvous'\? unknown preset"):
        snnctrl.preset_text("rendevous")
    with pytest.raises(ValueError, match=r"method: did you mean 'snn-lqg'\? unknown method 'snn-lqq'"):
        snnctrl.simulate(wb, "snn-lqq")
    with pytest.raises(ValueError, match=r"--methods: did you mean 'lqr-msif'\?"):
        parse_methods("lqg,lqr-msf")
    assert _core.suggest("zzzzzz", ["lqg", "snn-lqg"]) == ""


def test_method_names_are_case_insensitive(capsys, tmp_path):
    wb = snnctrl.load_scenario("workbench").with_overrides({"simulation.t_final": 1.0, "simulation.t_avg": 0.0})
    r = snnctrl.simulate(wb, "LQG")
    assert r.method == "lqg"
    np.testing.assert_array_equal(r.x, snnctrl.simulate(wb, "lqg").x)
    assert snnctrl.method_info("SNN-LQG").name == "snn-lqg"
    assert snnctrl.Controller(wb, "Snn-Lqg").method == "snn-lqg"
    assert parse_methods("LQG,snn-LQG,lqg") == ["lqg", "snn-lqg"]
    path = wb.save(tmp_path / "wb.toml")
    assert main(["run", str(path), "--methods", "LQG", "--out", str(tmp_path / "o"), "--no-figures", "--quiet"]) == 0
    assert list(json.loads((tmp_path / "o" / "summary.json").read_text())["methods"]) == ["lqg"]
    assert main(["export-fmu", str(path), "--method", "LQG", "-o", str(tmp_path / "c.fmu")]) == 0
    with zipfile.ZipFile(tmp_path / "c.fmu") as zf:
        assert "lqg controller" in zf.read("modelDescription.xml").decode()
    assert main(["export-fmu", str(path), "--method", "lqgg", "-o", str(tmp_path / "d.fmu")]) == 2
    assert "--method: did you mean 'lqg'?" in capsys.readouterr().err
