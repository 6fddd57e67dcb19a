"""The nonlinear two-body truth plant, the thrust limit and delta-v (docs/orbit.md)."""

import numpy as np
import pytest

import snnctrl

TWO_BODY = {"model.truth": "two-body"}


def rendezvous(overrides=None, t_final=120.0):
    base = {"simulation.t_final": t_final, "simulation.t_avg": t_final / 2}
    return snnctrl.load_scenario("rendezvous").with_overrides({**base, **(overrides or {})})


@pytest.mark.parametrize("method", ["lqg", "lqr-msif", "snn-lqr-msif"])
def test_small_separation_truth_is_close_to_cw(method):
    # 70 m on a 6771 km orbit: the nonlinear terms are O(d / r) = 1e-5 of the motion.
    lin = snnctrl.simulate(rendezvous(), method, seed=4)
    nl = snnctrl.simulate(rendezvous(TWO_BODY), method, seed=4)
    assert np.all(np.isfinite(nl.x))
    assert np.max(np.abs(nl.x - lin.x)) < 1e-3 * np.max(np.abs(lin.x))
    assert not np.array_equal(nl.x, lin.x)  # it is another plant, not the linear one


def test_two_body_runs_are_reproducible_and_eccentricity_matters():
    sc = rendezvous({**TWO_BODY, "model.eccentricity": 0.01})
    a, b = snnctrl.simulate(sc, "lqg", seed=2), snnctrl.simulate(sc, "lqg", seed=2)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)
    circular = snnctrl.simulate(rendezvous(TWO_BODY), "lqg", seed=2)
    assert not np.array_equal(a.x, circular.x)


@pytest.mark.parametrize("method", ["lqg", "snn-lqr-msif", "snn-msif+lqr"])
def test_thrust_limit_clips_every_method(method):
    limit = np.array([0.01, 0.02, 0.01])
    r = snnctrl.simulate(rendezvous({"controller.u_max": limit.tolist()}), method, seed=1)
    assert np.all(np.abs(r.u) <= limit + 0.0)
    assert 0 < r.saturated_share <= 1 and r.saturated_steps == round(r.saturated_share * r.steps)
    free = snnctrl.simulate(rendezvous(), method, seed=1)
    assert free.saturated_steps == 0 and np.max(np.abs(free.u[:, 0])) > limit[0]


def test_delta_v_is_the_integral_of_the_applied_control():
    r = snnctrl.simulate(rendezvous(), "lqr-msif", seed=0)
    dt = r.t[1] - r.t[0]
    expected = [sum(abs(r.u[k, i]) for k in range(r.steps)) * dt for i in range(3)]
    assert np.allclose(r.delta_v, expected, rtol=1e-12)
    assert max(r.delta_v) <= r.delta_v_total <= sum(r.delta_v) + 1e-12
    s = r.summary()
    assert s["delta_v"] == r.delta_v.tolist() and s["saturated_share"] == 0.0


@pytest.mark.parametrize("overrides, key", [
    ({"model.truth": "two-body", "model.eccentricity": 1.0}, "model.eccentricity"),
    ({"controller.u_max": [0.1, -0.1, 0.1]}, "controller.u_max"),
    ({"controller.u_max": [0.1, 0.1]}, "controller.u_max"),
    ({"model.truth": "orbit"}, "model.truth"),
])
def test_bad_truth_and_limit_settings_name_the_key(overrides, key):
    with pytest.raises(snnctrl.ScenarioError, match=key.replace(".", r"\.")):
        rendezvous(overrides)


def test_two_body_needs_the_rendezvous_model():
    with pytest.raises(snnctrl.ScenarioError, match=r"model\.truth"):
        snnctrl.load_scenario("workbench").with_overrides(TWO_BODY)
