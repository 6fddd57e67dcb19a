"""The engine against its floors, measured in the same run: every result as a ratio to its floor.

(a) Compute floor, N = 350: ``bench_floor.cpp compute`` does the minimal arithmetic of the
    3600-step ``rendezvous`` SNN-LQR-MSIF run (one 12 x N drive pass a step, one 12 x N
    spike pass per spike with the engine's own spike count, N ziggurat normals a step, the
    6 x 6 plant / sensor / MSIF / drive-vector work), everything in cache; against the
    engine's full run (``snnctrl.simulate``) and the run minus its set-up (a 1-step run).
(b) Bandwidth floors, N = 10^6: a streaming read of the 12 x N decoder (float64 and
    float32), and the minimal-traffic floor of exact greedy resolution, one drive pass
    (decoder + margin read, margin written) plus one read-only pass per spike (decoder +
    margin), with the engine's spikes per step over the same window; against one engine
    step (a short run minus a 1-step run, as ``bench_network.py`` measures it).

The floor kernels are compiled here with g++ -O3, once for the x86-64 baseline and once
with -mavx2 -mfma (when the CPU has them); the faster is the floor. Engine and floors are
interleaved, pinned to one core; CPU-time medians (wall times are recorded too). Results:
benchmarks/results/bench_floors.{json,md}. Nothing here asserts a speed.

Usage: python benchmarks/bench_floors.py [--quick] [--cpu K] [--no-pin] [--rounds R]
"""

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SOURCE = os.path.join(HERE, "bench_floor.cpp")
FLAGS = {"x86-64": ["-march=x86-64"], "avx2-fma": ["-march=x86-64", "-mavx2", "-mfma"]}
M_ROWS = 12  # rows of the stacked decoder G = [D; Dbar] on the rendezvous (2 x 6 states)


def _parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="few repeats, N = 10^5 instead of 10^6 (smoke test)")
    p.add_argument("--cpu", type=int, default=None, help="core to pin to (default: the last allowed one)")
    p.add_argument("--no-pin", action="store_true", help="do not pin to one core")
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 7, quick 2)")
    p.add_argument("--large-N", type=int, default=None, help="N of part (b) (default 10^6, quick 10^5)")
    p.add_argument("--large-window", type=int, default=60,
                   help="steps of the part (b) engine run (default 60: the 1-step run it is "
                   "subtracted from varies by 0.1-0.2 s, 2-3 ms a step over 60 steps)")
    p.add_argument("--out", default=os.path.join(HERE, "results"), help="output folder")
    p.add_argument("--build-dir", default=os.path.join(ROOT, "build", "floors"), help="where the kernels are built")
    return p.parse_args()


ARGS = _parse()
_allowed = sorted(os.sched_getaffinity(0))
if ARGS.no_pin:
    AFFINITY = {"pinned": False, "allowed_cpus": _allowed}
else:  # before numpy: OpenBLAS sizes its thread pool from the affinity mask
    _cpu = _allowed[-1] if ARGS.cpu is None else ARGS.cpu
    os.sched_setaffinity(0, {_cpu})
    AFFINITY = {"pinned": True, "cpu": _cpu, "allowed_cpus_before": _allowed}

import numpy as np  # noqa: E402

sys.path.insert(0, HERE)
import bench_network as bn  # noqa: E402

import snnctrl  # noqa: E402


# --------------------------------------------------------------------------- kernels
def cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            line = next(ln for ln in f if ln.startswith("flags"))
        return set(line.split(":", 1)[1].split())
    except (OSError, StopIteration):
        return set()


def build_kernels(build_dir):
    """Compile bench_floor.cpp per flag set (cached by the source's hash); name -> path."""
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        raise SystemExit("bench_floors: no C++ compiler (set CXX)")
    digest = hashlib.sha256(open(SOURCE, "rb").read()).hexdigest()[:12]
    have = cpu_flags()
    out = {}
    for name, flags in FLAGS.items():
        if name == "avx2-fma" and not {"avx2", "fma"} <= have:
            continue
        path = os.path.join(build_dir, f"bench_floor-{name}-{digest}")
        if not os.path.exists(path):
            os.makedirs(build_dir, exist_ok=True)
            cmd = [cxx, "-O3", "-std=c++17", *flags, "-o", path, SOURCE]
            subprocess.run(cmd, check=True)
        out[name] = path
    return out


def kernel(path, *args):
    p = subprocess.run([path, *map(str, args)], capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


# --------------------------------------------------------------------------- timing
def run_engine(sc):
    """One snnctrl.simulate: CPU time and wall time of the call, spikes."""
    c0, w0 = time.process_time(), time.perf_counter()
    r = snnctrl.simulate(sc, bn.METHOD, bn.SEED)
    return {"cpu": time.process_time() - c0, "wall": time.perf_counter() - w0, "spikes": int(r.spike_count)}


def med(values):
    return float(np.median(values))


def summary(values):
    v = np.asarray(values, dtype=float)
    return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def collect(rows, key, clock):
    return [x for r in rows for x in r[key][clock]]


# ------------------------------------------------------------------ (a) compute floor
def part_a(kernels, rounds, per_round):
    full, one = bn.scenario(), bn.scenario(steps=1)
    first = run_engine(full)  # warm-up; the spike count is deterministic per seed
    spikes, steps, N = first["spikes"], full.steps, full.N
    eng_full, eng_one, floors = [], [], {name: [] for name in kernels}
    for _ in range(rounds):
        for _ in range(per_round):
            eng_full.append(run_engine(full))
            eng_one.append(run_engine(one))
        for name, path in kernels.items():
            floors[name].append(kernel(path, "compute", N, steps, spikes, per_round)["run"])
    out = {"scenario": bn.PRESET, "method": bn.METHOD, "N": N, "steps": steps, "spikes": spikes,
           "spikes_per_step": spikes / steps}
    for clock in ("cpu", "wall"):
        e_full = [r[clock] for r in eng_full]
        e_one = [r[clock] for r in eng_one]
        f = {name: summary([x for run in rows for x in run[clock]]) for name, rows in floors.items()}
        best = min(f, key=lambda k: f[k]["median"])
        loop = med(e_full) - med(e_one)
        out[clock] = {"engine_full_s": summary(e_full), "engine_setup_s": summary(e_one),
                      "engine_loop_s": loop, "floor_s": f, "floor_best": best,
                      "ratio_full_over_floor": med(e_full) / f[best]["median"],
                      "ratio_loop_over_floor": loop / f[best]["median"]}
    out["work_per_step"] = {"fma_12xN": M_ROWS * N * (1 + spikes / steps), "normals": N + 9,
                            "note": "drive pass 12 N FMAs, 12 N per spike, N voltage normals + 9 plant/sensor "
                                    "normals, about 0.9 k FMAs of 6 x 6 / 12 x 12 work"}
    return out


# ------------------------------------------------------------------ (b) bandwidth floors
def traffic_bytes(N, spikes_per_step, decoder_bytes, margin_bytes=8):
    """Bytes moved by one exact greedy step at minimal traffic.

    Drive pass: read the 12 x N decoder and the margin, write the margin; each spike: a
    read-only pass over the decoder and the margin (the next arg-max of m - G^T s, s the
    sum of the columns fired this step; the resets are folded into the next drive).
    """
    drive = N * (M_ROWS * decoder_bytes + 2 * margin_bytes)
    spike = N * (M_ROWS * decoder_bytes + margin_bytes)
    return {"drive_pass": drive, "per_spike_pass": spike, "step": drive + spikes_per_step * spike}


#: The engine's precisions timed in (b): the float64 default and the float32 mode
#: (network.precision), each a window run minus a 1-step run, interleaved in every round.
PRECISIONS = ("float64", "float32")


def engine_step(runs, window, clock):
    """Per-step time of a window run minus a 1-step run (medians), / (window - 1)."""
    return (med([r[clock] for r in runs["win"]]) - med([r[clock] for r in runs["one"]])) / (window - 1)


def part_b(kernels, N, window, rounds):
    scen = {p: {"one": bn.scenario(N, 1, **{"network.precision": p}),
                "win": bn.scenario(N, window, **{"network.precision": p})} for p in PRECISIONS}
    eng = {p: {"one": [], "win": []} for p in PRECISIONS}
    streams, traffic = {k: [] for k in kernels}, {k: [] for k in kernels}
    reps = 3
    for rnd in range(rounds):
        print(f"  round {rnd + 1}/{rounds}: engine N = {N:.0e}", flush=True)
        for p in PRECISIONS:
            for kind in ("one", "win"):
                eng[p][kind].append(run_engine(scen[p][kind]))
        for name, path in kernels.items():
            streams[name].append(kernel(path, "stream", N, reps))
            traffic[name].append(kernel(path, "traffic", N, reps))
    eng_one, eng_win = eng["float64"]["one"], eng["float64"]["win"]
    spikes_per_step = eng_win[0]["spikes"] / window
    out = {"N": N, "window_steps": window, "spikes_per_step": spikes_per_step,
           "spikes_per_step_f32": eng["float32"]["win"][0]["spikes"] / window,
           "decoder_bytes_f64": M_ROWS * N * 8, "decoder_bytes_f32": M_ROWS * N * 4,
           "traffic_bytes_f64": traffic_bytes(N, spikes_per_step, 8),
           "traffic_bytes_f32_decoder": traffic_bytes(N, spikes_per_step, 4)}
    for clock in ("cpu", "wall"):
        step = engine_step(eng["float64"], window, clock)
        step32 = engine_step(eng["float32"], window, clock)
        res = {"engine_step_s": step, "engine_step_f32_s": step32,
               "engine_setup_s": summary([r[clock] for r in eng_one]),
               "engine_window_s": summary([r[clock] for r in eng_win]), "kernels": {}}
        for name in kernels:
            s64 = med(collect(streams[name], "f64", clock))
            s32 = med(collect(streams[name], "f32", clock))
            t = {k: med(collect(traffic[name], k, clock)) for k in ("drive_f64", "spike_f64", "drive_f32", "spike_f32")}
            res["kernels"][name] = {
                "stream_f64_s": s64, "stream_f32_s": s32,
                "bandwidth_f64_GBps": out["decoder_bytes_f64"] / s64 / 1e9,
                "bandwidth_f32_GBps": out["decoder_bytes_f32"] / s32 / 1e9,
                "passes": t,
                "traffic_floor_f64_s": t["drive_f64"] + spikes_per_step * t["spike_f64"],
                "traffic_floor_f32_s": t["drive_f32"] + spikes_per_step * t["spike_f32"],
                "traffic_bytes_over_bandwidth_f64_s": out["traffic_bytes_f64"]["step"] / (out["decoder_bytes_f64"] / s64),
                "traffic_bytes_over_bandwidth_f32_s":
                    out["traffic_bytes_f32_decoder"]["step"] / (out["decoder_bytes_f32"] / s32),
            }
        k = res["kernels"]
        best = lambda key: min(v[key] for v in k.values())  # noqa: E731
        res["floor"] = {key: best(key) for key in ("stream_f64_s", "stream_f32_s", "traffic_floor_f64_s",
                                                    "traffic_floor_f32_s")}
        res["ratios"] = {
            "engine_step_over_stream_f64": step / res["floor"]["stream_f64_s"],
            "engine_step_over_traffic_floor_f64": step / res["floor"]["traffic_floor_f64_s"],
            "engine_step_over_traffic_floor_f32": step / res["floor"]["traffic_floor_f32_s"],
            "engine_f32_step_over_traffic_floor_f32": step32 / res["floor"]["traffic_floor_f32_s"],
            "engine_f32_step_over_f64_step": step32 / step,
        }
        out[clock] = res
    return out


# ------------------------------------------------------------------ reporting
def write_markdown(res, path):
    env, a, b = res["environment"], res["compute"], res.get("bandwidth")
    lines = ["# bench_floors results", "",
             f"Generated by `benchmarks/bench_floors.py` on {res['date']} (git {env.get('git_commit', '?')}"
             + (", uncommitted changes in cpp/" if env.get("git_cpp_uncommitted") else "")
             + (f"; core built {env['core_library']['mtime']}" if "core_library" in env else "") + "). "
             f"CPU: {env.get('cpu_model', '?')}; "
             + (f"pinned to core {env['affinity']['cpu']}" if env["affinity"].get("pinned") else "not pinned")
             + f"; load average at start {env['loadavg_start'][0]:.2f}, at end {res['loadavg_end'][0]:.2f}. "
             "Kernels: " + ", ".join(f"`{k}`" for k in res["kernels"]) + " (g++ -O3). "
             "Times are medians of CPU time (process), wall time in brackets.", "",
             f"## (a) Compute floor: {a['steps']}-step `{a['scenario']}` {a['method']}, N = {a['N']}", "",
             f"Engine spikes: {a['spikes']} ({a['spikes_per_step']:.3f} a step); the floor kernel does the same "
             f"number of spike passes. Work a step: {a['work_per_step']['fma_12xN']:.0f} FMAs in 12 x N passes, "
             f"{a['work_per_step']['normals']} normals, about 0.9 k FMAs of small dense work.", "",
             "| measurement | CPU (ms) | wall (ms) | ratio to floor (CPU) | ratio (wall) |",
             "| --- | ---: | ---: | ---: | ---: |"]
    c, w = a["cpu"], a["wall"]
    lines.append(f"| engine, full run (`snnctrl.simulate`) | {c['engine_full_s']['median'] * 1e3:.2f} | "
                 f"{w['engine_full_s']['median'] * 1e3:.2f} | {c['ratio_full_over_floor']:.2f} | "
                 f"{w['ratio_full_over_floor']:.2f} |")
    lines.append(f"| engine, set-up (1-step run) | {c['engine_setup_s']['median'] * 1e3:.2f} | "
                 f"{w['engine_setup_s']['median'] * 1e3:.2f} | | |")
    lines.append(f"| engine, run minus set-up | {c['engine_loop_s'] * 1e3:.2f} | {w['engine_loop_s'] * 1e3:.2f} | "
                 f"{c['ratio_loop_over_floor']:.2f} | {w['ratio_loop_over_floor']:.2f} |")
    for name in c["floor_s"]:
        mark = " (the floor)" if name == c["floor_best"] else ""
        lines.append(f"| floor kernel `{name}`{mark} | {c['floor_s'][name]['median'] * 1e3:.2f} | "
                     f"{w['floor_s'][name]['median'] * 1e3:.2f} | | |")
    lines += ["", f"Goal (issue 14): the full run within 1.3 x of the compute floor: "
              f"**{c['ratio_full_over_floor']:.2f} x** (CPU time; run minus set-up {c['ratio_loop_over_floor']:.2f} x).", ""]
    if b:
        c, w = b["cpu"], b["wall"]
        t64, t32 = b["traffic_bytes_f64"], b["traffic_bytes_f32_decoder"]
        lines += [f"## (b) Bandwidth floors: one step at N = {b['N']:.0e}", "",
                  f"Engine: {b['window_steps']}-step run minus a 1-step run, / {b['window_steps'] - 1}; "
                  f"{b['spikes_per_step']:.2f} spikes a step over that window (the floors use the same count).", "",
                  "Minimal traffic of exact greedy resolution, s spikes a step, decoder of b bytes an entry, "
                  "float64 margin m = V - T: drive pass N (12 b + 16) bytes (decoder and margin read, margin "
                  "written; thresholds recomputed from the decoder column, the last step's resets folded into "
                  "the drive vector), each spike N (12 b + 8) (read-only arg-max of m - G^T s). "
                  f"float64: {t64['step'] / 1e9:.3f} GB a step; float32 decoder: {t32['step'] / 1e9:.3f} GB.", "",
                  "| measurement | CPU (ms) | wall (ms) | engine step / this (CPU) | (wall) |",
                  "| --- | ---: | ---: | ---: | ---: |",
                  f"| engine, one step (float64) | {c['engine_step_s'] * 1e3:.2f} | {w['engine_step_s'] * 1e3:.2f} | 1 | 1 |",
                  f"| engine, one step (`network.precision = \"float32\"`, {b['spikes_per_step_f32']:.2f} spikes a "
                  f"step) | {c['engine_step_f32_s'] * 1e3:.2f} | {w['engine_step_f32_s'] * 1e3:.2f} | "
                  f"{c['engine_step_s'] / c['engine_step_f32_s']:.2f} | {w['engine_step_s'] / w['engine_step_f32_s']:.2f} |"]
        labels = {"stream_f64_s": "streaming read of the 12 x N float64 decoder",
                  "stream_f32_s": "streaming read of the 12 x N float32 decoder",
                  "traffic_floor_f64_s": "minimal-traffic greedy step, float64 decoder (kernel)",
                  "traffic_floor_f32_s": "minimal-traffic greedy step, float32 decoder (kernel)"}
        for key, label in labels.items():
            lines.append(f"| {label} | {c['floor'][key] * 1e3:.2f} | {w['floor'][key] * 1e3:.2f} | "
                         f"{c['engine_step_s'] / c['floor'][key]:.2f} | {w['engine_step_s'] / w['floor'][key]:.2f} |")
        for key, label in (("traffic_bytes_over_bandwidth_f64_s", "minimal traffic at the streaming bandwidth, float64"),
                           ("traffic_bytes_over_bandwidth_f32_s", "minimal traffic at the streaming bandwidth, float32")):
            fc = min(k[key] for k in c["kernels"].values())
            fw = min(k[key] for k in w["kernels"].values())
            lines.append(f"| {label} | {fc * 1e3:.2f} | {fw * 1e3:.2f} | {c['engine_step_s'] / fc:.2f} | "
                         f"{w['engine_step_s'] / fw:.2f} |")
        lines += ["", "Per kernel build (CPU ms; bandwidth of the streaming read):", "",
                  "| kernel | stream f64 | GB/s | stream f32 | GB/s | drive pass f64 | spike pass f64 | "
                  "drive pass f32 | spike pass f32 |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for name, k in c["kernels"].items():
            p = k["passes"]
            lines.append(f"| `{name}` | {k['stream_f64_s'] * 1e3:.2f} | {k['bandwidth_f64_GBps']:.1f} | "
                         f"{k['stream_f32_s'] * 1e3:.2f} | {k['bandwidth_f32_GBps']:.1f} | "
                         + " | ".join(f"{p[x] * 1e3:.2f}" for x in ("drive_f64", "spike_f64", "drive_f32", "spike_f32"))
                         + " |")
        r = c["ratios"]
        lines += ["", "Goals (issue 14): one step within 1.5 x of the minimal-traffic floor (float32 mode): "
                  f"**{r['engine_f32_step_over_traffic_floor_f32']:.2f} x** of the float32 floor (the float64 "
                  f"engine: {r['engine_step_over_traffic_floor_f32']:.2f} x of it, "
                  f"{r['engine_step_over_traffic_floor_f64']:.2f} x of the float64 floor); at most 4 streaming "
                  f"passes over a float64 12 x N array: **{r['engine_step_over_stream_f64']:.1f}"
                  "** passes' worth.", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    os.makedirs(ARGS.out, exist_ok=True)
    t0 = time.perf_counter()
    kernels = build_kernels(ARGS.build_dir)
    res = {"date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "environment": bn.environment(),
           "kernels": {k: {"path": os.path.relpath(v, ROOT), "flags": FLAGS[k]} for k, v in kernels.items()}}
    res["environment"]["affinity"] = AFFINITY
    res["kernel_check"] = kernel(next(iter(kernels.values())), "check")
    rounds = ARGS.rounds or (2 if ARGS.quick else 7)
    print("(a) compute floor, N = 350", flush=True)
    res["compute"] = part_a(kernels, rounds, per_round=3)
    print(f"    engine {res['compute']['cpu']['engine_full_s']['median'] * 1e3:.2f} ms, floor "
          f"{res['compute']['cpu']['floor_s'][res['compute']['cpu']['floor_best']]['median'] * 1e3:.2f} ms (CPU)",
          flush=True)
    N = ARGS.large_N or (10**5 if ARGS.quick else 10**6)
    print(f"(b) bandwidth floors, N = {N:.0e}", flush=True)
    res["bandwidth"] = part_b(kernels, N, ARGS.large_window, 2 if ARGS.quick else 3)
    bn.save_results(res, t0, ARGS.out, "bench_floors", write_markdown)


if __name__ == "__main__":
    main()
