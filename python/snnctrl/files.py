"""Output files written whole or not at all.

Every file the package writes (``summary.json``, ``timeseries.npz``, PNG figures, the
reproduce CSVs, ``results.json``, ``report.md`` / ``report.html``, sweep-cache entries,
FMU archives, copied scenarios) goes through :func:`atomic_write`: the bytes go to a
temporary file in the destination's folder, are flushed to the disk, and the file is
renamed to its final name only when it is complete. A full disk, a lost permission or
any other write error leaves the previous file (or none) under the final name, removes
the temporary file and raises :class:`OutputError`, whose message names the file and
the cause in one line (``snnctrl`` prints it and exits with :data:`EXIT_OUTPUT_ERROR`).
"""

import contextlib
import errno
import os
import pathlib
import tempfile

__all__ = ["EXIT_OUTPUT_ERROR", "OutputError", "atomic_write", "write_text", "write_bytes", "os_error_reason"]

#: Exit status of the ``snnctrl`` CLI when an output file could not be written.
EXIT_OUTPUT_ERROR = 4

_REASONS = {
    errno.ENOSPC: "no space left on the device (disk full)",
    errno.EDQUOT: "disk quota exceeded",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EROFS: "read-only file system",
    errno.ENOENT: "the folder does not exist",
    errno.ENOTDIR: "a part of the path is not a folder",
    errno.EISDIR: "a folder has this name",
    errno.EFBIG: "file too large for the file system",
    errno.EIO: "input/output error of the device",
}

# The permissions a plain open() would give a new file: mkstemp makes it 0600.
_UMASK = os.umask(0)
os.umask(_UMASK)


def os_error_reason(exc):
    """A short cause for an :class:`OSError`: ``"no space left on the device (disk full)"``, ...

    Parameters
    ----------
    exc : OSError

    Returns
    -------
    str
    """
    return _REASONS.get(exc.errno) or exc.strerror or str(exc)


class OutputError(OSError):
    """An output file could not be written; nothing half-written is left under its name.

    ``str(exc)`` is ``"cannot write PATH: CAUSE"``; ``exc.filename`` is the final path,
    ``exc.errno`` the system's error number and ``exc.strerror`` the cause.
    """

    def __str__(self):
        return f"cannot write {self.filename}: {self.strerror}"


def _output_error(exc, path):
    if isinstance(exc, OutputError):
        return exc
    return OutputError(exc.errno, os_error_reason(exc), str(path))


@contextlib.contextmanager
def atomic_write(path, mode="w", encoding="utf-8", newline=None, durable=True):
    """Open a temporary file beside ``path``; rename it to ``path`` once the block completes.

    Parameters
    ----------
    path : str or pathlib.Path
        The final file. Its folder must exist.
    mode : {"w", "wb"}, optional
        Text or binary.
    encoding : str, optional
        Text mode only (default UTF-8).
    newline : str, optional
        Text mode only, as for :func:`open`.
    durable : bool, optional
        Flush the data to the device (``fsync``) before the rename, so that a write error
        the file system reports late (a full disk) is seen here. False for files whose
        readers verify them anyway (the sweep cache).

    Yields
    ------
    file object
        Write the content to it; do not close it.

    Raises
    ------
    OutputError
        When the temporary file cannot be created, written, flushed or renamed; the
        temporary file is removed and ``path`` is left as it was. Any other exception of
        the block also removes the temporary file and propagates unchanged.
    """
    path = pathlib.Path(path)
    binary = "b" in mode
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise _output_error(exc, path) from None
    try:
        with os.fdopen(fd, mode, **({} if binary else {"encoding": encoding, "newline": newline})) as f:
            yield f
            f.flush()
            if durable:
                os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _output_error(exc, path) from (None if isinstance(exc, OutputError) else exc)
        raise


def write_text(path, text, encoding="utf-8", durable=True):
    """Write ``text`` to ``path`` whole or not at all (:func:`atomic_write`); returns the path.

    Parameters
    ----------
    path : str or pathlib.Path
    text : str
    encoding : str, optional
    durable : bool, optional
        As for :func:`atomic_write`.

    Returns
    -------
    pathlib.Path
    """
    with atomic_write(path, "w", encoding=encoding, durable=durable) as f:
        f.write(text)
    return pathlib.Path(path)


def write_bytes(path, data, durable=True):
    """Write ``data`` to ``path`` whole or not at all (:func:`atomic_write`); returns the path.

    Parameters
    ----------
    path : str or pathlib.Path
    data : bytes
    durable : bool, optional
        As for :func:`atomic_write`.

    Returns
    -------
    pathlib.Path
    """
    with atomic_write(path, "wb", durable=durable) as f:
        f.write(data)
    return pathlib.Path(path)
