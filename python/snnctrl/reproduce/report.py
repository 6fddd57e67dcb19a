"""The reproduction report: report.md, a self-contained report.html, results.json, CSVs.

The report is built as a list of blocks (:class:`Doc`) rendered twice: Markdown with
the figures as files under ``figures/`` and HTML with the same figures embedded as
base64 PNGs. Numbers come from the cached run metrics (:mod:`.stats` over seeds);
time-series figures come from one representative seed simulated here.
"""

import base64
import csv
import datetime
import html
import json
import math
import pathlib
import platform
import re
import time

import numpy as np

from .. import __version__
from ..errors import SimulationDiverged
from ..presets import load_scenario, preset_names, preset_text
from ..runner import run_methods, state_labels
from . import experiments as X
from . import figures as F
from .stats import fmt, fmt_ci, fmt_mean_std, summarize
from .worker import core_fingerprint

METHOD_NAMES = {"lqg": "LQG", "lqr-msif": "LQR-MSIF", "snn-lqr-msif": "SNN-LQR-MSIF", "snn-msif+lqr": "SNN-MSIF+LQR"}


# =============================================================== document model
class Doc:
    """Report blocks rendered to Markdown and to self-contained HTML.

    Parameters
    ----------
    out_dir : pathlib.Path
        Report folder (figures are relative to it).
    """

    def __init__(self, out_dir):
        self.out = pathlib.Path(out_dir)
        self.blocks = []

    def h(self, level, text):
        """Add a heading.

        Parameters
        ----------
        level : int
            1 to 4.
        text : str
            Heading text.
        """
        self.blocks.append(("h", level, text))

    def p(self, text):
        """Add a paragraph (``**bold**`` and backticks allowed).

        Parameters
        ----------
        text : str
            Paragraph text.
        """
        self.blocks.append(("p", text))

    def ul(self, items):
        """Add a bullet list.

        Parameters
        ----------
        items : list of str
            Items.
        """
        if items:
            self.blocks.append(("ul", list(items)))

    def table(self, header, rows):
        """Add a table.

        Parameters
        ----------
        header : list of str
            Column titles.
        rows : list of list
            Cells (converted with ``str``).
        """
        self.blocks.append(("table", [str(h) for h in header], [[str(c) for c in r] for r in rows]))

    def code(self, text):
        """Add a code block.

        Parameters
        ----------
        text : str
            Code.
        """
        self.blocks.append(("code", text))

    def img(self, path, caption):
        """Add a figure.

        Parameters
        ----------
        path : pathlib.Path
            PNG file (inside the report folder).
        caption : str
            Caption.
        """
        self.blocks.append(("img", pathlib.Path(path), caption))

    # ---------------------------------------------------------------- render
    def markdown(self):
        """Render as Markdown.

        Returns
        -------
        str
        """
        out = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(b[1])
            elif kind == "ul":
                out.append("\n".join(f"* {i}" for i in b[1]))
            elif kind == "table":
                esc = [[c.replace("|", "\\|") for c in row] for row in [b[1]] + b[2]]
                lines = ["| " + " | ".join(esc[0]) + " |", "|" + "---|" * len(esc[0])]
                lines += ["| " + " | ".join(r) + " |" for r in esc[1:]]
                out.append("\n".join(lines))
            elif kind == "code":
                out.append("```\n" + b[1].rstrip() + "\n```")
            elif kind == "img":
                rel = b[1].relative_to(self.out).as_posix()
                out.append(f"![{b[2]}]({rel})\n\n*{b[2]}*")
        return "\n\n".join(out) + "\n"

    @staticmethod
    def _inline(text):
        t = html.escape(text)
        t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
        t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
        t = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r'<a href="\2">\1</a>', t)
        return t

    def html(self, title):
        """Render as one self-contained HTML page (figures embedded as base64 PNG).

        Parameters
        ----------
        title : str
            Page title.

        Returns
        -------
        str
        """
        parts = [
            "<!DOCTYPE html><html><head><meta charset='utf-8'>",
            f"<title>{html.escape(title)}</title><style>",
            "body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;line-height:1.4}"
            "table{border-collapse:collapse;margin:.6em 0;font-size:13px}"
            "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
            "td:first-child,th:first-child{text-align:left}th{background:#eee}"
            "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}"
            "figcaption{font-style:italic;font-size:13px}pre{background:#f6f6f6;padding:.6em;overflow:auto}",
            "</style></head><body>",
        ]
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                parts.append(f"<h{b[1]}>{self._inline(b[2])}</h{b[1]}>")
            elif kind == "p":
                parts.append(f"<p>{self._inline(b[1])}</p>")
            elif kind == "ul":
                parts.append("<ul>" + "".join(f"<li>{self._inline(i)}</li>" for i in b[1]) + "</ul>")
            elif kind == "table":
                head = "".join(f"<th>{self._inline(c)}</th>" for c in b[1])
                body = "".join("<tr>" + "".join(f"<td>{self._inline(c)}</td>" for c in r) + "</tr>" for r in b[2])
                parts.append(f"<table><tr>{head}</tr>{body}</table>")
            elif kind == "code":
                parts.append(f"<pre>{html.escape(b[1])}</pre>")
            elif kind == "img":
                data = base64.b64encode(b[1].read_bytes()).decode() if b[1].exists() else ""
                parts.append(f"<figure><img alt='{html.escape(b[2])}' src='data:image/png;base64,{data}'>"
                             f"<figcaption>{self._inline(b[2])}</figcaption></figure>")
        parts.append("</body></html>")
        return "\n".join(parts)


# ============================================================== data access
class Rows:
    """The (labels, result) pairs of an experiment, with filters and metric arrays.

    Parameters
    ----------
    pairs : list of (dict, dict)
        Labels and result of each entry.
    """

    def __init__(self, pairs):
        self.pairs = list(pairs)

    def where(self, **kw):
        """Entries whose labels equal the given values.

        Parameters
        ----------
        **kw : object
            Label name to required value (a ``params`` key may be given as ``p_<key>``).

        Returns
        -------
        Rows
        """
        def ok(lab):
            for k, v in kw.items():
                got = lab["params"].get(k[2:]) if k.startswith("p_") else lab.get(k)
                if got != v:
                    return False
            return True

        return Rows([(lab, res) for lab, res in self.pairs if ok(lab)])

    def values(self, fn, width=None):
        """One metric per entry; failed runs (or None metrics) give NaN rows.

        Parameters
        ----------
        fn : callable
            ``fn(result)`` returning a number or a list.
        width : int, optional
            Length of the list metric (inferred from the first ok run).

        Returns
        -------
        numpy.ndarray
            Shape ``(len, width)`` (``(len, 1)`` for scalars).
        """
        vals = []
        for _, r in self.pairs:
            v = None
            if r.get("status") == "ok":
                try:
                    v = fn(r)
                except (KeyError, TypeError, IndexError, ValueError):
                    v = None
            vals.append(v)
        if width is None:
            width = next((len(v) if isinstance(v, (list, tuple)) else 1 for v in vals if v is not None), 1)
        out = np.full((len(vals), width), np.nan)
        for i, v in enumerate(vals):
            if v is None:
                continue
            arr = np.array([np.nan if x is None else x for x in (v if isinstance(v, (list, tuple)) else [v])], float)
            out[i, : arr.size] = arr[:width]
        return out

    def summary(self, fn):
        """:func:`~snnctrl.reproduce.stats.summarize` of a metric.

        Parameters
        ----------
        fn : callable
            ``fn(result)``.

        Returns
        -------
        dict
        """
        v = self.values(fn)
        return summarize(v[:, 0] if v.shape[1] == 1 else v)

    @property
    def n(self):
        """Number of entries."""
        return len(self.pairs)

    @property
    def n_failed(self):
        """Entries whose run did not finish (diverged, failed, error)."""
        return sum(1 for _, r in self.pairs if r.get("status") != "ok")


def avg_state(r):
    """Averaged ``|x_i|`` after t_avg (the paper's metric).

    Parameters
    ----------
    r : dict
        Run result.

    Returns
    -------
    list of float
    """
    return r["avg_abs_state"]


def overall(r):
    """Overall averaged error: mean over the states of the averaged ``|x_i|``.

    Parameters
    ----------
    r : dict
        Run result.

    Returns
    -------
    float
    """
    return float(np.mean(r["avg_abs_state"]))


def spikes_percent(r):
    """Spikes emitted as a percentage of possible spikes (N x steps).

    Parameters
    ----------
    r : dict
        Run result.

    Returns
    -------
    float or None
    """
    return None if r.get("spike_fraction") is None else 100.0 * r["spike_fraction"]


# ============================================================== preset diffs
def _toml_comments(text):
    out, section = {}, ""
    for line in text.splitlines():
        s = line.strip()
        m = re.match(r"^\[([^\]]+)\]", s)
        if m:
            section = m.group(1)
            continue
        m = re.match(r"^([A-Za-z_][\w]*)\s*=\s*(.*)$", s)
        if not m:
            continue
        rest, in_str, cut = m.group(2), False, None
        for i, ch in enumerate(rest):
            if ch == '"':
                in_str = not in_str
            elif ch == "#" and not in_str:
                cut = i
                break
        if cut is not None:
            out[f"{section}.{m.group(1)}"] = rest[cut + 1:].strip()
    return out


#: Explanations for differences the preset files do not comment on.
DIFF_NOTES = {
    "simulation.dt": "code: dt = 0.05; Table 2: 0.1",
    "network.state_scale": "improved design: network coordinates normalised per state",
    "network.leak": "improved design: leak-compensated voltages",
}


def _short(v):
    if isinstance(v, float):
        return fmt(v, 4)
    if isinstance(v, list):
        if len(v) > 3 and all(x == v[0] for x in v):
            return f"[{_short(v[0])} x{len(v)}]"
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return str(v)


def preset_differences(case, families=None):
    """Keys in which a case study's preset families differ, with the files' explanations.

    Parameters
    ----------
    case : str
        Case study.
    families : list of str, optional
        Families to compare.

    Returns
    -------
    header : list of str
    rows : list of list of str
    """
    fams = X.family_presets(case, families)
    cfgs = {p: load_scenario(p).config for _, p in fams}
    notes = {p: _toml_comments(preset_text(p)) for _, p in fams}
    # keys the file leaves uncommented take the comment of the same family's other case study
    for fam, p in fams:
        for other in X.CASES:
            if other == case:
                continue
            for ofam, op in X.family_presets(other, [fam]):
                for k, v in _toml_comments(preset_text(op)).items():
                    notes[p].setdefault(k, v + f" (as in `{op}`)")
    header = ["key"] + [f"{f} (`{p}`)" for f, p in fams] + ["why (from the preset files)"]
    rows = []
    for section in ("model", "simulation", "noise", "controller", "estimator", "network", "faults"):
        keys = list(dict.fromkeys(k for p in cfgs for k in cfgs[p][section]))
        for key in keys:
            vals = [cfgs[p][section].get(key) for _, p in fams]
            if all(json.dumps(v, sort_keys=True) == json.dumps(vals[0], sort_keys=True) for v in vals):
                continue
            dotted = f"{section}.{key}"
            why = []
            for (fam, p), v in zip(fams, vals):
                if fam == "corrected":
                    continue
                if json.dumps(v) != json.dumps(vals[0]) and dotted in notes[p]:
                    why.append(f"{fam}: {notes[p][dotted]}")
            if fams and fams[0][0] == "corrected" and dotted in notes[fams[0][1]]:
                why.append(f"corrected: {notes[fams[0][1]][dotted]}")
            if not why and dotted in DIFF_NOTES:
                why.append(DIFF_NOTES[dotted])
            rows.append([f"`{dotted}`"] + [_short(v) for v in vals] + ["; ".join(why) or "-"])
    return header, rows


# ============================================================== representative runs
class Representatives:
    """Full time-series runs of one seed, simulated in this process for the figures.

    Parameters
    ----------
    seed : int
        The representative seed.
    """

    def __init__(self, seed):
        self.seed = int(seed)
        self._cache = {}

    def get(self, preset, overrides, methods):
        """Scenario and results (diverged methods left out) of one setting.

        Parameters
        ----------
        preset : str
            Preset name.
        overrides : dict
            Scenario overrides.
        methods : list of str
            Methods.

        Returns
        -------
        scenario : Scenario
        results : dict
            Method to SimulationResult.
        """
        sc = load_scenario(preset)
        if overrides:
            sc = sc.with_overrides(overrides)
        out = {}
        for m in methods:
            key = (preset, json.dumps(overrides, sort_keys=True), m)
            if key not in self._cache:
                try:
                    self._cache[key] = run_methods(sc, [m], seed=self.seed, show_progress=False)[m]
                except SimulationDiverged:
                    self._cache[key] = None
            if self._cache[key] is not None:
                out[m] = self._cache[key]
        return sc, out


# ============================================================== the report
def _ratio(ours, paper):
    if paper is None or not np.isfinite(ours) or paper == 0:
        return "-"
    return f"{ours / paper:.2g}x"


def _cell(summary, i=None, digits=3, ci=True):
    text = fmt_mean_std(summary, i, digits)
    if ci and text != "-":
        text += " " + fmt_ci(summary, i, digits)
    return text


#: Outlier-response fields (the table's columns, in order) and the factor they are shown with.
OUTLIER_FIELDS = (("base_active", 100), ("peak_active", 100), ("burst_steps", 1),
                  ("err_base", 1), ("err_peak", 1), ("err_halflife_steps", 1))


def _n_ok(rows):
    return f"{rows.n - rows.n_failed}/{rows.n}"


class ReportBuilder:
    """Builds every section from the experiments' results.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Report folder.
    experiments : list of Experiment
        The experiments run.
    results : dict
        Cache key to result.
    keys : dict
        Experiment name to the list of cache keys of its entries.
    seeds : list of int
        Seeds.
    info : dict
        Run information (command, backend, computed/cached counts, wall times).
    """

    def __init__(self, out_dir, experiments, results, keys, seeds, info):
        self.out = pathlib.Path(out_dir)
        self.figdir = self.out / "figures"
        self.figdir.mkdir(parents=True, exist_ok=True)
        self.doc = Doc(self.out)
        self.exps = {e.name: e for e in experiments}
        self.rows = {e.name: Rows((en.labels, results[k]) for en, k in zip(e.entries, keys[e.name]))
                     for e in experiments}
        self.seeds = list(seeds)
        self.info = info
        self.rep = Representatives(self.seeds[0])
        self.summary = {}          # machine-readable summaries, for results.json
        self.comparisons = []      # (table, family, method, state, paper, summary) for the closing note
        self.figures = []

    # -------------------------------------------------------------- helpers
    def _keep(self, value, *path):
        """Store ``value`` in the nested summaries at ``path`` (for results.json)."""
        d = self.summary
        for k in path[:-1]:
            d = d.setdefault(k, {})
        d[path[-1]] = value

    def _states(self, fams):
        """Scenario of the first family's preset and its state labels."""
        sc = load_scenario(fams[0][1])
        return sc, state_labels(sc)

    def fig(self, fig, name, caption):
        """Save a figure and add it to the document.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
            The figure.
        name : str
            File name (without folder).
        caption : str
            Caption.
        """
        path = F.save(fig, self.figdir / name)
        self.figures.append(path)
        self.doc.img(path, caption)

    def families(self, exp, case):
        """Families present in an experiment's results for a case study.

        Parameters
        ----------
        exp : str
            Experiment name.
        case : str
            Case study.

        Returns
        -------
        list of (str, str)
            ``(family, preset)``.
        """
        seen = {}
        for lab, _ in self.rows[exp].pairs:
            if lab["case"] == case:
                seen.setdefault(lab["family"], lab["preset"])
        return list(seen.items())

    def cases(self, exp):
        """Case studies present in an experiment.

        Parameters
        ----------
        exp : str
            Experiment name.

        Returns
        -------
        list of str
        """
        return list(dict.fromkeys(lab["case"] for lab, _ in self.rows[exp].pairs))

    # -------------------------------------------------------------- tables
    def paper_table(self, table_key, exp, case="rendezvous"):
        """Paper value, our mean +- std [95 % CI] and ratio, per family (Tables 3-5).

        Parameters
        ----------
        table_key : str
            ``"table3"``, ``"table4"`` or ``"table5"``.
        exp : str
            Experiment name.
        case : str, optional
            Case study of the table.
        """
        T = X.PAPER_TABLES[table_key]
        rows = self.rows[exp].where(case=case)
        if not rows.n:
            return
        fams = self.families(exp, case)
        sc, labels = self._states(fams)
        self.doc.h(3, f"{T['title']}: paper vs ours ({case}, averaged |x| for t >= {sc.t_avg:g} s, "
                      f"{len(self.seeds)} seeds)")
        self.doc.p("Cells: our mean +- standard deviation over seeds, then the 95 % t-interval of the mean; "
                   "ratio = our mean / paper.")
        paper_sp = fmt(T.get("spike_percent"), 2) if T.get("spike_percent") else "-"
        summ = {}
        for fam, preset in fams:
            header = ["state"]
            for m in X.TABLE_METHODS:
                header += [f"{METHOD_NAMES[m]} paper", f"{METHOD_NAMES[m]} ours ({fam})", "ratio"]
            by_m = {m: rows.where(family=fam, method=m) for m in X.TABLE_METHODS}
            s_m = {m: summarize(by_m[m].values(avg_state)) for m in X.TABLE_METHODS}
            out = []
            for i, lab in enumerate(labels):
                line = [lab]
                for m in X.TABLE_METHODS:
                    pv = T["values"][m][i]
                    line += [fmt(pv, 3), _cell(s_m[m], i), _ratio(s_m[m]["mean"][i], pv)]
                    self.comparisons.append((table_key, fam, m, lab, pv, s_m[m], i))
                out.append(line)
            sp = by_m["snn-lqr-msif"].summary(spikes_percent)
            line = ["spikes (% possible)", "-", "-", "-", "-", "-", "-", paper_sp, _cell(sp, None, 2),
                    _ratio(sp["mean"], T.get("spike_percent"))]
            out.append(line)
            out.append(["runs ok"] + sum(([" ", _n_ok(by_m[m]), " "] for m in X.TABLE_METHODS), []))
            self.doc.p(f"**{fam}** (`{preset}`)")
            self.doc.table(header, out)
            summ[fam] = {m: s_m[m] for m in X.TABLE_METHODS}
            summ[fam]["spike_percent"] = sp
        # compact SNN column per family (the "Table 3 comparison")
        header = ["state", "paper SNN-LQR-MSIF"] + [f"SNN-LQR-MSIF {fam}" for fam, _ in fams] + \
                 [f"LQR-MSIF {fams[0][0]}"]
        out = []
        for i, lab in enumerate(labels):
            pv = T["values"]["snn-lqr-msif"][i]
            line = [lab, fmt(pv, 3)]
            for fam, _ in fams:
                s = summ[fam]["snn-lqr-msif"]
                line.append(f"{fmt_mean_std(s, i)} ({_ratio(s['mean'][i], pv)})")
            line.append(fmt_mean_std(summ[fams[0][0]]["lqr-msif"], i))
            out.append(line)
        line = ["spikes (%)", paper_sp]
        line += [fmt_mean_std(summ[fam]["spike_percent"], None, 2) for fam, _ in fams] + ["-"]
        out.append(line)
        self.doc.p(f"**{T['title']} comparison, spiking network of every preset family** "
                   "(mean +- std, ratio to the paper in parentheses):")
        self.doc.table(header, out)
        self._keep(summ, exp, table_key)
        groups = []
        for m in X.TABLE_METHODS:
            for fam, _ in fams:
                groups.append((m, fam, rows.where(family=fam, method=m).values(avg_state)))
        self.fig(F.distribution_figure(labels, groups, T["values"], f"{T['title']}: every seed vs the paper"),
                 f"{table_key}_distribution.png",
                 f"{T['title']}: averaged |x| of every seed (dots), family means (bars) and the paper's "
                 f"single run (dashed magenta).")

    def method_table(self, exp, case, methods=X.TABLE_METHODS, title=None):
        """Averaged |x| per state, method and family without paper values (workbench).

        Parameters
        ----------
        exp : str
            Experiment name.
        case : str
            Case study.
        methods : tuple of str, optional
            Methods.
        title : str, optional
            Paragraph above the table.
        """
        rows = self.rows[exp].where(case=case)
        fams = self.families(exp, case)
        if not fams:
            return
        sc, labels = self._states(fams)
        header = ["family", "method"] + labels + ["spikes (%)", "runs ok"]
        out = []
        summ = {}
        for fam, _ in fams:
            for m in methods:
                r = rows.where(family=fam, method=m)
                if not r.n:
                    continue
                s = summarize(r.values(avg_state))
                sp = r.summary(spikes_percent)
                out.append([fam, METHOD_NAMES.get(m, m)] + [_cell(s, i) for i in range(len(labels))]
                           + [fmt_mean_std(sp, None, 2), _n_ok(r)])
                summ.setdefault(fam, {})[m] = {"avg_abs_state": s, "spike_percent": sp}
        self.doc.p(title or f"Averaged |x| for t >= {sc.t_avg:g} s ({case}; mean +- std [95 % CI] over "
                            f"{len(self.seeds)} seeds; the paper gives no table here):")
        self.doc.table(header, out)
        self._keep(summ, exp, f"{case}_table")

    def time_series(self, exp, case, overrides, methods, what, fig_ref, marks=None, zoom=None, errors=None):
        """Representative-seed figures of one setting for every family.

        Parameters
        ----------
        exp : str
            Experiment name.
        case : str
            Case study.
        overrides : dict
            Scenario overrides of the setting.
        methods : list of str
            Methods to show.
        what : str
            Description for captions.
        fig_ref : str
            The paper's figure numbers.
        marks : list of float, optional
            Times to mark on spike figures.
        zoom : int, optional
            Zoom half-width (steps) around marks.
        errors : bool, optional
            Also plot estimation errors (default: for the workbench).
        """
        errors = (case == "workbench") if errors is None else errors
        for fam, preset in self.families(exp, case):
            sc, res = self.rep.get(preset, overrides, methods)
            if not res:
                continue
            tag = f"{exp}_{case}_{fam}"
            self.fig(F.states_figure(sc, res, f"{what}: {preset}, seed {self.rep.seed}"), f"{tag}_states.png",
                     f"{fig_ref}: controlled states, {what}, `{preset}`, seed {self.rep.seed}.")
            if errors:
                self.fig(F.errors_figure(sc, res, f"{what}: {preset}, seed {self.rep.seed}"), f"{tag}_errors.png",
                         f"{fig_ref}: estimation errors with the filters' +-3 sigma bounds, {what}, `{preset}`.")
            if "snn-lqr-msif" in res:
                self.fig(F.spikes_figure(sc, res["snn-lqr-msif"], f"{preset}", marks, zoom), f"{tag}_spikes.png",
                         f"Spike raster and active neurons (%), SNN-LQR-MSIF, {what}, `{preset}`, "
                         f"seed {self.rep.seed}.")

    # -------------------------------------------------------------- sections
    def section_nominal(self):
        """Experiment 1: nominal run (Figs. 4, 11, 12; Table 3)."""
        exp = "nominal"
        if "rendezvous" in self.cases(exp):
            self.paper_table("table3", exp)
            self.active_windows(exp, "rendezvous")
            self.time_series(exp, "rendezvous", {}, list(X.TABLE_METHODS), "nominal", "Fig. 11 / Fig. 12")
        if "workbench" in self.cases(exp):
            self.doc.h(3, "Workbench (Fig. 4)")
            self.method_table(exp, "workbench")
            self.active_windows(exp, "workbench")
            self.time_series(exp, "workbench", {}, list(X.TABLE_METHODS), "nominal", "Fig. 4")

    def active_windows(self, exp, case):
        """Mean active-neuron share in the case's early/late windows (Fig. 12's 20 % / 5 %).

        Parameters
        ----------
        exp : str
            Experiment name.
        case : str
            Case study.
        """
        win = X.CASES[case]["windows"]
        rows = self.rows[exp].where(case=case, method="snn-lqr-msif")
        header = ["family"] + [f"active % in [{a:g}, {b:g}) s" for a, b in win] + ["peak active %", "spikes %"]
        out = []
        for fam, _ in self.families(exp, case):
            r = rows.where(family=fam)
            s = summarize(r.values(lambda x: [100 * v for v in x["extras"]["active_windows"]], len(win)))
            pk = r.summary(lambda x: 100 * x["max_active_fraction"])
            out.append([fam] + [fmt_mean_std(s, i, 2) for i in range(len(win))]
                       + [fmt_mean_std(pk, None, 2), fmt_mean_std(r.summary(spikes_percent), None, 2)])
            self._keep({"windows": win, "active_percent": s, "peak_active_percent": pk},
                       exp, f"{case}_active_percent", fam)
        if case == "rendezvous":
            out.append(["paper (Fig. 12)", f"about {X.PAPER_CLAIMS['fig12_early_active_percent']:g}",
                        f"about {X.PAPER_CLAIMS['fig12_late_active_percent']:g}", "-",
                        f"{X.PAPER_CLAIMS['table3_spike_percent']:g}"])
        self.doc.p(f"Share of neurons active per step, SNN-LQR-MSIF ({case}):")
        self.doc.table(header, out)

    def section_uncertainty(self):
        """Experiment 2: model uncertainty (Figs. 6, 13; Table 4)."""
        exp = "uncertainty"
        if "rendezvous" in self.cases(exp):
            self.paper_table("table4", exp)
            ov = {"faults.model_scale": X.CASES["rendezvous"]["model_scale"]}
            self.time_series(exp, "rendezvous", ov, list(X.TABLE_METHODS), "estimators use 0.9 A", "Fig. 13")
        if "workbench" in self.cases(exp):
            self.doc.h(3, "Workbench, estimators and network use 0.8 A (Fig. 6)")
            self.method_table(exp, "workbench")
            ov = {"faults.model_scale": X.CASES["workbench"]["model_scale"]}
            self.time_series(exp, "workbench", ov, list(X.TABLE_METHODS), "estimators use 0.8 A", "Fig. 6")

    def section_outliers(self):
        """Experiment 3: measurement outliers (Figs. 7, 8, 14, 15; Table 5)."""
        exp = "outliers"
        for case in ("rendezvous", "workbench"):
            if case not in self.cases(exp):
                continue
            o = X.CASES[case]["outliers"]
            if case == "rendezvous":
                self.paper_table("table5", exp)
            else:
                self.doc.h(3, f"Workbench, sensor noise x{o['factor']:g} at t = "
                              f"{', '.join(f'{t:g}' for t in o['times'])} s (Figs. 7, 8)")
                self.method_table(exp, "workbench")
            self.outlier_table(exp, case)
            ref = "Figs. 14, 15" if case == "rendezvous" else "Figs. 7, 8"
            self.time_series(exp, case, X.outlier_overrides(case), list(X.TABLE_METHODS),
                             f"outliers x{o['factor']:g}", ref, marks=o["times"], zoom=10)

    def outlier_table(self, exp, case):
        """Active neurons and recovery around each outlier, mean +- std over seeds.

        Parameters
        ----------
        exp : str
            Experiment name.
        case : str
            Case study.
        """
        o = X.CASES[case]["outliers"]
        rows = self.rows[exp].where(case=case)
        header = ["family", "method", "outlier t (s)", "active % before", "peak active %",
                  "burst (steps)", "|C e| before", "|C e| peak", "error half-life (steps)"]
        out = []
        summ = {}
        for fam, _ in self.families(exp, case):
            for m in X.TABLE_METHODS:
                r = rows.where(family=fam, method=m)
                for j, t in enumerate(o["times"]):
                    def get(field, scale=1.0, j=j):
                        return lambda x: None if x["extras"]["outliers"][j].get(field) is None else \
                            scale * x["extras"]["outliers"][j][field]
                    spiking = m in X.SPIKING
                    cells = {f: r.summary(get(f, s)) for f, s in OUTLIER_FIELDS
                             if spiking or not f.endswith("active") and f != "burst_steps"}
                    nan = {"mean": float("nan"), "std": float("nan")}
                    out.append([fam, METHOD_NAMES[m], f"{t:g}"]
                               + [fmt_mean_std(cells.get(f, nan), None, 2) for f, _ in OUTLIER_FIELDS])
                    summ.setdefault(fam, {}).setdefault(m, {})[f"{t:g}"] = cells
        if case == "workbench":
            out.append(["paper (Fig. 8)", "SNN-LQR-MSIF", "3, 5, 6", "few", "about 40", "2-3", "-", "-", "-"])
        else:
            out.append(["paper (Fig. 15)", "SNN-LQR-MSIF", "100, 150, 200", "about 10", "about 50", "2-3",
                        "-", "-", "-"])
        self.doc.p(f"Response to each outlier ({case}): active share in the {20} steps before and the peak in "
                   "the 10 steps after; burst = steps until the active share is back half-way to its "
                   "baseline (the paper's 'rejected within 2-3 time steps'); |C e| = norm of the output "
                   "estimation error, its half-life = steps until it is back half-way.")
        self.doc.table(header, out)
        self._keep(summ, exp, f"{case}_outlier_response")

    def section_network_size(self):
        """Experiment 4: averaged error versus N (Fig. 9), smallest working and best N."""
        exp = "network-size"
        sizes = self.exps[exp].meta["sizes"]
        self.doc.p("Overall averaged error = mean over the states of the averaged |x_i| after t_avg. "
                   "A size **works** when at least 90 % of the seeds finish (a run that raises "
                   "`SimulationDiverged` counts as failed) and its mean error is within a factor 10 of the "
                   "smallest mean over the sweep (outside the blow-up of the paper's region 1); the table also "
                   "gives the smallest N within a factor 2 of the best, and the best N (smallest mean).")
        for case in self.cases(exp):
            rows = self.rows[exp].where(case=case)
            curves = []
            header = ["N"] + [f"{fam}: mean +- std [95 % CI] (failed)" for fam, _ in self.families(exp, case)]
            table = {N: [str(N)] for N in sizes}
            verdict = []
            for fam, preset in self.families(exp, case):
                stats = []
                for N in sizes:
                    r = rows.where(family=fam, method="snn-lqr-msif", p_N=N)
                    s = r.summary(overall)
                    s["fail"] = r.n_failed / max(1, r.n)
                    stats.append(s)
                    table[N].append(f"{_cell(s)} ({r.n_failed}/{r.n})")
                means = np.array([s["mean"] for s in stats], float)
                best_i = int(np.nanargmin(means)) if np.any(np.isfinite(means)) else None
                def smallest(factor):
                    ok = [N for N, s, m in zip(sizes, stats, means)
                          if s["fail"] <= 0.1 and np.isfinite(m) and best_i is not None and m <= factor * means[best_i]]
                    return ok[0] if ok else None

                min_working, min_close = smallest(10.0), smallest(2.0)
                ref = rows.where(family=fam, method="lqr-msif").summary(overall)
                curves.append({"family": fam, "N": sizes, "mean": means, "median": [s["median"] for s in stats],
                               "ci_low": [s["ci_low"] for s in stats], "ci_high": [s["ci_high"] for s in stats],
                               "fail": [s["fail"] for s in stats], "reference": ref["mean"],
                               "min_working": min_working})
                verdict.append([fam, str(min_working), str(min_close), str(sizes[best_i]) if best_i is not None else "-",
                                fmt_mean_std({"mean": means[best_i], "std": stats[best_i]["std"]})
                                if best_i is not None else "-", fmt_mean_std(ref)])
                self._keep({"sizes": sizes, "overall": stats, "min_working_N": min_working,
                            "min_N_within_2x": min_close, "best_N": sizes[best_i] if best_i is not None else None,
                            "lqr_msif": ref}, exp, case, fam)
            self.doc.h(3, f"{case}")
            self.doc.table(header, [table[N] for N in sizes])
            if case == "workbench":
                verdict.append(["paper (Fig. 9)", str(X.PAPER_CLAIMS["fig9_min_N"]), "-",
                                str(X.PAPER_CLAIMS["fig9_best_N"]), "-", "-"])
            self.doc.table(["family", "smallest working N (within 10x of best)", "smallest N within 2x of best",
                            "best N", "error at best N", "LQR-MSIF (reference)"], verdict)
            claims = {"min_N": X.PAPER_CLAIMS["fig9_min_N"], "best_N": X.PAPER_CLAIMS["fig9_best_N"]} \
                if case == "workbench" else None
            self.fig(F.network_size_figure(case, curves, claims), f"network_size_{case}.png",
                     f"Fig. 9 ({case}): overall averaged error vs N, mean (line), median (dotted) and 95 % "
                     f"interval (band) over {len(self.seeds)} seeds; dashed horizontal: LQR-MSIF, dash-dot "
                     f"vertical: smallest working N of each family.")

    def section_firing_rule(self):
        """Experiment 5: the (mu, nu) map of Fig. 5."""
        exp = "firing-rule"
        meta = self.exps[exp].meta
        mus, nus = meta["mu_multipliers"], meta["nu_multipliers"]
        self.doc.p(f"Grid {len(mus)} x {len(nus)}: mu and nu are the preset's values times "
                   f"{', '.join(f'{m:g}' for m in mus)}. Colour: mean overall averaged error over the seeds "
                   "divided by the preset cell's (white circle); the number in each cell is the mean share of "
                   "possible spikes. Cells where runs diverged say so.")
        for case in self.cases(exp):
            for fam, preset in self.families(exp, case):
                rows = self.rows[exp].where(case=case, family=fam)
                mean = np.full((len(mus), len(nus)), np.nan)
                spk = np.full_like(mean, np.nan)
                fail = np.zeros_like(mean)
                for i, a in enumerate(mus):
                    for j, b in enumerate(nus):
                        r = rows.where(p_mu_mult=a, p_nu_mult=b)
                        mean[i, j] = r.summary(overall)["mean"]
                        spk[i, j] = r.summary(spikes_percent)["mean"]
                        fail[i, j] = r.n_failed / max(1, r.n)
                i0, j0 = mus.index(1.0), nus.index(1.0)
                norm = mean / mean[i0, j0]
                mu0 = float(X.preset_value(preset, "network.mu"))
                nu0 = float(X.preset_value(preset, "network.nu"))
                self.doc.h(3, f"{case}, {fam} (`{preset}`)")
                header = ["mu \\ nu"] + [fmt(nu0 * b, 2) for b in nus]
                out = [[fmt(mu0 * a, 2)] + [f"{fmt(norm[i, j], 2)} ({fmt(spk[i, j], 2)} %)"
                                           + (f" {100 * fail[i, j]:.0f}% div" if fail[i, j] else "")
                                           for j in range(len(nus))] for i, a in enumerate(mus)]
                self.doc.table(header, out)
                bi = np.unravel_index(np.nanargmin(mean), mean.shape) if np.any(np.isfinite(mean)) else (i0, j0)
                self.doc.p(f"Best cell: mu = {fmt(mu0 * mus[bi[0]], 2)}, nu = {fmt(nu0 * nus[bi[1]], 2)} "
                           f"(error {fmt(norm[bi], 2)} x the preset's, {fmt(spk[bi], 2)} % spikes); preset cell "
                           f"error {fmt(mean[i0, j0], 3)} with {fmt(spk[i0, j0], 2)} % spikes.")
                self.fig(F.munu_figure(f"Fig. 5 ({case}, {preset}): normalised averaged error", mus, nus, norm,
                                       spk, fail, mu0, nu0), f"firing_rule_{case}_{fam}.png",
                         f"Fig. 5 ({case}, `{preset}`): normalised averaged error over (mu, nu); numbers: spikes "
                         f"in % of possible.")
                self._keep({"mu": [mu0 * a for a in mus], "nu": [nu0 * b for b in nus], "mean_overall": mean.tolist(),
                            "normalized": norm.tolist(), "spike_percent": spk.tolist(),
                            "failed_share": fail.tolist()}, exp, case, fam)

    def section_silencing(self):
        """Experiment 6: neurons switched off during the run."""
        exp = "silencing"
        for case in self.cases(exp):
            s = X.CASES[case]["silencing"]
            self.doc.h(3, f"{case}: {', '.join(f'{100 * f:.0f} %' for f in s['fractions'])} of N silenced at "
                          f"t = {', '.join(f'{t:g}' for t in s['times'])} s (nested sets)")
            header = ["family", "method", "phase", "share off", "rate/survivor silenced (1/s)",
                      "rate/neuron intact (1/s)", "rate ratio", "est. error silenced", "est. error intact"]
            out = []
            for fam, preset in self.families(exp, case):
                ph = X.silencing_phases(case, preset)
                nph = len(ph["fractions"])
                spans = [f"{ph['bounds'][i]:g}-{ph['bounds'][i + 1]:g} s" for i in range(nph)]
                labels = [f"{spans[i]}, {100 * ph['fractions'][i]:.0f} % off" for i in range(nph)]
                series = []
                for m in X.SPIKING:
                    r_s = self.rows[exp].where(case=case, family=fam, method=m, variant="silenced")
                    r_i = self.rows[exp].where(case=case, family=fam, method=m, variant="intact")

                    def rate(x):
                        return [p["rate_per_active"] for p in x["extras"]["phases"]]

                    def err(x):
                        return [float(np.mean(p["est_err"])) for p in x["extras"]["phases"]]

                    rs, ri = summarize(r_s.values(rate, nph)), summarize(r_i.values(rate, nph))
                    es, ei = summarize(r_s.values(err, nph)), summarize(r_i.values(err, nph))
                    for i in range(nph):
                        out.append([fam, METHOD_NAMES[m], spans[i],
                                    f"{100 * ph['fractions'][i]:.0f} %", fmt_mean_std(rs, i), fmt_mean_std(ri, i),
                                    _ratio(rs["mean"][i], ri["mean"][i]), fmt_mean_std(es, i), fmt_mean_std(ei, i)])
                    half = lambda q: (np.array(q["ci_high"]) - np.array(q["ci_low"])) / 2  # noqa: E731
                    col = F.METHOD_COLORS.get(m)
                    for variant, rq, eq, style in (("silenced", rs, es, "o-"), ("intact", ri, ei, "s--")):
                        series.append({"label": f"{m} {variant}", "rate": rq["mean"], "rate_ci": half(rq),
                                       "err": eq["mean"], "err_ci": half(eq), "style": style, "color": col})
                    self._keep({"phases": labels, "rate_silenced": rs, "rate_intact": ri, "err_silenced": es,
                                "err_intact": ei, "avg_abs_state_silenced": summarize(r_s.values(avg_state)),
                                "avg_abs_state_intact": summarize(r_i.values(avg_state))}, exp, case, fam, m)
                self.fig(F.silencing_figure(f"Silencing ({case}, {preset}): mean and 95 % interval over seeds",
                                            labels, series), f"silencing_{case}_{fam}.png",
                         f"Silencing ({case}, `{preset}`): spikes per second per surviving neuron and estimation "
                         f"error per phase, silenced vs the same seeds intact.")
                sc, res = self.rep.get(preset, X.silencing_overrides(case), ["snn-lqr-msif"])
                sc0, res0 = self.rep.get(preset, {}, ["snn-lqr-msif"])
                if res and res0:
                    self.fig(F.silencing_timeseries_figure(sc0, res["snn-lqr-msif"], res0["snn-lqr-msif"], s["times"],
                                                           s["fractions"], f"{preset}, seed {self.rep.seed}"),
                             f"silencing_{case}_{fam}_timeseries.png",
                             f"Silencing ({case}, `{preset}`, seed {self.rep.seed}): population rate per surviving "
                             f"neuron and estimation error over time, SNN-LQR-MSIF.")
            self.doc.table(header, out)
        self.doc.p("Averaged |x| after t_avg with silencing (the run's final phase has the largest share off):")
        for case in self.cases(exp):
            fams = self.families(exp, case)
            sc, states = self._states(fams)
            header = ["family", "method", "variant"] + states
            out = []
            for fam, _ in fams:
                for m in X.SPIKING:
                    for v in ("silenced", "intact"):
                        r = self.rows[exp].where(case=case, family=fam, method=m, variant=v)
                        s = summarize(r.values(avg_state))
                        out.append([fam, METHOD_NAMES[m], v] + [fmt_mean_std(s, i) for i in range(sc.nx)])
            self.doc.table(header, out)

    def section_fig2(self):
        """Experiment 7: the Fig. 2 variant (spiking MSIF + conventional LQR) next to the full network."""
        exp = "fig2-variant"
        for case in self.cases(exp):
            self.doc.h(3, case)
            self.method_table(exp, case, X.FIG2_METHODS)
            groups = []
            for fam, _ in self.families(exp, case):
                for m in X.FIG2_METHODS:
                    groups.append((fam, m, self.rows[exp].where(case=case, family=fam, method=m).values(overall)[:, 0]))
            self.fig(F.boxes_figure(f"Fig. 2 vs Fig. 3 ({case}): overall averaged error over seeds", groups,
                                    "overall averaged error"), f"fig2_variant_{case}.png",
                     f"Fig. 2 variant ({case}): SNN-MSIF+LQR vs SNN-LQR-MSIF and the non-spiking LQR-MSIF.")

    def section_tradeoff(self):
        """The improved design's trade-off: error versus spike share over decoder scales."""
        exp = "tradeoff"
        labels = self.exps[exp].meta["sweep"]
        self.doc.p("Sweep over `network.D_scale` (the preset's value times the multiplier; the sweep is a list of "
                   "relative overrides, `experiments.TRADEOFF_SWEEP`, and runs on every preset family). Larger "
                   "decoder weights mean fewer, bigger spikes.")
        for case in self.cases(exp):
            curves = []
            header = ["family", "sweep point", "D_scale", "overall error", "spikes (%)", "runs ok"]
            out = []
            for fam, preset in self.families(exp, case):
                pts = {"family": fam, "preset": preset, "labels": [], "spikes": [], "spikes_std": [], "err": [],
                       "err_std": []}
                for lab in labels:
                    r = self.rows[exp].where(case=case, family=fam, variant=lab)
                    if not r.n:
                        continue
                    e, sp = r.summary(overall), r.summary(spikes_percent)
                    d = r.pairs[0][0]["params"].get("network.D_scale")
                    pts["labels"].append(lab)
                    pts["spikes"].append(sp["mean"])
                    pts["spikes_std"].append(sp["std"] if np.isfinite(sp["std"]) else 0)
                    pts["err"].append(e["mean"])
                    pts["err_std"].append(e["std"] if np.isfinite(e["std"]) else 0)
                    out.append([fam, lab, fmt(d, 3), _cell(e), fmt_mean_std(sp, None, 2), _n_ok(r)])
                    self._keep({"D_scale": d, "overall": e, "spike_percent": sp}, exp, case, fam, lab)
                curves.append(pts)
            self.doc.h(3, case)
            self.doc.table(header, out)
            self.fig(F.tradeoff_figure(f"{case}: error vs spike share over the decoder scale", curves),
                     f"tradeoff_{case}.png", f"Trade-off ({case}): mean overall averaged error vs mean spike share, "
                                             f"error bars one standard deviation.")

    # -------------------------------------------------------------- front/back matter
    def preset_section(self):
        """The paper-code and corrected (and scaled) presets side by side, every difference explained."""
        self.doc.h(2, "Presets side by side")
        self.doc.p("Every key in which the preset families differ; 'why' quotes the comment in the preset file "
                   "(the corrected presets fix the paper's printed errors, the paper-code presets follow the "
                   "published MATLAB code; see docs/theory.md).")
        cases = list(dict.fromkeys(lab["case"] for rows in self.rows.values() for lab, _ in rows.pairs))
        for case in cases:
            header, rows = preset_differences(case)
            self.doc.h(3, case)
            self.doc.table(header, rows)

    def claims_table(self):
        """The paper's qualitative claims next to ours, per preset family."""
        S = self.summary
        C = X.PAPER_CLAIMS
        fams = list(dict.fromkeys(lab["family"] for rows in self.rows.values() for lab, _ in rows.pairs))
        rows = []

        def get(*path):
            d = S
            for k in path:
                if not isinstance(d, dict) or k not in d:
                    return None
                d = d[k]
            return d

        def per_fam(fn):
            out = []
            for f in fams:
                try:
                    v = fn(f)
                except (KeyError, TypeError, IndexError):
                    v = None
                out.append("-" if v is None else v)
            return out

        if get("network-size", "workbench"):
            rows.append(["Fig. 9: smallest working N (workbench)", str(C["fig9_min_N"])]
                        + per_fam(lambda f: str(S["network-size"]["workbench"][f]["min_working_N"])))
            rows.append(["Fig. 9: best N (workbench)", str(C["fig9_best_N"])]
                        + per_fam(lambda f: str(S["network-size"]["workbench"][f]["best_N"])))

        def outl(case, field, f, scale=1.0):
            cells = S["outliers"][f"{case}_outlier_response"][f]["snn-lqr-msif"]
            return ", ".join(fmt_mean_std(c[field], None, 2) for c in cells.values())

        if get("outliers", "workbench_outlier_response"):
            rows.append(["Fig. 8: peak active % at the outliers (workbench)",
                         f"about {C['fig8_peak_active_percent']:g}"] + per_fam(lambda f: outl("workbench", "peak_active", f)))
            rows.append(["Fig. 8: steps to reject an outlier (workbench)", C["fig8_reject_steps"]]
                        + per_fam(lambda f: outl("workbench", "burst_steps", f)))
        if get("outliers", "rendezvous_outlier_response"):
            rows.append(["Fig. 15: active % before the outliers (rendezvous)",
                         f"about {C['fig15_base_active_percent']:g}"]
                        + per_fam(lambda f: outl("rendezvous", "base_active", f)))
            rows.append(["Fig. 15: peak active % at the outliers (rendezvous)",
                         f"about {C['fig15_peak_active_percent']:g}"]
                        + per_fam(lambda f: outl("rendezvous", "peak_active", f)))
            rows.append(["Fig. 15: steps to reject an outlier (rendezvous)", "2-3"]
                        + per_fam(lambda f: outl("rendezvous", "burst_steps", f)))
        if get("nominal", "rendezvous_active_percent"):
            A = S["nominal"]["rendezvous_active_percent"]
            rows.append(["Fig. 12: active % before 100 s / after (rendezvous, per step)",
                         f"about {C['fig12_early_active_percent']:g} / {C['fig12_late_active_percent']:g}"]
                        + per_fam(lambda f: f"{fmt_mean_std(A[f]['active_percent'], 0, 2)} / "
                                            f"{fmt_mean_std(A[f]['active_percent'], 1, 2)}"))
        if get("nominal", "table3"):
            rows.append(["Table 3: spikes, % of possible (rendezvous)", f"{C['table3_spike_percent']:g}"]
                        + per_fam(lambda f: fmt_mean_std(S["nominal"]["table3"][f]["spike_percent"], None, 2)))
        if rows:
            self.doc.h(3, "The paper's other claims")
            self.doc.p("Outlier columns list the three outliers in order (mean +- std over seeds).")
            self.doc.table(["claim", "paper"] + fams, rows)

    def closing_note(self):
        """Per paper table: the paper's value and our mean +- std, and where we differ."""
        self.doc.h(2, "Closing note: paper vs ours, and why we differ")
        self.claims_table()
        by_table = {}
        for table, fam, m, lab, pv, s, i in self.comparisons:
            by_table.setdefault(table, []).append((fam, m, lab, pv, s, i))
        for table, items in by_table.items():
            self.doc.h(3, X.PAPER_TABLES[table]["title"])
            header = ["family", "method"] + list(dict.fromkeys(lab for _, _, lab, _, _, _ in items))
            grid = {}
            for fam, m, lab, pv, s, i in items:
                grid.setdefault((fam, m), []).append(
                    f"{fmt(pv, 2)} / {fmt_mean_std(s, i, 2)}")
            self.doc.table(header, [[f, METHOD_NAMES[m]] + v for (f, m), v in grid.items()])
            far = []
            for fam, m, lab, pv, s, i in items:
                mean, lo, hi = s["mean"][i], s["min"][i], s["max"][i]
                if np.isfinite(mean) and pv and not (0.5 <= mean / pv <= 2):
                    inside = "inside" if lo <= pv <= hi else "outside"
                    far.append(f"{fam} {METHOD_NAMES[m]} {lab}: paper {fmt(pv, 3)}, ours {fmt_mean_std(s, i)} "
                               f"({mean / pv:.2g}x; the paper's value is {inside} our seed range "
                               f"[{fmt(lo, 2)}, {fmt(hi, 2)}])")
            self.doc.p("Cells: paper / ours (mean +- std). Differences beyond a factor 2:" if far else
                       "Cells: paper / ours (mean +- std). Every value is within a factor 2 of the paper.")
            self.doc.ul(far)
        self.doc.p("Why (structural reasons, independent of the seed):")
        self.doc.ul(WHY)

    def timing_section(self, t_figures):
        """Wall time, runs computed and reused, and what dominates the compute.

        Parameters
        ----------
        t_figures : float
            Seconds spent on figures and the report.
        """
        info = self.info
        self.doc.h(2, "Timing")
        cpu = {}
        per_preset = {}
        seen = set()
        for name, rows in self.rows.items():
            total = 0.0
            for (lab, r), key in zip(rows.pairs, self.info["keys"][name]):
                w = float(r.get("wall_s") or 0)
                total += w
                if key not in seen:
                    seen.add(key)
                    per_preset[lab["preset"]] = per_preset.get(lab["preset"], 0.0) + w
            cpu[name] = total
        self.doc.ul([
            f"**Total wall time: {info['total_s']:.1f} s** ({info['total_s'] / 60:.1f} min) on {info['backend']}; "
            f"sweep {info['sweep_s']:.1f} s, representative runs, figures and report {t_figures:.1f} s.",
            f"Runs: {info['unique']} distinct ({info['computed']} computed now, {info['cached']} reused from "
            f"`runs/`), {info['failed']} not finished (diverged or lost).",
            "Run time by experiment (sum of single-run wall times, shared runs counted in each): "
            + ", ".join(f"{k} {v:.0f} s" for k, v in sorted(cpu.items(), key=lambda kv: -kv[1])),
            "Run time by preset (each distinct run once): "
            + ", ".join(f"{k} {v:.0f} s" for k, v in sorted(per_preset.items(), key=lambda kv: -kv[1])),
        ])
        self.summary["timing"] = {"by_experiment_s": cpu, "by_preset_s": per_preset, "figures_s": t_figures}

    def build(self):
        """Assemble the whole document.

        Returns
        -------
        Doc
        """
        t0 = time.perf_counter()
        info = self.info
        d = self.doc
        d.h(1, "SNN-LQR-MSIF: reproduction of the paper's experiments")
        d.p(f"Ahmadvand, Sharif and Banad, *Neuromorphic robust framework for concurrent estimation and control "
            f"using spiking neural networks*. Every number below is a distribution over **{len(self.seeds)} "
            f"seeds** ({self.seeds[0]}..{self.seeds[-1]}); for one seed all methods see the same plant and "
            f"sensor noise (paired comparison). The paper reports single runs with unknown seeds.")
        header_at = len(d.blocks)
        d.p("To reproduce one run exactly: `snnctrl.simulate(snnctrl.load_scenario(preset).with_overrides(overrides), "
            "method, seed=seed)` with the values of its row in the CSV or `results.json`.")
        sections = [("nominal", self.section_nominal), ("uncertainty", self.section_uncertainty),
                    ("outliers", self.section_outliers), ("network-size", self.section_network_size),
                    ("firing-rule", self.section_firing_rule), ("silencing", self.section_silencing),
                    ("fig2-variant", self.section_fig2), ("tradeoff", self.section_tradeoff)]
        n = 0
        for name, fn in sections:
            if name in self.exps:
                n += 1
                e = self.exps[name]
                d.h(2, f"{n}. {e.title} ({e.paper_ref})")
                fn()
        self.preset_section()
        self.closing_note()
        t_fig = time.perf_counter() - t0
        info["total_s"] = info["sweep_s"] + t_fig + info.get("setup_s", 0.0)
        self.timing_section(t_fig)
        d.blocks.insert(header_at, ("ul", [
            f"Command: `{info['command']}`",
            f"Date: {info['date']}; snnctrl {__version__}, core {core_fingerprint()}, Python "
            f"{platform.python_version()}, {platform.machine()}",
            f"Backend: {info['backend']}; **total wall time {info['total_s']:.1f} s** "
            f"({info['total_s'] / 60:.1f} min; see Timing)",
            f"Experiments: {', '.join(self.exps)}",
            "Machine-readable: `results.json` (every run's labels, spec and metrics, and the summaries), "
            "one CSV per experiment; single runs are cached in `runs/` and reused by a rerun with the same --out."]))
        return d


#: Structural reasons for the differences (the closing note's "why").
WHY = [
    "**Non-spiking, paper-code preset**: the published code feeds the *true* state to the LQR of LQG and "
    "LQR-MSIF (`controller.feedback = \"true-state\"`), so their averaged errors are the deterministic LQR "
    "transient plus process noise; they hardly vary with the seed (std ~1e-5) and match Table 3's x within "
    "a few % while y and z come out about 1.4-1.6 times larger. That gap is deterministic: it is not the "
    "seed, and changing dt (0.05/0.1), lambda, delta or the CW matrix variant does not close it; the "
    "paper's runs must have used a setting we cannot recover from the text or the code.",
    "**Non-spiking, corrected preset**: the LQR acts on the estimate (LQG proper), so the errors carry the "
    "estimation error and vary with the seed; the corrected CW matrix (`3n^2 z`) and the spectral-density "
    "reading of Q change little here.",
    "**MSIF gain saturated**: with R >= 0.01 > delta the MSIF gain is the constant `C^+`, so the "
    "velocities are never corrected by measurements (a property of the method as published); LQR-MSIF "
    "and the spiking networks inherit it.",
    "**SNN-LQR-MSIF, paper-code preset**: held spikes (`s = 1` for a step), the code's fast weights and "
    "`randn` decoders make the network's error vary by a factor of several between seeds; the paper's "
    "single run is one draw of that distribution (its 2.4 % spikes match our paper-code spike share).",
    "**SNN-LQR-MSIF, corrected preset**: impulse spikes with greedy resolution code the state more "
    "precisely with far fewer spikes, but one decoder scale serves positions (tens of m) and velocities "
    "(~1 m/s), so the velocity states are coded coarsely and the positions settle 5-15 times above "
    "LQR-MSIF; the scaled preset (per-state coordinates, leak compensation) removes most of that gap.",
    "**Table 4, corrected presets**: the LQR acts on the estimate, and an estimator that uses 0.9 A (the "
    "kinematic rows too: it believes x' = 0.9 v) is biased, so LQG ends about 1.2 m off in x and z and the "
    "spiking networks with it; in the published code the non-spiking LQR sees the true state, which is why "
    "the paper's Table 4 LQG / LQR-MSIF columns equal Table 3's (and ours do for the paper-code preset).",
    "**Table 5, SNN x = 0.0001 m**: 200 times below the non-spiking methods' 0.022 m for the same "
    "quantity, and below every other SNN value in Tables 3-5; we find no seed or preset near it and "
    "read it as a misprint.",
    "**Active-neuron share (Fig. 12)**: if 'active' means 'spiked in that step' (our definition), the time "
    "average of the active share equals the spike share whenever a neuron fires at most once per step, as in "
    "the paper-code network; the paper's 20 % early and 5 % later would then mean about 9 % of possible "
    "spikes, not the 2.4 % it reports. The paper probably counts neurons active over a longer window; our "
    "numbers are per step.",
    "**Silencing**: the survivors raise their rates (about 1 / (1 - share off)) and the estimate holds up "
    "to 60 %; with 90 % off, 35 of 350 neurons must code six states and some rendezvous seeds lose the "
    "estimate (large mean, large std), the scaled design and the Fig. 2 variant much less so.",
    "**Outlier bursts**: in the paper-code network a held spike lasts a whole step, so an outlier makes "
    "~50 % of the neurons fire for ~10 steps (Fig. 15's 50 %); with impulse spikes a few neurons absorb "
    "the same error within one or two steps, so the corrected network's peak active share is far lower.",
]


# ============================================================== machine-readable outputs
def _flat(prefix, v, out):
    """Flatten nested dicts/lists into ``out`` with dotted keys."""
    if isinstance(v, dict):
        items = v.items()
    elif isinstance(v, list):
        items = enumerate(v)
    else:
        out[prefix.rstrip(".")] = v
        return
    for k, x in items:
        _flat(f"{prefix}{k}.", x, out)


def write_csvs(out_dir, experiments, results, keys):
    """One CSV per experiment, one row per run (labels, status, metrics, extras flattened).

    Parameters
    ----------
    out_dir : pathlib.Path
        Report folder.
    experiments : list of Experiment
        Experiments.
    results : dict
        Cache key to result.
    keys : dict
        Experiment name to the keys of its entries.

    Returns
    -------
    list of pathlib.Path
    """
    written = []
    for e in experiments:
        rows = []
        for en, key in zip(e.entries, keys[e.name]):
            r = results[key]
            lab = en.labels
            row = {"experiment": e.name, "case": lab["case"], "family": lab["family"], "preset": lab["preset"],
                   "method": lab["method"], "seed": lab["seed"], "variant": lab["variant"],
                   "overrides": json.dumps(en.spec.get("overrides") or {}, sort_keys=True),
                   "status": r.get("status"), "key": key}
            for k, v in lab["params"].items():
                row[f"param.{k}"] = v
            for name in ("avg_abs_state", "avg_abs_est_error"):
                for i, v in enumerate(r.get(name) or []):
                    row[f"{name}.{i}"] = v
            for name in ("spike_fraction", "max_active_fraction", "N", "wall_s", "message"):
                row[name] = r.get(name)
            flat = {}
            _flat("extras.", r.get("extras") or {}, flat)
            row.update(flat)
            rows.append(row)
        cols = list(dict.fromkeys(k for row in rows for k in row))
        path = pathlib.Path(out_dir) / f"{e.name}.csv"
        with path.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            for row in rows:
                w.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in cols})
        written.append(path)
    return written


def _json_safe(x):
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return _json_safe(x.tolist())
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def write_results_json(path, experiments, results, keys, summary, info, seeds):
    """``results.json``: run information, the paper's numbers, every run and the summaries.

    Parameters
    ----------
    path : pathlib.Path
        Target file.
    experiments : list of Experiment
        Experiments.
    results : dict
        Cache key to result.
    keys : dict
        Experiment name to the keys of its entries.
    summary : dict
        Summaries gathered while building the report.
    info : dict
        Run information.
    seeds : list of int
        Seeds.

    Returns
    -------
    pathlib.Path
    """
    doc = {
        "meta": {**{k: v for k, v in info.items() if k != "keys"}, "seeds": list(seeds), "version": __version__,
                 "core": core_fingerprint(), "presets": list(preset_names())},
        "paper": {"tables": X.PAPER_TABLES, "claims": X.PAPER_CLAIMS},
        "experiments": {},
    }
    for e in experiments:
        doc["experiments"][e.name] = {
            "title": e.title, "paper_ref": e.paper_ref, "meta": e.meta,
            "runs": [{"key": k, "labels": en.labels, "spec": en.spec, "result": results[k]}
                     for en, k in zip(e.entries, keys[e.name])],
            "summary": summary.get(e.name, {}),
        }
    doc["timing"] = summary.get("timing", {})
    path = pathlib.Path(path)
    path.write_text(json.dumps(_json_safe(doc), separators=(",", ":")))
    return path


def write_report(out_dir, experiments, outcome, seeds, info):
    """Build and write report.md, report.html, results.json and the CSVs.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Report folder.
    experiments : list of Experiment
        Experiments run.
    outcome : SweepOutcome
        The executor's results (keys in the order of the concatenated entries).
    seeds : list of int
        Seeds.
    info : dict
        ``command``, ``backend``, ``sweep_s``, ``setup_s``, ``computed``, ``cached``.

    Returns
    -------
    dict
        Paths by kind (``md``, ``html``, ``json``, ``csv``, ``figures``) and ``total_s``.
    """
    out = pathlib.Path(out_dir)
    keys, i = {}, 0
    for e in experiments:
        keys[e.name] = outcome.keys[i:i + len(e.entries)]
        i += len(e.entries)
    info = dict(info)
    info.update(keys=keys, unique=len(outcome.results), failed=outcome.failed,
                date=datetime.datetime.now().isoformat(timespec="seconds"))
    rb = ReportBuilder(out, experiments, outcome.results, keys, seeds, info)
    doc = rb.build()
    md = out / "report.md"
    md.write_text(doc.markdown())
    page = out / "report.html"
    page.write_text(doc.html("SNN-LQR-MSIF reproduction"))
    csvs = write_csvs(out, experiments, outcome.results, keys)
    js = write_results_json(out / "results.json", experiments, outcome.results, keys, rb.summary, info, seeds)
    return {"md": md, "html": page, "json": js, "csv": csvs, "figures": rb.figures, "total_s": info["total_s"]}
