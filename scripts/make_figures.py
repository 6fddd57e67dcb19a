"""Regenerate the figures of docs/ (python scripts/make_figures.py).

* ``spike_free_limit.png``: docs/theory.md section 7 (the network converges to the MSIF).
* ``run-<preset>/*.png``: what ``snnctrl run <preset> --seed 0`` writes (controlled
  states, estimation errors with each method's 3 sigma bound, spike rasters), for the
  two corrected presets; the README shows the rendezvous' states.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FixedLocator, NullLocator  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "python"))
from test_spike_free_limit import KERNELS, limit_errors  # noqa: E402

from snnctrl import load_scenario  # noqa: E402
from snnctrl.plots import write_run_figures  # noqa: E402
from snnctrl.runner import DEFAULT_METHODS, run_methods  # noqa: E402
from snnctrl.styles import method_label, method_style  # noqa: E402

OUT = pathlib.Path(__file__).resolve().parents[1] / "docs" / "figures"
#: Presets and seed of the ``snnctrl run`` figures.
RUN_PRESETS, RUN_SEED = ("workbench", "rendezvous"), 0


def spike_free_limit(seeds=(3, 4, 5)):
    """Max |x_hat_SNN - x_hat_MSIF| over the workbench run versus the decoder scale."""
    scales = np.array([s for s, _ in KERNELS])
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for method, marker in (("snn-msif+lqr", "o"), ("snn-lqr-msif", "s")):
        errs = np.array([limit_errors(method, seed) for seed in seeds])
        color, ls = method_style(method)
        ax.loglog(scales, errs.mean(axis=0), marker=marker, color=color, ls=ls, label=method_label(method))
        mean = errs.mean(axis=0)
    ax.loglog(scales, mean[0] * scales / scales[0], color="0.5", lw=0.8, label="slope 1 (error ~ D_scale)")
    ax.xaxis.set_major_locator(FixedLocator(scales))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels([f"{s:g}\n(N = {n})" for s, n in KERNELS], fontsize=8)
    ax.set_xlabel("decoder scale D_scale (network size N = 2 / D_scale)")
    ax.set_ylabel("max |x_hat - x_hat_MSIF| (a.u.)")
    ax.set_title(f"Spike-free limit: the network converges to the MSIF\n(workbench, no noise; mean of seeds "
                 f"{', '.join(map(str, seeds))})", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    OUT.mkdir(exist_ok=True)
    fig.savefig(OUT / "spike_free_limit.png", dpi=110)
    plt.close(fig)


def run_figures():
    """The figures of ``snnctrl run PRESET --seed 0`` for each preset of :data:`RUN_PRESETS`."""
    for preset in RUN_PRESETS:
        out = OUT / f"run-{preset}"
        out.mkdir(parents=True, exist_ok=True)
        results = run_methods(preset, list(DEFAULT_METHODS), seed=RUN_SEED, show_progress=False)
        write_run_figures(out, load_scenario(preset), results)


if __name__ == "__main__":
    spike_free_limit()
    run_figures()
