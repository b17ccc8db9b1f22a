"""One spoken command as a speech model hears it: readings of it, and a judge of any text.

The prompted reading (the room's place names in whisper's prompt) hears names better, but the
prompt also makes whisper write a name where there was none. The plain reading has no prompt.
Both are decoded only when first asked for: a clear command needs only the prompted one.
:meth:`Hearing.score_both` asks the model how likely any text is for this audio; that is what decides
whether a name was said (see verify.py and keywords.py). What a command may still ask of its
hearings, and of the second model, is the command's (command.py).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from .audio import Audio
from .stt import Decoded, Encoded, SpeechToText


@dataclass
class Hearing:
    """One model's readings of a command's audio, each decoded on first use and then kept."""

    stt: SpeechToText
    audio: Audio
    encoded: Encoded
    prompt: str | None
    started: float = field(default_factory=time.perf_counter)
    # The prompted reading's beam (None: the model's configured one). The plain reading is only
    # corroboration, and read with a beam it found nothing more on room2 and dev (both 80 and 214
    # exact, the same false beacons) for 0.1-0.2 s more a reading.
    beam_size: int | None = None
    _readings: dict[str | None, Decoded] = field(default_factory=dict)

    @classmethod
    def of(cls, stt: SpeechToText, audio: Audio, prompt: str | None, beam_size: int | None = None) -> Hearing:
        started = time.perf_counter()
        return cls(stt, audio, stt.encode(audio), prompt, started, beam_size=beam_size)

    def heard_by(self, other: SpeechToText) -> Hearing:
        """The same audio heard by another model, prompted and read with the same beam."""
        return Hearing.of(other, self.audio, self.prompt, self.beam_size)

    def reading(self, prompt: str | None) -> Decoded:
        if prompt not in self._readings:
            beam = self.beam_size if prompt == self.prompt else None
            self._readings[prompt] = self.stt.decode(self.encoded, prompt, beam)
        return self._readings[prompt]

    @property
    def prompted(self) -> Decoded:
        return self.reading(self.prompt)

    @property
    def plain(self) -> Decoded:
        return self.reading(None)

    @property
    def transcript(self) -> str:
        """What the answer shows as heard: the prompted reading (the plain one without a prompt)."""
        return self.prompted.text

    def score_both(self, texts: list[str]) -> list[tuple[float, float]]:
        """Each text's log-likelihood without the prompt and with it."""
        started = time.perf_counter()
        plain = self.stt.score(self.encoded, texts)
        steered = self.stt.score(self.encoded, texts, self.prompt) if self.prompt else plain
        self.stt.judging.observe(len(texts), time.perf_counter() - started)
        return list(zip(plain, steered, strict=True))

    def next_word_logprob(self, prefixes: list[str], spellings: list[str]) -> list[float]:
        return self.stt.next_word_logprob(self.encoded, prefixes, spellings)
