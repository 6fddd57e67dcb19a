"""``snnctrl reproduce``: the paper's experiments as Monte Carlo sweeps, with a report.

:mod:`.experiments` is the registry (one module per experiment), :mod:`.worker` what one
run does, :mod:`.executor` runs specs through :mod:`.cache` on :mod:`.local_pool` or
:mod:`.dask_pool`, :mod:`.report` writes the outputs; docs/reproduce.md lists the rest.
Importing the package imports neither matplotlib nor the figures' backend.

Typical use (a script that uses the local pool needs the usual ``if __name__ ==
"__main__":`` guard, since workers are started with ``spawn``)::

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
