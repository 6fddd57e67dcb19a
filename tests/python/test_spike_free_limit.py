"""As the decoder kernels shrink and N grows, the spiking estimator converges to the
non-spiking filter of the same preset (the network's spike-free limit).

The costs nu and mu are set to zero: they are absolute penalties on rates, and with
ever smaller kernels they would dominate the thresholds (nu lambda >> |D_i|^2) and
keep the network from representing small errors at all. docs/figures/spike_free_limit.png
shows the same sweep (scripts/make_figures.py).
"""

import numpy as np

import snnctrl

KERNELS = [(0.02, 100), (0.01, 200), (0.005, 400), (0.0025, 800), (0.00125, 1600)]


def limit_errors(method, seed=3):
    base = snnctrl.load_scenario("workbench").with_overrides(
        {"network.voltage_noise": 0.0, "network.nu": 0.0, "network.mu": 0.0})
    ref = snnctrl.simulate(base, "lqr-msif", seed=seed)
    errs = []
    for scale, n in KERNELS:
        sc = base.with_overrides({"network.D_scale": scale, "network.N": n, "network.Dbar_scale": scale / 8})
        r = snnctrl.simulate(sc, method, seed=seed)
        errs.append(np.abs(r.x_hat - ref.x_hat).max())
    return np.array(errs)


def test_estimate_converges_to_the_msif_as_kernels_shrink():
    for method in ("snn-msif+lqr", "snn-lqr-msif"):
        errs = limit_errors(method)
        # Falls by well over the factor 4 of a 16-fold kernel shrink ...
        assert errs[-1] < errs[0] / 5, (method, errs)
        # ... and never rises by more than a little from one halving to the next.
        assert np.all(errs[1:] < 1.25 * errs[:-1]), (method, errs)
        assert errs[-1] < 2e-3, (method, errs)
