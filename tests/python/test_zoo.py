"""The plant zoo (examples/zoo/): every file valid and written by the rules, lqg stable on
the fast subset, the table script's rows well formed (failures as rows), the rescaling
transform exact for lqg, and the nonlinear cart-pole through the step-wise API and the FMU.

The spiking methods' ratios are not asserted here (the spike code is being redesigned);
only that every spiking run either finishes with finite numbers or reports its failure.
"""

import importlib.util
import json
import math
import pathlib

import numpy as np
import pytest

import snnctrl

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
ZOO_FILES = sorted((EXAMPLES / "zoo").glob("*.toml"))

#: Zoo files the core refuses today, with the reason (each an expected failure that must
#: start passing when the unit-independent checks land: strict xfail).
# Plants the core refuses when read (stem: reason); none since the Riccati solvers and the
# PBH test were made independent of units (docs/theory.md section 5).
REFUSED_TODAY = {}


#: Zoo files whose steady-state filter Riccati equation (the Kalman-Bucy CARE with the
#: sampled noise's density R dt) the core refuses in their own SI units. There were four
#: (precise sensors made C^T (R dt)^-1 C large, and an absolute imaginary-axis test caught
#: well-separated eigenvalues; docs/notes/zoo-baseline.md); none since the solver decides
#: by a relative residual on the balanced problem.
FILTER_CARE_REFUSED_TODAY = ()


def _module(name):
    """Import examples/<name>.py as a module."""
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


zt = _module("zoo_table")


def test_the_zoo_has_at_least_twelve_plants_and_the_fast_subset_exists():
    assert len(ZOO_FILES) >= 12
    stems = {p.stem for p in ZOO_FILES}
    assert set(zt.FAST) <= stems and set(REFUSED_TODAY) <= stems
    assert not set(zt.FAST) & set(REFUSED_TODAY)


@pytest.mark.parametrize("path", ZOO_FILES, ids=lambda p: p.stem)
def test_zoo_file_follows_the_rules(path):
    text = path.read_text(encoding="utf-8")
    header = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert text.startswith("#") and len(header) >= 3, "a comment header saying what the plant is"
    raw = tomllib.loads(text)
    assert raw["model"]["kind"] == "custom"
    assert raw["network"] == {"N": 400, "state_scale": "auto"}, "every other network key at its default"
    assert round(raw["simulation"]["t_final"] / raw["simulation"]["dt"]) <= 3000


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.xfail(
    reason=REFUSED_TODAY[p.stem], raises=snnctrl.ScenarioError, strict=True)) if p.stem in REFUSED_TODAY else p
    for p in ZOO_FILES], ids=lambda p: p.stem)
def test_zoo_file_loads_and_validates(path):
    sc = snnctrl.load_scenario(str(path))
    assert sc.name.startswith("zoo-") and sc.N == 400 and sc.state_scale.shape == (sc.nx,)


def test_the_zoo_covers_the_required_kinds():
    loaded = {p.stem: snnctrl.load_scenario(str(p)) for p in ZOO_FILES if p.stem not in REFUSED_TODAY}
    assert max(sc.nx for sc in loaded.values()) >= 12
    assert any(sc.B.shape[1] >= 2 and sc.C.shape[0] >= 2 for sc in loaded.values())  # MIMO
    eig = {k: np.linalg.eigvals(sc.A) for k, sc in loaded.items()}
    # stiff: time constants from ~1 ms to ~10 s in one plant
    assert any(np.max(np.abs(e.real)) >= 500 and np.min(np.abs(e.real)) <= 0.2 for e in eig.values())
    # an unstable mode seen only through a 1e-3 entry of C
    hid = loaded["hidden_unstable"]
    assert np.max(eig["hidden_unstable"].real) > 0 and np.any(np.isclose(np.abs(hid.C), 1e-3))
    # lightly damped modes at ~2 and ~9 rad/s, damping 0.005
    e = eig["flexible_spacecraft"]
    osc = e[np.abs(e.imag) > 0.1]
    assert np.allclose(sorted(set(np.round(np.abs(osc), 6))), [2.0, 9.0])
    assert np.allclose(-osc.real / np.abs(osc), 0.005)
    # large initial error: x0 over 1000 sensor noise levels
    far = loaded["rendezvous_far"]
    assert np.max(np.abs(far.C @ np.asarray(far.config["simulation"]["x0"]))) / math.sqrt(0.25) >= 1e3


@pytest.mark.parametrize("stem", zt.FAST)
def test_lqg_is_stable_on_the_fast_subset(stem):
    sc = snnctrl.load_scenario(str(EXAMPLES / "zoo" / f"{stem}.toml"))
    r = snnctrl.simulate(sc, "lqg", seed=0)
    assert r.diverged is None and np.all(np.isfinite(r.avg_abs_state))
    assert np.max(np.linalg.eigvals(sc.A - sc.B @ r.lqr_gain).real) < 0
    # the loop settles: the late window is not larger than the early one
    k = r.x.shape[0] // 4
    assert np.all(np.mean(np.abs(r.x[-k:]), axis=0) <= np.mean(np.abs(r.x[:k]), axis=0) + 1e-12)


def _check_rows(rows, methods, seeds):
    """Every row well formed: finished seeds with finite numbers, the rest reported."""
    for r in rows:
        assert r["method"] in ["lqg"] + methods
        assert r["seeds"] == list(range(seeds))
        assert len(r["seeds_ok"]) + len({f["seed"] for f in r["failures"]}) >= seeds
        for f in r["failures"]:
            assert f["kind"] in ("refused", "divergence", "spike cap", "error", "lqg failed") and f["message"]
        if r["seeds_ok"]:
            assert len(r["ratio"]) == r["n"] and all(math.isfinite(v) and v > 0 for v in r["ratio"])
            assert r["worst"] == max(r["ratio"]) and r["ms_per_step"] > 0
            if r["method"] == "lqg":
                assert np.allclose(r["ratio"], 1.0)
            if r["method"].startswith("snn"):
                assert 0 < r["spike_share"] < 1 and r["spikes_per_step"] > 0
                assert r["worst_step_spikes"] >= r["spikes_per_step"]
                assert math.isclose(r["spike_share"] * 400, r["spikes_per_step"], rel_tol=1e-9)
        else:
            assert r["ratio"] is None and r["failures"]


def test_the_table_script_on_the_fast_subset(tmp_path, capsys):
    out = tmp_path / "zoo.json"
    zt.main(["--subset", "fast", "--seeds", "2", "--json", str(out), "--quiet"])
    text = capsys.readouterr().out
    res = json.loads(out.read_text())
    rows = res["rows"]
    assert {r["file"] for r in rows} == {str(EXAMPLES / "zoo" / f"{s}.toml") for s in zt.FAST}
    assert [r["method"] for r in rows] == ["lqg", "snn-lqg"] * len(zt.FAST)
    _check_rows(rows, ["snn-lqg"], 2)
    assert all(r["seeds_ok"] == [0, 1] for r in rows if r["method"] == "lqg")
    main_table, *_, design = text.split("\n\n")[:-1]  # the rows, then the Riccati table, then the summary
    table = [ln for ln in main_table.splitlines() if ln.startswith("| zoo-")]
    assert len(table) == len(rows) and all(ln.count("|") == 12 for ln in table)
    assert [ln for ln in design.splitlines() if ln.startswith("| zoo-")][0].count("|") == 4
    assert len(res["design"]) == len(zt.FAST)


def test_failures_become_rows_never_exceptions(tmp_path):
    # a refused plant (today's pneumatic cylinder, or any invalid file) ...
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "zoo-bad"\n[model]\nkind = "custom"\nA = [[1.0]]\nB = [0.0]\nC = [1.0]\n')
    rows, check = zt.plant_rows(bad, ["snn-lqg"], [0, 1], rescaled=True)
    assert [r["plant"] for r in rows] == ["zoo-bad"] * 2 + ["zoo-bad (rescaled)"] * 2 and check["original_refused"]
    assert all(r["ratio"] is None and [f["kind"] for f in r["failures"]] == ["refused"] * 2 for r in rows)
    assert check["rescaled_refused"] and check["failures"][0]["kind"] == "refused"
    assert "rescaled: refused too" in zt.markdown(rows, [check])
    # ... a runaway network (spike cap) and a diverging loop
    sc = snnctrl.load_scenario(str(EXAMPLES / "zoo" / "dc_motor_load.toml"))
    capped = sc.with_overrides({"network.max_spikes_per_step": 1})
    rows, _ = zt.scenario_rows(capped, ["snn-lqg"], [0])
    assert rows[1]["failures"][0]["kind"] == "spike cap" and rows[1]["ratio"] is None
    bounded = sc.with_overrides({"simulation.divergence_limit": 1e-3})  # |x0| = 1 is already beyond it
    rows, _ = zt.scenario_rows(bounded, ["snn-lqg"], [0, 1])
    assert [[f["kind"] for f in r["failures"]] for r in rows] == [["divergence"] * 2] * 2
    assert all(r["ratio"] is None and "divergence_limit" in r["failures"][0]["message"] for r in rows)
    assert zt._seed_ranges([7, 0, 1, 2, 3, 5, 6]) == "0-3, 5-7" and zt._seed_ranges([4, 9, 8]) == "4, 8, 9"
    assert "seeds 0, 1 (first at step 0)" in zt._failure_text(rows[0]["failures"])
    assert "|" not in zt._failure_text(rows[0]["failures"] + [{"seed": 1, "kind": "error", "step": None,
                                                               "message": "a | b"}])


def test_rescaling_moves_lqg_by_exactly_T():
    sc = snnctrl.load_scenario(str(EXAMPLES / "zoo" / "aircraft_pitch.toml"))
    T = zt.scaling(sc.nx)
    assert T[0] == 1e3 and T[-1] == 1e-3
    sc2 = zt.rescale_scenario(sc, T)
    assert np.allclose(sc2.A, np.diag(T) @ sc.A @ np.diag(1 / T)) and np.allclose(sc2.C, sc.C @ np.diag(1 / T))
    for seed in (0, 3):
        a, b = snnctrl.simulate(sc, "lqg", seed=seed), snnctrl.simulate(sc2, "lqg", seed=seed)
        scale = np.max(np.abs(T * a.x), axis=0)
        assert np.max(np.abs(b.x - T * a.x) / scale) < 1e-8
        assert np.max(np.abs(b.u - a.u)) <= 1e-8 * np.max(np.abs(a.u))
    rows, check = zt.plant_rows(EXAMPLES / "zoo" / "aircraft_pitch.toml", ["snn-lqg"], [0], rescaled=True)
    assert check["unchanged"] and check["max_traj_change"] < 1e-8
    assert [r["plant"] for r in rows] == ["zoo-aircraft-pitch"] * 2 + ["zoo-aircraft-pitch (rescaled)"] * 2
    with pytest.raises(ValueError, match="positive"):
        zt.rescale_scenario(sc, [1.0, -1.0, 1.0])


def test_the_rescaling_check_sees_a_change():
    # the check compares with T x: a wrong T must be reported as a change
    sc = snnctrl.load_scenario(str(EXAMPLES / "zoo" / "thermal_two_zone.toml"))
    T = zt.scaling(sc.nx)
    base = {0: zt.run_seed(sc, "lqg", 0, keep_x=True)}
    check = zt.rescale_check(zt.rescale_scenario(sc, T), base, [0], 2 * T)
    assert not check["unchanged"] and check["max_rel_change"] == pytest.approx(0.5, rel=1e-6)


def test_the_nonlinear_cartpole_through_stepwise_and_fmu():
    pytest.importorskip("fmpy")
    nl = _module("zoo_nonlinear")
    res = nl.compare(["snn-lqg"], seeds=1, fmu=True, t_final=4.0)
    rows = {(r["path"], r["method"]): r for r in res["rows"]}
    assert set(rows) == {("stepwise", "lqg"), ("stepwise", "snn-lqg"), ("fmu", "lqg"), ("fmu", "snn-lqg")}
    lqg = rows[("stepwise", "lqg")]
    assert not lqg["failures"] and lqg["ratio"] == [1.0] * 4 and lqg["avg_abs"][2] < 0.05
    snn = rows[("stepwise", "snn-lqg")]
    assert snn["failures"] or (all(math.isfinite(v) for v in snn["ratio"]) and snn["spikes_per_step"] > 0)
    # the FMU and the step-wise API are the same core: the same trajectories
    assert res["fmu_vs_stepwise"]["lqg"] <= 1e-12 and res["fmu_vs_stepwise"]["snn-lqg"] <= 1e-12
    assert rows[("fmu", "snn-lqg")]["spikes_per_step"] == snn["spikes_per_step"]
    A, B = nl.linearisation()
    x, eps = np.array([0.0, 0.0, 0.0, 0.0]), 1e-6
    J = np.column_stack([(nl.cartpole_rhs(x + eps * e, 0.0) - nl.cartpole_rhs(x - eps * e, 0.0)) / (2 * eps)
                         for e in np.eye(4)])
    assert np.allclose(J, A, atol=1e-8)
    assert np.allclose((nl.cartpole_rhs(x, eps) - nl.cartpole_rhs(x, -eps)) / (2 * eps), B[:, 0], atol=1e-8)


@pytest.mark.parametrize("name", ["zoo_table", "zoo_nonlinear"])
def test_every_function_of_the_zoo_scripts_has_a_numpydoc_docstring(name):
    import inspect

    mod = _module(name)
    objs = [(n, o) for n, o in vars(mod).items() if inspect.isfunction(o) and o.__module__ == mod.__name__]
    for cname, cls in vars(mod).items():
        if inspect.isclass(cls) and cls.__module__ == mod.__name__:
            objs.append((cname, cls))
            objs += [(f"{cname}.{n}", o) for n, o in vars(cls).items() if inspect.isfunction(o) and n != "__init__"]
            objs.append((f"{cname}.__init__ (class docstring)", cls.__init__))
    assert len(objs) > 5
    for qual, obj in objs:
        doc = inspect.getdoc(vars(mod)[qual.split(".")[0]] if qual.endswith("(class docstring)") else obj)
        assert doc, f"{name}.{qual} has no docstring"
        if inspect.isclass(obj):
            continue
        params = [p for p in inspect.signature(obj).parameters if p not in ("self", "cls") and not p.startswith("*")]
        if params:
            assert "Parameters\n----------" in doc, f"{name}.{qual}: no Parameters section"
        for p in params:
            assert f"{p} :" in doc or f"{p}," in doc or f", {p}" in doc, f"{name}.{qual}: parameter '{p}' undocumented"


def test_the_pneumatic_cylinder_runs_in_mm_and_kpa():
    # refused in m and Pa today (REFUSED_TODAY); T = diag(1e3, 1, 1e-3) makes it mm, m/s, kPa
    path = EXAMPLES / "zoo" / "pneumatic_cylinder.toml"
    rows, check = zt.plant_rows(path, ["snn-lqg"], [0], rescaled=True)
    assert check["T"] == [1e3, 1.0, 1e-3] and not check["rescaled_refused"]
    lqg = [r for r in rows if r["plant"].endswith("(rescaled)") and r["method"] == "lqg"][0]
    assert lqg["seeds_ok"] == [0] and not lqg["failures"]
    _check_rows(rows, ["snn-lqg"], 1)


def test_riccati_checks_name_the_refused_equation():
    sc = snnctrl.load_scenario(str(EXAMPLES / "zoo" / "dc_motor_load.toml"))
    assert zt.riccati_checks(sc) == {"filter": None, "lqr": None}
    # no process noise on the marginal (integrator) mode: no stabilising filter solution exists
    # "auto" cannot size its spikes for a filter without a steady state, and says so
    with pytest.raises(snnctrl.ScenarioError, match="network.state_scale"):
        sc.with_overrides({"noise.Q": 0.0})
    noiseless = zt.riccati_checks(sc.with_overrides({"noise.Q": 0.0, "network.state_scale": None}))
    assert noiseless["lqr"] is None and "no stabilising" in noiseless["filter"]
    row = zt.design_row(EXAMPLES / "zoo" / "dc_motor_load.toml", rescaled=True)
    assert row["own"] == row["rescaled"] == {"filter": None, "lqr": None}
    text = zt.markdown([], design=[row])
    assert "| zoo-dc-motor-load | ok | ok | ok | ok |" in text


@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.xfail(
    reason="the core's imaginary-axis test refuses this filter CARE in SI units today", strict=True))
    if p.stem in FILTER_CARE_REFUSED_TODAY else p for p in ZOO_FILES if p.stem not in REFUSED_TODAY],
    ids=lambda p: p.stem)
def test_the_filter_riccati_equation_behind_auto_coordinates_is_solved(path):
    sc = snnctrl.load_scenario(str(path))
    assert zt.riccati_checks(sc) == {"filter": None, "lqr": None}


def test_the_nonlinear_loop_reports_a_refused_controller(monkeypatch):
    nl = _module("zoo_nonlinear")

    def refuse(*args, **kwargs):
        raise ValueError("Q: the Hamiltonian has eigenvalues on the imaginary axis")

    monkeypatch.setattr(nl.snnctrl, "Controller", refuse)
    res = nl.compare(["snn-lqg"], seeds=2, fmu=False, t_final=1.0)
    assert all(r["ratio"] is None and len(r["failures"]) == 2 for r in res["rows"])
    assert "controller refused: ValueError: Q: the Hamiltonian" in res["rows"][1]["failures"][0][1]
    assert "seed 0: controller refused" in nl.markdown(res)
