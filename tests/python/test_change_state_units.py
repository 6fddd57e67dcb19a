"""snnctrl.change_state_units: the same custom scenario in other state units runs the same
closed loop (x' = T x), and what it cannot transform it refuses."""

import pathlib

import numpy as np
import pytest

import snnctrl
from stiff_plants import PLANTS

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "plants"


def plant(name):
    if name in PLANTS:
        return snnctrl.Scenario(PLANTS[name]())
    return snnctrl.load_scenario(str(EXAMPLES / f"{name}.toml"))


def assert_scaled(new, old, t, rtol, what):
    """new = old * T, state by state, relative to that state's largest |value|."""
    for i in range(old.shape[1]):
        scale = np.abs(old[:, i]).max() * t[i]
        err = np.abs(new[:, i] - old[:, i] * t[i]).max()
        assert err <= rtol * scale, f"{what}: state {i}: relative error {err / scale:.2e}"


def test_matrices_follow_the_rules():
    sc = plant("pneumatic").with_overrides({"network.state_scale": [1e-3, 1e-2, 1e3, 1e3],
                                            "reference.x": [0.005, 0.0, 0.0, 0.0]})
    t = np.array([1e3, 1e3, 1e-3, 1e-3])  # m -> mm, Pa -> kPa
    new = snnctrl.change_state_units(sc, t)
    np.testing.assert_allclose(new.A, t[:, None] * sc.A / t, rtol=1e-15)
    np.testing.assert_allclose(new.B, t[:, None] * sc.B, rtol=1e-15)
    np.testing.assert_allclose(new.C, sc.C / t, rtol=1e-15)
    np.testing.assert_allclose(new.state_scale, t * sc.state_scale, rtol=1e-15)
    assert new.config["reference"]["x"] == pytest.approx([5.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.diag(new.config["controller"]["Qc"]), [1.0, 1e-4, 1e-4, 1e-4], rtol=1e-15)
    np.testing.assert_allclose(np.diag(new.config["noise"]["Q"]), [0, 1e4, 1.0, 1.0], rtol=1e-15)
    np.testing.assert_allclose(np.diag(new.config["simulation"]["P0"]), [1e-2, 1e2, 1.0, 1.0], rtol=1e-15)
    assert new.config["noise"]["R"] == sc.config["noise"]["R"]
    assert new.config["controller"]["Rc"] == sc.config["controller"]["Rc"]
    back = snnctrl.change_state_units(new, 1 / t)
    np.testing.assert_allclose(back.A, sc.A, rtol=1e-15, atol=0)


def test_refuses_what_it_cannot_transform():
    with pytest.raises(snnctrl.ScenarioError, match="model.kind: change_state_units needs a custom model"):
        snnctrl.change_state_units(snnctrl.load_scenario("workbench"), [1.0, 2.0])
    sc = plant("dc_motor")
    with pytest.raises(snnctrl.ScenarioError, match="T: expected the 2 diagonal entries"):
        snnctrl.change_state_units(sc, [1.0, 2.0, 3.0])
    for bad in ([1.0, 0.0], [1.0, -2.0], [np.inf, 1.0]):
        with pytest.raises(snnctrl.ScenarioError, match="T: every entry must be positive and finite"):
            snnctrl.change_state_units(sc, bad)


@pytest.mark.parametrize("method", ["lqg", "lqr-msif"])
@pytest.mark.parametrize("name", ["pneumatic", "dc_motor_si", "dc_motor", "two_mass_spring"])
def test_closed_loop_is_the_same_in_other_units(name, method):
    sc = plant(name)
    rng = np.random.default_rng(3)
    ref = snnctrl.simulate(sc, method, seed=2)
    for _ in range(2):
        t = 10.0 ** rng.uniform(-6, 6, size=sc.nx)
        r = snnctrl.simulate(snnctrl.change_state_units(sc, t), method, seed=2)
        assert_scaled(r.x, ref.x, t, 1e-8, f"x, T = {t}")
        assert_scaled(r.x_hat, ref.x_hat, t, 1e-8, f"x_hat, T = {t}")
        np.testing.assert_allclose(r.u, ref.u, rtol=1e-8, atol=1e-8 * np.abs(ref.u).max())
        np.testing.assert_allclose(r.z, ref.z, rtol=1e-8, atol=1e-8 * np.abs(ref.z).max())
