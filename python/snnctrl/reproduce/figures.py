"""Figures of the reproduction report.

Statistics figures (distributions over seeds, error versus N, the mu-nu map, rates
after silencing, the decoder-scale trade-off) take summaries computed from the cached
run metrics; time-series figures (controlled states, estimation errors, spike rasters)
take one representative run of an experiment's own specs. Every function returns a
matplotlib Figure; :func:`save` writes and closes it.

matplotlib is imported inside the functions, so importing this module (or the
package) neither imports it nor chooses a backend: that is the caller's business
(``snnctrl reproduce`` selects Agg).
"""

import pathlib

import numpy as np

from .core_rules import silenced_count, step_of

#: Colour of each preset family (methods take theirs from :func:`snnctrl.styles.method_style`).
FAMILY_COLORS = {"corrected": "tab:blue", "paper-code": "tab:red", "scaled": "tab:green"}
#: Resolution of the written PNGs.
DPI = 90


def _color(family, i=0):
    return FAMILY_COLORS.get(family, f"C{i + 3}")


def save(fig, path):
    """Write a figure as PNG and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or pathlib.Path

    Returns
    -------
    pathlib.Path
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _titled(fig, title):
    fig.suptitle(title)
    return fig


def states_figure(scenario, results, title):
    """Controlled states of every method of one representative run (Figs. 4ab, 6ab, 7ab, 11, 13, 14).

    Parameters
    ----------
    scenario : Scenario
    results : dict
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .. import plots

    return _titled(plots.plot_states(scenario, results), title)


def errors_figure(scenario, results, title):
    """Estimation errors with the filters' +-3 sigma bounds (Figs. 4cd, 6cd, 7cd).

    Parameters
    ----------
    scenario : Scenario
    results : dict
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .. import plots

    return _titled(plots.plot_estimation_errors(scenario, results), title)


def spikes_figure(scenario, result, title, marks=None, zoom=None):
    """Spike raster and share of active neurons (Figs. 8, 12, 15).

    Parameters
    ----------
    scenario : Scenario
    result : SimulationResult
        A spiking run.
    title : str
    marks : list of float, optional
        Times (s) to mark (outliers, silencing events).
    zoom : int, optional
        With marks: also show a zoom of ``-zoom .. +2 zoom`` steps around each mark.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    marks = list(marks or [])
    nz = len(marks) if zoom else 0
    fig = plt.figure(figsize=(11, 5.2 if not nz else 7.6))
    gs = fig.add_gridspec(4 if nz else 2, max(1, nz), height_ratios=[2, 1, 1.6, 1][: 4 if nz else 2])
    ax1 = fig.add_subplot(gs[0, :])
    ax2 = fig.add_subplot(gs[1, :], sharex=ax1)
    k = np.arange(result.active_fraction.size)
    ax1.plot(result.spike_steps, result.spike_neurons, "k.", ms=1.2, mew=0, rasterized=True)
    ax1.set_ylabel("neuron")
    ax1.set_title(f"{title}: {100 * result.spike_fraction:.2f} % of possible spikes, "
                  f"peak {100 * result.max_active_fraction:.0f} % active")
    ax2.plot(k, 100 * result.active_fraction, "k", lw=0.6)
    ax2.set_ylabel("active (%)")
    ax2.set_xlabel("time step")
    for t in marks:
        for ax in (ax1, ax2):
            ax.axvline(t / scenario.dt, color="tab:red", lw=0.8, alpha=0.6)
    ax2.grid(True, alpha=0.3)
    for j, t in enumerate(marks if nz else []):
        kk = step_of(scenario, t)
        lo, hi = kk - zoom, kk + 2 * zoom
        a = fig.add_subplot(gs[2, j])
        b = fig.add_subplot(gs[3, j], sharex=a)
        sel = (result.spike_steps >= lo) & (result.spike_steps <= hi)
        a.scatter(result.spike_steps[sel], result.spike_neurons[sel], s=3, c="k", marker="|", linewidths=0.6)
        a.axvline(kk, color="tab:red", lw=0.8)
        a.set_title(f"around t = {t:g} s (step {kk})", fontsize=9)
        b.plot(k[lo:hi + 1], 100 * result.active_fraction[lo:hi + 1], "k.-", lw=0.8, ms=3)
        b.axvline(kk, color="tab:red", lw=0.8)
        b.set_xlabel("time step")
        b.grid(True, alpha=0.3)
        if j == 0:
            a.set_ylabel("neuron")
            b.set_ylabel("active (%)")
    fig.tight_layout()
    return fig


def distribution_figure(state_labels, groups, paper, title):
    """Averaged |x_i| of every seed, per method and preset family, with the paper's value.

    Parameters
    ----------
    state_labels : list of str
        One subplot per state.
    groups : list of (str, str, numpy.ndarray)
        ``(method, family, values)``, values of shape ``(M, n_states)`` (failed runs
        as NaN rows).
    paper : dict
        Method to the paper's values per state (may lack methods).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    n = len(state_labels)
    cols = 3 if n > 2 else n
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.1 * rows), squeeze=False)
    methods = list(dict.fromkeys(m for m, _, _ in groups))
    families = list(dict.fromkeys(f for _, f, _ in groups))
    width = 0.8 / max(1, len(families))
    rng = np.random.default_rng(0)
    for i, ax in enumerate(axes.ravel()):
        if i >= n:
            ax.set_visible(False)
            continue
        for m, fam, vals in groups:
            x0 = methods.index(m) + (families.index(fam) - (len(families) - 1) / 2) * width
            v = np.asarray(vals, float)[:, i]
            v = v[np.isfinite(v) & (v > 0)]
            if v.size:
                ax.scatter(x0 + rng.uniform(-0.3, 0.3, v.size) * width, v, s=7, color=_color(fam), alpha=0.6,
                           label=fam if (i == 0 and m == methods[0]) else None)
                ax.plot([x0 - 0.4 * width, x0 + 0.4 * width], [v.mean()] * 2, color=_color(fam), lw=2)
        for m, vals in paper.items():
            if m in methods:
                j = methods.index(m)
                ax.plot([j - 0.45, j + 0.45], [vals[i]] * 2, color="m", lw=1.6, ls="--",
                        label="paper" if (i == 0 and j == 0) else None)
        ax.set_yscale("log")
        ax.set_xticks(range(len(methods)))
        ax.set_xticklabels(methods, fontsize=8)
        ax.set_title(state_labels[i], fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def network_size_figure(case, curves, claims=None):
    """Averaged overall error after t_avg versus N (Fig. 9), mean and 95 % interval.

    Parameters
    ----------
    case : str
    curves : list of dict
        Per family: ``family``, ``N`` (list), ``mean``, ``ci_low``, ``ci_high``,
        ``median``, ``fail`` (share of seeds that diverged), ``reference`` (mean
        LQR-MSIF error or None), ``min_working`` (N or None).
    claims : dict, optional
        ``min_N`` and ``best_N`` of the paper, drawn as vertical lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.4))
    for i, c in enumerate(curves):
        col = _color(c["family"], i)
        N = np.asarray(c["N"], float)
        mean = np.asarray(c["mean"], float)
        ax.plot(N, mean, "o-", color=col, label=f"{c['family']} (mean)")
        ax.plot(N, c["median"], "x:", color=col, alpha=0.7, label=f"{c['family']} (median)")
        ax.fill_between(N, np.maximum(np.asarray(c["ci_low"], float), 1e-6), c["ci_high"], color=col, alpha=0.15)
        for n, f, m in zip(N, c["fail"], mean):
            if f > 0:
                ax.annotate(f"{100 * f:.0f}% failed", (n, m if np.isfinite(m) else 1), fontsize=7, color=col)
        if c.get("reference") is not None:
            ax.axhline(c["reference"], color=col, lw=0.8, ls="--", alpha=0.7)
        if c.get("min_working"):
            ax.axvline(c["min_working"], color=col, lw=0.8, ls="-.", alpha=0.6)
    if claims:
        for key, ls in (("min_N", ":"), ("best_N", "--")):
            if claims.get(key):
                ax.axvline(claims[key], color="m", ls=ls, lw=1, label=f"paper {key.replace('_', ' ')} = {claims[key]}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("number of neurons N")
    ax.set_ylabel("overall averaged error")
    ax.set_title(f"{case}: averaged error after t_avg vs N")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def munu_figure(title, mu_mults, nu_mults, normalized, spike_percent, failed, mu0, nu0):
    """Fig. 5: normalised averaged error over a (mu, nu) grid, spike share printed per cell.

    Parameters
    ----------
    title : str
    mu_mults, nu_mults : list of float
        Multipliers of the preset's mu (rows) and nu (columns).
    normalized : numpy.ndarray
        Mean overall error per cell divided by the preset cell's, shape (rows, cols).
    spike_percent : numpy.ndarray
        Mean spike share (%) per cell.
    failed : numpy.ndarray
        Share of failed (diverged) seeds per cell.
    mu0, nu0 : float
        The preset's values (marked with a white circle).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.6, 5.4))
    data = np.log10(np.where(np.isfinite(normalized) & (normalized > 0), normalized, np.nan))
    im = ax.imshow(data, origin="lower", cmap="viridis", aspect="auto")
    cb = fig.colorbar(im, ax=ax)
    cb.set_label("log10(averaged error / error at the preset's mu, nu)")
    for i in range(len(mu_mults)):
        for j in range(len(nu_mults)):
            txt = f"{spike_percent[i, j]:.2g}%" if np.isfinite(spike_percent[i, j]) else "-"
            if failed[i, j] > 0:
                txt += f"\n{100 * failed[i, j]:.0f}% div"
            ax.text(j, i, txt, ha="center", va="center", fontsize=7,
                    color="w" if not np.isfinite(data[i, j]) or data[i, j] < np.nanmedian(data) else "k")
    i0, j0 = list(mu_mults).index(1.0), list(nu_mults).index(1.0)
    ax.scatter([j0], [i0], s=520, facecolors="none", edgecolors="w", linewidths=2)
    ax.set_xticks(range(len(nu_mults)))
    ax.set_xticklabels([f"{nu0 * m:.2g}" for m in nu_mults], fontsize=8)
    ax.set_yticks(range(len(mu_mults)))
    ax.set_yticklabels([f"{mu0 * m:.2g}" for m in mu_mults], fontsize=8)
    ax.set_xlabel("nu")
    ax.set_ylabel("mu")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def silencing_figure(title, phases, series):
    """Rates per surviving neuron and estimation error per phase, silenced vs intact.

    Parameters
    ----------
    title : str
    phases : list of str
        Phase labels (e.g. ``"0-2 s, 0 % off"``).
    series : list of dict
        ``label``, ``rate`` / ``rate_ci`` (mean and half-width per phase),
        ``err`` / ``err_ci`` (mean overall estimation error per phase), ``style``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8))
    x = np.arange(len(phases))
    for i, s in enumerate(series):
        a.errorbar(x + 0.04 * i, s["rate"], yerr=s["rate_ci"], fmt=s.get("style", "o-"), capsize=3,
                   label=s["label"], color=s.get("color"))
        b.errorbar(x + 0.04 * i, s["err"], yerr=s["err_ci"], fmt=s.get("style", "o-"), capsize=3,
                   label=s["label"], color=s.get("color"))
    for ax in (a, b):
        ax.set_xticks(x)
        ax.set_xticklabels(phases, fontsize=7)
        ax.grid(True, alpha=0.3)
        ax.set_yscale("log")
    a.set_ylabel("spikes / s per surviving neuron")
    b.set_ylabel("mean |x - x_hat| (overall)")
    a.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def silencing_timeseries_figure(scenario, silenced, intact, times, fractions, title, bin_s=None):
    """One representative run with silencing: population rate per surviving neuron and estimation error.

    Parameters
    ----------
    scenario : Scenario
    silenced, intact : SimulationResult
        The run with silencing and the same seed without.
    times, fractions : list of float
        Silencing events.
    title : str
    bin_s : float, optional
        Bin width of the rate (default: 1/50 of the run).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    T = silenced.t[-1]
    bin_s = bin_s or T / 50
    edges = np.arange(0, T + bin_s, bin_s)
    N = silenced.N
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 5.2), sharex=True)
    floors = []
    for r, lab, col, frac in ((intact, "intact", "0.5", [0.0] * len(times)), (silenced, "silenced", "k", fractions)):
        ts = r.spike_steps * scenario.dt
        counts, _ = np.histogram(ts, edges)
        mid = 0.5 * (edges[1:] + edges[:-1])
        off = np.zeros_like(mid)
        for t, f in zip(times, frac):
            off[mid >= t] = f
        n_act = N - np.array([silenced_count(f, N) for f in off])
        a.step(mid, counts / (n_act * bin_s), where="mid", color=col, label=lab)
        err = np.linalg.norm(r.x - r.x_hat, axis=1)
        b.plot(r.t[1:], err[1:], color=col, lw=0.8, label=lab)
        floors.append(np.percentile(err[1:], 1) if err.size > 2 else np.nan)
    floor = np.nanmin(floors) if np.any(np.isfinite(floors)) else np.nan
    if np.isfinite(floor) and floor > 0:
        b.set_ylim(bottom=0.5 * floor)
    for t, f in zip(times, fractions):
        for ax in (a, b):
            ax.axvline(t, color="tab:red", lw=0.8)
        a.text(t, a.get_ylim()[1] * 0.9, f" {100 * f:.0f}% off", color="tab:red", fontsize=8, va="top")
    a.set_ylabel("spikes/s per surviving neuron")
    b.set_ylabel("|x - x_hat|")
    b.set_yscale("log")
    b.set_xlabel("time (s)")
    a.legend(fontsize=8)
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def boxes_figure(title, groups, ylabel):
    """Box plots of one metric over seeds, grouped by family and method.

    Parameters
    ----------
    title : str
    groups : list of (str, str, numpy.ndarray)
        ``(family, method, values)``.
    ylabel : str
        Axis label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(groups)), 4))
    data = [np.asarray(v, float)[np.isfinite(v)] for _, _, v in groups]
    bp = ax.boxplot([d if d.size else [np.nan] for d in data], patch_artist=True)
    for patch, (fam, m, _) in zip(bp["boxes"], groups):
        patch.set_facecolor(_color(fam))
        patch.set_alpha(0.4)
    ax.set_xticks(range(1, len(groups) + 1))
    ax.set_xticklabels([f"{f}\n{m}" for f, m, _ in groups], fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def tradeoff_figure(title, curves):
    """Error versus spike share over a decoder-scale sweep, one curve per preset.

    Parameters
    ----------
    title : str
    curves : list of dict
        ``family``, ``preset``, ``labels`` (per point), ``spikes`` / ``spikes_std`` (%),
        ``err`` / ``err_std`` (overall averaged error).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for i, c in enumerate(curves):
        col = _color(c["family"], i)
        ax.errorbar(c["spikes"], c["err"], xerr=c["spikes_std"], yerr=c["err_std"], fmt="o-", color=col,
                    capsize=2, label=c["preset"])
        for x, y, lab in zip(c["spikes"], c["err"], c["labels"]):
            if np.isfinite(x) and np.isfinite(y):
                ax.annotate(lab.replace("D_scale ", ""), (x, y), fontsize=7, color=col,
                            xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("spikes (% of possible)")
    ax.set_ylabel("overall averaged error after t_avg")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    return fig
