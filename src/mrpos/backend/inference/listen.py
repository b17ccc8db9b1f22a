"""One spoken command understood: the places it names, or whether its keyword was said.

The first model (tiny.en by default) hears every command. The second, larger one is asked only
when the first leaves something open — fewer places than the pointer rested on, a name read
into words that only sound like it, or a keyword not heard — and only in time (command.py).
Where both leave places open, the first model's unprompted reading is understood as a command
of its own: the prompt that steers whisper toward the room's names also makes it drop the words
around them ("One facing, one facing, one facing, but hour." against the unprompted "one facing
the sink and one facing the tower.").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

from ..domain.state import LabelState
from ..settings import Settings
from . import intent, keywords
from .audio import Audio
from .command import OUT_OF_TIME, Command, Kind
from .extract import Extraction
from .hearing import Hearing
from .keywords import Judgement
from .models import Models
from .spans import Transcript, words


def stt_prompt(labels: list[LabelState]) -> str | None:
    """Naming the room's places in the prompt steers whisper toward spelling them right."""
    names = [n for label in labels for n in (label.name, *label.aliases)]
    return ", ".join(names) + "." if names else None


def shortened(first: Extraction, heard: str, second: str) -> bool:
    """Whether a second reading that would make a request of talk the first reading judged talk
    writes under half its words: readings that disagree on how much was said, one of them having
    dropped words ("the water bottle is empty" read "water bottle," by base with a 6 s encoder
    margin, a beacon moved), get the safe answer."""
    return first.not_asked is not None and 2 * len(words(second)) < len(words(heard))


def as_sure_as_both(first: Extraction, second: Extraction) -> float | None:
    """The request model's score of the first reading, given the second model's reading too.

    Two readings the grammar found talk in: the model is only as sure as the reading it likes
    less ("the water bottle is empty" read "water bottle, lamp," by base is a list of names, and
    no request). A second reading that names no place at all doubts that any was said (the first
    model, prompted with the room's names, can write one into talk): nothing acts on it. A
    reading the grammar took as a request is not talk.

    Measured, not assumed: letting a placeless second reading leave the score alone rescued held
    misheard commands but made talk act when overheard (docs/decisions/request-model.md).
    """
    if first.labels or second.labels or first.p_request is None:
        return first.p_request
    return min(first.p_request, second.p_request or 0.0)


def _short(got: Extraction, pointed: int | None) -> bool:
    """Whether a reading leaves something open: no place taken, or fewer named than pointed at."""
    return not got.labels or (pointed is not None and got.named < pointed)


@dataclass
class Understood:
    transcript: str
    stt_s: float
    extract_s: float = 0.0
    extraction: Extraction | None = None
    judgement: Judgement | None = None
    notes: list[str] = field(default_factory=list)


class Listener:
    def __init__(self, models: Models, settings: Settings, since: float | None = None):
        """``since``: when the request came (``time.perf_counter``), if not as the command is
        heard: the answer budget is the person's wait, so what came before the hearing (reading
        the upload, waiting for the token's turn) is spent from it."""
        self.models, self.settings, self.since = models, settings, since

    def lead(self, lead_s: float, started: float) -> float:
        """The command's lead (command.Command) for a hearing begun at ``started``."""
        return lead_s if self.since is None else lead_s - max(0.0, started - self.since)

    def hearing(self, audio: Audio, labels: list[LabelState], pointed: int | None) -> Hearing:
        """The first model's hearing of a command naming places: prompted with the room's names,
        and read with a beam when the pointer says it names several (a beam hears more, at about
        0.15-0.25 s more a reading on 2 cores, which a command whose time is per place can afford)."""
        several = pointed is not None and pointed >= 2
        beam = self.settings.stt_beam_size_several if several else None
        return Hearing.of(self.models.stt, audio, stt_prompt(labels), beam)

    def places(
        self,
        audio: Audio,
        labels: list[LabelState],
        pointed: int | None,
        strategy: str | None = None,
        hearing: Hearing | None = None,
        lead_s: float = 0.0,
    ) -> Understood:
        """The room's places the command names, in spoken order (add and edit).

        ``hearing``: the first model's hearing of this audio, when already made (benchmarks
        compare strategies on one hearing). stt_s: the encoder and the prompted reading;
        extract_s: everything after (the plain reading, scoring, the second model). ``lead_s``:
        how long before the person starts to wait this is heard (command.Command).
        """
        started = time.perf_counter()
        if hearing is None:
            hearing = self.hearing(audio, labels, pointed)
        budget = self.settings.answer_budget_s
        lead = self.lead(lead_s, started)
        command = Command(hearing, Kind.PLACES, self.models, pointed or 1, budget, started, lead)
        transcript = hearing.transcript
        stt_s = time.perf_counter() - started
        extractor = self.models.extractor(strategy)
        got = extractor.extract(transcript, labels, command.judge(), pointed)
        notes = list(got.notes)
        # a question stays a question: the second model is not asked to hear a request in it; other
        # talk is, since its reading is judged by the same grammar (and it hears misheard commands)
        question = got.not_asked is not None and intent.asking(Transcript(transcript)) is not None
        if labels and not question and _short(got, pointed):
            second = command.second()
            if command.out_of_time:
                notes.append(OUT_OF_TIME)
            if second is not None:
                other = extractor.extract(second.transcript, labels, command.judge(second), pointed)
                got = replace(got, p_request=as_sure_as_both(got, other))
                if len(other.labels) > len(got.labels):
                    if shortened(got, transcript, second.transcript):
                        notes.append(f"not taken: the second model's '{second.transcript}' drops words the first heard")
                    else:
                        notes = [*other.notes, f"the second model heard '{second.transcript}'"]
                        got, transcript = other, second.transcript
        if labels and not question and _short(got, pointed):
            plain = hearing.plain.text
            if plain and plain != hearing.transcript:
                # judged against the same hearing, whose plain reading is this text: a name written
                # in it counts as both readings', which is fair, since no prompt could have put it there
                other = extractor.extract(plain, labels, command.judge(), pointed)
                if len(other.labels) > len(got.labels) and not shortened(got, transcript, plain):
                    notes = [*other.notes, f"the first model's unprompted reading heard '{plain}'"]
                    got, transcript = other, plain
        command.answered()
        total = time.perf_counter() - started
        return Understood(transcript, stt_s, max(0.0, total - stt_s), got, None, notes)

    def keyword(self, keyword: str, audio: Audio, lead_s: float = 0.0) -> Understood:
        """Whether ``keyword`` (take, go, delete) was said as a command."""
        started = time.perf_counter()
        first = Hearing.of(self.models.stt, audio, None)
        command = Command(first, Kind.KEYWORD, self.models, started=started, lead_s=self.lead(lead_s, started))
        judged = keywords.judge(keyword, command)
        command.answered()
        notes = [OUT_OF_TIME] if command.out_of_time else []
        return Understood(judged.heard, time.perf_counter() - started, judgement=judged, notes=notes)
