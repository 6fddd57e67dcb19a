"""The engine against Brian2 and Nengo running the same network, timed in the same run.

The network is the engine's SNN-LQR-MSIF on the ``rendezvous`` preset (N = 350, 3600
steps of 0.1 s, seed 0): same decoders, slow and fast weights, thresholds, initial rates,
voltage noise density (network_spec.py). The peers run it on a replay of the engine's
measurements (open loop: the measurement drive of an engine run of the same seed); the
engine runs its full closed loop (plant, sensor, MSIF covariance and network), so the
comparison carries the engine's extra plant/filter work (about 1 k FMAs a step of about
12 k). Configurations (see README.md):

* Brian2 cpp_standalone, native rule (its own threshold: all neurons above fire at once),
  and with the engine's greedy resolution as a C++ user function; the compiled binary is
  run directly and timed (process CPU, and Brian2's own run time);
* Brian2 runtime (its default target: cython when installed, else numpy; both with
  ``--all-targets``), native rule and exact greedy resolution in a ``network_operation``;
* Nengo core simulator, a custom greedy neuron type.

Each peer configuration runs in a child process (brian2_net.py / nengo_net.py), rounds
interleaved with engine runs, all pinned to one core; CPU-time medians. Dynamics: every
configuration also runs without voltage noise, open loop and closed loop (the plant
stepped in Python with the engine's realised noise), against the engine's run of the
same scenario: spikes per step, averaged |state| and |estimation error|, and whether the
spikes per step equal the engine's. Results: benchmarks/results/bench_peers.{json,md}.

Usage: python benchmarks/peers/bench_peers.py [--quick] [--cpu K] [--no-pin] [--rounds R]
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.dirname(HERE)
ROOT = os.path.dirname(BENCH)


ENGINE_RUNS_PER_ROUND = 9  # the engine's full run, and as many 1-step runs (its set-up)
STANDALONE_RUNS_PER_ROUND = 5  # the compiled Brian2 binaries (about 0.1 s each)


def _parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="600 steps, one round, no dynamics runs at large N")
    p.add_argument("--cpu", type=int, default=None)
    p.add_argument("--no-pin", action="store_true")
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 2, quick 1)")
    p.add_argument("--no-cython", action="store_true", help="time Brian2's runtime with the numpy target, not cython")
    p.add_argument("--all-targets", action="store_true", help="time both runtime targets, numpy and cython")
    p.add_argument("--out", default=os.path.join(BENCH, "results"))
    p.add_argument("--build-dir", default=os.path.join(ROOT, "build", "peers"))
    return p.parse_args()


ARGS = _parse()
_allowed = sorted(os.sched_getaffinity(0))
if ARGS.no_pin:
    AFFINITY = {"pinned": False, "allowed_cpus": _allowed}
else:
    _cpu = _allowed[-1] if ARGS.cpu is None else ARGS.cpu
    os.sched_setaffinity(0, {_cpu})
    AFFINITY = {"pinned": True, "cpu": _cpu, "allowed_cpus_before": _allowed}

import numpy as np  # noqa: E402

sys.path.insert(0, HERE)
sys.path.insert(0, BENCH)
import network_spec as ns  # noqa: E402

import bench_network as bn  # noqa: E402


def have(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


# ------------------------------------------------------------------ runners
def run_child(script, *args):
    cmd = [sys.executable, os.path.join(HERE, script), *args]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": p.stderr.strip().splitlines()[-3:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def run_engine(sc):
    import snnctrl
    c0, w0 = time.process_time(), time.perf_counter()
    r = snnctrl.simulate(sc, ns.METHOD, ns.SEED)
    return {"cpu": time.process_time() - c0, "wall": time.perf_counter() - w0, "spikes": int(r.spike_count)}


def run_standalone_binary(directory):
    """One run of Brian2's compiled binary: process CPU and wall, and Brian2's own run time."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    subprocess.run(["./main"], cwd=directory, check=True, capture_output=True)
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(os.path.join(directory, "results", "last_run_info.txt")) as f:
        run_time = float(f.read().split()[0])
    return {"cpu": (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime), "wall": wall, "run_time": run_time}


def configs(steps_args):
    out = {}
    if have("brian2"):
        # Brian2's default runtime target is cython when it is installed, numpy otherwise
        cython = not ARGS.no_cython and have("Cython")
        targets = ["numpy", "cython"] if ARGS.all_targets and cython else ["cython" if cython else "numpy"]
        for target in targets:
            out[f"brian2 {target}, greedy (network_operation)"] = ("brian2_net.py",
                                                                   ["--target", target, "--rule", "greedy"])
            out[f"brian2 {target}, native rule"] = ("brian2_net.py", ["--target", target, "--rule", "native"])
    if have("nengo"):
        out["nengo, greedy neuron type"] = ("nengo_net.py", [])
    return {k: (s, a + steps_args) for k, (s, a) in out.items()}


def med(v):
    return float(np.median(v))


# ------------------------------------------------------------------ timing
def bench_timing(steps, rounds):
    steps_args = ["--steps", str(steps)]
    sc = ns.load(steps=steps)
    one = ns.load(steps=1)
    cfg = configs(steps_args)
    out = {"steps": steps, "N": sc.N, "rounds": rounds, "peers": {}}
    standalone = {}
    if have("brian2"):
        for name, rule in (("brian2 cpp_standalone, native rule", "native"),
                           ("brian2 cpp_standalone, greedy (C++ function)", "greedy-cpp")):
            directory = os.path.join(ARGS.build_dir, f"brian2_standalone_{rule}")
            print(f"  {name}: build (code generation and compilation, not timed)", flush=True)
            t0 = time.perf_counter()
            first = run_child("brian2_net.py", "--target", "cpp_standalone", "--rule", rule, "--directory",
                              directory, *steps_args)
            if "error" in first:
                out["peers"][name] = first
                continue
            standalone[name] = directory
            out["peers"][name] = {"first": first, "runs": [],
                                  "build_and_first_run_wall_s": time.perf_counter() - t0}
    for name, (script, args) in cfg.items():  # warm-up (cython compiles here)
        print(f"  {name}: warm-up", flush=True)
        first = run_child(script, *args)
        out["peers"][name] = first if "error" in first else {"first": first, "runs": []}
    engine, engine_one = [], []
    run_engine(sc)
    for rnd in range(rounds):
        print(f"  round {rnd + 1}/{rounds}", flush=True)
        # Many short engine runs (about 10 ms each): a median of few is at the mercy of
        # one burst of the shared host, which moved the ratios by 1.3x between runs.
        for _ in range(ENGINE_RUNS_PER_ROUND):
            engine.append(run_engine(sc))
            engine_one.append(run_engine(one))
        for name, directory in standalone.items():
            for _ in range(STANDALONE_RUNS_PER_ROUND):
                out["peers"][name]["runs"].append(run_standalone_binary(directory))
        for name, (script, args) in cfg.items():
            if "error" in out["peers"][name]:
                continue
            r = run_child(script, *args)
            if "error" not in r:
                out["peers"][name]["runs"] += [{"cpu": x["run_cpu"], "wall": x["run_wall"],
                                                "build_wall": x["build_wall"]} for x in r["runs"]]
    out["engine"] = {"cpu": med([r["cpu"] for r in engine]), "wall": med([r["wall"] for r in engine]),
                     "setup_cpu": med([r["cpu"] for r in engine_one]), "n": len(engine),
                     "spikes_per_step": engine[0]["spikes"] / steps}
    for name, v in out["peers"].items():
        if "runs" not in v or not v["runs"]:
            continue
        v["cpu"] = med([r["cpu"] for r in v["runs"]])
        v["wall"] = med([r["wall"] for r in v["runs"]])
        v["ratio_cpu_over_engine"] = v["cpu"] / out["engine"]["cpu"]
        v["ratio_wall_over_engine"] = v["wall"] / out["engine"]["wall"]
        if "run_time" in v["runs"][0]:
            v["brian_run_time"] = med([r["run_time"] for r in v["runs"]])
            v["ratio_brian_run_time_over_engine_cpu"] = v["brian_run_time"] / out["engine"]["cpu"]
        v["spikes_per_step"] = v["first"]["metrics"]["spikes_per_step"]
    return out


# ------------------------------------------------------------------ dynamics
def bench_dynamics(steps):
    """Without voltage noise, open loop and closed loop: against the engine's own run."""
    rows = []
    base = ["--steps", str(steps), "--no-noise"]
    cases = []
    if have("brian2"):
        for rule in ("greedy", "native"):
            cases.append((f"brian2 numpy, {rule}", "brian2_net.py", ["--target", "numpy", "--rule", rule]))
    if have("nengo"):
        cases.append(("nengo, greedy neuron type", "nengo_net.py", []))
    if have("brian2"):  # cpp_standalone runs no Python: the replay only (a build of its own)
        cases.append(("brian2 cpp_standalone, greedy (C++ function)", "brian2_net.py",
                      ["--target", "cpp_standalone", "--rule", "greedy-cpp", "--directory",
                       os.path.join(ARGS.build_dir, "brian2_standalone_greedy-cpp_no-noise")]))
    for name, script, args in cases:
        loops = ("open loop (replay)",) if "cpp_standalone" in args else ("open loop (replay)", "closed loop")
        for loop in loops:
            extra = ["--closed-loop"] if loop == "closed loop" else []
            print(f"  {name}, {loop}", flush=True)
            r = run_child(script, *args, *base, *extra)
            rows.append({"config": name, "loop": loop, **({"error": r["error"]} if "error" in r else {
                "metrics": r["metrics"], "engine_metrics": r["engine_metrics"],
                "spike_counts_equal_engine": r["spike_counts_equal_engine"],
                "max_abs_xhat_diff_vs_engine": r["max_abs_xhat_diff_vs_engine"]})})
    return rows


def native_rule_scaling(cases):
    """Spikes per step of the native rule (numpy, the same rule as Brian2's) against greedy, over N."""
    rng = np.random.default_rng(0)
    rows = []
    for N, steps in cases:
        sc = ns.load(N=N, steps=steps)
        spec = ns.NetworkSpec(sc)
        eng = ns.engine_run(sc)
        w = spec.measurement_drive(eng.z)
        t0 = time.perf_counter()
        rates, counts = ns.replay_numpy(spec, w, "native", rng=rng)
        xh, _ = spec.decode(rates)
        rows.append({"N": N, "steps": steps, "engine_spikes_per_step": eng.spike_count / steps,
                     "native_spikes_per_step": float(counts.mean()),
                     "native_over_engine": float(counts.mean()) / max(eng.spike_count / steps, 1e-12),
                     "native_mean_abs_est_error": float(np.mean(np.abs(eng.x - xh))),
                     "engine_mean_abs_est_error": float(np.mean(np.abs(eng.x - eng.x_hat))),
                     "seconds": time.perf_counter() - t0})
        print(f"  N = {N}: native {counts.mean():.1f} spikes a step, engine {eng.spike_count / steps:.2f}", flush=True)
    return rows


# ------------------------------------------------------------------ report
def fmt_err(m):
    return ", ".join(f"{v:.3g}" for v in m)


def write_markdown(res, path):
    env, tm = res["environment"], res["timing"]
    e = tm["engine"]
    lines = ["# bench_peers results", "",
             f"Generated by `benchmarks/peers/bench_peers.py` on {res['date']} (git {env.get('git_commit', '?')}; "
             f"brian2 {res['versions'].get('brian2', '-')}, nengo {res['versions'].get('nengo', '-')}). "
             + (f"Pinned to core {env['affinity']['cpu']}" if env["affinity"].get("pinned") else "Not pinned")
             + f"; load average at start {env['loadavg_start'][0]:.2f}, at end {res['loadavg_end'][0]:.2f}.", "",
             f"## Time: `rendezvous` snn-lqr-msif network, N = {tm['N']}, {tm['steps']} steps", "",
             f"Engine: full closed-loop run `snnctrl.simulate`, median CPU {e['cpu'] * 1e3:.2f} ms "
             f"(wall {e['wall'] * 1e3:.2f} ms, {e['n']} runs; set-up, a 1-step run, {e['setup_cpu'] * 1e3:.2f} ms), "
             f"{e['spikes_per_step']:.2f} spikes a step. Peers: the network on a replay of the engine's measurements, "
             "run time only (build, code generation and compilation excluded), with voltage noise.", "",
             "| peer | median CPU (s) | wall (s) | runs | spikes/step | CPU / engine | wall / engine |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for name, v in tm["peers"].items():
        if "cpu" not in v:
            lines.append(f"| {name} | failed: {' '.join(v.get('error', ['no runs']))[:160]} | | | | | |")
            continue
        lines.append(f"| {name} | {v['cpu']:.3g} | {v['wall']:.3g} | {len(v['runs'])} | {v['spikes_per_step']:.1f} | "
                     f"**{v['ratio_cpu_over_engine']:.1f}** | {v['ratio_wall_over_engine']:.1f} |")
        if "brian_run_time" in v:
            lines.append(f"| {name}: Brian2's own run time (no array loading / writing) | {v['brian_run_time']:.3g} "
                         f"| | | | {v['ratio_brian_run_time_over_engine_cpu']:.1f} | |")
    lines += ["", "Goals (issue 14): engine at least 8 x faster than Brian2 cpp_standalone and 25 x faster than "
              "Nengo on the same network (ratios above). The native-rule rows are Brian2's own threshold rule, "
              "which is not the engine's dynamics (see below); the greedy rows are the engine's network.", "",
              "## Dynamics: the same network without voltage noise, against the engine", "",
              "| configuration | loop | spikes/step (engine) | spike counts = engine's | max abs(x_hat - engine) "
              "| avg abs state (engine) | avg abs estimation error (engine) |",
              "| --- | --- | ---: | --- | ---: | --- | --- |"]
    for r in res["dynamics"]:
        if "error" in r:
            lines.append(f"| {r['config']} | {r['loop']} | failed | | | | |")
            continue
        m, em = r["metrics"], r["engine_metrics"]
        lines.append(f"| {r['config']} | {r['loop']} | {m['spikes_per_step']:.2f} ({em['spikes_per_step']:.2f}) | "
                     f"{'yes' if r['spike_counts_equal_engine'] else 'no'} | {r['max_abs_xhat_diff_vs_engine']:.2g} | "
                     f"{fmt_err(m['avg_abs_state'][:3])} ({fmt_err(em['avg_abs_state'][:3])}) | "
                     f"{fmt_err(m['avg_abs_est_error'][:3])} ({fmt_err(em['avg_abs_est_error'][:3])}) |")
    lines += ["", "Position states only (the velocities are in the JSON); averages over t >= t_avg. In the open loop the "
              "state is the engine's, so only the estimate can differ.", ""]
    if res.get("native_scaling"):
        lines += ["## The native rule against N (numpy, the same rule as Brian2's; open loop, with voltage noise)", "",
                  "| N | steps | engine spikes/step | native spikes/step | ratio | mean abs est. error native (engine) |",
                  "| ---: | ---: | ---: | ---: | ---: | --- |"]
        for r in res["native_scaling"]:
            lines.append(f"| {r['N']} | {r['steps']} | {r['engine_spikes_per_step']:.2f} | "
                         f"{r['native_spikes_per_step']:.1f} | {r['native_over_engine']:.0f} | "
                         f"{r['native_mean_abs_est_error']:.3g} ({r['engine_mean_abs_est_error']:.3g}) |")
        lines.append("")
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    os.makedirs(ARGS.out, exist_ok=True)
    t0 = time.perf_counter()
    versions = {}
    for mod in ("brian2", "nengo"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    if not any(versions.values()):
        print("bench_peers: neither brian2 nor nengo is installed (pip install -e '.[peers]')")
    res = {"date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "environment": bn.environment(), "versions": versions}
    res["environment"]["affinity"] = AFFINITY
    steps = 600 if ARGS.quick else 3600
    print("timing", flush=True)
    res["timing"] = bench_timing(steps, ARGS.rounds or (1 if ARGS.quick else 2))
    print("dynamics", flush=True)
    res["dynamics"] = bench_dynamics(steps)
    print("native rule against N", flush=True)
    res["native_scaling"] = native_rule_scaling([(350, 100), (1000, 100)] if ARGS.quick else
                                                [(350, 300), (1000, 300), (10**4, 300), (10**5, 100)])
    bn.save_results(res, t0, ARGS.out, "bench_peers", write_markdown)


if __name__ == "__main__":
    main()
