"""What happens to a run that raised or whose worker was lost (shared by both backends)."""


def _failed(message):
    return {"status": "failed", "message": message}


def errored(exc):
    """The result of a run that raised (a bug, not a divergence).

    Parameters
    ----------
    exc : Exception
        What it raised.

    Returns
    -------
    dict
    """
    return {"status": "error", "message": f"{type(exc).__name__}: {exc}"}


def retry(attempts, key, spec, max_attempts, record, resubmit, why):
    """Count a lost run; resubmit it, or record it as failed after ``max_attempts``.

    Parameters
    ----------
    attempts : collections.Counter
        Tries per key so far.
    key : str
        Cache key.
    spec : dict
        Run spec.
    max_attempts : int
        Tries before the run counts as failed.
    record : callable
        ``record(key, spec, result)``.
    resubmit : callable
        ``resubmit(key, spec)``.
    why : str
        Failure message; ``{n}`` is replaced by the number of tries.
    """
    attempts[key] += 1
    if attempts[key] >= max_attempts:
        record(key, spec, _failed(why.format(n=attempts[key])))
    else:
        resubmit(key, spec)
