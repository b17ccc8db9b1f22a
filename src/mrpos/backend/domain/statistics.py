"""The statistics a study's report gives: a summary of each metric, and the paper's paired
procedure between two conditions over participants.

The paper ("Evaluation Indices"): Shapiro–Wilk on the data first; a paired-sample t-test where
they are normal, the Wilcoxon signed-rank test where not. Which choices reproduce the pairs it
printed is written in :class:`Conventions` (the defaults): its NASA-TLX pair, p 0.013 and r
0.620, is T = 20 of 16 pairs that all differ under the normal approximation without continuity
correction (z = -2.482, p = 0.0131) with r = |z| / sqrt(16) = 0.6205, N all pairs (printed
0.620: z to two decimals, 2.48 / 4); its SUS pair, p 0.064 and r 0.464, fits the same
conventions (|z| in [1.854, 1.857) gives both digits).

scipy does the arithmetic; it is imported when a report is made, not with the domain.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Literal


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


class Procedure(StrEnum):
    PAIRED_T = "paired t"
    WILCOXON = "Wilcoxon signed-rank"


@dataclass(frozen=True, slots=True)
class Conventions:
    """How a pair of conditions is compared. The defaults are the paper's (module docstring)."""

    normality_alpha: float = 0.05  # Shapiro–Wilk on the differences: p below this, not normal
    # the Wilcoxon p: "approx" (the normal approximation, tie-corrected) or "auto" (scipy's choice:
    # the exact null distribution of the ranks as they are, ties and zeros included, for small
    # samples; scipy's forced "exact" ignores tied ranks, so it is not offered)
    wilcoxon_method: Literal["approx", "auto"] = "approx"
    # zero differences: "wilcox" drops them before ranking (Wilcoxon's own), "pratt" ranks them
    # and drops their ranks, "zsplit" splits their ranks between the signs
    zero_method: Literal["wilcox", "pratt", "zsplit"] = "wilcox"
    continuity: bool = False  # the approximation's continuity correction
    # N in r = |Z| / sqrt(N): "all" pairs (the paper: 0.620 = 2.482 / sqrt(16)) or those that "differ"
    r_over: Literal["all", "differ"] = "all"
    # the t test's effect size: "r" = t / sqrt(t^2 + df), or Cohen's "dz" = mean / sd of the differences
    t_effect: Literal["r", "dz"] = "r"

    def describe(self) -> str:
        wilcoxon = {
            "approx": "normal approximation (tie-corrected)",
            "auto": "exact null distribution for small samples, else the normal approximation (scipy's choice)",
        }[self.wilcoxon_method]
        zeros = {"wilcox": "dropped before ranking", "pratt": "ranked, then dropped (Pratt)", "zsplit": "split"}
        n = "all pairs" if self.r_over == "all" else "the pairs that differ"
        t_effect = "r = t / sqrt(t² + df)" if self.t_effect == "r" else "Cohen's d_z = mean / sd of the differences"
        return (
            f"Shapiro–Wilk on the paired differences (α = {self.normality_alpha:g}); where normal, a paired "
            f"t-test with {t_effect}; where not, the Wilcoxon signed-rank test, p by the {wilcoxon}"
            f"{', with' if self.continuity else ', no'} continuity correction, zero differences "
            f"{zeros[self.zero_method]}, r = |Z| / sqrt(N) with N {n}; differences rounded to the "
            "measure's resolution before ranking; p uncorrected, Holm's correction over the report's "
            "tests beside it"
        )


PAPER = Conventions()


@dataclass(frozen=True, slots=True)
class PairedTest:
    n: int  # pairs
    differ: int  # pairs whose difference is not zero (at the measure's resolution)
    shapiro_w: float
    shapiro_p: float
    procedure: Procedure
    statistic: float  # t; or T, the smaller of the signed-rank sums
    df: int | None  # t: n - 1
    p: float
    z: float | None  # Wilcoxon: the normal approximation's statistic
    effect: float  # r (or d_z for a t-test with that convention), a magnitude
    effect_name: str  # "r", "d_z"
    effect_n: int | None  # Wilcoxon: N in r = |Z| / sqrt(N)

    @property
    def normal(self) -> bool:
        return self.procedure is Procedure.PAIRED_T


def differences(first: Sequence[float], second: Sequence[float], resolution: float | None = None) -> list[float]:
    """first[i] - second[i], rounded to ``resolution`` (a SUS moves in steps of 2.5), or to 1e-9
    without one: two means that differ in the 15th digit are the same value, not two ranks."""
    if len(first) != len(second):
        raise ValueError("paired values come in pairs")
    step = resolution or 1e-9
    return [round((a - b) / step) * step for a, b in zip(first, second, strict=True)]


def paired(
    first: Sequence[float],
    second: Sequence[float],
    resolution: float | None = None,
    conventions: Conventions = PAPER,
) -> PairedTest | None:
    """The paper's procedure over pairs (first[i], second[i]); None when there is nothing to test
    (fewer than three pairs, or fewer than two that differ)."""
    from scipy import stats

    d = differences(first, second, resolution)
    n, differ = len(d), sum(x != 0 for x in d)
    if n < 3 or differ < 2:
        return None
    constant = all(x == d[0] for x in d)
    sw = stats.shapiro(d) if not constant else None
    w, sw_p = (float(sw.statistic), float(sw.pvalue)) if sw is not None else (math.nan, 0.0)
    if sw is not None and sw_p >= conventions.normality_alpha:
        t = stats.ttest_1samp(d, 0.0)
        tv, df = float(t.statistic), n - 1
        if conventions.t_effect == "r":
            effect, name = math.sqrt(tv * tv / (tv * tv + df)), "r"
        else:
            import numpy as np

            effect, name = abs(float(np.mean(d)) / float(np.std(d, ddof=1))), "d_z"
        return PairedTest(n, differ, w, sw_p, Procedure.PAIRED_T, tv, df, float(t.pvalue), None, effect, name, None)
    c = conventions
    got = stats.wilcoxon(d, zero_method=c.zero_method, correction=c.continuity, method=c.wilcoxon_method)
    # the z statistic is the normal approximation's, whichever p was asked for
    z_of = (
        got
        if c.wilcoxon_method == "approx"
        else stats.wilcoxon(d, zero_method=c.zero_method, correction=c.continuity, method="approx")
    )
    z = float(z_of.zstatistic)
    big_n = n if c.r_over == "all" else differ
    return PairedTest(
        n,
        differ,
        w,
        sw_p,
        Procedure.WILCOXON,
        float(got.statistic),
        None,
        float(got.pvalue),
        z,
        abs(z) / math.sqrt(big_n),
        "r",
        big_n,
    )


def holm(ps: Sequence[float | None]) -> list[float | None]:
    """Holm's step-down adjusted p over a family of tests (None: no test, left out of the family)."""
    order = sorted((p, k) for k, p in enumerate(ps) if p is not None)
    m = len(order)
    out: list[float | None] = [None] * len(ps)
    running = 0.0
    for rank, (p, k) in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p))
        out[k] = running
    return out


def significance(p: float | None) -> str:
    """The marks the paper's figures use: * p < 0.05, ** < 0.01, *** < 0.001."""
    if p is None or math.isnan(p):
        return ""
    return "***" if p < 0.001 else "**" if p < 0.01 else "*" if p < 0.05 else "n.s."


def p_text(p: float | None) -> str:
    """A p as a paper prints it: three significant digits, "< 0.001" below that."""
    if p is None or math.isnan(p):
        return ""
    return "< 0.001" if p < 0.001 else f"{p:.3g}"
