"""Run many run specs: a local process pool or a Dask cluster, a per-run cache, retries.

* Cache. Every finished run is one JSON file ``DIR/runs/<key>.json``; ``key`` hashes
  the run spec together with the text of its preset, the metrics version and a
  fingerprint of the compiled core, so a rerun with the same ``--out`` reuses every
  run whose inputs are unchanged and recomputes the others. Files are written
  atomically (temporary file, then rename) as results arrive, so an interrupt keeps
  all finished runs. Runs that raised an error (a bug, not a divergence) are not cached.
* Local pool (default). ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn``
  start method; workers ignore SIGINT, so Ctrl-C reaches only this process, which
  cancels the queue and stops the workers. At most ``4 x workers`` runs are in flight.
  If a worker process dies the pool breaks: the in-flight runs are retried in a new
  pool, up to ``max_attempts`` times each.
* Dask (``dask_address``). The same runs as tasks on a ``dask.distributed`` cluster;
  the scheduler reschedules the task of a worker that dies, and a task that ends in
  ``KilledWorker`` is resubmitted (again up to ``max_attempts``). A result computed by a
  different build of the core (its fingerprint differs from this process's) is used but
  not cached, and counted in ``SweepOutcome.core_mismatch``.
"""

import collections
import concurrent.futures as cf
import hashlib
import json
import multiprocessing
import os
import pathlib
import signal
import time

from .worker import METRICS_VERSION, core_fingerprint, run_spec


class Interrupted(KeyboardInterrupt):
    """The sweep was interrupted (Ctrl-C); finished runs are kept in the cache.

    Parameters
    ----------
    done : int
        Runs finished (computed or cached) when it stopped.
    total : int
        Runs of the sweep.
    """

    def __init__(self, done, total):
        super().__init__(f"interrupted after {done} of {total} runs")
        self.done = done
        self.total = total


# ------------------------------------------------------------------ cache keys
def _preset_text(preset):
    from ..presets import preset_names, preset_text

    if preset in preset_names():
        return preset_text(preset)
    p = pathlib.Path(str(preset))
    return p.read_text(encoding="utf-8") if p.exists() else str(preset)


def key_context():
    """What a cache key depends on besides the run spec.

    Returns
    -------
    dict
        ``metrics`` version and ``core`` fingerprint.
    """
    return {"metrics": METRICS_VERSION, "core": core_fingerprint()}


def spec_key(spec, context=None, _texts=None):
    """Cache key of a run spec: hash of the spec, its preset's text and the context.

    Parameters
    ----------
    spec : dict
        Run spec (JSON-serialisable).
    context : dict, optional
        :func:`key_context` (computed when None).
    _texts : dict, optional
        Cache of preset texts by preset name (speed-up for many specs).

    Returns
    -------
    str
        20 hex digits.
    """
    context = key_context() if context is None else context
    preset = spec["preset"]
    texts = {} if _texts is None else _texts
    if preset not in texts:
        texts[preset] = hashlib.sha256(_preset_text(preset).encode()).hexdigest()
    text_hash = texts[preset]
    blob = json.dumps({"spec": spec, "preset_sha": text_hash, **context}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


class RunCache:
    """One JSON file per finished run under ``directory``.

    Parameters
    ----------
    directory : str or pathlib.Path
        Folder of the run files (created).
    """

    def __init__(self, directory):
        self.dir = pathlib.Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)

    def path(self, key):
        """File of a key.

        Parameters
        ----------
        key : str
            Cache key.

        Returns
        -------
        pathlib.Path
        """
        return self.dir / f"{key}.json"

    def get(self, key):
        """The stored result of a key, or None (also for an unreadable file).

        Parameters
        ----------
        key : str
            Cache key.

        Returns
        -------
        dict or None
        """
        p = self.path(key)
        try:
            return json.loads(p.read_text())["result"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def put(self, key, spec, result):
        """Store a finished run atomically.

        Parameters
        ----------
        key : str
            Cache key.
        spec : dict
            Its run spec.
        result : dict
            Its result.
        """
        p = self.path(key)
        tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"key": key, "spec": spec, "result": result}))
        os.replace(tmp, p)

    def __len__(self):
        return sum(1 for _ in self.dir.glob("*.json"))


# --------------------------------------------------------------------- backends
def _init_worker():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's business


def _stop_pool(pool, kill):
    if pool is None:
        return
    procs = list((getattr(pool, "_processes", None) or {}).values()) if kill else []
    if kill:
        for p in procs:
            try:
                p.terminate()
            except Exception:  # noqa: BLE001 - already gone
                pass
    pool.shutdown(wait=not kill, cancel_futures=True)
    if kill:
        for p in procs:
            try:
                p.join(timeout=2)
            except Exception:  # noqa: BLE001
                pass


def _failed(message):
    return {"status": "failed", "message": message}


def _errored(exc):
    return {"status": "error", "message": f"{type(exc).__name__}: {exc}"}


def _retry(attempts, key, spec, max_attempts, record, resubmit, why):
    """Count a lost run; resubmit it, or record it as failed after ``max_attempts``."""
    attempts[key] += 1
    if attempts[key] >= max_attempts:
        record(key, spec, _failed(why.format(n=attempts[key])))
    else:
        resubmit(key, spec)


def _run_local(todo, record, workers, max_attempts):
    ctx = multiprocessing.get_context("spawn")
    queue = collections.deque(todo)
    attempts = collections.Counter()
    window = max(2, 4 * workers)
    pool = None
    inflight = {}
    interrupted = True
    try:
        while queue or inflight:
            if pool is None:
                pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker)
            broken = False
            while queue and len(inflight) < window and not broken:
                key, spec = queue.popleft()
                try:
                    inflight[pool.submit(run_spec, spec)] = (key, spec)
                except cf.process.BrokenProcessPool:
                    queue.appendleft((key, spec))
                    broken = True
            if not broken:
                done, _ = cf.wait(list(inflight), timeout=1.0, return_when=cf.FIRST_COMPLETED)
                for fut in done:
                    key, spec = inflight.pop(fut)
                    try:
                        res = fut.result()
                    except cf.process.BrokenProcessPool:
                        broken = True
                        inflight[fut] = (key, spec)  # handled below with the others
                        continue
                    except Exception as exc:  # noqa: BLE001 - a bug in one run must not stop the sweep
                        res = _errored(exc)
                    record(key, spec, res)
            if broken:
                # A worker died: every in-flight run of this pool ends; keep the results
                # that made it, retry the others in a fresh pool.
                cf.wait(list(inflight), timeout=30)
                for fut, (key, spec) in list(inflight.items()):
                    try:
                        res = fut.result(timeout=0)
                    except (cf.process.BrokenProcessPool, cf.CancelledError, cf.TimeoutError):
                        _retry(attempts, key, spec, max_attempts, record, lambda k, s: queue.appendleft((k, s)),
                               "worker process died {n} times")
                        continue
                    except Exception as exc:  # noqa: BLE001
                        res = _errored(exc)
                    record(key, spec, res)
                inflight.clear()
                _stop_pool(pool, kill=True)
                pool = None
        interrupted = False
    finally:
        _stop_pool(pool, kill=interrupted)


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


def _run_dask(todo, record, address, max_attempts):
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
                _retry(attempts, key, spec, max_attempts, record, lambda k, s: ac.add(submit(k, s)),
                       f"lost on the cluster {{n}} times ({type(exc).__name__})")
                fut.release()
                continue
            except Exception as exc:  # noqa: BLE001
                res = _errored(exc)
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


class SweepOutcome:
    """Results of :func:`execute`.

    Parameters
    ----------
    results : dict
        Cache key to result.
    keys : list of str
        Key of each input spec, in input order.
    computed : int
        Runs computed in this call.
    cached : int
        Runs reused from the cache.
    wall_s : float
        Wall time of the call.
    backend : str
        ``"local:<K>"`` or ``"dask:<address>"``.
    """

    def __init__(self, results, keys, computed, cached, wall_s, backend):
        self.results = results
        self.keys = keys
        self.computed = computed
        self.cached = cached
        self.wall_s = wall_s
        self.backend = backend
        self.core_mismatch = 0

    def result_of(self, index):
        """Result of the ``index``-th input spec.

        Parameters
        ----------
        index : int
            Position in the input list.

        Returns
        -------
        dict
        """
        return self.results[self.keys[index]]

    @property
    def failed(self):
        """Number of distinct runs whose status is not ``"ok"``."""
        return sum(1 for r in self.results.values() if r.get("status") != "ok")


def execute(specs, out_dir, workers=None, dask_address=None, progress=None, on_result=None, max_attempts=3):
    """Run specs (reusing cached ones) on a local pool or a Dask cluster.

    Parameters
    ----------
    specs : list of dict
        Run specs (duplicates are run once).
    out_dir : str or pathlib.Path
        Output folder; runs are cached in ``out_dir/runs``.
    workers : int, optional
        Local pool size (default: the number of cores). 1 still uses one worker process.
    dask_address : str or distributed.Client, optional
        Scheduler address (``tcp://host:8786``) or a connected client; then the runs go
        to that cluster instead of the local pool.
    progress : callable, optional
        ``progress(done, total)`` after every finished run (and once at the start).
    on_result : callable, optional
        ``on_result(key, spec, result)`` after each newly computed run is stored (the
        tests use it to interrupt a sweep).
    max_attempts : int, optional
        How often a run is tried when its worker dies.

    Returns
    -------
    SweepOutcome

    Raises
    ------
    Interrupted
        On Ctrl-C (or a KeyboardInterrupt from ``on_result``); finished runs stay cached.
    """
    t0 = time.perf_counter()
    cache = RunCache(pathlib.Path(out_dir) / "runs")
    context = key_context()
    texts = {}
    keys = [spec_key(s, context, texts) for s in specs]
    results, todo, seen = {}, [], set()
    for key, spec in zip(keys, specs):
        if key in seen:
            continue
        seen.add(key)
        hit = cache.get(key)
        if hit is not None:
            results[key] = hit
        else:
            todo.append((key, spec))
    total = len(seen)
    cached = len(results)
    if progress:
        progress(cached, total)

    mismatched = []

    def record(key, spec, res):
        results[key] = res
        if res.get("core") not in (None, context["core"]):
            mismatched.append(key)  # another build ran it: keep the result, do not cache it under this key
        elif res.get("status") in ("ok", "diverged"):
            cache.put(key, spec, res)
        if progress:
            progress(len(results), total)
        if on_result:
            on_result(key, spec, res)

    workers = int(workers or os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"--workers: must be >= 1, got {workers}")
    if dask_address is None:
        backend = f"local:{workers}"
    else:
        backend = f"dask:{dask_address if isinstance(dask_address, str) else 'client'}"
    try:
        if todo:
            if dask_address is None:
                _run_local(todo, record, workers, max_attempts)
            else:
                _run_dask(todo, record, dask_address, max_attempts)
    except KeyboardInterrupt:
        raise Interrupted(len(results), total) from None
    outcome = SweepOutcome(results, keys, len(results) - cached, cached, time.perf_counter() - t0, backend)
    outcome.core_mismatch = len(mismatched)
    return outcome
