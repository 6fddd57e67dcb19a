"""The presets against the paper's numbers (means over seeds; see README for the full table)."""

import numpy as np
import pytest

import snnctrl

TABLE3 = {  # KF (LQG) and LQR-MSIF columns, t >= 300 s
    "lqg": [0.0223, 0.0057, 0.0048, 0.0012, 0.0005, 0.0005],
    "lqr-msif": [0.0222, 0.0057, 0.0048, 0.0012, 0.0005, 0.0005],
}


def mean_avg(scenario, method, seeds):
    return np.mean([snnctrl.simulate(scenario, method, seed=s).avg_abs_state for s in seeds], axis=0)


@pytest.mark.parametrize("method", ["lqg", "lqr-msif"])
def test_paper_code_rendezvous_non_spiking_within_factor_2_of_table3(method):
    got = mean_avg("rendezvous-paper-code", method, range(5))
    ratio = got / np.array(TABLE3[method])
    assert np.all((ratio > 0.5) & (ratio < 2.0)), ratio


def test_corrected_rendezvous_snn_brings_positions_below_2m_with_few_spikes():
    sc = snnctrl.load_scenario("rendezvous")
    runs = [snnctrl.simulate(sc, "snn-lqr-msif", seed=s) for s in range(5)]
    pos = np.array([r.avg_abs_state[:3] for r in runs])
    assert pos.max() < 2.0, pos
    assert max(r.spike_fraction for r in runs) < 0.05


def test_corrected_workbench_lqg_and_snn_settle():
    for method in ("lqg", "snn-lqr-msif"):
        got = mean_avg("workbench", method, range(5))
        assert got[0] < 0.15, (method, got)


def test_scaled_design_reaches_lqr_msif_accuracy_with_few_spikes():
    """The improved network (per-state coordinates, leak compensated) on the rendezvous."""
    seeds = range(6)
    ref = mean_avg("rendezvous", "lqr-msif", seeds)
    runs = [snnctrl.simulate("rendezvous-scaled", "snn-lqr-msif", seed=s) for s in seeds]
    got = np.mean([r.avg_abs_state for r in runs], axis=0)
    assert np.all(got[:3] / ref[:3] < 1.5), got[:3] / ref[:3]
    assert np.mean([r.spike_fraction for r in runs]) < 0.012
    plain = mean_avg("rendezvous", "snn-lqr-msif", seeds)
    assert np.all(got[:3] < plain[:3] / 2)  # the paper's network is several times worse
