"""Small statistics of campaign results.

Wilson score interval of a binomial proportion: E. B. Wilson, "Probable inference, the law of
succession, and statistical inference", J. Am. Stat. Assoc. 22 (1927) 209-212; formula as in
R. G. Newcombe, "Two-sided confidence intervals for the single proportion: comparison of seven
methods", Statistics in Medicine 17 (1998) 857-872 (method 3). Unlike the normal ("Wald")
interval it stays inside [0, 1] and does not collapse to a point at 0 or n successes, which is
what a success rate of a few tens of runs needs.
"""

from __future__ import annotations

import math

Z95 = 1.959964  # two-sided 95 %: the standard normal's 0.975 quantile (1.95996398...)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval (lo, hi) of the proportion ``successes / n``, both in [0, 1]::

        centre = (p + z^2 / 2n) / (1 + z^2 / n)
        half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2),   p = successes / n

    ``z`` is the normal quantile of the confidence level (default 95 %, two-sided). Raises
    ValueError unless ``n`` >= 1, 0 <= ``successes`` <= ``n`` and ``z`` > 0 (no runs, no
    interval: the caller says so with None)."""
    if isinstance(successes, bool) or isinstance(n, bool):
        raise ValueError("successes and n must be integers, not booleans")
    if int(n) != n or int(successes) != successes:
        raise ValueError(f"successes and n must be integers, got {successes!r}, {n!r}")
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes}")
    if not (z > 0.0 and math.isfinite(z)):
        raise ValueError(f"z must be a positive number, got {z!r}")
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2.0 * n)) / denom
    half = z / denom * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))
    # At p = 0 (or 1) the bound is exactly 0 (or 1); rounding could put it a few ulp outside.
    return max(0.0, centre - half), min(1.0, centre + half)
