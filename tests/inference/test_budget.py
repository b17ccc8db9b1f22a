"""The time budgets: the second model's gate and the pace of judging texts learn what the work
costs and keep to the budget."""

from mrpos.backend.inference.budget import Pace, SecondOpinionGate


def test_a_young_command_may_ask_and_an_old_one_may_not():
    gate = SecondOpinionGate(0.8, ratio=1.5)
    assert gate.allows("places", 0.2)  # 0.2 + 1.5 x 0.2 = 0.5 s
    assert not gate.allows("places", 0.4)  # 0.4 + 0.6 = 1.0 s: over the budget


def test_a_slow_second_model_is_asked_less_and_a_fast_one_more():
    slow, fast = SecondOpinionGate(0.8, ratio=1.5), SecondOpinionGate(0.8, ratio=1.5)
    for _ in range(10):
        slow.observe("places", 0.2, 0.6)  # three times what came before
        fast.observe("places", 0.2, 0.1)
    assert not slow.allows("places", 0.25) and fast.allows("places", 0.45)


def test_refusals_drift_back_so_one_slow_spell_does_not_shut_it_out():
    gate = SecondOpinionGate(0.8, ratio=1.5)
    for _ in range(10):
        gate.observe("places", 0.1, 10.0)  # a stall: clamped, but the estimate is now pessimistic
    assert not gate.allows("places", 0.2)
    refusals = 0
    while not gate.allows("places", 0.2):
        refusals += 1
        assert refusals < 50
    assert gate.ratio("places") <= 3.0


def test_each_kind_of_command_learns_its_own_cost():
    gate = SecondOpinionGate(0.8, ratio=1.5)
    for _ in range(10):
        gate.observe("places", 0.2, 0.8)  # reading and rescoring
        gate.observe("keyword", 0.2, 0.2)  # one reading
    assert gate.allows("keyword", 0.3) and not gate.allows("places", 0.3)


def test_a_command_naming_more_places_has_more_time():
    gate = SecondOpinionGate(0.8, ratio=1.5)
    assert not gate.allows("places", 0.4)  # one place: 1.0 s expected, over 0.8
    assert gate.allows("places", 0.4, places=2)  # two pointed spots: 1.6 s to answer in
    assert not gate.allows("places", 0.7, places=2)  # 1.75 s: over even that


def test_the_pace_says_how_much_work_fits_and_learns_from_each_timed_call():
    pace = Pace(0.02)
    assert pace.affordable(30, 1.0) == 30 and pace.affordable(30, 0.3) == 15
    for _ in range(10):
        pace.observe(10, 0.5)  # a busy machine: 50 ms a text
    assert 0.045 < pace.per_item_s <= 0.05
    assert pace.affordable(30, 0.3) in (5, 6)
    pace.observe(10, 60.0)  # one stall counts for at most three times the pace
    assert pace.per_item_s < 0.1


def test_work_whose_cost_varies_is_planned_at_what_it_may_cost():
    """The last judging before a deadline cannot be taken back, so a cost that swings is planned
    above its average: steady 40 ms a text fits 15 in 0.6 s, swinging 20-60 ms about 10."""
    steady, swinging = Pace(0.04), Pace(0.04)
    for k in range(30):
        steady.observe(10, 0.4)
        swinging.observe(10, 0.2 if k % 2 else 0.6)
    assert steady.affordable(30, 0.6) == 15
    assert 0.035 < swinging.per_item_s < 0.045
    assert 8 <= swinging.affordable(30, 0.6) <= 11


def test_work_left_undone_drifts_the_pace_back_so_it_is_tried_again():
    pace = Pace(0.02)
    for _ in range(20):
        pace.observe(1, 1.0)  # a long slow spell
    assert pace.affordable(10, 0.25) == 0
    refusals = 0
    while pace.affordable(10, 0.25) < 10:  # 25 ms a text: near the prior again
        refusals += 1
        assert refusals < 100


def test_a_command_heard_ahead_of_the_wait_has_that_much_more_time():
    gate = SecondOpinionGate(0.8, ratio=1.5)
    assert not gate.allows("places", 0.4)  # 1.0 s expected, over 0.8
    assert gate.allows("places", 0.4, lead_s=0.35)  # understood 0.35 s before the person waits
