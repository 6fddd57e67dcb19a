"""Time per step of snn-lqg with the spike code of docs/theory.md section 10, against a
baseline build, paired: the same plants, seeds and network in both.

Two measurements per plant of the zoo (N = 400):

* ``same network``: an explicit network that both builds run identically (explicit
  ``state_scale``, desired state as an input, leak compensated, the Kalman-Bucy gain;
  ``decoder_spread = "none"`` on a build that has the key): equal N and equal spikes, so
  the ratio is the engine's cost alone;
* ``defaults``: each build's own ``snn-lqg`` defaults (different spikes), reported with
  the spikes per step of each.

The engine's time per step is the core's wall time of a run minus that of a one-step run
(set-up), divided by the steps; the median over ``--repeats`` runs. With ``--baseline
PYTHON`` the script runs itself under both interpreters, round by round (ABAB...), and
writes the paired ratios (this build / baseline) to benchmarks/results/bench_spike_code.*.
Nothing here asserts a speed.

Usage::

    python benchmarks/bench_spike_code.py --baseline /path/to/other/python [--rounds 3]
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
ZOO = HERE.parent / "examples" / "zoo"
PLANTS = ("flexible_spacecraft", "mass_chain12", "rendezvous_far", "quarter_car", "integrator_chain5",
          "stiff_valve_tank")


def per_step(sc, method, seed, repeats):
    """Median engine seconds per step and the spikes per step of one run.

    Parameters
    ----------
    sc : snnctrl.Scenario
    method : str
    seed : int
    repeats : int

    Returns
    -------
    tuple of float
        (seconds per step, spikes per step).
    """
    import snnctrl

    one = sc.with_overrides({"simulation.t_final": sc.dt, "simulation.t_avg": 0.0})
    runs = [snnctrl.simulate(sc, method, seed=seed) for _ in range(repeats)]
    setup = [snnctrl.simulate(one, method, seed=seed).wall_seconds for _ in range(repeats)]
    spikes = runs[0].spike_steps.size / sc.steps
    return (statistics.median(r.wall_seconds for r in runs) - statistics.median(setup)) / (sc.steps - 1), spikes


def fixed_networks():
    """Per plant, overrides that give the same network on any build (module docstring),
    with this build's automatic scale written out explicitly."""
    import snnctrl

    return {name: {"network.desired_state": "input", "network.leak": "compensated",
                   "estimator.kalman_update": "held",
                   "network.state_scale": [float(v) for v in snnctrl.load_scenario(str(ZOO / f"{name}.toml")).state_scale]}
            for name in PLANTS}


def measure(seeds, repeats, fixed_keys):
    """One round on this interpreter's snnctrl: {plant: {case: [(s/step, spikes/step) per seed]}}."""
    import snnctrl

    out = {}
    for name in PLANTS:
        sc = snnctrl.load_scenario(str(ZOO / f"{name}.toml"))
        keys = dict(fixed_keys[name])
        if "network.decoder_spread" in snnctrl.scenario.FIELDS:
            keys["network.decoder_spread"] = "none"
        fixed = sc.with_overrides(keys)
        out[name] = {"same network": [per_step(fixed, "snn-lqg", s, repeats) for s in seeds],
                     "defaults": [per_step(sc, "snn-lqg", s, repeats) for s in seeds]}
    return out


def compare(baseline, rounds, seeds, repeats):
    """Rounds ABAB... of this interpreter (A) and the baseline (B); paired ratios A / B."""
    res = {"this": [], "baseline": []}
    fixed = json.dumps(fixed_networks())
    for _ in range(rounds):
        for who, py in (("this", sys.executable), ("baseline", baseline)):
            cmd = [py, __file__, "--round", fixed, "--seeds", ",".join(map(str, seeds)), "--repeats", str(repeats)]
            res[who].append(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout))
    table = {}
    for name in PLANTS:
        table[name] = {}
        for case in ("same network", "defaults"):
            def med(who, i, k):
                return statistics.median(r[name][case][i][k] for r in res[who])
            ratios = [med("this", i, 0) / med("baseline", i, 0) for i in range(len(seeds))]
            table[name][case] = {"time_ratio": statistics.median(ratios),
                                 "us_per_step": [1e6 * med("this", 0, 0), 1e6 * med("baseline", 0, 0)],
                                 "spikes_per_step": [statistics.mean(med("this", i, 1) for i in range(len(seeds))),
                                                     statistics.mean(med("baseline", i, 1) for i in range(len(seeds)))]}
    return table


def markdown(table):
    """The table as Markdown (str)."""
    rows = ["| plant | case | time per step, this / baseline (median of paired seeds) | us per step (this, baseline) "
            "| spikes per step (this, baseline) |", "|---|---|---|---|---|"]
    for name, cases in table.items():
        for case, v in cases.items():
            us = ", ".join(f"{x:.1f}" for x in v["us_per_step"])
            sp = ", ".join(f"{x:.2f}" for x in v["spikes_per_step"])
            rows.append(f"| {name} | {case} | {v['time_ratio']:.2f} | {us} | {sp} |")
    return "\n".join(rows)


def main(argv=None):
    """Command line (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--baseline", help="python of the baseline build")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--round", help=argparse.SUPPRESS)  # one round, with the fixed networks as JSON
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    if args.round:
        print(json.dumps(measure(seeds, args.repeats, json.loads(args.round))))
        return
    if not args.baseline:
        p.error("--baseline PYTHON is required (the build to compare with)")
    table = compare(args.baseline, args.rounds, seeds, args.repeats)
    results = HERE / "results"
    os.makedirs(results, exist_ok=True)
    (results / "bench_spike_code.json").write_text(json.dumps(table, indent=1), encoding="utf-8")
    text = markdown(table)
    (results / "bench_spike_code.md").write_text(text + "\n", encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
