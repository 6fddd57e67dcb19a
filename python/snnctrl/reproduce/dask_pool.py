"""Dask backend: the same runs as tasks on a ``dask.distributed`` cluster.

The scheduler reschedules the task of a worker that dies; a task that ends in
``KilledWorker`` is resubmitted, up to ``max_attempts`` times.
"""

import collections
import concurrent.futures as cf

from .retries import errored, retry
from .worker import run_spec


def _connect(address):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - optional extra
        raise ValueError("--dask: dask.distributed is not installed (pip install 'snnctrl[dask]')") from None
    if not isinstance(address, str):
        return address, False  # an existing Client
    try:
        return Client(address, timeout="15s"), True
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"--dask: cannot reach the scheduler at {address} ({exc})") from None


def run_dask(todo, record, address, max_attempts):
    """Run ``todo`` on a Dask cluster, calling ``record`` for every result.

    Parameters
    ----------
    todo : list of (str, dict)
        Cache keys and run specs.
    record : callable
        ``record(key, spec, result)``.
    address : str or distributed.Client
        Scheduler address or a connected client.
    max_attempts : int
        Tries of a run whose worker is lost.
    """
    from distributed import as_completed

    try:
        from distributed import KilledWorker
    except ImportError:  # pragma: no cover - older layout
        from distributed.scheduler import KilledWorker

    client, owned = _connect(address)
    attempts = collections.Counter()
    meta = {}

    def submit(key, spec):
        fut = client.submit(run_spec, spec, key=f"snnctrl-run-{key}-{attempts[key]}", pure=False)
        meta[fut.key] = (key, spec)
        return fut

    futures = [submit(k, s) for k, s in todo]
    ac = as_completed(futures)
    interrupted = True
    try:
        for fut in ac:
            key, spec = meta.pop(fut.key)
            try:
                res = fut.result()
            except (KilledWorker, cf.CancelledError, OSError) as exc:
                retry(attempts, key, spec, max_attempts, record, lambda k, s: ac.add(submit(k, s)),
                       f"lost on the cluster {{n}} times ({type(exc).__name__})")
                fut.release()
                continue
            except Exception as exc:  # noqa: BLE001
                res = errored(exc)
            fut.release()
            record(key, spec, res)
        interrupted = False
    finally:
        if interrupted:
            try:
                client.cancel([f for f in ac.futures] if hasattr(ac, "futures") else [])
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        if owned:
            client.close()
