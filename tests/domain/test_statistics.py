"""The report's statistics on data whose answers are worked out by hand."""

import json
import math
from itertools import product

import pytest

from mrpos.backend import demo
from mrpos.backend.domain.geometry import Vec3, facing, yaw_of
from mrpos.backend.domain.statistics import (
    PAPER,
    Conventions,
    Procedure,
    differences,
    holm,
    p_text,
    paired,
    significance,
    summary,
)
from mrpos.backend.domain.study import rotation_error_deg, standing_facing

ALWAYS_WILCOXON = Conventions(normality_alpha=1.01)  # no Shapiro-Wilk p reaches it


def normal_p(z: float) -> float:
    return math.erfc(abs(z) / math.sqrt(2))  # two-sided


def test_wilcoxon_with_a_tie_and_an_equal_pair_matches_the_worked_answer():
    # differences 15, -7, 5, 20, 0, -9, 17, -12, 5, -10: the 0 is dropped (9 differ), the two 5s
    # share rank 1.5; W+ = 27, W- = 18; mean 9*10/4 = 22.5; variance 9*10*19/24 - (2^3 - 2)/48
    after = [125, 115, 130, 140, 140, 115, 140, 125, 140, 135]
    before = [110, 122, 125, 120, 140, 124, 123, 137, 135, 145]
    t = paired(after, before, 1.0, ALWAYS_WILCOXON)
    assert t is not None and (t.n, t.differ, t.procedure) == (10, 9, Procedure.WILCOXON)
    assert t.statistic == 18.0
    z = (18 - 22.5) / math.sqrt(9 * 10 * 19 / 24 - 6 / 48)
    assert t.z == pytest.approx(z, abs=1e-9)
    assert t.p == pytest.approx(normal_p(z), abs=1e-9)
    assert (t.effect, t.effect_n) == (pytest.approx(abs(z) / math.sqrt(10)), 10)  # N: all pairs, as the paper
    differ = paired(after, before, 1.0, Conventions(normality_alpha=1.01, r_over="differ"))
    assert differ is not None and differ.effect == pytest.approx(abs(z) / 3) and differ.effect_n == 9
    # the exact null distribution: the share of the 2^9 sign patterns of these ranks as extreme
    exact = paired(after, before, 1.0, Conventions(normality_alpha=1.01, wilcoxon_method="auto"))
    ranks = [1.5, 1.5, 3, 4, 5, 6, 7, 8, 9]
    extreme = sum(
        min(w, 45 - w) <= 18
        for w in (sum(r for r, s in zip(ranks, signs, strict=True) if s) for signs in product((0, 1), repeat=9))
    )
    assert exact is not None and exact.p == pytest.approx(extreme / 2**9)
    assert exact.z == pytest.approx(z)  # the z (and r) stay the approximation's


def paper_nasa_sample() -> tuple[list[float], list[float]]:
    """16 participants' TLX, every pair differing, T = 20: the ranks 1, 2, 3, 5 and 9 favour the
    first condition, the other eleven the second; the differences grow geometrically (skewed, as
    workload differences are), so Shapiro-Wilk rejects normality."""
    against = {1, 2, 3, 5, 9}
    second = [20.0 + k for k in range(16)]
    first = [b + (-1 if r in against else 1) * 1.35**r for r, b in zip(range(1, 17), second, strict=True)]
    return first, second


def test_the_papers_nasa_tlx_pair_is_reproduced_to_its_digits():
    from scipy import stats

    first, second = paper_nasa_sample()
    t = paired(first, second)
    assert t is not None and t.shapiro_p < 0.05 and t.procedure is Procedure.WILCOXON
    assert t.statistic == 20.0 and t.n == t.differ == 16
    z = (20 - 16 * 17 / 4) / math.sqrt(16 * 17 * 33 / 24)  # by hand: -48 / sqrt(374)
    assert t.z == pytest.approx(z) and t.p == pytest.approx(normal_p(z))
    # the paper's table: p 0.013, r 0.620 (its r is z to two decimals over 4: 2.48 / 4)
    assert round(t.p, 3) == 0.013 and round(abs(t.z), 2) / 4 == 0.620 and t.effect == pytest.approx(0.6205, abs=1e-4)
    assert p_text(t.p) == "0.0131"
    scipy_says = stats.wilcoxon(first, second, method="approx", correction=False)
    assert (t.statistic, t.p) == (pytest.approx(scipy_says.statistic), pytest.approx(scipy_says.pvalue))
    w = stats.shapiro([a - b for a, b in zip(first, second, strict=True)])
    assert (t.shapiro_w, t.shapiro_p) == (pytest.approx(w.statistic), pytest.approx(w.pvalue))
    # scipy's own choice for 16 untied pairs is the exact distribution: p 0.0110, not the paper's
    assert stats.wilcoxon(first, second).pvalue == pytest.approx(0.011, abs=5e-4)


def test_the_papers_sus_pair_is_reproduced_by_a_constructed_sample_under_the_same_conventions():
    # 16 SUS differences in steps of 2.5, one of them zero (found by a seeded search): Shapiro-Wilk
    # rejects normality (p 0.046), and the normal approximation gives the paper's p 0.064, r 0.464
    d = [20.0, -7.5, 20.0, 12.5, 12.5, 15.0, 0.0, 20.0, -15.0, -10.0, -15.0, 2.5, 5.0, 15.0, 7.5, 20.0]
    manual = [70.0 - 2.5 * (k % 5) for k in range(16)]
    mrpos = [m + x for m, x in zip(manual, d, strict=True)]
    t = paired(mrpos, manual, 2.5)
    assert t is not None and t.procedure is Procedure.WILCOXON and t.shapiro_p < 0.05
    assert (t.n, t.differ, t.effect_n) == (16, 15, 16)
    assert (round(t.p, 3), round(t.effect, 3)) == (0.064, 0.464)


def test_normal_differences_get_the_paired_t_test_checked_by_hand_and_by_scipy():
    from scipy import stats

    d = [1.2, -0.4, 2.1, 0.8, 1.5, -0.9, 0.3, 1.1, 0.6, 1.9, -0.2, 0.9, 1.4, 0.1, 0.7, 1.0]
    second = [50.0 + 3 * k for k in range(16)]
    first = [b + x for b, x in zip(second, d, strict=True)]
    t = paired(first, second)
    assert t is not None and t.shapiro_p >= 0.05 and t.procedure is Procedure.PAIRED_T and t.df == 15
    mean = sum(d) / 16
    sd = math.sqrt(sum((x - mean) ** 2 for x in d) / 15)
    tv = mean / (sd / 4)
    assert t.statistic == pytest.approx(tv)
    assert t.effect == pytest.approx(math.sqrt(tv**2 / (tv**2 + 15))) and t.effect_name == "r"
    ref = stats.ttest_rel(first, second)
    assert (t.statistic, t.p) == (pytest.approx(ref.statistic), pytest.approx(ref.pvalue))
    dz = paired(first, second, conventions=Conventions(t_effect="dz"))
    assert dz is not None and dz.effect == pytest.approx(mean / sd) and dz.effect_name == "d_z"


def test_float_noise_is_not_a_rank_difference():
    # raw TLX means that are equal but for the 15th digit: one tie, not two ranks
    first = [5.0000000000000036, 4.999999999999998, 12.5, 30.0, 8.0, 3.0]
    second = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert differences(first, second)[:2] == [5.0, 5.0]
    t = paired(first, second, conventions=ALWAYS_WILCOXON)
    assert t is not None
    # 5, 5, 12.5, 30, 8, 3: ranks 2.5, 2.5, 5, 6, 4, 1, all positive; variance 6*7*13/24 - (8-2)/48
    z = (0 - 6 * 7 / 4) / math.sqrt(6 * 7 * 13 / 24 - 6 / 48)
    assert t.z == pytest.approx(z)
    # and differences are rounded to the measure's step: SUS 2.5
    assert differences([72.5, 70.0000001], [70.0, 70.0], 2.5) == [2.5, 0.0]


def test_nothing_to_test_when_pairs_do_not_differ():
    assert paired([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]) is None
    assert paired([1.0, 2.0], [2.0, 3.0]) is None  # two pairs: no Shapiro-Wilk
    assert paired([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 5.0]) is None  # one pair differs


def test_holm_adjusts_over_the_family_worked_by_hand():
    # sorted 0.01, 0.03, 0.04 of three tests: 3 * 0.01, 2 * 0.03, max(0.06, 1 * 0.04)
    assert holm([0.01, 0.04, 0.03, None]) == [pytest.approx(0.03), pytest.approx(0.06), pytest.approx(0.06), None]
    assert holm([0.6, 0.9]) == [pytest.approx(1.0), pytest.approx(1.0)]


def test_p_and_marks_as_a_paper_prints_them():
    assert [p_text(p) for p in (0.0131, 0.06354, 0.00076, None)] == ["0.0131", "0.0635", "< 0.001", ""]
    assert [significance(p) for p in (0.0004, 0.0022, 0.013, 0.064)] == ["***", "**", "*", "n.s."]
    assert "N all pairs" in PAPER.describe() and "normal approximation" in PAPER.describe()


def test_summary_quartiles_and_sample_sd():
    s = summary([1.0, 2.0, 3.0, 4.0, 5.0])
    assert (s.n, s.mean, s.median, s.q1, s.q3, s.iqr) == (5, 3.0, 3.0, 2.0, 4.0, 2.0)
    assert s.sd == pytest.approx(math.sqrt(2.5))
    assert summary([]).n == 0 and math.isnan(summary([7.0]).sd)


def test_the_paper_preset_targets_face_their_places_and_stand_on_the_demo_floor():
    preset = json.loads((demo.ROOM.parent / "paper-study.json").read_text())
    places = {p["name"]: Vec3.from_dict(p["position"]) for p in json.loads(demo.ROOM.read_text())["labels"]}
    for stage in preset["stages"]:
        for t in stage["targets"]:
            spot = standing_facing(places[t["label"]], t["yaw_deg"], t["distance_m"])
            heading = math.degrees(yaw_of(facing(spot, places[t["label"]])))
            assert rotation_error_deg(heading, t["yaw_deg"]) == pytest.approx(0.0, abs=1e-9)
            # inside the demo room's walls (ops/make-demo-map.py: map x = target z, map y = -target x)
            assert -2.2 < spot.z < 4.6 and -3.2 < -spot.x < 3.2, (t, spot)
    assert [len(s["targets"]) for s in preset["stages"]] == [1, 3]
