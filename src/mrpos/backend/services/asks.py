"""Commands the server asked about instead of dropping them ("a beacon facing the printer? say yes").

A question is held in memory, one per token, for ``ASK_TTL_S`` (moments.py): nothing is recorded
until the person answers yes (spoken, or the Yes button); a no, any other answer, or the time
running out drops it. A server that restarts (or a replica that never heard the question) answers
that there is nothing to confirm, which is what the person sees anyway once 10 s have passed.
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass

from ..domain import poses
from .moments import Latest

ASK_TTL_S = 10.0


@dataclass(frozen=True)
class Question:
    id: str
    mode: str  # add or edit
    transcript: str
    labels: tuple[str, ...]
    candidates: tuple[poses.Pose, ...]
    taken: str | None  # edit: the beacon that would move
    expires: float  # on the asks' clock

    def line(self) -> str:
        """The one line the person is asked, as the page and the headset show it."""
        names = [f"the {n}" for n in self.labels]
        places = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
        what = "a beacon" if len(names) == 1 else f"{len(names)} beacons"
        verb = "move it to face" if self.mode == "edit" else f"{what} facing"
        return f"{verb} {places}? say yes"


class Asks(Latest[Question]):
    def __init__(self, ttl_s: float = ASK_TTL_S, clock: Callable[[], float] = time.monotonic):
        super().__init__(ttl_s, clock)

    def ask(
        self,
        actor: str,
        mode: str,
        transcript: str,
        candidates: list[poses.Pose],
        taken: str | None,
    ) -> Question:
        """Holds a new question for ``actor``, replacing any earlier one."""
        names = tuple(p.label.name for p in candidates)
        q = Question(str(uuid.uuid4()), mode, transcript, names, tuple(candidates), taken, self.expiry())
        return self.hold(actor, q)

    def pending(self, actor: str) -> Question | None:
        return self.get(actor)

    def take(self, actor: str, question_id: str | None = None) -> Question | None:
        """The actor's open question (the one named, if ``question_id``), no longer open."""
        q = self.get(actor)
        if q is None or (question_id is not None and q.id != question_id):
            return None
        self.release(actor, q)
        return q
