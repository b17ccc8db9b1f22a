"""The statistics a study's report gives: a summary of each metric, and the paired test the paper
used between two conditions over participants (Wilcoxon signed-rank, with r = |Z| / sqrt(N)).

scipy does the arithmetic; it is imported when a report is made, not with the domain.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Summary:
    n: int
    mean: float
    sd: float  # sample standard deviation (n - 1); nan below two values
    median: float
    q1: float
    q3: float

    @property
    def iqr(self) -> float:
        return self.q3 - self.q1


def summary(values: Sequence[float]) -> Summary:
    import numpy as np

    if not values:
        nan = math.nan
        return Summary(0, nan, nan, nan, nan, nan)
    a = np.asarray(values, dtype=float)
    q1, median, q3 = np.percentile(a, [25, 50, 75])
    sd = float(a.std(ddof=1)) if len(a) > 1 else math.nan
    return Summary(len(a), float(a.mean()), sd, float(median), float(q1), float(q3))


@dataclass(frozen=True, slots=True)
class PairedTest:
    """Wilcoxon signed-rank between paired values. ``p``: scipy's (the exact distribution for
    small samples, the normal approximation for large ones); ``z``: the normal approximation's statistic;
    ``r`` = |z| / sqrt(n), n the pairs that differ (equal pairs carry no sign and are dropped, as
    Wilcoxon did); the paper's 0.464 for SUS is 1.85 / sqrt(16)."""

    n: int
    statistic: float
    p: float
    z: float
    r: float


def wilcoxon(first: Sequence[float], second: Sequence[float]) -> PairedTest | None:
    """The test over pairs (first[i], second[i]); None when there is nothing to test (fewer than
    two pairs, or every pair equal)."""
    if len(first) != len(second):
        raise ValueError("paired values come in pairs")
    n = sum(a != b for a, b in zip(first, second, strict=True))
    if n < 2:
        return None
    from scipy import stats

    exact = stats.wilcoxon(first, second)
    approx = stats.wilcoxon(first, second, method="approx")
    z = float(approx.zstatistic)
    return PairedTest(n, float(exact.statistic), float(exact.pvalue), z, abs(z) / math.sqrt(n))
