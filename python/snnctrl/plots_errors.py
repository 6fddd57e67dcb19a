"""The estimation-error figure (the paper's Fig. 4c-d) as a log-magnitude view.

The methods' errors and bounds differ by orders of magnitude (rendezvous: the spiking
network's velocity error about 0.01 m/s, the filters' 3 sigma about 7e-5 m/s; workbench:
the MSIF's 3 sigma of 1.35 against errors of 0.05), so signed errors on shared linear axes
flatten all but the largest. Here each state is a row and each method a column; a panel
shows the method's ``|x - x_hat|`` (thin), its moving RMS (bold) and the 3 sigma bound of
the covariance the method propagates (dashed, shaded below), all in the method's colour,
on a log axis shared along the row, so methods compare across a row and a consistent
filter's RMS sits near a third of its bound. The y range is fitted to the steady state
(after the first tenth of the run); a panel whose transient goes above it says so and
gives the transient's peak.
"""

import numpy as np

from .figure_layout import tight_layout
from .labels import state_axis_labels
from .plot_events import event_times, mark_events
from .styles import method_style, run_label

#: The steady-state zoom ignores the first share of the run (the filters' transient).
TRANSIENT_SHARE = 0.1
#: The moving RMS spans this share of the run.
RMS_SHARE = 0.02


def sigma3(result, i):
    """``3 sqrt(P_ii)`` over time, or None when the method records no covariance for state i.

    Parameters
    ----------
    result : SimulationResult
    i : int
        State index.

    Returns
    -------
    numpy.ndarray or None
    """
    p = np.asarray(result.P_diag, float)
    if p.ndim != 2 or p.shape[1] <= i:
        return None
    col = p[:, i]
    if not np.all(np.isfinite(col)) or not np.any(col > 0):
        return None
    return 3 * np.sqrt(np.maximum(col, 0))


def moving_rms(e, width):
    """Centred moving RMS of ``e`` over ``width`` samples (shorter at the ends).

    Parameters
    ----------
    e : numpy.ndarray
    width : int

    Returns
    -------
    numpy.ndarray
    """
    e2 = np.nan_to_num(np.asarray(e, float) ** 2, posinf=0.0)
    width = max(1, min(int(width), e2.size))
    c = np.concatenate([[0.0], np.cumsum(e2)])
    k = np.arange(e2.size)
    lo, hi = np.maximum(0, k - width // 2), np.minimum(e2.size, k + width - width // 2)
    return np.sqrt((c[hi] - c[lo]) / (hi - lo))


def _panel_curves(r, i, width):
    e = np.abs(r.x[:, i] - r.x_hat[:, i])
    return e, moving_rms(r.x[:, i] - r.x_hat[:, i], width), sigma3(r, i)


def _row_limits(t_end, runs):
    """``(low, high)`` of a row's log axis fitted to the steady state of every method's RMS and bound.

    ``runs`` holds ``(t, (e, rms, band))`` per method; each run's steady state is its part
    after ``TRANSIENT_SHARE`` of the whole run (``t_end``), so a run that diverged early
    (shorter records) adds only what it recorded there.
    """
    highs, lows = [], []
    for t, (e, rms, band) in runs:
        late = t >= TRANSIENT_SHARE * t_end
        if not late.any():
            continue
        for c in (e, band):
            if c is not None:
                highs.append(np.max(c[late]))
        for c in (rms, band):
            if c is not None:
                lows.append(np.min(c[late]))
    high = 2.0 * max(highs) if highs else 1.0
    low = 0.3 * min(x for x in lows if x > 0) if any(x > 0 for x in lows) else high * 1e-3
    return max(low, high * 1e-6), max(high, 1e-300)


def plot_estimation_errors(scenario, results, title=None):
    """Estimation errors ``|x - x_hat|``, their moving RMS and each method's 3 sigma bound.

    One row per state and one column per method (log axes shared along a row).

    Parameters
    ----------
    scenario : Scenario
    results : dict
        Method name to result.
    title : str, optional
        First title line (default ``"Estimation errors and each method's 3 sigma bound: <scenario>"``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt  # the backend is the caller's (the CLI picks Agg)
    from matplotlib.patches import Patch
    from matplotlib.ticker import LogLocator, NullLocator

    labels = state_axis_labels(scenario)
    methods = list(results)
    rows, cols = len(labels), len(methods)
    fig, axes = plt.subplots(rows, cols, figsize=(3.5 * cols + 1.0, 1.6 * rows + 2.1), squeeze=False,
                             sharex=True, sharey="row")
    first = results[methods[0]]
    width = max(5, int(RMS_SHARE * first.t.size))
    rms_s = width * scenario.dt
    events = event_times(scenario)
    for i in range(rows):
        curves = [_panel_curves(results[m], i, width) for m in methods]
        kept = [j for j, m in enumerate(methods) if results[m].diverged is None] or range(cols)
        low, high = _row_limits((scenario.steps * scenario.dt), [(results[methods[j]].t, curves[j]) for j in kept])
        for j, (m, (e, rms, band)) in enumerate(zip(methods, curves)):
            ax, t = axes[i, j], results[m].t
            color = method_style(m)[0] or f"C{j}"
            ax.semilogy(t, np.maximum(e, low * 1e-3), color=color, lw=0.4, alpha=0.25)
            ax.semilogy(t, rms, color=color, lw=1.6)
            if band is not None:
                ax.semilogy(t, band, color=color, lw=1.4, ls="--")
                ax.fill_between(t, low * 1e-3, band, color=color, alpha=0.1, lw=0)
            peak_j = int(np.argmax(e if band is None else np.maximum(e, band)))
            peak = float(e[peak_j] if band is None else max(e[peak_j], band[peak_j]))
            if peak > high:
                ax.text(0.98, 0.95, f"transient clipped: peak {peak:.3g} at t = {t[peak_j]:.3g} s",
                        transform=ax.transAxes, ha="right", va="top", fontsize=6.5, color="0.25")
            ax.set_ylim(low, high)
            mark_events(ax, events)
            # decades only: minor log ticks on every panel cost most of the drawing time
            ax.yaxis.set_major_locator(LogLocator(base=10, numticks=5))
            ax.yaxis.set_minor_locator(NullLocator())
            ax.grid(True, which="major", alpha=0.3)
            ax.tick_params(labelsize=7.5)
            if j == 0:
                ax.set_ylabel(f"|error| {labels[i]}", fontsize=8)
            if i == rows - 1:
                ax.set_xlabel("time (s)", fontsize=8)
    handles = []
    for j, m in enumerate(methods):  # legend: one column per method, in its colour, under its panels
        color = method_style(m)[0] or f"C{j}"
        name = run_label(m, results[m])
        axes[0, j].set_title(name, fontsize=10, color=color)
        has_band = any(sigma3(results[m], i) is not None for i in range(rows))
        handles += [plt.Line2D([], [], color=color, lw=0.6, alpha=0.5, label=f"{name}: |x - x_hat|"),
                    plt.Line2D([], [], color=color, lw=1.6, label=f"{name}: moving RMS ({rms_s:.3g} s)"),
                    plt.Line2D([], [], color=color, lw=1.4, ls="--", label=f"{name}: 3 sigma of its covariance")
                    if has_band else Patch(facecolor="none", edgecolor="none", label=f"{name}: no covariance")]
    fig.legend(handles=handles, ncol=cols, loc="lower center", fontsize=7.5, frameon=False)
    title = title or f"Estimation errors and each method's 3 sigma bound: {scenario.name}"
    fig.suptitle(f"{title}\n"
                 f"(log scale; y fitted to t >= {TRANSIENT_SHARE * (scenario.steps * scenario.dt):.3g} s, the steady state"
                 f"{'; red: outliers / silencing' if events else ''})", fontsize=10.5)
    tight_layout(fig, rect=(0, 0.75 / fig.get_figheight(), 1, 1))
    return fig
