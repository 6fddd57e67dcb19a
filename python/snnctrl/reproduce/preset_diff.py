"""The preset families of a case study side by side: every key in which they differ,
with the explanation the preset files give in their end-of-line comments."""

import json
import re

from ..presets import load_scenario, preset_text
from .stats import fmt
from .sweep import CASES, family_presets


def _toml_comments(text):
    """``section.key`` -> the end-of-line comment of that key (tomllib drops comments)."""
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
    families : list of str, optional

    Returns
    -------
    header : list of str
    rows : list of list of str
    """
    fams = family_presets(case, families)
    cfgs = {p: load_scenario(p).config for _, p in fams}
    notes = {p: _toml_comments(preset_text(p)) for _, p in fams}
    # keys the file leaves uncommented take the comment of the same family's other case study
    for fam, p in fams:
        for other in CASES:
            if other == case:
                continue
            for ofam, op in family_presets(other, [fam]):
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
