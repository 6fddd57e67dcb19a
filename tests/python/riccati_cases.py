"""The Riccati problems of the presets and example plants (LQR and filter), shared by
the bit-identity test and the script that recorded its reference."""

import pathlib

import numpy as np

import snnctrl

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANTS = ROOT / "examples" / "plants"
REFERENCE = pathlib.Path(__file__).resolve().parent / "data" / "riccati_reference.json"
#: model_scale values the experiments use (faults.model_scale: nominal, Fig. 6, Fig. 13).
MODEL_SCALES = (1.0, 0.8, 0.9)


def scenarios():
    """(label, Scenario) of every preset and example plant."""
    out = [(name, snnctrl.load_scenario(name)) for name in snnctrl.presets.preset_names()]
    out += [(p.stem, snnctrl.load_scenario(str(p))) for p in sorted(PLANTS.glob("*.toml"))]
    return out


def _matrices(sc):
    """The scenario's matrices from its text form (17 digits: exact)."""
    mats = {}
    for line in sc.to_text().splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] in ("Qc", "Rc", "Q", "R"):
            r, c = int(parts[1]), int(parts[2])
            mats[parts[0]] = np.array([float(v) for v in parts[3:]]).reshape(r, c)
    return mats


def problems():
    """(label, A, B, Q, R) of each LQR and filter Riccati equation the core solves for them."""
    out = []
    for name, sc in scenarios():
        m = _matrices(sc)
        est = sc.config["estimator"]
        Rf = m["R"] * sc.dt if est["measurement_density"] == "R*dt" else m["R"]
        out.append((f"{name}/lqr", sc.A, sc.B, m["Qc"], m["Rc"]))
        for scale in MODEL_SCALES:
            out.append((f"{name}/filter@{scale:g}", (scale * sc.A).T, sc.C.T, m["Q"], Rf))
    return out


def auto_scale_scenarios():
    """(label, Scenario) with network.state_scale = "auto" (the network_scale path)."""
    return [(f"{name}/auto@{scale:g}", sc.with_overrides({"network.state_scale": "auto", "faults.model_scale": scale}))
            for name, sc in scenarios() for scale in MODEL_SCALES]


def _hex(M):
    return [float(v).hex() for v in np.asarray(M, dtype=float).ravel()]


def solve_all():
    """{label: hex floats of K and S, or the refusal} for every problem, and the auto state scales."""
    out = {}
    for label, A, B, Q, R in problems():
        try:
            K, S, _ = snnctrl.lqr(A, B, Q, R)
            out[label] = {"K": _hex(K), "S": _hex(S)}
        except ValueError as exc:
            out[label] = {"refused": str(exc)}
    for label, sc in auto_scale_scenarios():
        out[label] = {"state_scale": _hex(sc.state_scale)}
    return out


if __name__ == "__main__":  # records the reference (run once, on the solver before the unit-free path)
    import json

    REFERENCE.write_text(json.dumps(solve_all(), indent=1) + "\n")
