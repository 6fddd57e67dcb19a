"""``snnctrl reproduce``: the paper's experiments as Monte Carlo sweeps, with a report.

* :mod:`.experiments` -- experiment name -> run specs (preset, overrides, method, seed)
  and the paper's published numbers;
* :mod:`.worker` -- what one run does in a worker process (metrics only, no time series);
* :mod:`.executor` -- local process pool or Dask cluster, retries, the per-run cache;
* :mod:`.stats` -- mean, standard deviation and the 95 % t-interval over seeds;
* :mod:`.figures` and :mod:`.report` -- figures, report.md / report.html, results.json, CSVs.

Typical use from Python (a script that uses the local pool needs the usual
``if __name__ == "__main__":`` guard, since workers are started with ``spawn``)::

    from snnctrl.reproduce import build_experiments, execute
    exps = build_experiments(["nominal"], seeds=range(5))
    outcome = execute([e.spec for x in exps for e in x.entries], "out/repro")
"""

from . import executor, experiments, figures, report, stats, worker
from .executor import Interrupted, RunCache, SweepOutcome, execute, spec_key
from .experiments import EXPERIMENT_NAMES, Entry, Experiment, build_experiment, build_experiments
from .report import write_report
from .stats import summarize, t_quantile
from .worker import run_spec

__all__ = [
    "EXPERIMENT_NAMES", "Entry", "Experiment", "Interrupted", "RunCache", "SweepOutcome", "build_experiment",
    "build_experiments", "execute", "executor", "experiments", "figures", "report", "run_spec", "spec_key",
    "stats", "summarize", "t_quantile", "worker", "write_report",
]
