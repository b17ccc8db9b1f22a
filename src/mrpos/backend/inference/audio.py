"""WAV in, 16 kHz mono float32 out. 16 kHz mono PCM16 is read directly; other WAVs — other rates,
channels and widths, IEEE float, WAVE_FORMAT_EXTENSIBLE, as recorders and browsers write them —
are decoded and resampled by FFmpeg (PyAV)."""

from __future__ import annotations

import io
import struct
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

    samples: np.ndarray = decode_audio(io.BytesIO(data), sampling_rate=SAMPLE_RATE)
    return samples


# fmt chunk format tags the standard library's wave refuses but FFmpeg reads
_FLOAT, _EXTENSIBLE = 3, 0xFFFE


def _fmt(data: bytes) -> tuple[int, int, int, int] | None:
    """(format tag, channels, rate, bits per sample) from the fmt chunk, or None without one."""
    at = 12
    while at + 8 <= len(data):
        kind, size = data[at : at + 4], struct.unpack_from("<I", data, at + 4)[0]
        if kind == b"fmt " and size >= 16 and at + 24 <= len(data):
            tag, channels, rate, _, _, bits = struct.unpack_from("<HHIIHH", data, at + 8)
            return tag, channels, rate, bits
        at += 8 + size + (size & 1)
    return None


def _decode_other(data: bytes, max_seconds: float) -> Audio:
    """Float and extensible WAVs: FFmpeg decodes them; what it cannot decode is not audio to us."""
    fmt = _fmt(data)
    if fmt is None or fmt[0] not in (_FLOAT, _EXTENSIBLE) or not fmt[1] or not fmt[2]:
        raise UnsupportedAudio("unreadable WAV: send PCM or IEEE float WAV, ideally 16 kHz mono 16-bit")
    _, channels, rate, bits = fmt
    try:
        samples = _convert(data)
    except Exception as exc:  # FFmpeg's reasons vary; the caller only needs to know it failed
        raise UnsupportedAudio(f"could not decode this WAV ({rate} Hz, {channels} ch, {bits}-bit): {exc}") from None
    _check_length(len(samples) / SAMPLE_RATE, max_seconds)
    return Audio(samples.astype(np.float32), rate, channels)


def _check_length(seconds: float, max_seconds: float) -> None:
    if seconds <= 0:
        raise InvalidInput("the audio is empty: the WAV holds no samples")
    if seconds > max_seconds:
        raise InvalidInput(f"the audio is {seconds:.1f} s long; at most {max_seconds:g} s is accepted")
    if seconds < MIN_AUDIO_S:
        raise InvalidInput(f"the audio is {seconds * 1000:.0f} ms long, too short to hold a command")


def decode_wav(data: bytes, max_seconds: float) -> Audio:
    if len(data) < 12 or data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise UnsupportedAudio("audio must be a WAV file (RIFF/WAVE), ideally 16 kHz mono 16-bit PCM")
    try:
        with wave.open(io.BytesIO(data)) as w:
            rate, channels, width, frames = w.getframerate(), w.getnchannels(), w.getsampwidth(), w.getnframes()
            raw = w.readframes(frames)
    except wave.Error as exc:
        if "unknown format" in str(exc):  # float or extensible: the standard library reads PCM only
            return _decode_other(data, max_seconds)
        raise UnsupportedAudio(f"unreadable WAV ({exc}); send PCM WAV, ideally 16 kHz mono 16-bit") from None
    except EOFError as exc:
        raise UnsupportedAudio(f"unreadable WAV ({exc}); send PCM WAV, ideally 16 kHz mono 16-bit") from None
    # Trust the samples, not the header: a header may claim frames the file does not hold, and a
    # data chunk may end in half a sample.
    frame_bytes = max(1, width * channels)
    raw = raw[: len(raw) - len(raw) % frame_bytes]
    frames = len(raw) // frame_bytes
    if frames == 0 or rate <= 0:
        raise InvalidInput("the audio is empty: the WAV holds no samples")
    _check_length(frames / rate, max_seconds)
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


def voiced_seconds(audio: Audio) -> float:
    """From the first voiced moment to the last, as Silero's voice detection (bundled with
    faster-whisper) hears it; 0 for no voice."""
    from faster_whisper.vad import VadOptions, get_speech_timestamps

    chunks = get_speech_timestamps(audio.samples, VadOptions(min_silence_duration_ms=300))
    if not chunks:
        return 0.0
    return float(chunks[-1]["end"] - chunks[0]["start"]) / SAMPLE_RATE


# Longest closing silence a hearing of a command's start may stand for: a Talk button held in
# silence for longer is let go late, and a fresh hearing is cheap next to that wait.
MAX_CLOSING_SILENCE_S = 3.0
# Silero is given this much of the head before the rest, so that its state has settled on the
# room's sound when the rest begins (its first frames alone read noise as the start of a voice).
_SILERO_CONTEXT_S = 0.2


def only_silence_after(head: Audio, whole: Audio) -> bool:
    """Whether ``whole`` is ``head`` and then no voice: what a hearing of ``head`` heard is all
    that ``whole`` holds. The start must be sample for sample the same (the client sent the audio
    so far, then all of it), and what follows no longer than ``MAX_CLOSING_SILENCE_S`` and without
    any voice that Silero (bundled with faster-whisper) hears, however short."""
    from faster_whisper.vad import VadOptions, get_speech_timestamps

    n = len(head.samples)
    rest = len(whole.samples) - n
    if n == 0 or rest < 0 or rest > MAX_CLOSING_SILENCE_S * SAMPLE_RATE:
        return False
    if not np.array_equal(whole.samples[:n], head.samples):
        return False
    if rest == 0:
        return True
    context = min(n, int(_SILERO_CONTEXT_S * SAMPLE_RATE))
    tail = whole.samples[n - context :]
    voiced = get_speech_timestamps(tail, VadOptions(min_speech_duration_ms=0, min_silence_duration_ms=0))
    return all(chunk["end"] <= context for chunk in voiced)
