"""The paper's experiments as lists of run specs, and the paper's published numbers.

An experiment is a name and a list of :class:`Entry` objects: a run spec (what to
simulate; the cache key) plus labels (how the report groups it: case study, preset
family, method, seed, swept parameter). Specs that describe the same run (e.g. the
nominal SNN run, the N = 350 point of the network-size sweep and the x1 point of the
decoder-scale sweep) are the same dictionary, so they are computed once.

Preset families per case study: ``corrected`` (``workbench``, ``rendezvous``),
``paper-code`` (``*-paper-code``) and, when the presets exist, ``scaled``
(``*-scaled``: the improved spiking design). Any other family can be added to
:data:`FAMILIES`.
"""

import numpy as np

from ..presets import load_scenario, preset_names

#: Case studies and what each experiment does to them (times in seconds).
CASES = {
    "workbench": {
        "title": "Case study 1: workbench (double integrator)",
        "model_scale": 0.8,                                       # Fig. 6
        "outliers": {"times": [3.0, 5.0, 6.0], "factor": 500.0},  # Figs. 7, 8
        "windows": [[0.0, 2.0], [2.0, 10.0]],                     # active share early / later
        "silencing": {"times": [2.0, 4.0, 6.0], "fractions": [0.3, 0.6, 0.9]},
    },
    "rendezvous": {
        "title": "Case study 2: satellite rendezvous (Clohessy-Wiltshire)",
        "model_scale": 0.9,                                             # Fig. 13, Table 4
        "outliers": {"times": [100.0, 150.0, 200.0], "factor": 200.0},  # Figs. 14, 15, Table 5
        "windows": [[0.0, 100.0], [100.0, 360.0]],                      # Fig. 12: ~20 % early, ~5 % later
        "silencing": {"times": [120.0, 180.0, 240.0], "fractions": [0.3, 0.6, 0.9]},
    },
}

#: Preset family -> preset name pattern (``{case}`` is replaced).
FAMILIES = {"corrected": "{case}", "paper-code": "{case}-paper-code", "scaled": "{case}-scaled"}

#: Methods of the comparison tables (Tables 3-5).
TABLE_METHODS = ("lqg", "lqr-msif", "snn-lqr-msif")
#: Method of the paper's Fig. 2 variant and the full network it is compared with.
FIG2_METHODS = ("lqr-msif", "snn-lqr-msif", "snn-msif+lqr")
SPIKING = ("snn-lqr-msif", "snn-msif+lqr")

#: Fig. 9 grid (N = 50..400 step 50) extended to 2000.
NETWORK_SIZES = (50, 100, 150, 200, 250, 300, 350, 400, 500, 750, 1000, 1500, 2000)
#: Fig. 5 grid: multipliers of the preset's mu (rows) and nu (columns); 1 is the preset.
MU_MULTIPLIERS = (0.01, 0.1, 1.0, 10.0, 100.0, 1000.0)
NU_MULTIPLIERS = (0.01, 0.1, 1.0, 10.0, 100.0, 1000.0)
#: Decoder-scale trade-off sweep: a list of (label, relative overrides); works with any preset.
TRADEOFF_SWEEP = tuple((f"D_scale x{m:g}", {"network.D_scale": m}) for m in (0.25, 0.5, 1.0, 2.0, 4.0))

#: The paper's Tables 3-5 (rendezvous, averaged |x| after t = 300 s), states x, y, z, vx, vy, vz.
PAPER_TABLES = {
    "table3": {
        "title": "Table 3: nominal", "experiment": "nominal",
        "values": {"lqg": [0.0223, 0.0057, 0.0048, 0.0012, 0.0005, 0.0005],
                   "lqr-msif": [0.0222, 0.0057, 0.0048, 0.0012, 0.0005, 0.0005],
                   "snn-lqr-msif": [0.3924, 0.3626, 0.0936, 0.0018, 0.0002, 0.0030]},
        "spike_percent": 2.4,
    },
    "table4": {
        "title": "Table 4: model uncertainty (0.9 A)", "experiment": "uncertainty",
        "values": {"lqg": [0.0223, 0.0058, 0.0049, 0.0012, 0.0005, 0.0005],
                   "lqr-msif": [0.0222, 0.0057, 0.0049, 0.0012, 0.0005, 0.0005],
                   "snn-lqr-msif": [0.3059, 0.4001, 0.0082, 0.0030, 0.0001, 0.0035]},
    },
    "table5": {
        "title": "Table 5: measurement outliers (x200 at 100, 150, 200 s)", "experiment": "outliers",
        "values": {"lqg": [0.0223, 0.0058, 0.0049, 0.0012, 0.0005, 0.0005],
                   "lqr-msif": [0.0222, 0.0057, 0.0049, 0.0012, 0.0005, 0.0005],
                   "snn-lqr-msif": [0.0001, 1.2319, 0.2518, 0.0050, 0.0077, 0.0047]},
    },
}

#: The paper's qualitative claims that the report checks.
PAPER_CLAIMS = {
    "fig9_min_N": 100, "fig9_best_N": 250,
    "fig8_peak_active_percent": 40.0, "fig8_reject_steps": "2-3",
    "fig12_early_active_percent": 20.0, "fig12_late_active_percent": 5.0,
    "fig15_base_active_percent": 10.0, "fig15_peak_active_percent": 50.0,
    "table3_spike_percent": 2.4,
}

#: Paper figure / table of each experiment.
PAPER_REFS = {
    "nominal": "Figs. 4, 11, 12; Table 3",
    "uncertainty": "Figs. 6, 13; Table 4",
    "outliers": "Figs. 7, 8, 14, 15; Table 5",
    "network-size": "Fig. 9 (extended to N = 2000)",
    "firing-rule": "Fig. 5",
    "silencing": "Section IV.A (neuron loss), as in Slijkhuis et al.",
    "fig2-variant": "Fig. 2 vs Fig. 3",
    "tradeoff": "improved design: error vs spike share",
}

TITLES = {
    "nominal": "Nominal run",
    "uncertainty": "Model uncertainty",
    "outliers": "Measurement outliers",
    "network-size": "Network size",
    "firing-rule": "Firing-rule sensitivity (mu, nu)",
    "silencing": "Neuron silencing during a run",
    "fig2-variant": "Fig. 2 variant: spiking MSIF + conventional LQR",
    "tradeoff": "Decoder-scale trade-off (improved design)",
}

#: Every experiment, in report order.
EXPERIMENT_NAMES = tuple(TITLES)


class Entry:
    """One run of an experiment: its spec (what to simulate) and labels (how to group it).

    Parameters
    ----------
    spec : dict
        Run spec (see :mod:`snnctrl.reproduce.worker`).
    labels : dict
        ``case``, ``family``, ``preset``, ``method``, ``seed``, ``variant`` (a label
        of the swept setting, ``""`` for none) and ``params`` (the swept values).
    """

    __slots__ = ("spec", "labels")

    def __init__(self, spec, labels):
        self.spec = spec
        self.labels = labels

    def __repr__(self):
        return f"Entry({self.labels['preset']}, {self.labels['method']}, seed={self.labels['seed']}, " \
               f"{self.labels['variant']!r})"


class Experiment:
    """A named experiment: its entries and what the report needs to know about it.

    Parameters
    ----------
    name : str
        One of :data:`EXPERIMENT_NAMES`.
    entries : list of Entry
        Its runs.
    meta : dict, optional
        Grids and settings (for the report and figures).
    """

    def __init__(self, name, entries, meta=None):
        self.name = name
        self.title = TITLES.get(name, name)
        self.paper_ref = PAPER_REFS.get(name, "")
        self.entries = entries
        self.meta = meta or {}

    def __repr__(self):
        return f"Experiment({self.name!r}, {len(self.entries)} runs)"


def family_presets(case, families=None):
    """The presets of a case study's families that exist.

    Parameters
    ----------
    case : str
        ``"workbench"`` or ``"rendezvous"``.
    families : list of str, optional
        Restrict to these families (default: all of :data:`FAMILIES`).

    Returns
    -------
    list of (str, str)
        ``(family, preset)`` pairs.
    """
    names = preset_names()
    out = []
    for fam, pattern in FAMILIES.items():
        if families is not None and fam not in families:
            continue
        preset = pattern.format(case=case)
        if preset in names:
            out.append((fam, preset))
    return out


_CONFIG_CACHE = {}


def preset_value(preset, dotted):
    """A preset's value of a dotted scenario key.

    Parameters
    ----------
    preset : str
        Preset name.
    dotted : str
        ``"section.key"``.

    Returns
    -------
    object
    """
    if preset not in _CONFIG_CACHE:
        _CONFIG_CACHE[preset] = load_scenario(preset).config
    section, _, key = dotted.partition(".")
    return _CONFIG_CACHE[preset][section][key]


def resolve_relative(preset, relative):
    """Turn multipliers of a preset's values into absolute overrides.

    Parameters
    ----------
    preset : str
        Preset name.
    relative : dict
        Dotted key to multiplier, e.g. ``{"network.D_scale": 0.5}``.

    Returns
    -------
    dict
        Dotted key to value (the preset's value times the multiplier).
    """
    return {k: float(preset_value(preset, k)) * float(m) for k, m in relative.items()}


def _effective(preset, overrides):
    """Drop overrides equal to the preset's own values (so equal runs share a cache key)."""
    out = {}
    for k, v in overrides.items():
        cur = preset_value(preset, k)
        same = False
        try:
            same = cur == v or (isinstance(v, float) and isinstance(cur, (int, float))
                                and np.isclose(float(cur), v, rtol=1e-14, atol=0))
        except (TypeError, ValueError):
            same = False
        if not same:
            out[k] = v
    return out


def make_entry(case, family, preset, method, seed, overrides=None, extras=None, variant="", params=None):
    """Build one entry; spiking runs always record the active share in the case's windows.

    Parameters
    ----------
    case : str
        Case study.
    family : str
        Preset family.
    preset : str
        Preset name.
    method : str
        Method.
    seed : int
        Seed.
    overrides : dict, optional
        Dotted scenario overrides (values equal to the preset's are dropped).
    extras : dict, optional
        Additional diagnostics (see :func:`snnctrl.reproduce.worker.compute_extras`).
    variant : str, optional
        Label of the swept setting.
    params : dict, optional
        Swept values, for tables and figures.

    Returns
    -------
    Entry
    """
    ex = {}
    if method in SPIKING:
        ex["windows"] = CASES[case]["windows"]
    ex.update(extras or {})
    spec = {"preset": preset, "overrides": _effective(preset, overrides or {}), "method": method,
            "seed": int(seed)}
    if ex:
        spec["extras"] = ex
    labels = {"case": case, "family": family, "preset": preset, "method": method, "seed": int(seed),
              "variant": variant, "params": params or {}}
    return Entry(spec, labels)


def _loop(cases, families):
    for case in cases:
        for family, preset in family_presets(case, families):
            yield case, family, preset


def outlier_overrides(case):
    """The ``faults.outliers`` override of a case study.

    Parameters
    ----------
    case : str
        Case study.

    Returns
    -------
    dict
    """
    o = CASES[case]["outliers"]
    return {"faults.outliers": [{"t": t, "factor": o["factor"]} for t in o["times"]]}


def silencing_overrides(case):
    """The ``faults.silencing`` override of a case study (nested, cumulative shares).

    Parameters
    ----------
    case : str
        Case study.

    Returns
    -------
    dict
    """
    s = CASES[case]["silencing"]
    return {"faults.silencing": [{"t": t, "fraction": f} for t, f in zip(s["times"], s["fractions"])]}


def silencing_phases(case, preset):
    """Phase boundaries and silenced shares of the silencing experiment.

    Parameters
    ----------
    case : str
        Case study.
    preset : str
        Preset (for its final time).

    Returns
    -------
    dict
        ``bounds`` (s) and ``fractions`` per phase.
    """
    s = CASES[case]["silencing"]
    t_final = float(preset_value(preset, "simulation.t_final"))
    return {"bounds": [0.0, *s["times"], t_final], "fractions": [0.0, *s["fractions"]]}


def build_experiment(name, seeds, cases=None, families=None):
    """The entries of one experiment.

    Parameters
    ----------
    name : str
        One of :data:`EXPERIMENT_NAMES`.
    seeds : list of int
        Seeds (every setting runs with each).
    cases : list of str, optional
        Case studies (default both).
    families : list of str, optional
        Preset families (default all that exist).

    Returns
    -------
    Experiment
    """
    cases = list(cases or CASES)
    E = []
    meta = {}
    if name in ("nominal", "fig2-variant"):
        methods = TABLE_METHODS if name == "nominal" else FIG2_METHODS
        for case, fam, preset in _loop(cases, families):
            for m in methods:
                E += [make_entry(case, fam, preset, m, s) for s in seeds]
    elif name == "uncertainty":
        for case, fam, preset in _loop(cases, families):
            ov = {"faults.model_scale": CASES[case]["model_scale"]}
            for m in TABLE_METHODS:
                E += [make_entry(case, fam, preset, m, s, ov, variant=f"{ov['faults.model_scale']:g} A",
                                 params={"model_scale": ov["faults.model_scale"]}) for s in seeds]
    elif name == "outliers":
        for case, fam, preset in _loop(cases, families):
            ov = outlier_overrides(case)
            ex = {"outliers": CASES[case]["outliers"]["times"]}
            for m in TABLE_METHODS:
                E += [make_entry(case, fam, preset, m, s, ov, ex, variant="outliers") for s in seeds]
        meta["outliers"] = {c: CASES[c]["outliers"] for c in cases}
    elif name == "network-size":
        for case, fam, preset in _loop(cases, families):
            E += [make_entry(case, fam, preset, "lqr-msif", s, variant="reference") for s in seeds]
            for N in NETWORK_SIZES:
                E += [make_entry(case, fam, preset, "snn-lqr-msif", s, {"network.N": N}, variant=f"N={N}",
                                 params={"N": N}) for s in seeds]
        meta["sizes"] = list(NETWORK_SIZES)
    elif name == "firing-rule":
        for case, fam, preset in _loop(cases, families):
            mu0, nu0 = float(preset_value(preset, "network.mu")), float(preset_value(preset, "network.nu"))
            for a in MU_MULTIPLIERS:
                for b in NU_MULTIPLIERS:
                    ov = {"network.mu": mu0 * a, "network.nu": nu0 * b}
                    E += [make_entry(case, fam, preset, "snn-lqr-msif", s, ov, variant=f"mu x{a:g}, nu x{b:g}",
                                     params={"mu_mult": a, "nu_mult": b, "mu": mu0 * a, "nu": nu0 * b})
                          for s in seeds]
        meta.update(mu_multipliers=list(MU_MULTIPLIERS), nu_multipliers=list(NU_MULTIPLIERS))
    elif name == "silencing":
        for case, fam, preset in _loop(cases, families):
            ph = silencing_phases(case, preset)
            ref_ph = {"bounds": ph["bounds"], "fractions": [0.0] * len(ph["fractions"])}
            for m in SPIKING:
                E += [make_entry(case, fam, preset, m, s, silencing_overrides(case), {"phases": ph},
                                 variant="silenced") for s in seeds]
                E += [make_entry(case, fam, preset, m, s, None, {"phases": ref_ph}, variant="intact")
                      for s in seeds]
        meta["silencing"] = {c: CASES[c]["silencing"] for c in cases}
    elif name == "tradeoff":
        for case, fam, preset in _loop(cases, families):
            for label, rel in TRADEOFF_SWEEP:
                ov = resolve_relative(preset, rel)
                E += [make_entry(case, fam, preset, "snn-lqr-msif", s, ov, variant=label,
                                 params={"multiplier": next(iter(rel.values())), **ov}) for s in seeds]
        meta["sweep"] = [label for label, _ in TRADEOFF_SWEEP]
    else:
        raise ValueError(f"unknown experiment {name!r} (known: {', '.join(EXPERIMENT_NAMES)})")
    return Experiment(name, E, meta)


def build_experiments(names, seeds, cases=None, families=None):
    """Several experiments (see :func:`build_experiment`).

    Parameters
    ----------
    names : list of str
        Experiment names (unknown names raise ValueError).
    seeds : list of int
        Seeds.
    cases : list of str, optional
        Case studies.
    families : list of str, optional
        Preset families.

    Returns
    -------
    list of Experiment
    """
    for given, known, what in ((names, EXPERIMENT_NAMES, "unknown experiment(s)"),
                               (cases, CASES, "--cases: unknown case(s)"),
                               (families, FAMILIES, "--families: unknown famil(ies)")):
        bad = [g for g in given or () if g not in known]
        if bad:
            raise ValueError(f"{what} {', '.join(bad)} (known: {', '.join(known)})")
    return [build_experiment(n, seeds, cases, families) for n in names]
