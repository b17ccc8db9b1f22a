"""The report's statistics on data whose answers are worked out by hand."""

import json
import math
from itertools import product

import pytest

from mrpos.backend import demo
from mrpos.backend.domain.geometry import Vec3, facing, yaw_of
from mrpos.backend.domain.statistics import summary, wilcoxon
from mrpos.backend.domain.study import rotation_error_deg, standing_facing


def test_wilcoxon_with_a_tie_and_an_equal_pair_matches_the_worked_answer():
    # differences 15, -7, 5, 20, 0, -9, 17, -12, 5, -10: the 0 is dropped (n = 9), the two 5s
    # share rank 1.5; W+ = 27, W- = 18; mean 9*10/4 = 22.5; variance 9*10*19/24 - (2^3 - 2)/48
    after = [125, 115, 130, 140, 140, 115, 140, 125, 140, 135]
    before = [110, 122, 125, 120, 140, 124, 123, 137, 135, 145]
    t = wilcoxon(after, before)
    assert t is not None and t.n == 9
    assert t.statistic == 18.0
    z = (18 - 22.5) / math.sqrt(9 * 10 * 19 / 24 - 6 / 48)
    assert t.z == pytest.approx(z, abs=1e-6)
    # p: the share of the 2^9 equally likely sign patterns of these ranks as extreme as T = 18
    ranks = [1.5, 1.5, 3, 4, 5, 6, 7, 8, 9]
    extreme = sum(
        min(w, 45 - w) <= 18
        for w in (sum(r for r, s in zip(ranks, signs, strict=True) if s) for signs in product((0, 1), repeat=9))
    )
    assert t.p == pytest.approx(extreme / 2**9)
    assert t.r == pytest.approx(abs(z) / 3)


def test_wilcoxon_without_ties_is_exact():
    # every one of ten pairs goes the same way: only 2 of the 2^10 sign patterns are as extreme
    t = wilcoxon([1.0 * k for k in range(10)], [k + 0.5 + 0.1 * k for k in range(10)])
    assert t is not None and t.statistic == 0.0
    assert t.p == pytest.approx(2 / 2**10)


def test_nothing_to_test_when_pairs_do_not_differ():
    assert wilcoxon([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]) is None
    assert wilcoxon([1.0], [2.0]) is None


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
