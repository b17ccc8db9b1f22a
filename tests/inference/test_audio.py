import io
import shutil
import subprocess
import wave

import numpy as np
import pytest

from mrpos.backend.domain.errors import InvalidInput
from mrpos.backend.inference.audio import SAMPLE_RATE, UnsupportedAudio, decode_wav
from tests.support.corpus import SPEECH


def wav_bytes(samples: np.ndarray, rate: int, channels: int = 1, width: int = 2) -> bytes:
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        dtype = {1: np.uint8, 2: "<i2", 4: "<i4"}[width]
        scale = {1: 127, 2: 32767, 4: 2**31 - 1}[width]
        data = samples * scale + (128 if width == 1 else 0)
        w.writeframes(data.astype(dtype).tobytes())
    return buf.getvalue()


def tone(seconds: float, rate: int, hz: float = 440.0) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return 0.5 * np.sin(2 * np.pi * hz * t)


def test_16k_mono_pcm16_is_read_as_is():
    a = decode_wav((SPEECH / "u01_enus.wav").read_bytes(), 30)
    assert a.source_rate == SAMPLE_RATE and a.samples.dtype == np.float32
    assert a.seconds == pytest.approx(3.733, abs=0.01) and np.abs(a.samples).max() <= 1.0


@pytest.mark.parametrize("rate, channels, width", [(44100, 2, 2), (22050, 1, 2), (8000, 1, 1), (48000, 1, 4)])
def test_other_rates_channels_and_widths_are_converted_to_16k_mono(rate, channels, width):
    x = tone(1.0, rate)
    if channels == 2:
        x = np.stack([x, x], axis=1).reshape(-1)
    a = decode_wav(wav_bytes(x, rate, channels, width), 30)
    assert a.source_rate == rate and a.source_channels == channels
    assert a.seconds == pytest.approx(1.0, abs=0.02)
    # the 440 Hz tone survives resampling: its spectrum peaks where it should
    spectrum = np.abs(np.fft.rfft(a.samples))
    assert np.argmax(spectrum) * SAMPLE_RATE / len(a.samples) == pytest.approx(440, abs=5)


@pytest.mark.skipif(
    shutil.which("espeak-ng") is None, reason="ops/setup.sh installs espeak-ng; without it this case has no input"
)
def test_espeak_output_at_22050_hz_is_accepted(tmp_path):
    out = tmp_path / "go.wav"
    subprocess.run(["espeak-ng", "-w", str(out), "go to the chair"], check=True)
    a = decode_wav(out.read_bytes(), 30)
    assert a.source_rate == 22050 and a.seconds > 0.5


@pytest.mark.parametrize(
    "data, kind",
    [
        (b"", UnsupportedAudio),
        (b"ID3\x03\x00" + b"\x00" * 100, UnsupportedAudio),  # an MP3
        (b"RIFF\x24\x00\x00\x00WAVEfmt ", UnsupportedAudio),  # truncated header
    ],
)
def test_non_wav_is_refused(data, kind):
    with pytest.raises(kind):
        decode_wav(data, 30)


def test_empty_too_short_and_too_long_audio_are_refused():
    with pytest.raises(InvalidInput, match="empty"):
        decode_wav(wav_bytes(np.zeros(0), 16000), 30)
    with pytest.raises(InvalidInput, match="too short"):
        decode_wav(wav_bytes(tone(0.05, 16000), 16000), 30)
    with pytest.raises(InvalidInput, match="at most 2 s"):
        decode_wav(wav_bytes(tone(2.5, 16000), 16000), 2)


def riff(tag: int, samples: np.ndarray, rate: int, channels: int, bits: int, extensible_of: int | None = None) -> bytes:
    """A WAV that the standard library's wave cannot write: IEEE float, or WAVE_FORMAT_EXTENSIBLE."""
    import struct

    if tag == 3 or extensible_of == 3:
        body = samples.astype("<f4" if bits == 32 else "<f8").tobytes()
    elif bits == 24:
        ints = (samples * (2**23 - 1)).astype("<i4")
        body = b"".join(int(v).to_bytes(4, "little", signed=True)[:3] for v in ints)
    else:
        body = (samples * (2**31 - 1)).astype("<i4").tobytes()
    block = channels * bits // 8
    fmt = struct.pack("<HHIIHH", tag, channels, rate, rate * block, block, bits)
    if tag == 0xFFFE:  # cbSize, valid bits, channel mask, the sub-format GUID (its first two bytes: the tag)
        guid = struct.pack("<H", extensible_of) + bytes.fromhex("000000001000800000aa00389b71")
        fmt += struct.pack("<HHI", 22, bits, 0x4 if channels == 1 else 0x3) + guid
    chunks = b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(body)) + body
    return b"RIFF" + struct.pack("<I", 4 + len(chunks)) + b"WAVE" + chunks


@pytest.mark.parametrize(
    "tag, rate, channels, bits, sub",
    [
        (3, 48000, 1, 32, None),  # float32, what browsers' and many recorders' WAVs are
        (3, 44100, 2, 32, None),
        (3, 16000, 1, 64, None),
        (0xFFFE, 48000, 1, 24, 1),  # extensible 24-bit PCM
        (0xFFFE, 44100, 2, 32, 3),  # extensible float
        (0xFFFE, 16000, 1, 32, 1),
    ],
)
def test_float_and_extensible_wavs_are_decoded(tag, rate, channels, bits, sub):
    x = tone(1.0, rate)
    if channels == 2:
        x = np.stack([x, x], axis=1).reshape(-1)
    a = decode_wav(riff(tag, x, rate, channels, bits, sub), 30)
    assert a.source_rate == rate and a.source_channels == channels
    assert a.seconds == pytest.approx(1.0, abs=0.02)
    spectrum = np.abs(np.fft.rfft(a.samples))
    assert np.argmax(spectrum) * SAMPLE_RATE / len(a.samples) == pytest.approx(440, abs=5)
    with pytest.raises(InvalidInput, match="at most 0.5 s"):
        decode_wav(riff(tag, x, rate, channels, bits, sub), 0.5)


def test_a_wav_of_what_is_not_audio_is_still_refused():
    junk = riff(3, np.zeros(100), 16000, 1, 32)
    junk = junk[:20] + (0x55).to_bytes(2, "little") + junk[22:]  # format tag: MPEG layer 3 inside a WAV
    with pytest.raises(UnsupportedAudio):
        decode_wav(junk, 30)
    broken = riff(3, tone(1.0, 16000), 16000, 1, 32)[:60] + b"\xff" * 10  # float header, no real data
    with pytest.raises(InvalidInput):
        decode_wav(broken, 30)


def test_a_start_followed_only_by_silence_stands_for_the_whole():
    from mrpos.backend.inference.audio import MAX_CLOSING_SILENCE_S, Audio, only_silence_after

    said = decode_wav((SPEECH / "u01_enus.wav").read_bytes(), 30)
    hush = np.random.default_rng(1).normal(0, 1e-3, int(0.4 * SAMPLE_RATE)).astype(np.float32)

    def audio(*parts: np.ndarray) -> Audio:
        return Audio(np.concatenate(parts).astype(np.float32), SAMPLE_RATE, 1)

    assert only_silence_after(said, audio(said.samples))
    assert only_silence_after(said, audio(said.samples, hush))
    # speech after the start: the second half of the command, or another word
    half = Audio(said.samples[: len(said.samples) // 2], SAMPLE_RATE, 1)
    assert not only_silence_after(half, said)
    assert not only_silence_after(said, audio(said.samples, said.samples))
    # not the same start, sample for sample; longer than a closing silence; nothing heard at all
    altered = said.samples.copy()
    altered[100] += 1e-3
    assert not only_silence_after(said, audio(altered, hush))
    long_hush = np.zeros(int((MAX_CLOSING_SILENCE_S + 0.1) * SAMPLE_RATE), np.float32)
    assert not only_silence_after(said, audio(said.samples, long_hush))
    assert not only_silence_after(audio(said.samples[:0]), said)
