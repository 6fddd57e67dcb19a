"""Regenerate the figures of docs/ (python docs/make_figures.py)."""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
from test_spike_free_limit import KERNELS, limit_errors  # noqa: E402

OUT = pathlib.Path(__file__).resolve().parent / "figures"


def spike_free_limit(seeds=(3, 4, 5)):
    """Max |x_hat_SNN - x_hat_MSIF| over the workbench run versus the decoder scale."""
    scales = np.array([s for s, _ in KERNELS])
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for method, style in (("snn-msif+lqr", "o-"), ("snn-lqr-msif", "s--")):
        errs = np.array([limit_errors(method, seed) for seed in seeds])
        ax.loglog(scales, errs.mean(axis=0), style, label=method)
    ax.loglog(scales, 0.25 * scales / scales[0] * errs.mean(axis=0)[0] * 4, "k:", lw=0.8, label="slope 1")
    ax.set_xlabel("decoder scale D_scale  (N = 2 / D_scale)")
    ax.set_ylabel("max |x_hat - x_hat_MSIF|")
    ax.set_title("Spike-free limit: the network converges to the MSIF")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    OUT.mkdir(exist_ok=True)
    fig.savefig(OUT / "spike_free_limit.png", dpi=110)


if __name__ == "__main__":
    spike_free_limit()
