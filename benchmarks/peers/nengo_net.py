"""The engine's SNN-LQR-MSIF network (network_spec.py) in Nengo (core simulator).

Nengo's neuron types (LIF and friends) have no greedy resolution and no fast weights
inside a step, so the population uses a custom, LIF-free ``NeuronType`` whose state is
the voltage and the rate of every neuron: its ``step`` does the exact step of the
voltage and the rates for the input current J, then the engine's greedy resolution
(network_spec.greedy_resolve), and outputs the rates r. Everything else is Nengo:

* ``drive``, a 6-d passthrough Node: ``w_k + psi L_top G r_k`` (the measurement drive
  plus the slow weights' read-out, a Connection from the neurons with transform
  ``psi L_top G`` and a one-step delay, so that it reads r at the start of the step);
* a Connection ``drive -> neurons`` with transform D^T (the input current);
* ``w_k``: a Node replaying an engine run, or (``closed_loop``) a Node stepping the
  plant from ``u = -K_c (D - Dbar) r_k`` (a delayed Connection from the neurons) with the
  engine's realised process and sensor noise;
* the estimate ``D r_k`` through a delayed Connection into a probed Node.

Ensemble gain 1 and bias 0 (J is the neuron input only). Run as a script it is the
child process of bench_peers.py: one configuration, JSON out.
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


def neuron_type(nengo, spec, noise, counts, seed=1):
    rng = np.random.default_rng(seed)
    ea, sigma = spec.ea, spec.sigma if noise else 0.0

    class GreedySpikeCoding(nengo.neurons.NeuronType):
        """Exact step of V and r, then greedy resolution; outputs the rates."""

        state = {"voltage": nengo.dists.Choice([0.0]), "rate": nengo.dists.Choice([0.0])}
        spiking = True

        def max_rates_intercepts(self, gain, bias):  # Nengo asks; not a rate neuron
            return np.full_like(gain, np.nan), np.full_like(gain, np.nan)

        def step(self, dt, J, output, voltage, rate):
            voltage *= ea
            voltage += J
            if sigma > 0:
                voltage += sigma * rng.standard_normal(voltage.size)
            rate *= ea
            counts.append(len(ns.greedy_resolve(spec, voltage, rate)))
            output[:] = rate

    return GreedySpikeCoding(initial_state={"voltage": np.zeros(spec.N), "rate": spec.r0.copy()})


def build(nengo, spec, w, closed_loop=None, noise=True):
    """The model; returns (Network, probe of D r, spike counts list, plant states list)."""
    N, h = spec.N, spec.dt
    delay = nengo.synapses.LinearFilter([1.0], [1.0, 0.0], analog=False)  # z^-1: one step
    counts, xs = [], []
    with nengo.Network(seed=0) as model:
        ens = nengo.Ensemble(N, 1, neuron_type=neuron_type(nengo, spec, noise, counts),
                             gain=np.ones(N), bias=np.zeros(N))
        drive = nengo.Node(size_in=6)
        # Nengo's delayed connections start from zero, not from the initial rates r0: their
        # contribution on the first step (psi L_top G r0, and u0 in the closed loop) is added here.
        first = spec.psi * (spec.Lq @ spec.r0)
        u0 = -spec.Kc @ ((spec.D - spec.Dbar) @ spec.r0)
        if closed_loop is None:
            source = nengo.Node(lambda t: w[int(round(t / h)) - 1] + (first if t < 1.5 * h else 0.0), size_out=6)
        else:
            w_proc, v_sens = closed_loop
            x = np.asarray(spec.scenario.config["simulation"]["x0"], dtype=float).copy()
            xs.append(x.copy())

            def plant(t, u):
                k = int(round(t / h)) - 1
                x[:] = spec.Ad @ x + spec.Bd @ (u0 if k == 0 else u) + w_proc[k]
                xs.append(x.copy())
                return spec.phi * (spec.Kxi @ (spec.C @ x + v_sens[k + 1])) + (first if k == 0 else 0.0)

            source = nengo.Node(plant, size_in=spec.Kc.shape[0], size_out=6)
            nengo.Connection(ens.neurons, source, transform=-spec.Kc @ (spec.D - spec.Dbar), synapse=delay)
        nengo.Connection(source, drive, synapse=None)
        nengo.Connection(ens.neurons, drive, transform=spec.psi * spec.Lq, synapse=delay)
        nengo.Connection(drive, ens.neurons, transform=spec.D.T, synapse=None)
        xhat = nengo.Node(size_in=6)
        nengo.Connection(ens.neurons, xhat, transform=spec.D, synapse=delay)
        probe = nengo.Probe(xhat)
    return model, probe, counts, xs


def child(args):
    import nengo
    sc, spec, eng, w, closed = ns.peer_inputs(args)
    out = {"peer": "nengo", "target": "nengo core simulator", "rule": "greedy", "N": spec.N, "steps": spec.steps,
           "closed_loop": bool(args.closed_loop), "voltage_noise": not args.no_noise, "nengo": nengo.__version__}
    runs = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        model, probe, counts, xs = build(nengo, spec, w, closed, noise=not args.no_noise)
        sim = nengo.Simulator(model, dt=spec.dt, progress_bar=False)
        t1 = time.perf_counter()
        c0, w0 = time.process_time(), time.perf_counter()
        sim.run_steps(spec.steps)
        runs.append({"build_wall": t1 - t0, "run_cpu": time.process_time() - c0, "run_wall": time.perf_counter() - w0})
        xh = np.array(sim.data[probe])         # row k: D r_k, k = 0 .. steps - 1 (delayed one step)
        xh[0] = spec.D @ spec.r0               # the delay's zero initial output
        sim.close()
    out["runs"] = runs
    counts = np.asarray(counts[:spec.steps])
    x = np.asarray(xs) if closed is not None else eng.x
    out["metrics"] = ns.metrics(spec, x[:spec.steps], xh, counts.mean())
    out["engine_metrics"] = ns.metrics(spec, eng.x[:spec.steps], eng.x_hat[:spec.steps], eng.spike_count / spec.steps)
    out["max_abs_xhat_diff_vs_engine"] = float(np.max(np.abs(xh - eng.x_hat[:spec.steps])))
    eng_counts = np.bincount(eng.spike_steps - 1, minlength=spec.steps)[:spec.steps]
    out["spike_counts_equal_engine"] = bool(np.array_equal(counts, eng_counts))
    print(json.dumps(out))


def main():
    p = argparse.ArgumentParser(description="one Nengo configuration of the peer network (JSON out)")
    p.add_argument("--N", type=int, default=None)
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--no-noise", action="store_true", help="no voltage noise (exact comparison with the engine)")
    p.add_argument("--closed-loop", action="store_true", help="the plant in a Node")
    child(p.parse_args())


if __name__ == "__main__":
    main()
