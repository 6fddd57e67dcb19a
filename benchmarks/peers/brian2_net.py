"""The engine's SNN-LQR-MSIF network (network_spec.py) in Brian2.

Built low-rank, as a Brian2 user would write a spike coding network with a decoder
population: a 6-unit group ``dec`` reads the rates through one summed variable
(``q = L_top G r``, and ``xh = D r`` for the record), the neurons read ``q`` and the
measurement drive ``wz`` back through linked variables, and one ``run_regularly``
operation in the ``groups`` slot does the exact step of the voltage and the rates:

    v = e^{-lam h} v + sum_c D_ci (wz_c + psi q_c) + sigma randn(),   r = e^{-lam h} r.

Spike resolution, one of

* ``rule="native"``: Brian2's own threshold ``v > T``: every neuron above fires in the
  same step, the dense fast weights ``G^T G + mu lam^2 I`` (N^2 synapses, ``on_pre``)
  act after the threshold check, ``r += 1`` as the reset; any target (cpp_standalone too);
* ``rule="greedy"``: the engine's exact greedy resolution in a ``network_operation`` in
  the thresholds slot (numpy; runtime targets only: cpp_standalone runs no Python).

The measurement drive is a replay of an engine run (a TimedArray read by ``dec``), or,
``closed_loop=True`` (runtime only), a plant stepped in a ``network_operation`` with the
engine's realised process and sensor noise.

Run as a script it is the child process of bench_peers.py: one configuration, JSON out.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import network_spec as ns  # noqa: E402


def build(b2, spec, w, rule, closed_loop=None, noise=True):
    """Create the network objects; returns (Network, records dict)."""
    N, h = spec.N, spec.dt
    b2.defaultclock.dt = h * b2.second
    wta = b2.TimedArray(np.ascontiguousarray(w), dt=h * b2.second)
    dec = b2.NeuronGroup(6, "wz : 1\nq : 1\nxh : 1", name="dec")
    if closed_loop is None:
        dec.run_regularly("wz = wta(t, i)", when="groups", order=0, name="dec_replay")
    eqs = "v : 1\nr : 1\nT : 1 (constant)\n" + "".join(
        f"d{c} : 1 (constant)\nq{c} : 1 (linked)\nwz{c} : 1 (linked)\n" for c in range(6))
    native = rule == "native"
    neurons = b2.NeuronGroup(N, eqs, threshold="v > T" if native else None, reset="r += 1" if native else None,
                             name="neurons")
    idx = [np.full(N, c, dtype=int) for c in range(6)]
    for c in range(6):
        setattr(neurons, f"q{c}", b2.linked_var(dec, "q", index=idx[c]))
        setattr(neurons, f"wz{c}", b2.linked_var(dec, "wz", index=idx[c]))
        setattr(neurons, f"d{c}", spec.D[c])
    neurons.T = spec.T
    neurons.r = spec.r0
    neurons.v = 0.0
    drive = " + ".join(f"d{c} * (wz{c} + psi * q{c})" for c in range(6))
    code = f"v = ea * v + {drive}" + (" + sigma * randn()" if noise and spec.sigma > 0 else "") + "\nr = ea * r"
    neurons.run_regularly(code, when="groups", order=1, name="drive")
    readout = b2.Synapses(neurons, dec, "lq : 1 (constant)\nd : 1 (constant)\n"
                          "q_post = lq * r_pre : 1 (summed)\nxh_post = d * r_pre : 1 (summed)", name="readout")
    pre, post = np.repeat(np.arange(N), 6), np.tile(np.arange(6), N)
    readout.connect(i=pre, j=post)
    readout.lq = spec.Lq[post, pre]
    readout.d = spec.D[post, pre]
    objects = [dec, neurons, readout]
    rec = {"counts": []}
    if native:
        fast = b2.Synapses(neurons, neurons, "wf : 1 (constant)", on_pre="v_post -= wf", name="fast")
        ii, jj = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
        fast.connect(i=ii.ravel(), j=jj.ravel())
        fast.wf = ns.fast_weights(spec)[jj.ravel(), ii.ravel()]
        spikes = b2.SpikeMonitor(neurons, record=True, name="spikes")
        objects += [fast, spikes]
        rec["spike_monitor"] = spikes
    elif rule == "greedy-cpp":
        resolver = b2.NeuronGroup(1, "nspk : 1", name="resolver")
        resolver.run_regularly("nspk = greedy_resolve(i)", when="thresholds", order=-1, name="greedy")
        spk = b2.StateMonitor(resolver, "nspk", record=True, when="end", name="nspk_mon")
        objects += [resolver, spk]
        rec["nspk"] = spk
    else:
        counts = rec["counts"]

        @b2.network_operation(when="thresholds", order=-1)
        def greedy():
            V, r = np.array(neurons.v[:]), np.array(neurons.r[:])
            fired = ns.greedy_resolve(spec, V, r)
            if fired:
                neurons.v[:] = V
                neurons.r[:] = r
            counts.append(len(fired))

        objects.append(greedy)
    if closed_loop is not None:
        objects.append(_plant_operation(b2, spec, neurons, dec, closed_loop, rec))
    xmon = b2.StateMonitor(dec, "xh", record=True, when="end", name="xmon")
    objects.append(xmon)
    rec["xmon"] = xmon
    namespace = {"wta": wta, "ea": spec.ea, "psi": spec.psi, "sigma": spec.sigma}
    if rule == "greedy-cpp":
        namespace["greedy_resolve"] = greedy_function(b2, spec)
    return b2.Network(*objects), rec, namespace


# The engine's greedy resolution as a C++ user function for cpp_standalone, which runs no
# Python: called once a step (a 1-unit group's run_regularly in the thresholds slot), it
# works on the neuron group's arrays directly (brian::_array_neurons_v / _r, declared in
# the standalone project's objects.h) and returns the number of spikes.
GREEDY_CPP = """
double greedy_resolve(const int32_t) {
    double* V = brian::_array_neurons_v;
    double* r = brian::_array_neurons_r;
    const double* G = _namespace_G;  // N x 12, neuron-major: one neuron's column is contiguous
    const double* T = _namespace_T;
    const int N = %(N)d, M = 12, cap = %(cap)d;
    int best = -1, count = 0;
    double top = 0.0;
    for (int j = 0; j < N; ++j)
        if (V[j] - T[j] > top) { top = V[j] - T[j]; best = j; }
    while (best >= 0 && count < cap) {
        const double* gi = G + (long)best * M;
        r[best] += 1.0;
        V[best] -= %(reset).17g;
        ++count;
        best = -1;
        top = 0.0;
        for (int j = 0; j < N; ++j) {
            const double* gj = G + (long)j * M;
            double d = 0.0;
            for (int c = 0; c < M; ++c) d += gj[c] * gi[c];
            V[j] -= d;
            if (V[j] - T[j] > top) { top = V[j] - T[j]; best = j; }
        }
    }
    return count;
}
"""


def greedy_function(b2, spec):
    code = GREEDY_CPP % {"N": spec.N, "cap": 4 * spec.N + 100, "reset": spec.self_reset}

    @b2.implementation("cpp", code, namespace={"_G": np.ascontiguousarray(spec.G.T), "_T": spec.T.copy()},
                       name="greedy_resolve")
    @b2.check_units(i=1, result=1)
    def greedy_resolve(i):
        raise NotImplementedError("C++ only (cpp_standalone)")

    return greedy_resolve


def _plant_operation(b2, spec, neurons, dec, noise, rec):
    """Closed loop: u from the rates, the plant and sensor to z_{k+1}, the drive of dec."""
    w_proc, v_sens = noise
    x = np.asarray(spec.scenario.config["simulation"]["x0"], dtype=float).copy()
    rec["x"] = [x.copy()]
    DmDbar_T = (spec.D - spec.Dbar).T

    @b2.network_operation(when="start", order=0)
    def plant(t):
        k = int(round(float(t / b2.second) / spec.dt))
        u = -spec.Kc @ (np.asarray(neurons.r[:]) @ DmDbar_T)
        x[:] = spec.Ad @ x + spec.Bd @ u + w_proc[k]
        z = spec.C @ x + v_sens[k + 1]
        dec.wz[:] = spec.phi * (spec.Kxi @ z)
        rec["x"].append(x.copy())

    return plant


def spike_counts(rec, steps, dt):
    if "nspk" in rec:
        return np.rint(np.asarray(rec["nspk"].nspk)[0]).astype(np.int64)[:steps]
    if "spike_monitor" in rec:
        k = np.rint(np.asarray(rec["spike_monitor"].t_[:]) / dt).astype(np.int64)
        return np.bincount(k, minlength=steps)[:steps]
    return np.asarray(rec["counts"][:steps])


def child(args):
    import brian2 as b2
    b2.prefs.codegen.target = "numpy" if args.target == "cpp_standalone" else args.target
    if args.target == "cpp_standalone":
        b2.set_device("cpp_standalone", directory=args.directory, build_on_run=True)
        b2.prefs.devices.cpp_standalone.openmp_threads = 0
    b2.prefs.logging.console_log_level = "ERROR"
    sc, spec, eng, w, closed = ns.peer_inputs(args)
    out = {"peer": "brian2", "target": args.target, "rule": args.rule, "N": spec.N, "steps": spec.steps,
           "closed_loop": bool(args.closed_loop), "voltage_noise": not args.no_noise, "brian2": b2.__version__}
    runs = []
    for rep in range(1 if args.target == "cpp_standalone" else args.repeats):
        if rep:
            b2.device.reinit() if args.target == "cpp_standalone" else None
        b2.start_scope()
        t0 = time.perf_counter()
        net, rec, namespace = build(b2, spec, w, args.rule, closed, noise=not args.no_noise)
        timed = spec.steps
        if args.target != "cpp_standalone":
            # the first step generates, compiles (cython) or loads the code: not timed
            net.run(spec.dt * b2.second, namespace=namespace)
            timed -= 1
        t1 = time.perf_counter()
        c0, w0 = time.process_time(), time.perf_counter()
        net.run(timed * spec.dt * b2.second, namespace=namespace)
        scale = spec.steps / timed  # per full run
        runs.append({"build_wall": t1 - t0, "run_cpu": (time.process_time() - c0) * scale,
                     "run_wall": (time.perf_counter() - w0) * scale})
    out["runs"] = runs
    counts = spike_counts(rec, spec.steps, spec.dt)
    xh = np.asarray(rec["xmon"].xh).T            # (steps, 6): D r_k, k = 0 .. steps - 1
    x = np.asarray(rec["x"]) if closed is not None else eng.x
    out["metrics"] = ns.metrics(spec, x[:spec.steps], xh, counts.mean())
    out["engine_metrics"] = ns.metrics(spec, eng.x[:spec.steps], eng.x_hat[:spec.steps], eng.spike_count / spec.steps)
    out["max_abs_xhat_diff_vs_engine"] = float(np.max(np.abs(xh - eng.x_hat[:spec.steps])))
    eng_counts = np.bincount(eng.spike_steps - 1, minlength=spec.steps)[:spec.steps]
    out["spike_counts_equal_engine"] = bool(np.array_equal(counts, eng_counts))
    if args.target == "cpp_standalone":
        out["directory"] = os.path.abspath(args.directory)
        out["brian_run_time_s"] = float(b2.device._last_run_time)
        out["compiler_flags"] = list(b2.prefs.codegen.cpp.extra_compile_args_gcc)
    print(json.dumps(out))


def main():
    p = argparse.ArgumentParser(description="one Brian2 configuration of the peer network (JSON out)")
    p.add_argument("--target", default="numpy", choices=["numpy", "cython", "cpp_standalone"])
    p.add_argument("--rule", default="greedy", choices=["greedy", "native", "greedy-cpp"],
                   help="greedy: network_operation (runtime); greedy-cpp: a C++ function (cpp_standalone)")
    p.add_argument("--N", type=int, default=None)
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--no-noise", action="store_true", help="no voltage noise (exact comparison with the engine)")
    p.add_argument("--closed-loop", action="store_true", help="plant in a network_operation (runtime targets)")
    p.add_argument("--directory", default=os.path.join(HERE, "..", "..", "build", "peers", "brian2_standalone"))
    args = p.parse_args()
    if args.target == "cpp_standalone" and (args.rule == "greedy" or args.closed_loop):
        raise SystemExit("brian2 cpp_standalone runs no network_operation: rule native or greedy-cpp, replay only")
    if args.target != "cpp_standalone" and args.rule == "greedy-cpp":
        raise SystemExit("rule greedy-cpp: cpp_standalone only")
    child(args)


if __name__ == "__main__":
    main()
