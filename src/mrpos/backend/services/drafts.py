"""Commands understood while the voice was still closing: the draft of each token's next command.

A client that cuts the voice after a stretch of silence (0.6 s on the web page) knows a command
is probably over well before it cuts it. It sends the audio so far as a draft; the server
understands it in that closing silence (speech to text, the places or the keyword: everything but
the decision and the write), and the command itself, when it comes with the draft's id, is
answered from that understanding if nothing but silence followed and the room is as it was.
The models' time then leaves the wait the person feels.

One draft per token, the latest, held in memory for ``DRAFT_TTL_S`` (moments.py): a draft is a
moment of one command, never recorded, and a server that restarts (or a replica that did not hear
it) simply hears the command afresh.
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..domain.state import LabelState
from ..inference.audio import Audio, only_silence_after
from ..inference.listen import Understood
from .moments import Latest

DRAFT_TTL_S = 10.0


@dataclass(frozen=True)
class Draft:
    id: str
    mode: str
    audio: Audio
    labels: tuple[LabelState, ...]  # the room it was understood in (add and edit)
    pointed: int | None  # the spots the pointer had rested on (add and edit)
    understood: Understood
    expires: float  # on the drafts' clock

    def stands_for(self, audio: Audio, labels: Sequence[LabelState] = (), pointed: int | None = None) -> bool:
        """Whether the command with this audio, in this room, pointing at this many spots, is
        understood as the draft was: the same places, the same spots, and after the draft's audio
        only silence."""
        return self.labels == tuple(labels) and self.pointed == pointed and only_silence_after(self.audio, audio)


class Drafts(Latest[Draft]):
    def __init__(self, ttl_s: float = DRAFT_TTL_S, clock: Callable[[], float] = time.monotonic):
        super().__init__(ttl_s, clock)

    def keep(
        self,
        actor: str,
        mode: str,
        audio: Audio,
        understood: Understood,
        labels: Sequence[LabelState] = (),
        pointed: int | None = None,
    ) -> Draft:
        """Holds ``actor``'s new draft, replacing any earlier one (its voice went on)."""
        d = Draft(str(uuid.uuid4()), mode, audio, tuple(labels), pointed, understood, self.expiry())
        return self.hold(actor, d)

    def take(self, actor: str, draft_id: str, mode: str) -> Draft | None:
        """``actor``'s draft ``draft_id``, if it is still held and was understood for ``mode``; it
        is held no longer either way (a command is heard once)."""
        d = self.get(actor)
        if d is None:
            return None
        self.release(actor, d)
        return d if d.id == draft_id and d.mode == mode else None
