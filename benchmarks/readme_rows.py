"""One round of the C++ rows of benchmarks/README.md (a), (b), (c), printed as JSON.

Runs with whichever snnctrl is importable, so that builds can be compared row by row in
interleaved rounds, each in its own process (PYTHONPATH or a venv per build):

    for r in 1 2 3; do for part in small large; do
      PYTHONPATH=/path/to/old taskset -c 1 python benchmarks/readme_rows.py $part
      taskset -c 1 python benchmarks/readme_rows.py $part
    done; done

``small``: (a) the 3600-step rendezvous run (CPU time, median of 9 after a warm-up) and
(b) the time per step at N = 10^2 .. 10^5 (a 300-step window minus a 1-step run, / 299).
``large``: (c) N = 10^6, set-up (a 1-step run), time per step (a 61-step run minus the
set-up, / 60) and the process's peak RSS.
"""
import json
import resource
import sys
import time

import numpy as np
import snnctrl

METHOD = "snn-lqr-msif"
BASE = snnctrl.load_scenario("rendezvous")


def scenario(N=None, steps=None):
    """The rendezvous preset with N neurons and a horizon of `steps` steps.

    bench_network.scenario's twin, kept here on purpose: importing bench_network (and
    with it numpy_reference) adds about 25 MiB to the process, which the peak-RSS row
    would then carry.
    """
    overrides = {}
    if N:
        overrides["network.N"] = int(N)
    if steps:
        overrides.update({"simulation.t_final": steps * BASE.dt, "simulation.t_avg": 0.0})
    return BASE.with_overrides(overrides) if overrides else BASE


def cpu_seconds(sc):
    """CPU time of one simulate call."""
    t = time.process_time()
    snnctrl.simulate(sc, METHOD, 0)
    return time.process_time() - t


def small():
    full = scenario()
    cpu_seconds(full)
    out = {"a_full_run_ms": float(np.median([cpu_seconds(full) for _ in range(9)]) * 1e3)}
    for N in (100, 1000, 10000, 100000):
        one, window = scenario(N, 1), scenario(N, 300)
        reps = 5 if N < 100000 else 3
        per_step = (np.median([cpu_seconds(window) for _ in range(reps)]) -
                    np.median([cpu_seconds(one) for _ in range(reps)])) / 299
        out[f"b_step_us_N{N}"] = float(per_step * 1e6)
    return out


def large():
    N, steps = 10**6, 61
    setup = cpu_seconds(scenario(N, 1))
    run = cpu_seconds(scenario(N, steps))
    return {"c_setup_s": setup, "c_step_ms": (run - setup) / (steps - 1) * 1e3,
            "c_peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


if __name__ == "__main__":
    part = sys.argv[1] if len(sys.argv) > 1 else "small"
    if part not in ("small", "large"):
        raise SystemExit("usage: readme_rows.py small|large")
    print(json.dumps(small() if part == "small" else large()))
