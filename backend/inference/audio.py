"""WAV in, 16 kHz mono float32 out. 16 kHz mono PCM16 is read directly; other WAVs are converted."""

from __future__ import annotations

import io
import wave
from dataclasses import dataclass

import numpy as np

from ..domain.errors import InvalidInput

SAMPLE_RATE = 16_000
MIN_AUDIO_S = 0.1


class UnsupportedAudio(InvalidInput):
    """Not a WAV file we can read."""


@dataclass(frozen=True)
class Audio:
    samples: np.ndarray  # float32 in [-1, 1], 16 kHz mono
    source_rate: int
    source_channels: int

    @property
    def seconds(self) -> float:
        return len(self.samples) / SAMPLE_RATE


def _convert(data: bytes) -> np.ndarray:
    """Any PCM WAV to 16 kHz mono, through FFmpeg's resampler (PyAV, a faster-whisper dependency)."""
    from faster_whisper.audio import decode_audio

    return decode_audio(io.BytesIO(data), sampling_rate=SAMPLE_RATE)


def decode_wav(data: bytes, max_seconds: float) -> Audio:
    if len(data) < 12 or data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise UnsupportedAudio("audio must be a WAV file (RIFF/WAVE), ideally 16 kHz mono 16-bit PCM")
    try:
        with wave.open(io.BytesIO(data)) as w:
            rate, channels, width, frames = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
            raw = w.readframes(frames)
    except (wave.Error, EOFError) as exc:
        raise UnsupportedAudio(f"unreadable WAV ({exc}); send PCM WAV, ideally 16 kHz mono 16-bit") from None
    # Trust the samples, not the header: a header may claim frames the file does not hold, and a
    # data chunk may end in half a sample.
    frame_bytes = max(1, width * channels)
    raw = raw[: len(raw) - len(raw) % frame_bytes]
    frames = len(raw) // frame_bytes
    if frames == 0 or rate <= 0:
        raise InvalidInput("the audio is empty: the WAV holds no samples")
    seconds = frames / rate
    if seconds > max_seconds:
        raise InvalidInput(f"the audio is {seconds:.1f} s long; at most {max_seconds:g} s is accepted")
    if seconds < MIN_AUDIO_S:
        raise InvalidInput(f"the audio is {seconds * 1000:.0f} ms long, too short to hold a command")
    if (rate, channels, width) == (SAMPLE_RATE, 1, 2):
        samples = np.frombuffer(raw, dtype="<i2").astype(np.float32) / 32768.0
    else:
        try:
            samples = _convert(data)
            if len(samples) == 0:
                raise ValueError("no samples decoded")
        except Exception as exc:  # FFmpeg's reasons vary; the caller only needs to know it failed
            raise UnsupportedAudio(
                f"could not convert this WAV ({rate} Hz, {channels} ch, {8 * width}-bit): {exc}"
            ) from None
    return Audio(samples, rate, channels)
