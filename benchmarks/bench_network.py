"""Speed and scale of the SNN-LQR-MSIF closed loop: the C++ core against plain numpy.

Measures, in one run of this script (so that ratios compare like with like):

(a) the wall time of one full 3600-step ``rendezvous`` SNN-LQR-MSIF run (N = 350)
    through ``snnctrl.simulate`` (and the core's own ``wall_seconds``), against the numpy
    reference (``numpy_reference.py``, low-rank and dense weights);
(b) the time per step for N = 10^2 ... 10^5 over the same window of the run (the first
    ``--window`` steps), C++ and numpy, and the slope of log(time per step) against
    log(N);
(c) N = 10^6 in a fresh subprocess: set-up time, time per step and peak resident memory.

The process is pinned to one core (``os.sched_setaffinity``) before numpy is imported,
so that OpenBLAS starts one thread; the environment (OPENBLAS_CORETYPE, thread counts)
is left as it is and recorded with numpy's BLAS configuration. Results go to
benchmarks/results/bench_network.{json,md,png}. Nothing here asserts a speed.

Usage: python benchmarks/bench_network.py [--quick] [--cpu K] [--no-pin]
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
RESULTS = os.path.join(HERE, "results")
PRESET = "rendezvous"
METHOD = "snn-lqr-msif"
SEED = 0
TARGET_FULL_RUN_S = 0.020


def _parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer repeats and N up to 10^4 (smoke test)")
    p.add_argument("--cpu", type=int, default=None, help="core to pin to (default: the last allowed one)")
    p.add_argument("--no-pin", action="store_true", help="do not pin to one core")
    p.add_argument("--window", type=int, default=300, help="steps of the scaling runs (default 300)")
    p.add_argument("--large-steps", type=int, default=100, help="steps of the N = 10^6 run (default 100)")
    p.add_argument("--large-repeats", type=int, default=3, help="subprocess runs at N = 10^6 (default 3)")
    p.add_argument("--no-numpy-large", action="store_true", help="skip numpy at N = 10^6")
    p.add_argument("--out", default=RESULTS, help="output folder")
    p.add_argument("--core-driver", default=os.path.join(ROOT, "build", "bench", "benchmarks", "bench_core"),
                   help="C++ driver for (a) without Python (used when it exists; see README)")
    p.add_argument("--child", nargs=3, metavar=("IMPL", "N", "STEPS"), help=argparse.SUPPRESS)
    return p.parse_args(argv)


def _pin(args):
    allowed = sorted(os.sched_getaffinity(0))
    if args.no_pin:
        return {"pinned": False, "allowed_cpus": allowed}
    cpu = allowed[-1] if args.cpu is None else args.cpu
    os.sched_setaffinity(0, {cpu})
    return {"pinned": True, "cpu": cpu, "allowed_cpus_before": allowed}


# Run as a script: its command line, and the pinning before numpy (OpenBLAS sizes its
# thread pool from the affinity mask). Imported (bench_floors, bench_peers, readme_rows):
# the defaults, unpinned; the importer pins itself.
ARGS = _parse(None if __name__ == "__main__" else ["--no-pin"])
AFFINITY = _pin(ARGS)

import numpy as np  # noqa: E402

sys.path.insert(0, HERE)
import numpy_reference as ref  # noqa: E402

import snnctrl  # noqa: E402


# --------------------------------------------------------------------------- helpers
def scenario(N=None, steps=None, **extra):
    """The preset with N and the horizon overridden."""
    sc = snnctrl.load_scenario(PRESET)
    ov = dict(extra)
    if N is not None:
        ov["network.N"] = int(N)
    if steps is not None:
        ov["simulation.t_final"] = steps * sc.dt
        ov["simulation.t_avg"] = 0.0
    return sc.with_overrides(ov) if ov else sc


def rss_kib(field="VmHWM"):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return -1


def run_cpp(sc):
    t = time.perf_counter()
    r = snnctrl.simulate(sc, METHOD, SEED)
    return {"wall": time.perf_counter() - t, "core_wall": r.wall_seconds, "spikes": r.spike_count}


def run_numpy(sc, weights):
    out = ref.simulate(sc, SEED, weights=weights)
    return {"wall": out["wall_seconds"], "loop": out["loop_seconds"], "setup": out["setup_seconds"],
            "spikes": int(out["spike_steps"].size)}


def median(rows, key):
    return float(np.median([r[key] for r in rows]))


def stats(rows, key):
    v = np.array([r[key] for r in rows])
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def environment():
    info = {
        "python": sys.version.split()[0], "numpy": np.__version__, "snnctrl": snnctrl.__version__,
        "platform": platform.platform(), "machine": platform.machine(), "affinity": AFFINITY,
        "cpus_online": os.cpu_count(), "loadavg_start": os.getloadavg(),
        "env": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                              "MKL_NUM_THREADS")},
    }
    try:
        with open("/proc/cpuinfo") as f:
            info["cpu_model"] = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), None)
    except OSError:
        pass
    try:
        cfg = np.show_config(mode="dicts")
        deps = cfg.get("Build Dependencies", {})
        info["numpy_blas"] = {k: deps.get(k, {}) for k in ("blas", "lapack")}
        info["numpy_simd"] = cfg.get("SIMD Extensions", {})
    except TypeError:  # numpy < 1.25
        info["numpy_blas"] = "np.show_config(mode='dicts') not available"
    try:
        import threadpoolctl
        info["threadpools"] = threadpoolctl.threadpool_info()
    except ImportError:
        info["threadpools"] = "threadpoolctl not installed"
    try:
        so = snnctrl._core.__file__
        info["core_library"] = {"path": so, "mtime": time.ctime(os.path.getmtime(so))}
    except Exception:  # pragma: no cover - informational only
        pass
    try:
        git = ["git", "-C", ROOT]
        info["git_commit"] = subprocess.run(git + ["rev-parse", "--short", "HEAD"], capture_output=True,
                                            text=True).stdout.strip()
        dirty = subprocess.run(git + ["status", "--porcelain", "--", "cpp"], capture_output=True,
                               text=True).stdout.strip()
        info["git_cpp_uncommitted"] = dirty.splitlines()
    except OSError:
        pass
    return info


# ------------------------------------------------------------------ (a) full run
def run_driver(sc, repeats):
    """The full run timed by the C++ driver (no Python in the loop), if it is built."""
    path = ARGS.core_driver
    if not path or not os.path.exists(path):
        return None
    import tempfile
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write(sc.to_text())
    try:
        p = subprocess.run([path, f.name, METHOD, str(SEED), str(repeats)], capture_output=True, text=True)
    finally:
        os.unlink(f.name)
    if p.returncode != 0:
        return {"error": p.stderr.strip()}
    out = json.loads(p.stdout)
    rows = [{"wall": w} for w in out["wall"]]
    return {"path": os.path.relpath(path, ROOT), "built": time.ctime(os.path.getmtime(path)),
            "wall_s": stats(rows, "wall"), "spikes": out["spikes"]}


def bench_full_run(rounds, cpp_per_round):
    sc = scenario()
    run_cpp(sc)  # warm-up
    run_numpy(sc, "lowrank")
    cpp, low, dense = [], [], []
    for _ in range(rounds):
        for _ in range(cpp_per_round):
            cpp.append(run_cpp(sc))
        low.append(run_numpy(sc, "lowrank"))
        dense.append(run_numpy(sc, "dense"))
    out = {
        "scenario": PRESET, "method": METHOD, "N": sc.N, "steps": sc.steps, "seed": SEED,
        "cpp_wall_s": stats(cpp, "wall"), "cpp_core_wall_s": stats(cpp, "core_wall"),
        "cpp_spikes": cpp[0]["spikes"],
        "numpy_lowrank_wall_s": stats(low, "wall"), "numpy_dense_wall_s": stats(dense, "wall"),
        "numpy_spikes": low[0]["spikes"],
    }
    out["ratio_numpy_lowrank_over_cpp"] = out["numpy_lowrank_wall_s"]["median"] / out["cpp_wall_s"]["median"]
    out["ratio_numpy_dense_over_cpp"] = out["numpy_dense_wall_s"]["median"] / out["cpp_wall_s"]["median"]
    out["cpp_driver"] = run_driver(sc, rounds * cpp_per_round)
    out["target_s"] = TARGET_FULL_RUN_S
    out["meets_target"] = out["cpp_wall_s"]["median"] < TARGET_FULL_RUN_S
    return out


# --------------------------------------------------------------- (b) scaling in N
def cpp_per_step(N, window, repeats):
    """Median time per step over the window, the set-up (a 1-step run) subtracted."""
    one = [run_cpp(scenario(N, 1)) for _ in range(repeats)]
    full = [run_cpp(scenario(N, window)) for _ in range(repeats)]
    setup = median(one, "wall")
    per_step = (median(full, "wall") - setup) / (window - 1)
    return {"per_step_s": per_step, "setup_s": setup, "window_wall_s": stats(full, "wall"),
            "spikes_per_step": full[0]["spikes"] / window}


def numpy_per_step(N, window, repeats, weights):
    rows = [run_numpy(scenario(N, window), weights) for _ in range(repeats)]
    return {"per_step_s": median(rows, "loop") / window, "setup_s": median(rows, "setup"),
            "loop_s": stats(rows, "loop"), "spikes_per_step": rows[0]["spikes"] / window}


def slope(Ns, ts):
    """Least-squares slope of log t against log N."""
    if len(Ns) < 2:
        return None
    return float(np.polyfit(np.log(Ns), np.log(ts), 1)[0])


def bench_scaling(Ns, window, numpy_max, dense_max):
    rows = []
    for N in Ns:
        reps = 5 if N <= 10**4 else 3
        row = {"N": N, "window_steps": window}
        print(f"  N = {N}: C++", flush=True)
        row["cpp"] = cpp_per_step(N, window, reps)
        if N <= numpy_max:
            print(f"  N = {N}: numpy low-rank", flush=True)
            row["numpy_lowrank"] = numpy_per_step(N, window, max(1, reps - 2), "lowrank")
        if N <= dense_max:
            print(f"  N = {N}: numpy dense", flush=True)
            row["numpy_dense"] = numpy_per_step(N, window, 1 if N >= 10**4 else 3, "dense")
        for key in ("numpy_lowrank", "numpy_dense"):
            if key in row:
                row[f"ratio_{key}_over_cpp"] = row[key]["per_step_s"] / row["cpp"]["per_step_s"]
        rows.append(row)
    return rows


def slopes(rows, large=None):
    out = {}
    for impl in ("cpp", "numpy_lowrank", "numpy_dense"):
        pts = [(r["N"], r[impl]["per_step_s"]) for r in rows if impl in r]
        if impl == "cpp" and large and "per_step_s" in large.get("cpp", {}):
            pts.append((large["N"], large["cpp"]["per_step_s"]))
        if impl == "numpy_lowrank" and large and "per_step_s" in large.get("numpy_lowrank", {}):
            pts.append((large["N"], large["numpy_lowrank"]["per_step_s"]))
        big = [(n, t) for n, t in pts if n >= 1000]
        huge = [(n, t) for n, t in pts if n >= 10**4]
        out[impl] = {
            "all_points": slope([n for n, _ in pts], [t for _, t in pts]),
            "N_ge_1000": slope([n for n, _ in big], [t for _, t in big]),
            "N_ge_10000": slope([n for n, _ in huge], [t for _, t in huge]),
            "N_range": [min(n for n, _ in pts), max(n for n, _ in pts)] if pts else None,
        }
    return out


# --------------------------------------------------------------- (c) N = 10^6
def child(impl, N, steps):
    """Runs in a fresh interpreter: set-up, per-step time and peak memory at large N."""
    base = rss_kib("VmRSS")
    out = {"impl": impl, "N": N, "steps": steps, "rss_before_kib": base}
    if impl == "cpp":
        t = time.perf_counter()
        snnctrl.decoders(scenario(N, 1), SEED)
        out["decoders_s"] = time.perf_counter() - t
        one = run_cpp(scenario(N, 1))
        full = run_cpp(scenario(N, steps))
        out.update(setup_s=one["wall"], wall_s=full["wall"], core_wall_s=full["core_wall"],
                   per_step_s=(full["wall"] - one["wall"]) / (steps - 1), spikes_per_step=full["spikes"] / steps)
        t = time.perf_counter()
        G = np.vstack(snnctrl.decoders(scenario(N, 1), SEED))
        np.linalg.pinv(G)
        out["numpy_decoders_plus_pinv_s"] = time.perf_counter() - t
    else:
        r = run_numpy(scenario(N, steps), "lowrank")
        out.update(setup_s=r["setup"], wall_s=r["wall"], per_step_s=r["loop"] / steps,
                   spikes_per_step=r["spikes"] / steps)
    out["peak_rss_kib"] = rss_kib("VmHWM")
    out["peak_rss_kib_getrusage"] = __import__("resource").getrusage(__import__("resource").RUSAGE_SELF).ru_maxrss
    print(json.dumps(out))


def _child_run(cmd_impl, n, s):
    cmd = [sys.executable, os.path.abspath(__file__), "--child", cmd_impl, str(n), str(s)]
    if ARGS.no_pin:
        cmd.insert(2, "--no-pin")
    elif "cpu" in AFFINITY:
        cmd[2:2] = ["--cpu", str(AFFINITY["cpu"])]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": p.stderr.strip().splitlines()[-5:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def bench_large(N, steps, with_numpy, repeats):
    """Each implementation in fresh subprocesses, interleaved; medians over the repeats."""
    out = {"N": N, "steps": steps, "repeats": repeats}
    print("  N = 100: baseline (subprocess)", flush=True)
    out["baseline"] = _child_run("cpp", 100, 2)
    impls = {"cpp": "cpp"}
    if with_numpy:
        impls["numpy_lowrank"] = "numpy"
    runs = {impl: [] for impl in impls}
    for rep in range(repeats):
        for impl, cmd_impl in impls.items():
            print(f"  N = {N}: {impl} (subprocess {rep + 1}/{repeats})", flush=True)
            runs[impl].append(_child_run(cmd_impl, N, steps))
    for impl, rows in runs.items():
        good = [r for r in rows if "error" not in r]
        if not good:
            out[impl] = rows[0]
            continue
        agg = dict(good[0])
        for key in ("setup_s", "wall_s", "per_step_s", "decoders_s", "numpy_decoders_plus_pinv_s"):
            if key in agg:
                agg[key] = float(np.median([r[key] for r in good]))
        agg["per_step_s_runs"] = [r["per_step_s"] for r in good]
        agg["peak_rss_kib"] = max(r["peak_rss_kib"] for r in good)
        agg["errors"] = [r["error"] for r in rows if "error" in r]
        out[impl] = agg
    base = out.get("baseline", {}).get("peak_rss_kib")
    for impl in ("cpp", "numpy_lowrank"):
        if impl in out and "peak_rss_kib" in out[impl] and base:
            extra = (out[impl]["peak_rss_kib"] - base) * 1024
            out[impl]["peak_rss_MiB"] = out[impl]["peak_rss_kib"] / 1024
            out[impl]["extra_over_baseline_MiB"] = extra / 2**20
            out[impl]["bytes_per_neuron"] = extra / N
    with open("/proc/meminfo") as f:
        out["machine_mem_total_MiB"] = int(next(ln for ln in f if ln.startswith("MemTotal")).split()[1]) / 1024
    return out


# ------------------------------------------------------------------- reporting
def fmt_ms(s):
    return f"{s * 1e3:.3g}"


def fmt_us(s):
    return f"{s * 1e6:.3g}"


def write_markdown(res, path):
    a, env = res["full_run"], res["environment"]
    lines = ["# bench_network results", "",
             f"Generated by `benchmarks/bench_network.py` on {res['date']} "
             f"(git {env.get('git_commit', '?')}"
             + (", uncommitted changes in cpp/" if env.get("git_cpp_uncommitted") else "")
             + (f"; core `{os.path.basename(env['core_library']['path'])}` built {env['core_library']['mtime']}"
                if "core_library" in env else "") + "). "
             f"CPU: {env.get('cpu_model', '?')}; "
             + (f"pinned to core {env['affinity']['cpu']}" if env["affinity"].get("pinned") else "not pinned")
             + f"; load average at start {env['loadavg_start'][0]:.2f}, at end {res['loadavg_end'][0]:.2f}.",
             "",
             f"## (a) One {a['steps']}-step `{a['scenario']}` {a['method']} run, N = {a['N']}", "",
             "| implementation | median wall (ms) | min (ms) | runs | spikes | ratio to C++ |",
             "| --- | ---: | ---: | ---: | ---: | ---: |",
             f"| C++ core via `snnctrl.simulate` | {fmt_ms(a['cpp_wall_s']['median'])} | "
             f"{fmt_ms(a['cpp_wall_s']['min'])} | {a['cpp_wall_s']['n']} | {a['cpp_spikes']} | 1 |",
             f"| C++ core, its own `wall_seconds` | {fmt_ms(a['cpp_core_wall_s']['median'])} | "
             f"{fmt_ms(a['cpp_core_wall_s']['min'])} | {a['cpp_core_wall_s']['n']} | | |"]
    drv = a.get("cpp_driver")
    if drv and "wall_s" in drv:
        lines.append(f"| C++ driver `bench_core`, no Python (built {drv['built']}) | {fmt_ms(drv['wall_s']['median'])} | "
                     f"{fmt_ms(drv['wall_s']['min'])} | {drv['wall_s']['n']} | {drv['spikes']} | "
                     f"{drv['wall_s']['median'] / a['cpp_wall_s']['median']:.2f} |")
    lines += [
             f"| numpy, low-rank `G^T (M (G r))` | {fmt_ms(a['numpy_lowrank_wall_s']['median'])} | "
             f"{fmt_ms(a['numpy_lowrank_wall_s']['min'])} | {a['numpy_lowrank_wall_s']['n']} | {a['numpy_spikes']} | "
             f"{a['ratio_numpy_lowrank_over_cpp']:.1f} |",
             f"| numpy, dense N x N weights | {fmt_ms(a['numpy_dense_wall_s']['median'])} | "
             f"{fmt_ms(a['numpy_dense_wall_s']['min'])} | {a['numpy_dense_wall_s']['n']} | {a['numpy_spikes']} | "
             f"{a['ratio_numpy_dense_over_cpp']:.1f} |",
             ""]
    lines += [
             f"Target: under {a['target_s'] * 1e3:.0f} ms on one core: "
             f"**{'met' if a['meets_target'] else 'not met'}** (median {fmt_ms(a['cpp_wall_s']['median'])} ms). "
             "numpy draws its own noise, so its spike count differs slightly from the core's.", ""]
    rows = res["scaling"]
    w = rows[0]["window_steps"] if rows else 0
    lines += [f"## (b) Time per step against N (first {w} steps of the run, set-up excluded)", "",
              "| N | C++ (us/step) | C++ ns per neuron-step | spikes/step | C++ ns per neuron-pass "
              "| numpy low-rank (us/step) | ratio | numpy dense (us/step) | ratio | C++ set-up (ms) |",
              "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    large = res.get("large", {})
    all_rows = list(rows)
    if "per_step_s" in large.get("cpp", {}):
        lg = {"N": large["N"], "cpp": large["cpp"]}
        if "per_step_s" in large.get("numpy_lowrank", {}):
            lg["numpy_lowrank"] = large["numpy_lowrank"]
            lg["ratio_numpy_lowrank_over_cpp"] = large["numpy_lowrank"]["per_step_s"] / large["cpp"]["per_step_s"]
        all_rows.append(lg)
    for r in all_rows:
        c = r["cpp"]
        lo, de = r.get("numpy_lowrank"), r.get("numpy_dense")
        lines.append(
            f"| {r['N']:.0e} | {fmt_us(c['per_step_s'])} | {c['per_step_s'] / r['N'] * 1e9:.3g} | "
            f"{c['spikes_per_step']:.2f} | {c['per_step_s'] / (r['N'] * (2 + c['spikes_per_step'])) * 1e9:.3g} | "
            + (f"{fmt_us(lo['per_step_s'])} | {r['ratio_numpy_lowrank_over_cpp']:.1f}" if lo else "- | -") + " | "
            + (f"{fmt_us(de['per_step_s'])} | {r['ratio_numpy_dense_over_cpp']:.1f}" if de else "- | -")
            + f" | {fmt_ms(c['setup_s'])} |")
    if "per_step_s" in large.get("cpp", {}):
        lines += ["", f"(The N = {large['N']:.0e} row: {large['steps']} steps, median of {large.get('repeats', 1)} "
                  "fresh subprocesses.) "
                  "A neuron-pass is one sweep over the neurons: a step makes about 2 + (spikes per step) of them "
                  "(the drive G^T(c + L G r), then one V -= G^T G_i update and argmax per spike), so that column "
                  "is the cost per neuron with the falling spike rate taken out. From N = 65536 on the engine defers "
                  "the spikes instead (docs/notes/performance.md, \"Deferred spikes at large N\"): one pass over the "
                  "decoder a step and, per spike, one over a 20-byte-a-neuron bound panel, so the column there "
                  "counts passes of unequal size."]
    s = res["slopes"]
    lines += ["", "Slope of log(time per step) against log(N) (1 = linear):", "",
              "| implementation | N range | slope, all points | N >= 10^3 | N >= 10^4 |",
              "| --- | --- | ---: | ---: | ---: |"]
    for impl, v in s.items():
        if v["N_range"]:
            lines.append(f"| {impl} | {v['N_range'][0]:.0e} .. {v['N_range'][1]:.0e} | "
                         f"{v['all_points']:.2f} | " + " | ".join(
                             f"{v[k]:.2f}" if v[k] is not None else "-" for k in ("N_ge_1000", "N_ge_10000")) + " |")
    if large:
        lines += ["", f"## (c) N = {large['N']:.0e}", "",
                  "| implementation | set-up (s) | per step (ms) | spikes/step | peak RSS (MiB) | "
                  "over interpreter baseline (MiB) | bytes per neuron |",
                  "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for impl in ("cpp", "numpy_lowrank"):
            v = large.get(impl)
            if not v:
                continue
            if "error" in v:
                lines.append(f"| {impl} | failed: {' '.join(v['error'])[:200]} | | | | | |")
                continue
            lines.append(f"| {impl} | {v['setup_s']:.3g} | {fmt_ms(v['per_step_s'])} | {v['spikes_per_step']:.2f} | "
                         f"{v.get('peak_rss_MiB', float('nan')):.0f} | {v.get('extra_over_baseline_MiB', float('nan')):.0f} | "
                         f"{v.get('bytes_per_neuron', float('nan')):.0f} |")
        runs = {impl: large[impl].get("per_step_s_runs") for impl in ("cpp", "numpy_lowrank") if impl in large}
        if any(runs.values()):
            lines += ["", "Per-step times of the single runs (ms): " + "; ".join(
                f"{impl} " + ", ".join(f"{t * 1e3:.3g}" for t in v) for impl, v in runs.items() if v)
                + ". At this size a step streams about 1 GB through memory, so other work on the "
                "machine (sharing memory bandwidth) shows most here."]
        if "cpp" in large and "decoders_s" in large["cpp"]:
            c = large["cpp"]
            lines += ["", f"C++ set-up breakdown at N = {large['N']:.0e}: drawing the decoders "
                      f"(`snnctrl.decoders`) {c['decoders_s']:.3g} s of the {c['setup_s']:.3g} s of a 1-step run; "
                      f"numpy's decoders + `pinv` of the 12 x N stacked decoder: {c['numpy_decoders_plus_pinv_s']:.3g} s. "
                      f"Interpreter baseline peak RSS: {large['baseline'].get('peak_rss_kib', 0) / 1024:.0f} MiB; "
                      f"machine memory {large['machine_mem_total_MiB'] / 1024:.1f} GiB."]
    lines += ["", "## Environment", "",
              f"numpy {env['numpy']} ({_blas_name(env)}); environment: "
              + ", ".join(f"{k}={v}" for k, v in env["env"].items()) + ".", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def _blas_name(env):
    b = env.get("numpy_blas")
    if isinstance(b, dict):
        blas = b.get("blas", {})
        return f"BLAS {blas.get('name', '?')} {blas.get('version', '')}, {blas.get('openblas configuration', '')}".strip()
    return str(b)


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    large = res.get("large", {})
    for impl, label, mk in (("cpp", "C++ core", "o-"), ("numpy_lowrank", "numpy low-rank", "s--"),
                            ("numpy_dense", "numpy dense N x N", "^:")):
        pts = [(r["N"], r[impl]["per_step_s"]) for r in res["scaling"] if impl in r]
        if impl in large and "per_step_s" in large[impl]:
            pts.append((large["N"], large[impl]["per_step_s"]))
        if pts:
            n, t = zip(*pts)
            ax.loglog(n, np.array(t) * 1e6, mk, label=label)
    cpp = [(r["N"], r["cpp"]["per_step_s"]) for r in res["scaling"]]
    if cpp:
        n0, t0 = cpp[-1]
        ns = np.array([1e2, 1e6])
        ax.loglog(ns, t0 * 1e6 * ns / n0, color="0.6", lw=0.8, label="slope 1")
    ax.set_xlabel("N (neurons)")
    ax.set_ylabel("time per step (us)")
    ax.set_title(f"{PRESET} {METHOD}: time per step (first {res['scaling'][0]['window_steps']} steps)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    if ARGS.child:
        impl, N, steps = ARGS.child
        child(impl, int(N), int(steps))
        return
    os.makedirs(ARGS.out, exist_ok=True)
    t0 = time.perf_counter()
    res = {"date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "environment": environment()}
    print("(a) full 3600-step run", flush=True)
    res["full_run"] = bench_full_run(rounds=3 if ARGS.quick else 7, cpp_per_round=3)
    print(f"    C++ median {res['full_run']['cpp_wall_s']['median'] * 1e3:.2f} ms, numpy "
          f"{res['full_run']['numpy_lowrank_wall_s']['median'] * 1e3:.1f} ms", flush=True)
    print("(b) time per step against N", flush=True)
    Ns = [100, 1000, 10**4] + ([] if ARGS.quick else [10**5])
    window = 50 if ARGS.quick else ARGS.window
    res["scaling"] = bench_scaling(Ns, window, numpy_max=10**5, dense_max=10**4 if not ARGS.quick else 10**3)
    if not ARGS.quick:
        print("(c) N = 10^6", flush=True)
        res["large"] = bench_large(10**6, ARGS.large_steps, not ARGS.no_numpy_large, ARGS.large_repeats)
    res["slopes"] = slopes(res["scaling"], res.get("large"))
    save_results(res, t0, ARGS.out, "bench_network", write_markdown, also=lambda stem: plot(res, stem + ".png"))


def save_results(res, t0, out, name, write_markdown, also=None):
    """Stamp the end of a benchmark run and write ``out/name.{json,md}``, then print the table.

    Shared by the benchmark scripts (bench_floors.py, peers/bench_peers.py import it).

    Parameters
    ----------
    res : dict
        The run's results; ``loadavg_end`` and ``bench_seconds`` are added.
    t0 : float
        ``time.perf_counter()`` at the start of the run.
    out, name : str
        Output folder and file stem.
    write_markdown : callable
        ``write_markdown(res, path)``: the script's own table writer.
    also : callable, optional
        ``also(stem)``: further files of the script (a figure), written before printing.
    """
    res["loadavg_end"] = os.getloadavg()
    res["bench_seconds"] = time.perf_counter() - t0
    stem = os.path.join(out, name)
    with open(stem + ".json", "w") as f:
        json.dump(res, f, indent=1, default=str)
    write_markdown(res, stem + ".md")
    if also is not None:
        also(stem)
    print(open(stem + ".md").read())


if __name__ == "__main__":
    main()
