"""Cost of one ``fmi2DoStep`` of the controller FMU against one step of the in-process engine.

Measured in one run of this script, for each method on a preset's full horizon:

* in-process: ``snnctrl.simulate`` of the scenario; the core's own wall time of the run
  minus that of a one-step run of the same scenario (set-up: gains, decoders, initial
  rates), divided by the number of steps (one step = control, plant step, measurement,
  controller update, divergence check and recording), median over ``--repeats`` runs;
* FMU: the same closed loop as controller FMU + plant FMU, stepped by a Gauss-Seidel
  master in Python (fmpy for get/set). Each ``fmi2DoStep`` of the controller (and of the
  plant) is called through a bare ctypes function pointer and timed on its own with
  ``time.perf_counter_ns``; the median over all steps of all repeats is reported, with
  the cost of an empty ctypes call into the same library (``fmi2GetTypesPlatform``) for
  scale, and the wall time of the whole master loop per step.

The process is pinned to one core. Results go to benchmarks/results/bench_fmu.{json,md}.
Nothing here asserts a speed.

Usage: python benchmarks/bench_fmu.py [--preset rendezvous] [--repeats 5] [--quick]
"""

import argparse
import ctypes
import json
import os
import platform
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
METHODS = ("lqg", "lqr-msif", "snn-lqr-msif", "snn-msif+lqr")


def _parse():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--preset", default="rendezvous", help="preset (default rendezvous: N = 350, 3600 steps)")
    p.add_argument("--repeats", type=int, default=5, help="runs per method and face (default 5)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quick", action="store_true", help="one repeat, horizon cut to 500 steps (smoke test)")
    p.add_argument("--no-pin", action="store_true", help="do not pin to one core")
    p.add_argument("--out", default=RESULTS, help="output folder")
    return p.parse_args()


def _pin(args):
    allowed = sorted(os.sched_getaffinity(0))
    if args.no_pin:
        return {"pinned": False, "allowed_cpus": allowed}
    os.sched_setaffinity(0, {allowed[-1]})
    return {"pinned": True, "cpu": allowed[-1]}


class _Slave:
    """An FMI 2 co-simulation instance: fmpy for set-up and get/set, raw ctypes for doStep."""

    def __init__(self, path, name):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.refs = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        lib = self.slave.dll
        self.do_step = lib.fmi2DoStep
        self.do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        self.do_step.restype = ctypes.c_int
        self.null_call = lib.fmi2GetTypesPlatform
        self.null_call.argtypes = []
        self.null_call.restype = ctypes.c_char_p

    def vector(self, name):
        out, i = [], 1
        while f"{name}[{i}]" in self.refs:
            out.append(self.refs[f"{name}[{i}]"])
            i += 1
        return out

    def start(self, seed):
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.setInteger([self.refs["seed"]], [seed])
        self.slave.exitInitializationMode()

    def close(self):
        import shutil

        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def _fmu_run(ctrl_path, plant_path, steps, dt, seed):
    ctrl, plant = _Slave(ctrl_path, "controller"), _Slave(plant_path, "plant")
    ctrl.start(seed)
    plant.start(seed)
    u_refs, z_refs = ctrl.vector("u"), ctrl.vector("z")
    ref_refs, pu_refs, pz_refs = ctrl.vector("x_ref"), plant.vector("u"), plant.vector("z")
    zeros = [0.0] * len(ref_refs)
    c_comp, p_comp = ctrl.slave.component, plant.slave.component
    t_ctrl, t_plant = [], []
    clock = time.perf_counter_ns
    wall0 = time.perf_counter()
    for k in range(steps):
        t = k * dt
        plant.slave.setReal(pu_refs, ctrl.slave.getReal(u_refs))
        a = clock()
        st_p = plant.do_step(p_comp, t, dt, 1)
        b = clock()
        ctrl.slave.setReal(z_refs, plant.slave.getReal(pz_refs))
        ctrl.slave.setReal(ref_refs, zeros)
        c = clock()
        st_c = ctrl.do_step(c_comp, t, dt, 1)
        d = clock()
        if st_p or st_c:
            raise RuntimeError(f"doStep failed at step {k}")
        t_plant.append(b - a)
        t_ctrl.append(d - c)
    wall = time.perf_counter() - wall0
    null = []
    for _ in range(2000):
        a = clock()
        ctrl.null_call()
        null.append(clock() - a)
    ctrl.close()
    plant.close()
    return t_ctrl, t_plant, wall / steps, null


def main():
    args = _parse()
    env = _pin(args)
    import numpy as np

    import snnctrl
    from snnctrl.fmu_export import export_fmu

    sc = snnctrl.load_scenario(args.preset)
    repeats = 1 if args.quick else args.repeats
    if args.quick:
        sc = sc.with_overrides({"simulation.t_final": 500 * sc.dt, "simulation.t_avg": 0.0})
    steps, dt = sc.steps, sc.dt
    one_step = sc.with_overrides({"simulation.t_final": dt, "simulation.t_avg": 0.0})
    tmp = tempfile.mkdtemp(prefix="bench_fmu_")
    plant_fmu = export_fmu(sc, os.path.join(tmp, "plant.fmu"), plant=True)
    rows = []
    for method in METHODS:
        ctrl_fmu = export_fmu(sc, os.path.join(tmp, f"{method.replace('+', '_')}.fmu"), method=method)
        snnctrl.simulate(sc, method, seed=args.seed)  # warm-up
        setup = statistics.median(snnctrl.simulate(one_step, method, seed=args.seed).wall_seconds
                                  for _ in range(max(5, repeats)))
        inproc = [(snnctrl.simulate(sc, method, seed=args.seed).wall_seconds - setup) / (steps - 1)
                  for _ in range(repeats)]
        ctrl_ns, plant_ns, loop_s, null_ns = [], [], [], []
        _fmu_run(ctrl_fmu, plant_fmu, min(steps, 200), dt, args.seed)  # warm-up
        for _ in range(repeats):
            c, p, w, n = _fmu_run(ctrl_fmu, plant_fmu, steps, dt, args.seed)
            ctrl_ns += c
            plant_ns += p
            loop_s.append(w)
            null_ns += n
        row = {
            "method": method,
            "in_process_step_us": 1e6 * statistics.median(inproc),
            "in_process_setup_ms": 1e3 * setup,
            "controller_doStep_median_us": 1e-3 * statistics.median(ctrl_ns),
            "controller_doStep_mean_us": 1e-3 * statistics.fmean(ctrl_ns),
            "controller_doStep_p90_us": 1e-3 * float(np.percentile(ctrl_ns, 90)),
            "plant_doStep_median_us": 1e-3 * statistics.median(plant_ns),
            "plant_doStep_mean_us": 1e-3 * statistics.fmean(plant_ns),
            "empty_ctypes_call_us": 1e-3 * statistics.median(null_ns),
            "fmu_master_loop_step_us": 1e6 * statistics.median(loop_s),
        }
        row["ratio_controller_doStep_to_in_process_step"] = (row["controller_doStep_median_us"]
                                                             / row["in_process_step_us"])
        row["ratio_controller_doStep_mean_to_in_process_step"] = (row["controller_doStep_mean_us"]
                                                                  / row["in_process_step_us"])
        row["ratio_both_doSteps_mean_to_in_process_step"] = ((row["controller_doStep_mean_us"]
                                                              + row["plant_doStep_mean_us"]) / row["in_process_step_us"])
        rows.append(row)
        print(f"{method:14s} in-process step {row['in_process_step_us']:7.2f} us | controller doStep median "
              f"{row['controller_doStep_median_us']:6.2f} us (x{row['ratio_controller_doStep_to_in_process_step']:.2f})"
              f" mean {row['controller_doStep_mean_us']:6.2f} us | plant doStep {row['plant_doStep_median_us']:5.2f} us"
              f" | (ctrl+plant mean)/in-process x{row['ratio_both_doSteps_mean_to_in_process_step']:.2f} | empty call "
              f"{row['empty_ctypes_call_us']:.2f} us | Python master loop {row['fmu_master_loop_step_us']:5.1f} us/step",
              flush=True)
    import shutil

    shutil.rmtree(tmp, ignore_errors=True)
    result = {"preset": args.preset, "steps": steps, "dt": dt, "N": sc.N, "repeats": repeats, "seed": args.seed,
              "environment": {**env, "python": sys.version.split()[0], "platform": platform.platform(),
                              "processor": platform.processor()},
              "rows": rows}
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "bench_fmu.json"), "w") as f:
        json.dump(result, f, indent=2)
    lines = [f"# FMU doStep against the in-process engine ({args.preset}, {steps} steps, N = {sc.N}, "
             f"{repeats} repeats)", "",
             "| method | in-process step (us) | controller doStep median (us) | median / in-process | "
             "controller doStep mean (us) | plant doStep median (us) | (controller + plant means) / in-process | "
             "empty ctypes call (us) | Python master loop (us/step) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['method']} | {r['in_process_step_us']:.2f} | {r['controller_doStep_median_us']:.2f} | "
                     f"{r['ratio_controller_doStep_to_in_process_step']:.2f} | {r['controller_doStep_mean_us']:.2f} | "
                     f"{r['plant_doStep_median_us']:.2f} | {r['ratio_both_doSteps_mean_to_in_process_step']:.2f} | "
                     f"{r['empty_ctypes_call_us']:.2f} | {r['fmu_master_loop_step_us']:.1f} |")
    with open(os.path.join(args.out, "bench_fmu.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {os.path.join(args.out, 'bench_fmu.json')} and bench_fmu.md")


if __name__ == "__main__":
    main()
