"""Dask backend: the same runs as tasks on a ``dask.distributed`` cluster.

The scheduler reschedules the task of a worker that dies; a task that ends in
``KilledWorker`` is resubmitted, up to ``max_attempts`` times.
"""

import collections
import concurrent.futures as cf

from .retries import retry, settle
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
    todo, record, max_attempts
        As for :func:`~snnctrl.reproduce.local_pool.run_local`.
    address : str or distributed.Client
        Scheduler address or a connected client.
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
            lost = settle(fut.result, key, spec, record, (KilledWorker, cf.CancelledError, OSError))
            if lost:
                retry(attempts, key, spec, max_attempts, record, lambda k, s: ac.add(submit(k, s)),
                      f"lost on the cluster {{n}} times ({type(lost).__name__})")
            fut.release()
        interrupted = False
    finally:
        if interrupted:
            try:
                client.cancel([f for f in ac.futures] if hasattr(ac, "futures") else [])
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        if owned:
            client.close()
