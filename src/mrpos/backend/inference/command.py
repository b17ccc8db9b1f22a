"""One spoken command while it is understood: the models that hear it and the time it has.

The first model's hearing is made by the caller. The second, larger model is asked at most once
a command, and only when ``SecondOpinionGate`` expects its answer within ``answer_budget_s`` of
the command's arrival (its start, less any wait before it: ``lead_s``) per spot the pointer
rested on, so that a busy machine answers in time by a first reading, never by seconds. Judging
texts stops at the same deadline, planned at what judging may cost now (budget.Pace): what cannot
be judged in time is not taken.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import StrEnum

from .hearing import Hearing
from .models import Models
from .spans import Transcript

# said in the answer when the second model was wanted but skipped: a busy machine's answer says
# why it knows less, instead of dropping the command silently
OUT_OF_TIME = "the second model was not asked: its answer would have come after this command's time budget"


class Kind(StrEnum):
    """Kinds of command, whose second readings cost differently (the gate learns each apart)."""

    PLACES = "places"
    KEYWORD = "keyword"


class Command:
    """``models`` None: no second model (a hearing judged alone). ``budget_s`` None: no deadline.
    ``lead_s``: how long before the person starts to wait it is heard (a draft, understood while
    the voice closes, ends that much sooner than they wait): the budget counts from then."""

    def __init__(
        self,
        first: Hearing,
        kind: Kind = Kind.PLACES,
        models: Models | None = None,
        places: int = 1,
        budget_s: float | None = None,
        started: float | None = None,
        lead_s: float = 0.0,
    ):
        self.first, self.kind, self.models, self.places = first, kind, models, places
        self.started = time.perf_counter() if started is None else started  # the gate's clock
        self.lead_s = lead_s
        self.deadline = None if budget_s is None else first.started + budget_s * places + lead_s
        self._second: Hearing | None = None
        self._asked_at: float | None = None  # when the second model was asked, if it was
        self._second_decided = False
        self.out_of_time = False  # the second model was wanted, and its answer not expected in time

    def second(self) -> Hearing | None:
        """The second model's hearing, made on first call; None when there is no second model or
        its answer is not expected in time."""
        if not self._second_decided:
            self._second_decided = True
            models = self.models
            if models is not None and (model := models.second_stt) is not None:
                now = time.perf_counter()
                if models.second_gate.allows(self.kind, now - self.started, self.places, self.lead_s):
                    self._asked_at = now
                    self._second = self.first.heard_by(model)
                else:
                    self.out_of_time = True
        return self._second

    def other(self, hearing: Hearing) -> Hearing | None:
        """The other model's hearing of the same audio: each checks what the other rescored."""
        return self.second() if hearing is self.first else self.first

    def judge(self, hearing: Hearing | None = None) -> Judge:
        return Judge(self, self.first if hearing is None else hearing)

    def answered(self) -> None:
        """Call when the command is answered: the gate learns what the second model cost."""
        if self._asked_at is not None and self.models is not None:
            now = time.perf_counter()
            self.models.second_gate.observe(self.kind, self._asked_at - self.started, now - self._asked_at)


@dataclass
class Judge:
    """Texts judged against one model's hearing of a command, within the command's deadline."""

    command: Command
    hearing: Hearing
    cut_short: bool = False  # some judging was left undone for the deadline

    def plain(self) -> Transcript:
        return Transcript(self.hearing.plain.text)

    def score(self, texts: list[str]) -> list[tuple[float, float]]:
        """Each text's log-likelihood without the prompt and with it."""
        return self.hearing.score_both(texts)

    def tokens(self, text: str) -> int:
        return self.hearing.stt.token_count(text)

    def affords(self, texts: int) -> int:
        """How many of ``texts`` :meth:`score` can judge before the deadline, at what judging
        costs on this machine now."""
        if self.command.deadline is None:
            return texts
        fit = self.hearing.stt.judging.affordable(texts, self.command.deadline - time.perf_counter())
        self.cut_short |= fit < texts
        return fit

    def other(self) -> Hearing | None:
        return self.command.other(self.hearing)
