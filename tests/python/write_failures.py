"""Injected write failures for the output tests and the output fuzzer (not a test module)."""

import os


class FailingFile:
    """A file object whose writes fail with ``err`` once ``budget`` bytes are written.

    Parameters
    ----------
    f : file object
        The real file; what fits in the budget is written to it.
    budget : int
        Bytes that still succeed.
    err : int
        The errno of the failure (``errno.ENOSPC``: a full disk).
    """

    def __init__(self, f, budget, err):
        self._f, self._left, self._err = f, budget, err

    def write(self, data):
        if len(data) > self._left:
            self._f.write(data[:self._left])
            self._left = 0
            raise OSError(self._err, os.strerror(self._err))
        self._left -= len(data)
        return self._f.write(data)

    def __getattr__(self, name):
        return getattr(self._f, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return self._f.__exit__(*exc)
