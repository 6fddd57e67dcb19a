"""Validation of user-supplied numbers: shapes, finiteness, scalar/diagonal shorthands."""

import numpy as np


def _float_array(value, name, what):
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: not a numeric {what} ({exc})") from None


def _require_finite(arr, name):
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or Inf")


def as_matrix(value, name, shape=None):
    """Convert ``value`` to a finite float matrix.

    Parameters
    ----------
    value : array_like
        A scalar (times the identity, needs ``shape``), a 1-D list (a diagonal) or a
        2-D nested list.
    name : str
        Parameter name used in error messages.
    shape : tuple of int, optional
        Required shape.

    Returns
    -------
    numpy.ndarray
        2-D float array.
    """
    arr = _float_array(value, name, "matrix")
    if arr.ndim == 0:
        if shape is None:
            raise ValueError(f"{name}: a scalar needs a known shape")
        if shape[0] != shape[1]:
            raise ValueError(f"{name}: a scalar can only stand for a square matrix")
        arr = arr * np.eye(shape[0])
    elif arr.ndim == 1:
        arr = np.diag(arr)
    elif arr.ndim != 2:
        raise ValueError(f"{name}: expected a matrix, got {arr.ndim} dimensions")
    _require_finite(arr, name)
    if shape is not None and arr.shape != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {arr.shape}")
    return arr


def as_vector(value, name, size=None):
    """Convert ``value`` to a finite 1-D float array of the given size.

    Parameters
    ----------
    value : array_like
        Numbers.
    name : str
        Parameter name used in error messages.
    size : int, optional
        Required length.

    Returns
    -------
    numpy.ndarray
        1-D float array.
    """
    arr = np.atleast_1d(_float_array(value, name, "vector"))
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a vector, got shape {arr.shape}")
    _require_finite(arr, name)
    if size is not None and arr.size != size:
        raise ValueError(f"{name}: expected {size} entries, got {arr.size}")
    return arr
