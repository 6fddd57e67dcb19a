"""``snnctrl reproduce``: the paper's experiments as Monte Carlo sweeps, with a report.

* :mod:`.experiments` -- the registry: one module per experiment (its run specs, its
  analysis rows -> summary, its Markdown section and figures); :mod:`.sweep` what they
  share (case studies, preset families, entries), :mod:`.tables` their common tables;
* :mod:`.worker` -- what one run does in a worker process (metrics only, no time series);
* :mod:`.executor` -- runs specs through :mod:`.cache` on :mod:`.local_pool` or :mod:`.dask_pool`;
* :mod:`.stats` -- mean, standard deviation and the 95 % t-interval over seeds;
* :mod:`.report` -- summaries, then report.md / report.html (:mod:`.doc`, :mod:`.figures`),
  results.json and CSVs (:mod:`.outputs`); the paper's numbers and discussion are package
  data read by :mod:`.paper`.

Importing the package imports neither matplotlib nor the figures' backend.

Typical use from Python (a script that uses the local pool needs the usual
``if __name__ == "__main__":`` guard, since workers are started with ``spawn``)::

    from snnctrl.reproduce import build_experiments, execute
    exps = build_experiments(["nominal"], seeds=range(5))
    outcome = execute([e.spec for x in exps for e in x.entries], "out/repro")
"""

from . import executor, experiments, figures, report, stats, worker
from .cache import RunCache, spec_key
from .executor import Interrupted, SweepOutcome, execute
from .experiments import EXPERIMENT_NAMES, build_experiment, build_experiments
from .report import write_report
from .stats import summarize, t_quantile
from .sweep import Entry, Experiment
from .worker import run_spec

__all__ = [
    "EXPERIMENT_NAMES", "Entry", "Experiment", "Interrupted", "RunCache", "SweepOutcome", "build_experiment",
    "build_experiments", "execute", "executor", "experiments", "figures", "report", "run_spec", "spec_key",
    "stats", "summarize", "t_quantile", "worker", "write_report",
]
