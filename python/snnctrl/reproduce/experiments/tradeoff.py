"""Experiment 8, the improved design's trade-off: error versus spike share over the
decoder scale ``network.D_scale``, on every preset family."""

import numpy as np

from .. import figures
from ..rows import overall, spikes_percent
from ..stats import fmt, fmt_mean_std
from ..sweep import make_entry, resolve_relative, settings
from ..tables import cell

NAME = "tradeoff"
TITLE = "Decoder-scale trade-off (improved design)"
PAPER_REF = "improved design: error vs spike share"
#: The sweep: (label, {dotted key: multiplier of the preset's value}); works with any preset.
SWEEP = tuple((f"D_scale x{m:g}", {"network.D_scale": m}) for m in (0.25, 0.5, 1.0, 2.0, 4.0))


def specs(seeds, cases, families):
    """SNN-LQR-MSIF at every sweep point, on every family and seed."""
    entries = []
    for case, fam, preset in settings(cases, families):
        for label, rel in SWEEP:
            ov = resolve_relative(preset, rel)
            entries += [make_entry(case, fam, preset, "snn-lqr-msif", s, ov, variant=label,
                                   params={"multiplier": next(iter(rel.values())), **ov}) for s in seeds]
    return entries, {"sweep": [label for label, _ in SWEEP]}


def analyse(rows):
    """Decoder scale, overall error and spike share per case study, family and sweep point."""
    out = {}
    for case in rows.cases():
        for fam, _ in rows.families(case):
            for label, _ in SWEEP:
                r = rows.where(case=case, family=fam, variant=label)
                if r.n:
                    out.setdefault(case, {}).setdefault(fam, {})[label] = {
                        "D_scale": r.pairs[0][0]["params"].get("network.D_scale"),
                        "overall": r.summary(overall), "spike_percent": r.summary(spikes_percent)}
    return out


def _finite_or_zero(x):
    return x if np.isfinite(x) else 0


def render(sec, rows, summary):
    """Per case study: the sweep table and the error-vs-spikes figure."""
    sec.doc.p("Sweep over `network.D_scale` (the preset's value times the multiplier; the sweep is a list of "
              "relative overrides, `SWEEP` in `reproduce/experiments/tradeoff.py`, and runs on every preset "
              "family). Larger decoder weights mean fewer, bigger spikes.")
    for case, by_fam in summary.items():
        curves, out = [], []
        for (fam, preset), points in zip(rows.families(case), by_fam.values()):
            pts = {"family": fam, "preset": preset, "labels": list(points),
                   "spikes": [p["spike_percent"]["mean"] for p in points.values()],
                   "spikes_std": [_finite_or_zero(p["spike_percent"]["std"]) for p in points.values()],
                   "err": [p["overall"]["mean"] for p in points.values()],
                   "err_std": [_finite_or_zero(p["overall"]["std"]) for p in points.values()]}
            out += [[fam, lab, fmt(p["D_scale"], 3), cell(p["overall"]), fmt_mean_std(p["spike_percent"], None, 2),
                     rows.where(case=case, family=fam, variant=lab).n_ok] for lab, p in points.items()]
            curves.append(pts)
        sec.doc.h(3, case)
        sec.doc.table(["family", "sweep point", "D_scale", "overall error", "spikes (%)", "runs ok"], out)
        sec.fig(_tradeoff_figure(f"{case}: error vs spike share over the decoder scale", curves),
                f"tradeoff_{case}.png", f"Trade-off ({case}): mean overall averaged error vs mean spike share, "
                                        f"error bars one standard deviation.")


def _tradeoff_figure(title, curves):
    """Error vs spike share (mean +- std) over the decoder-scale sweep, one curve per preset."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for i, c in enumerate(curves):
        col = figures.family_color(c["family"], i)
        ax.errorbar(c["spikes"], c["err"], xerr=c["spikes_std"], yerr=c["err_std"], fmt="o-", color=col,
                    capsize=2, label=c["preset"])
        for x, y, lab in zip(c["spikes"], c["err"], c["labels"]):
            if np.isfinite(x) and np.isfinite(y):
                ax.annotate(lab.replace("D_scale ", ""), (x, y), fontsize=7, color=col,
                            xytext=(3, 3), textcoords="offset points")
    ax.set(xscale="log", yscale="log", xlabel="spikes (% of possible)", ylabel="overall averaged error after t_avg",
           title=title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
