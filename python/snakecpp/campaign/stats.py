"""Statistics of a campaign: success rates with Wilson intervals, quantiles, ECDFs, and two-sample tests."""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

Z95 = 1.959963984540054  # the 97.5 % normal quantile


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (95 % by default); (nan, nan) for n = 0.

    Unlike the normal approximation it stays inside [0, 1] and is not zero-width at 0/n or n/n, where campaigns
    of a few dozen runs often are.
    """
    if n == 0:
        return math.nan, math.nan
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # At k = 0 and k = n the bound is exactly 0 or 1; the formula reaches it only up to rounding.
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def finite(values: Sequence[float]) -> np.ndarray:
    a = np.asarray([v for v in values if v is not None], dtype=float)
    return a[np.isfinite(a)]


def summary(values: Sequence[float]) -> dict[str, float]:
    """n (finite values), median, 5 % and 95 % quantiles (linear interpolation), min, max."""
    a = finite(values)
    if a.size == 0:
        return {"n": 0, "median": math.nan, "q05": math.nan, "q95": math.nan, "min": math.nan, "max": math.nan}
    q05, med, q95 = np.quantile(a, [0.05, 0.5, 0.95])
    return {"n": int(a.size), "median": float(med), "q05": float(q05), "q95": float(q95), "min": float(a.min()),
            "max": float(a.max())}


def ecdf(values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Sorted values and the fraction of runs at or below each."""
    a = np.sort(finite(values))
    return a, np.arange(1, a.size + 1) / max(a.size, 1)


def bootstrap_median_diff(a: Sequence[float], b: Sequence[float], n_boot: int = 5000, seed: int = 0,
                          level: float = 0.95) -> tuple[float, float, float]:
    """median(b) - median(a) and its percentile bootstrap interval (resampling each side; fixed seed, so a
    report reads the same every time it is written)."""
    x, y = finite(a), finite(b)
    if x.size == 0 or y.size == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    mx = np.median(x[rng.integers(0, x.size, (n_boot, x.size))], axis=1)
    my = np.median(y[rng.integers(0, y.size, (n_boot, y.size))], axis=1)
    d = my - mx
    lo, hi = np.quantile(d, [(1 - level) / 2, (1 + level) / 2])
    return float(np.median(y) - np.median(x)), float(lo), float(hi)


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> float:
    """Two-sided Mann-Whitney U p-value (nan when a side is empty or every value is the same)."""
    from scipy.stats import mannwhitneyu

    x, y = finite(a), finite(b)
    if x.size == 0 or y.size == 0 or np.ptp(np.concatenate([x, y])) == 0:
        return math.nan
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def fisher_exact(k_a: int, n_a: int, k_b: int, n_b: int) -> float:
    """Two-sided Fisher exact p-value of two success rates."""
    from scipy.stats import fisher_exact as fe

    if n_a == 0 or n_b == 0:
        return math.nan
    return float(fe([[k_a, n_a - k_a], [k_b, n_b - k_b]]).pvalue)
