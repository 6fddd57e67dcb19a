"""The paper-code step's voltage noise: one draw a step against the published four stage
draws (network.paper_noise; docs/theory.md, docs/notes/performance.md)."""

import numpy as np
import pytest

import snnctrl

SEEDS = range(20)


def _runs(preset, mode):
    sc = snnctrl.load_scenario(preset).with_overrides({"network.paper_noise": mode})
    return [snnctrl.simulate(sc, "snn-lqr-msif", seed=s) for s in SEEDS]


def _welch_t(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return (a.mean() - b.mean()) / np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)


@pytest.mark.parametrize("preset", ["rendezvous-paper-code", "workbench-paper-code"])
def test_one_draw_agrees_with_the_four_stage_draws_over_20_seeds(preset):
    one, four = _runs(preset, "one-draw"), _runs(preset, "stage-draws")
    # Another noise realisation, not a rounding change: the spike trains differ in every seed.
    assert all(not np.array_equal(a.spike_neurons, b.spike_neurons) for a, b in zip(one, four))
    measures = {
        "spike fraction": lambda r: r.spike_fraction,
        "log state error": lambda r: np.log(np.mean(r.avg_abs_state)),
        "log estimation error": lambda r: np.log(np.mean(r.avg_abs_est_error)),
    }
    for name, f in measures.items():
        t = _welch_t([f(r) for r in one], [f(r) for r in four])
        assert abs(t) < 3.0, (preset, name, t)


def test_the_default_is_one_draw_and_stage_draws_needs_the_paper_code_mode():
    assert snnctrl.load_scenario("rendezvous-paper-code").config["network"]["paper_noise"] == "one-draw"
    with pytest.raises(ValueError, match="network.paper_noise"):
        snnctrl.simulate(snnctrl.load_scenario("rendezvous").with_overrides({"network.paper_noise": "stage-draws"}),
                         "snn-lqr-msif", seed=0)
    with pytest.raises(ValueError, match="network.paper_noise"):
        snnctrl.load_scenario("rendezvous-paper-code").with_overrides({"network.paper_noise": "two-draws"})
