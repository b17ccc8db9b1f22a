"""A study's pure parts: the counterbalanced orders, the two questionnaires scored by hand, and a
trial's metrics from a history whose counts and errors are known by construction."""

import math
from collections import Counter
from itertools import pairwise

import pytest

from mrpos.backend.domain import payloads as P
from mrpos.backend.domain import questionnaires as Q
from mrpos.backend.domain.errors import InvalidInput
from mrpos.backend.domain.events import Actor, EventMeta, EventType, RecordedEvent, StreamType
from mrpos.backend.domain.geometry import Vec3, yaw_quat
from mrpos.backend.domain.payloads import StageTarget as Target
from mrpos.backend.domain.state import HeardCommand as Command
from mrpos.backend.domain.study import (
    allocation,
    balanced_orders,
    free_slot,
    order_for,
    rotation_error_deg,
    trial_metrics,
)

# --- orders ---------------------------------------------------------------------------------


def test_two_conditions_alternate_between_participants():
    assert [order_for(["mrpos", "manual"], i) for i in range(4)] == [
        ("mrpos", "manual"),
        ("manual", "mrpos"),
        ("mrpos", "manual"),
        ("manual", "mrpos"),
    ]


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_a_balanced_latin_square_puts_each_condition_first_and_after_each_other_equally_often(n):
    conditions = [f"c{k}" for k in range(n)]
    rows = balanced_orders(conditions)
    assert len(rows) == (n if n % 2 == 0 else 2 * n)
    assert all(sorted(r) == conditions for r in rows)
    for position in range(n):  # a Latin square: each condition once in every position
        assert Counter(r[position] for r in rows) == {c: len(rows) // n for c in conditions}
    follows = Counter(p for r in rows for p in pairwise(r))  # carry-over balanced
    assert set(follows.values()) == {len(rows) // n}
    assert len(follows) == n * (n - 1)


# --- questionnaires (scores worked out by hand) ----------------------------------------------


def test_sus_counts_positive_items_from_one_and_negative_items_from_five():
    assert Q.sus([5, 1] * 5).score == 100.0
    assert Q.sus([1, 5] * 5).score == 0.0
    assert Q.sus([3] * 10).score == 50.0
    # (4-1)+(5-2)+(3-1)+(5-1)+(5-1)+(5-3)+(4-1)+(5-2)+(2-1)+(5-2) = 28 -> 70
    assert Q.sus([4, 2, 3, 1, 5, 3, 4, 2, 2, 2]).score == 70.0


def test_raw_and_weighted_tlx():
    ratings = [50, 20, 40, 60, 30, 10]
    assert Q.nasa_tlx(ratings).score == 35.0
    # mental wins all five of its pairs, temporal four, performance three, effort two, physical one, frustration none
    rank = {"mental": 5, "temporal": 4, "performance": 3, "effort": 2, "physical": 1, "frustration": 0}
    pairs = [a if rank[a] > rank[b] else b for a, b in Q.TLX_PAIRS]
    weighted = Q.nasa_tlx(ratings, pairs)
    assert weighted.raw == 35.0
    assert weighted.score == pytest.approx((50 * 5 + 20 * 1 + 40 * 4 + 60 * 3 + 30 * 2 + 10 * 0) / 15)


@pytest.mark.parametrize(
    "call",
    [
        lambda: Q.sus([3] * 9),
        lambda: Q.sus([3] * 9 + [6]),
        lambda: Q.sus([3] * 9 + [0]),
        lambda: Q.sus([3] * 9 + [2.5]),
        lambda: Q.nasa_tlx([50] * 5),
        lambda: Q.nasa_tlx([50] * 5 + [52]),
        lambda: Q.nasa_tlx([50] * 5 + [105]),
        lambda: Q.nasa_tlx([50] * 6, ["mental"] * 14),
        lambda: Q.nasa_tlx([50] * 6, ["frustration"] * 15),  # not one of the first pair
    ],
)
def test_a_sheet_of_the_wrong_length_or_range_is_refused(call):
    with pytest.raises(InvalidInput):
        call()


# --- a trial's metrics -------------------------------------------------------------------------


class Log:
    """A history written by hand: events at known times by known tokens."""

    def __init__(self) -> None:
        self.events: list[RecordedEvent] = []
        self.versions: Counter[str] = Counter()

    def add(self, stream, etype, payload, actor="hl2", t=0.0, corr=None, undoes=None):
        self.versions[stream] += 1
        meta = EventMeta(Actor(actor, "headset"), f"2026-12-18T10:00:{t:06.3f}+00:00", corr, None, undoes)
        ev = RecordedEvent(
            len(self.events) + 1, stream, StreamType.BEACON, self.versions[stream], etype, 2, P.encode(payload), meta
        )
        self.events.append(ev)
        return ev


def pose(x, z, yaw_deg):
    return Vec3(x, 0.0, z), yaw_quat(math.radians(yaw_deg))


TARGETS = [Target(Vec3(1.0, 0.0, 2.0), 0.0), Target(Vec3(-1.0, 0.0, 2.0), 90.0), Target(Vec3(0.0, 0.0, -1.0), -90.0)]


def test_a_spoken_trial_counts_each_command_once_and_scores_the_beacons_it_left():
    log = Log()
    # one command in add mode makes three beacons (near targets 1, 0 and a spare far away)
    a, b, spare = pose(-0.9, 2.0, 80.0), pose(1.0, 2.1, 5.0), pose(3.0, 3.0, 0.0)
    for sid, (p, q) in (("b1", a), ("b2", b), ("b3", spare)):
        log.add(sid, EventType.BEACON_CREATED, P.BeaconCreated(p, q), t=4.0, corr="c1")
    # an ignored command, then an edit command that moves b1 closer
    p2, q2 = pose(-1.0, 2.0, 92.0)
    log.add("b1", EventType.BEACON_MOVED, P.BeaconMoved(p2, q2, None, a[0], a[1], None), t=9.0, corr="c3")
    # someone else's beacon in the room at the same time is not the trial's
    log.add("x1", EventType.BEACON_CREATED, P.BeaconCreated(*pose(0.0, -1.0, -90.0)), actor="other", t=9.5)
    commands = [
        Command("add", "created", "c1"),
        Command("add", "ignored", "c2"),
        Command("take", "selected", "c4"),
        Command("edit", "moved", "c3"),
    ]
    m = trial_metrics(
        "hl2", "2026-12-18T10:00:01.500+00:00", "2026-12-18T10:00:12.000+00:00", log.events, commands, TARGETS
    )
    assert m.duration_s == pytest.approx(10.5)
    # the paper's count: the actions performed; the ignored command has its own column
    assert (m.adds, m.edits, m.undos, m.deletes, m.ignored) == (1, 1, 0, 0, 1)
    # a study that declared ignored commands actions counts it as an Add
    every = trial_metrics(
        "hl2", "2026-12-18T10:00:01.500+00:00", "2026-12-18T10:00:12.000+00:00", log.events, commands, TARGETS, True
    )
    assert (every.adds, every.edits, every.ignored) == (2, 1, 1)
    by_target = {r.target: r for r in m.targets}
    assert by_target[0].beacon_id == "b2" and by_target[0].location_error_m == pytest.approx(0.1)
    assert by_target[0].rotation_error_deg == pytest.approx(5.0)
    assert by_target[1].beacon_id == "b1" and by_target[1].location_error_m == pytest.approx(0.0, abs=1e-9)
    assert by_target[1].rotation_error_deg == pytest.approx(2.0)
    # the third target gets the spare, 4.12 m away: one-to-one, so nothing is missing, nothing extra
    assert by_target[2].beacon_id == "b3" and by_target[2].location_error_m == pytest.approx(math.hypot(3, 4))
    assert (m.missing, m.extra) == (0, 0)


def test_a_question_and_its_yes_count_as_one_add_either_way():
    log = Log()
    log.add("b1", EventType.BEACON_CREATED, P.BeaconCreated(*pose(1.0, 2.0, 0.0)), t=3.0, corr="c2")
    commands = [Command("add", "asked", "c1"), Command("yes", "created", "c2"), Command("add", "asked", "c3")]
    start, end = "2026-12-18T10:00:00+00:00", "2026-12-18T10:00:09+00:00"
    m = trial_metrics("hl2", start, end, log.events, commands, TARGETS)
    assert (m.adds, m.edits, m.ignored) == (1, 0, 0)  # the yes made it; the unanswered question made nothing
    every = trial_metrics("hl2", start, end, log.events, commands, TARGETS, True)
    assert (every.adds, every.edits) == (2, 0)  # two attempts, the yes part of the first


def test_a_manual_trial_counts_placements_and_moves_and_undos_and_what_is_missing():
    log = Log()
    c1 = log.add("b1", EventType.BEACON_CREATED, P.BeaconCreated(*pose(1.0, 2.0, 170.0), None, 1.5), t=2.0, corr="r1")
    log.add(
        "b1",
        EventType.BEACON_MOVED,
        P.BeaconMoved(*pose(1.0, 2.0, 10.0), None, *pose(1.0, 2.0, 170.0), None, 2.25),
        t=3.0,
        corr="r2",
    )
    log.add("b2", EventType.BEACON_CREATED, P.BeaconCreated(*pose(-1.0, 2.5, 90.0)), t=5.0, corr="r3")
    # undo of b2's creation (a compensating delete), then b2 placed again elsewhere by hand
    log.add("b2", EventType.BEACON_DELETED, P.Nothing(), t=6.0, corr="r4", undoes=3)
    log.add("b4", EventType.BEACON_CREATED, P.BeaconCreated(*pose(-1.0, 2.2, 100.0)), t=7.0, corr="r5")
    # a beacon placed and deleted
    log.add("b5", EventType.BEACON_CREATED, P.BeaconCreated(*pose(0.0, 0.0, 0.0)), t=8.0, corr="r6")
    log.add("b5", EventType.BEACON_DELETED, P.Nothing(), t=8.5, corr="r7")
    assert c1.seq == 1
    m = trial_metrics("hl2", "2026-12-18T10:00:00.000+00:00", "2026-12-18T10:00:10.000+00:00", log.events, [], TARGETS)
    assert (m.adds, m.edits, m.undos, m.deletes, m.ignored) == (4, 1, 1, 1, 0)
    # the paper's generation time by hand: the timed gestures, press to release (the others untimed)
    assert m.generation_s == pytest.approx(1.5 + 2.25) and m.breakdown is None
    by_target = {r.target: r for r in m.targets}
    assert by_target[0].beacon_id == "b1" and by_target[0].rotation_error_deg == pytest.approx(10.0)
    assert by_target[1].beacon_id == "b4" and by_target[1].location_error_m == pytest.approx(0.2)
    assert by_target[2].beacon_id is None and by_target[2].location_error_m is None
    assert (m.missing, m.extra) == (1, 0)
    assert m.location_errors == pytest.approx([0.0, 0.2])


def test_headings_wrap_to_at_most_half_a_turn():
    assert rotation_error_deg(179.0, -179.0) == pytest.approx(2.0)
    assert rotation_error_deg(-90.0, 270.0) == pytest.approx(0.0)
    assert rotation_error_deg(0.0, 180.0) == pytest.approx(180.0)
    assert rotation_error_deg(210.0, -150.0) == pytest.approx(0.0)


def test_a_seeded_allocation_is_balanced_in_every_block_and_reproducible():
    conditions = ["mrpos", "manual", "gesture"]
    rows = balanced_orders(conditions)
    drawn = [allocation(conditions, 7, k) for k in range(4 * len(rows))]
    for b in range(4):  # each block holds every row of the square once
        assert sorted(drawn[b * len(rows) : (b + 1) * len(rows)]) == sorted(rows)
    assert drawn == [allocation(conditions, 7, k) for k in range(4 * len(rows))]  # the seed says it all
    assert drawn != [allocation(conditions, 8, k) for k in range(4 * len(rows))]
    # a withdrawn participant's slot is the next one's
    assert free_slot([0, 1, 3]) == 2 and free_slot([]) == 0 and free_slot([0, 1, 2]) == 3
