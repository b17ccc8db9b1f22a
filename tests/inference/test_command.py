"""One command's second model and time (command.py), with hearings whose costs are given."""

from __future__ import annotations

import time
from types import SimpleNamespace

import pytest

from mrpos.backend.inference.budget import Pace, SecondOpinionGate
from mrpos.backend.inference.command import Command, Kind


class _Hearing:
    """A hearing that records which models were asked to hear its audio again."""

    def __init__(self, name: str, per_text_s: float = 0.01, started: float | None = None):
        self.name, self.heard = name, []
        self.started = time.perf_counter() if started is None else started
        self.stt = SimpleNamespace(judging=Pace(per_text_s))

    def heard_by(self, model):
        self.heard.append(model)
        return _Hearing(f"{self.name} by {model}")


class _Gate(SecondOpinionGate):
    def __init__(self, budget_s: float):
        super().__init__(budget_s)
        self.asked: list[tuple[str, int]] = []
        self.seen: list[str] = []

    def allows(self, kind, elapsed_s, places=1, lead_s=0.0):
        self.asked.append((kind, places))
        return super().allows(kind, elapsed_s, places, lead_s)

    def observe(self, kind, before_s, cost_s):
        self.seen.append(kind)
        super().observe(kind, before_s, cost_s)


def test_the_second_model_is_asked_once_a_command_and_each_model_checks_the_other():
    gate = _Gate(budget_s=10.0)
    first = _Hearing("tiny")
    command = Command(first, Kind.PLACES, SimpleNamespace(second_stt="base", second_gate=gate), places=2)
    second = command.second()
    assert second is not None and command.second() is second and first.heard == ["base"]
    assert gate.asked == [("places", 2)]  # the budget is per place pointed at
    assert command.other(first) is second and command.other(second) is first
    assert command.judge().other() is second and command.judge(second).other() is first
    command.answered()
    assert gate.seen == ["places"]  # the gate learns what it cost


def test_no_second_model_when_none_is_configured_or_its_answer_would_come_too_late():
    assert Command(_Hearing("tiny")).second() is None  # a hearing judged alone
    unset = Command(_Hearing("tiny"), models=SimpleNamespace(second_stt=None, second_gate=_Gate(1.0)))
    assert unset.second() is None
    gate = _Gate(budget_s=0.5)
    late = Command(
        _Hearing("tiny"),
        Kind.KEYWORD,
        SimpleNamespace(second_stt="base", second_gate=gate),
        started=time.perf_counter() - 1,
    )
    assert late.second() is None and gate.asked == [("keyword", 1)]
    late.answered()
    assert gate.seen == []  # a refusal teaches nothing about the cost


def test_judging_keeps_to_the_deadline_and_says_when_it_did_not_finish():
    assert Command(_Hearing("tiny")).judge().affords(1000) == 1000  # no budget: no deadline
    began = time.perf_counter()
    command = Command(_Hearing("tiny", per_text_s=0.01, started=began), budget_s=0.2, places=3)
    assert command.deadline == pytest.approx(began + 0.6)  # per place pointed at, from when the first model began
    first = command.judge()
    fit = first.affords(1000)
    assert 0 < fit < 1000 and first.cut_short
    other = command.judge(_Hearing("base"))
    assert other.affords(1) == 1 and not other.cut_short  # each hearing's judging is its own


def test_a_draft_heard_before_the_person_waits_has_that_much_more_time():
    """A draft is understood while the voice closes: its budget counts from the end of the voice."""
    began = time.perf_counter()
    drafted = Command(_Hearing("tiny", started=began), budget_s=0.25, lead_s=0.35)
    assert drafted.deadline == pytest.approx(began + 0.6)
    gate = _Gate(budget_s=0.25)
    models = SimpleNamespace(second_stt="base", second_gate=gate)
    at_the_cut = Command(_Hearing("tiny"), Kind.PLACES, models, started=time.perf_counter() - 0.2)
    assert at_the_cut.second() is None  # 0.2 s in, with 1.5 times that to come: past 0.25 s
    ahead = Command(_Hearing("tiny"), Kind.PLACES, models, started=time.perf_counter() - 0.2, lead_s=0.35)
    assert ahead.second() is not None  # 0.5 s of 0.6


def test_what_came_before_the_hearing_is_spent_from_the_budget():
    """The budget is the person's wait: reading the upload or waiting for the token's turn counts."""
    from mrpos.backend.inference.listen import Listener

    came = time.perf_counter()
    assert Listener(SimpleNamespace(), SimpleNamespace()).lead(0.35, came + 0.1) == 0.35  # no arrival known
    waited = Listener(SimpleNamespace(), SimpleNamespace(), since=came)
    assert waited.lead(0.0, came + 0.1) == pytest.approx(-0.1)  # a command: 0.1 s of its budget gone
    assert waited.lead(0.35, came + 0.1) == pytest.approx(0.25)  # a draft: its lead less the wait
    gate = _Gate(budget_s=0.8)
    models = SimpleNamespace(second_stt="base", second_gate=gate)
    in_time = Command(_Hearing("tiny"), Kind.PLACES, models, started=time.perf_counter() - 0.3)
    assert in_time.second() is not None  # 0.3 s in, 0.45 s to come: within 0.8 s
    queued = Command(_Hearing("tiny"), Kind.PLACES, models, started=time.perf_counter() - 0.3, lead_s=-0.1)
    assert queued.second() is None  # the same, after 0.1 s in the queue: past it
