"""The reproduction report: summaries and sections, report.md / report.html, results.json, CSVs.

:func:`write_report` splits the sweep's results by experiment; every experiment analyses
its rows into a summary (:mod:`.experiments`) and renders its section from it, side by
side in worker processes while this process writes the CSVs (:mod:`.render_pool`). This
module adds the front and back matter (run information, presets side by side, the
closing note, timing) and writes ``results.json`` from the same summaries.
:func:`analyse` makes the summaries alone.
"""

import datetime
import json
import pathlib
import platform
import re
import time

import numpy as np

from .. import __version__
from ..files import write_text
from ..presets import load_scenario, preset_text
from ..styles import method_label
from .doc import Doc
from .experiments import REGISTRY
from .outputs import write_csvs, write_results_json
from .rows import experiment_rows
from .render_pool import render_sections
from .stats import fmt, fmt_mean_std
from .sweep import CASES, family_presets, settings
from .tables import PAPER_CASE, discussion, paper, states_of, table_methods
from .worker import core_fingerprint


def analyse(experiments, results, keys):
    """Every experiment's rows and summary (its ``analyse`` output), both by name.

    Parameters
    ----------
    experiments : list of Experiment
    results, keys : dict
        As for :func:`~snnctrl.reproduce.outputs.write_csvs`.
    """
    rows = rows_by_experiment(experiments, results, keys)
    return rows, {name: REGISTRY[name].analyse(r) for name, r in rows.items()}


def rows_by_experiment(experiments, results, keys):
    """Experiment name to its Rows (the runs of its entries, in order).

    Parameters
    ----------
    experiments : list of Experiment
    results, keys : dict
        As for :func:`~snnctrl.reproduce.outputs.write_csvs`.
    """
    return {e.name: experiment_rows(e, results, keys[e.name]) for e in experiments}


def _toml_comments(text):
    """``section.key`` -> the end-of-line comment of that key (tomllib drops comments)."""
    out, section = {}, ""
    for line in text.splitlines():
        if m := re.match(r"^\[([^\]]+)\]", line.strip()):
            section = m.group(1)
        elif m := re.match(r'^([A-Za-z_]\w*)\s*=\s*(?:[^"#]|"[^"]*")*#(.*)$', line.strip()):
            out[f"{section}.{m.group(1)}"] = m.group(2).strip()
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


def _preset_differences(case, families=None):
    """Header and rows of the keys in which a case study's preset families differ, with the files' comments."""
    fams = family_presets(case, families)
    cfgs = {p: load_scenario(p).config for _, p in fams}
    notes = {p: _toml_comments(preset_text(p)) for _, p in fams}
    # keys the file leaves uncommented take the comment of the same family's other case study
    for fam, p in fams:
        for _, _, op in settings([c for c in CASES if c != case], [fam]):
            for k, v in _toml_comments(preset_text(op)).items():
                notes[p].setdefault(k, v + f" (as in `{op}`)")
    header = ["key"] + [f"{f} (`{p}`)" for f, p in fams] + ["why (from the preset files)"]
    rows = []
    for section in ("model", "simulation", "noise", "controller", "estimator", "network", "faults"):
        for key in dict.fromkeys(k for p in cfgs for k in cfgs[p][section]):
            vals = [cfgs[p][section].get(key) for _, p in fams]
            if all(json.dumps(v, sort_keys=True) == json.dumps(vals[0], sort_keys=True) for v in vals):
                continue
            dotted = f"{section}.{key}"
            why = [f"{fam}: {notes[p][dotted]}" for (fam, p), v in zip(fams, vals)
                   if fam != "corrected" and json.dumps(v) != json.dumps(vals[0]) and dotted in notes[p]]
            if fams and fams[0][0] == "corrected" and dotted in notes[fams[0][1]]:
                why.append(f"corrected: {notes[fams[0][1]][dotted]}")
            if not why and dotted in DIFF_NOTES:
                why.append(DIFF_NOTES[dotted])
            rows.append([f"`{dotted}`"] + [_short(v) for v in vals] + ["; ".join(why) or "-"])
    return header, rows


def _families(rows):
    return list(dict.fromkeys(lab["family"] for r in rows.values() for lab, _ in r.pairs))


def _preset_section(doc, rows):
    doc.h(2, "Presets side by side")
    doc.p("Every key in which the preset families differ; 'why' quotes the comment in the preset file "
          "(the corrected presets fix the paper's printed errors, the paper-code presets follow the "
          "published MATLAB code; see docs/theory.md).")
    for case in dict.fromkeys(c for r in rows.values() for c in r.cases()):
        header, lines = _preset_differences(case)
        doc.h(3, case)
        doc.table(header, lines)


def _paper_comparison(doc, key, by_fam, preset):
    """Paper / ours per family, method and state of one paper table, and what lies beyond 2x."""
    T = paper()["tables"][key]
    labels = states_of(preset)[1]
    doc.h(3, T["title"])
    grid, far = {}, []
    for fam, S in by_fam.items():
        for i, lab in enumerate(labels):
            for m in table_methods():
                pv, s = T["values"][m][i], S[m]
                grid.setdefault((fam, m), []).append(f"{fmt(pv, 2)} / {fmt_mean_std(s, i, 2)}")
                mean, lo, hi = s["mean"][i], s["min"][i], s["max"][i]
                if np.isfinite(mean) and pv and not (0.5 <= mean / pv <= 2):
                    inside = "inside" if lo <= pv <= hi else "outside"
                    far.append(f"{fam} {method_label(m)} {lab}: paper {fmt(pv, 3)}, ours {fmt_mean_std(s, i)} "
                               f"({mean / pv:.2g}x; the paper's value is {inside} our seed range "
                               f"[{fmt(lo, 2)}, {fmt(hi, 2)}])")
    doc.table(["family", "method"] + labels, [[f, method_label(m)] + v for (f, m), v in grid.items()])
    doc.p("Cells: paper / ours (mean +- std). Differences beyond a factor 2:" if far else
          "Cells: paper / ours (mean +- std). Every value is within a factor 2 of the paper.")
    doc.ul(far)


def _closing_note(doc, rows, summaries):
    doc.h(2, "Closing note: paper vs ours, and why we differ")
    fams = _families(rows)
    claims = [line for name, S in summaries.items() if hasattr(REGISTRY[name], "claims")
              for line in REGISTRY[name].claims(S, fams)]
    if claims:
        doc.h(3, "The paper's other claims")
        doc.p("Outlier columns list the three outliers in order (mean +- std over seeds).")
        doc.table(["claim", "paper"] + fams, claims)
    for key, T in paper()["tables"].items():
        by_fam = summaries.get(T["experiment"], {}).get(key)
        if by_fam:
            _paper_comparison(doc, key, by_fam, rows[T["experiment"]].families(PAPER_CASE)[0][1])
    doc.p("Why (structural reasons, independent of the seed):")
    doc.ul(discussion())


def _timing(doc, rows, info, t_figures):
    """Wall time, runs computed and reused, and what dominates the compute; returns its summary."""
    cpu, per_preset, seen = {}, {}, set()
    for name, r in rows.items():
        cpu[name] = 0.0
        for (lab, res), key in zip(r.pairs, info["keys"][name]):
            w = float(res.get("wall_s") or 0)
            cpu[name] += w
            if key not in seen:
                seen.add(key)
                per_preset[lab["preset"]] = per_preset.get(lab["preset"], 0.0) + w
    doc.h(2, "Timing")
    doc.ul([
        f"**Total wall time: {info['total_s']:.1f} s** ({info['total_s'] / 60:.1f} min) on {info['backend']}; "
        f"sweep {info['sweep_s']:.1f} s, representative runs, figures and report {t_figures:.1f} s.",
        f"Runs: {info['unique']} distinct ({info['computed']} computed now, {info['cached']} reused from "
        f"`runs/`), {info['failed']} not finished (diverged or lost).",
        "Run time by experiment (sum of single-run wall times, shared runs counted in each): "
        + ", ".join(f"{k} {v:.0f} s" for k, v in sorted(cpu.items(), key=lambda kv: -kv[1])),
        "Run time by preset (each distinct run once): "
        + ", ".join(f"{k} {v:.0f} s" for k, v in sorted(per_preset.items(), key=lambda kv: -kv[1])),
    ])
    return {"by_experiment_s": cpu, "by_preset_s": per_preset, "figures_s": t_figures}


def render(out_dir, experiments, rows, seeds, info, progress=None, workers=1, meanwhile=None):
    """``(doc, figure paths, summaries, timing summary)``: the whole document, its figures written under ``out_dir/figures``.

    Parameters
    ----------
    out_dir : pathlib.Path
    experiments : list of Experiment
    rows : dict
        Experiment name to its Rows; each experiment's summary is made with its section.
    seeds : list of int
    info : dict
        Run information (``command``, ``backend``, ``sweep_s``, ``keys``...).
    progress : callable, optional
        ``progress(done, total, experiment)``: experiments rendered, the last one finished.
    workers : int, optional
        Processes that analyse and render the experiments' sections side by side (:mod:`.render_pool`).
    meanwhile : callable, optional
        Work of this process while the sections are rendered (:func:`.render_pool.render_sections`).
    """
    t0 = time.perf_counter()
    doc = Doc(out_dir)
    doc.h(1, "SNN-LQR-MSIF: reproduction of the paper's experiments")
    doc.p(f"Ahmadvand, Sharif and Banad, *Neuromorphic robust framework for concurrent estimation and control "
          f"using spiking neural networks*. Every number below is a distribution over **{len(seeds)} "
          f"seeds** ({seeds[0]}..{seeds[-1]}); for one seed all methods see the same plant and "
          f"sensor noise (paired comparison). The paper reports single runs with unknown seeds.")
    header_at = len(doc.blocks)
    doc.p("To reproduce one run exactly: `snnctrl.simulate(snnctrl.load_scenario(preset).with_overrides(overrides), "
          "method, seed=seed)` with the values of its row in the CSV or `results.json`.")
    by_name = {e.name: e for e in experiments}
    names = [m for m in REGISTRY if m in by_name]
    tasks = {name: {"number": n, "name": name, "title": f"{by_name[name].title} ({by_name[name].paper_ref})",
                    "rows": rows[name], "seeds": list(seeds)}
             for n, name in enumerate(names, 1)}
    if progress:
        progress(0, len(names), "starting")
    figures, summaries = [], {}
    for name, (blocks, paths, summary) in render_sections(out_dir, tasks, workers, progress, meanwhile).items():
        doc.blocks.extend(blocks)
        figures.extend(paths)
        summaries[name] = summary
    _preset_section(doc, rows)
    _closing_note(doc, rows, summaries)
    t_fig = time.perf_counter() - t0
    info["total_s"] = info["sweep_s"] + t_fig + info.get("setup_s", 0.0)
    timing = _timing(doc, rows, info, t_fig)
    doc.blocks.insert(header_at, ("ul", [
        f"Command: `{info['command']}`",
        f"Date: {info['date']}; snnctrl {__version__}, core {core_fingerprint()}, Python "
        f"{platform.python_version()}, {platform.machine()}",
        f"Backend: {info['backend']}; **total wall time {info['total_s']:.1f} s** "
        f"({info['total_s'] / 60:.1f} min; see Timing)",
        f"Experiments: {', '.join(by_name)}",
        "Machine-readable: `results.json` (every run's labels, spec and metrics, and the summaries), "
        "one CSV per experiment; single runs are cached in `runs/` and reused by a rerun with the same --out."]))
    return doc, figures, summaries, timing


def write_report(out_dir, experiments, outcome, seeds, info, progress=None, workers=1):
    """Analyse, then write the CSVs, report.md, report.html and results.json.

    Parameters
    ----------
    out_dir : str or pathlib.Path
    experiments : list of Experiment
    outcome : SweepOutcome
        The executor's results (keys in the order of the concatenated entries).
    seeds : list of int
    info : dict
        Run information: ``command``, ``backend``, ``sweep_s``, ``computed``, ``cached``.
    progress : callable, optional
        ``progress(done, total, experiment)`` while the experiments are rendered.
    workers : int, optional
        Processes that render the experiments' sections side by side.

    Returns
    -------
    dict
        Paths by kind (``md``, ``html``, ``json``, ``csv``, ``figures``) and ``total_s``.
    """
    out = pathlib.Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    keys, i = {}, 0
    for e in experiments:
        keys[e.name] = outcome.keys[i:i + len(e.entries)]
        i += len(e.entries)
    info = dict(info, keys=keys, unique=len(outcome.results), failed=outcome.failed,
                date=datetime.datetime.now().isoformat(timespec="seconds"))
    seeds = list(seeds)
    rows = rows_by_experiment(experiments, outcome.results, keys)
    csvs = []
    doc, figs, summaries, timing = render(out, experiments, rows, seeds, info, progress=progress, workers=workers,
                                          meanwhile=lambda: csvs.extend(write_csvs(out, experiments, outcome.results,
                                                                                   keys)))
    md, page = out / "report.md", out / "report.html"
    write_text(md, doc.markdown())
    write_text(page, doc.html("SNN-LQR-MSIF reproduction"))
    js = write_results_json(out / "results.json", experiments, outcome.results, keys,
                            dict(summaries, timing=timing), info, seeds)
    return {"md": md, "html": page, "json": js, "csv": csvs, "figures": figs, "total_s": info["total_s"]}
