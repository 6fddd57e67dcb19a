"""Summary statistics over seeds: mean, standard deviation and the 95 % t-interval.

Only numpy and the standard library are used; the Student-t quantile comes from the
regularised incomplete beta function (continued fraction), accurate to ~1e-12.
"""

import math

import numpy as np

#: Confidence level of the intervals in every table.
CONFIDENCE = 0.95


def _nonzero(v, tiny=1e-300):
    return v if abs(v) > tiny else tiny


def _betacf(a, b, x):
    """Continued fraction of the incomplete beta function (modified Lentz)."""
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 / _nonzero(1.0 - qab * x / qap)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 / _nonzero(1.0 + aa * d)
            c = _nonzero(1.0 + aa / c)
            delta = d * c
            h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def _betainc(a, b, x):
    """Regularised incomplete beta ``I_x(a, b)``."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbeta = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(lbeta + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_cdf(t, df):
    """Cumulative distribution function of Student's t.

    Parameters
    ----------
    t : float
    df : float
        Degrees of freedom (> 0).
    """
    if df <= 0:
        raise ValueError(f"df: must be positive, got {df}")
    tail = 0.5 * _betainc(0.5 * df, 0.5, df / (df + t * t))
    return 1.0 - tail if t >= 0 else tail


def t_quantile(p, df):
    """Quantile (inverse CDF) of Student's t.

    Parameters
    ----------
    p : float
        Probability in (0, 1).
    df : float
        Degrees of freedom (> 0).
    """
    if not 0.0 < p < 1.0:
        raise ValueError(f"p: must lie in (0, 1), got {p}")
    if p < 0.5:
        return -t_quantile(1.0 - p, df)
    if p == 0.5:
        return 0.0
    lo, hi = 0.0, 1.0
    while t_cdf(hi, df) < p:
        lo, hi = hi, 2.0 * hi
        if hi > 1e12:
            return math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


def summarize(values, confidence=CONFIDENCE):
    """Mean, sample standard deviation and t-interval of the mean over seeds; non-finite rows (failed runs) left out.

    Parameters
    ----------
    values : array_like, shape (M,) or (M, k)
        One row per seed; columns are summarised independently.
    confidence : float, optional
        Level of the two-sided interval for the mean.

    Returns
    -------
    dict
        ``n`` (finite rows used), ``n_total``, ``mean``, ``std`` (ddof 1), ``ci_low``,
        ``ci_high``, ``median``, ``min``, ``max``; scalars for 1-D input, lists of
        length ``k`` for 2-D input. With fewer than two rows ``std`` and the interval
        are NaN.
    """
    a = np.asarray(values, dtype=float)
    scalar = a.ndim == 1
    if scalar:
        a = a.reshape(-1, 1)
    if a.ndim != 2:
        raise ValueError(f"values: expected 1-D or 2-D, got shape {a.shape}")
    n_total = a.shape[0]
    rows = np.all(np.isfinite(a), axis=1) if a.size else np.zeros(n_total, bool)
    a = a[rows]
    n = a.shape[0]
    k = a.shape[1]
    nan = np.full(k, np.nan)
    if n == 0:
        mean = std = lo = hi = med = mn = mx = nan
    else:
        mean = a.mean(axis=0)
        med = np.median(a, axis=0)
        mn, mx = a.min(axis=0), a.max(axis=0)
        if n > 1:
            std = a.std(axis=0, ddof=1)
            half = t_quantile(0.5 + 0.5 * confidence, n - 1) * std / math.sqrt(n)
            lo, hi = mean - half, mean + half
        else:
            std = lo = hi = nan
    out = {"n": int(n), "n_total": int(n_total)}
    for key, v in (("mean", mean), ("std", std), ("ci_low", lo), ("ci_high", hi), ("median", med),
                   ("min", mn), ("max", mx)):
        out[key] = float(v[0]) if scalar else [float(x) for x in v]
    return out


def fmt(x, digits=3):
    """A number with ``digits`` significant digits ('-' for None or NaN).

    Parameters
    ----------
    x : float or None
    digits : int, optional
    """
    if x is None or not np.isfinite(x):
        return "-"
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-4:
        return f"{x:.{max(1, digits - 1)}e}"
    return f"{x:.{digits}g}"


def _fields(summary, names, index):
    """The named entries of a summary, at column ``index`` of 2-D summaries."""
    return [summary[n] if index is None else summary[n][index] for n in names]


def fmt_mean_std(summary, index=None, digits=3, scale=1.0):
    """``mean +- std`` text of a :func:`summarize` result.

    Parameters
    ----------
    summary : dict
    index : int, optional
        Column for 2-D summaries.
    digits : int, optional
        Significant digits.
    scale : float, optional
        Factor applied first (e.g. 100 for percent).
    """
    m, s = _fields(summary, ("mean", "std"), index)
    if m is None or not np.isfinite(m):
        return "-"
    text = fmt(scale * m, digits)
    if s is not None and np.isfinite(s):
        text += " +- " + fmt(scale * s, 2)
    return text


def fmt_ci(summary, index=None, digits=3, scale=1.0):
    """``[low, high]`` text of the interval of a :func:`summarize` result.

    Parameters
    ----------
    summary, index, digits, scale
        As for :func:`fmt_mean_std`.
    """
    lo, hi = _fields(summary, ("ci_low", "ci_high"), index)
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "-"
    return f"[{fmt(scale * lo, digits)}, {fmt(scale * hi, digits)}]"
