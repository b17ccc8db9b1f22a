"""A generated speech corpus in the format of ../shared/speech: espeak-ng (and mbrola) voices at
several speeds and pitches, noise of several colours and levels, reverberation, pointer traces
with their true beacon poses.

    python -m tests.support.speechgen OUT [--split dev|heldout] [--per-room N] [--seed S]

writes OUT/<split>-<room>/{manifest.tsv, room.json, pointer/<id>.json, <id>.wav}, one folder per
room, each readable by :func:`tests.support.corpus.load_set`. The same seed gives the same corpus.
mbrola voices are used only where espeak-ng can speak them (the mbrola package and its voices
installed); the others are skipped with a note.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import random
import shutil
import subprocess
import sys
import tempfile
import wave
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import phrasebook as pb

RATE = 16_000
LEAD_S, TAIL_S = 0.3, 0.4  # silence around the voice, as in the shared corpus


# --- audio ----------------------------------------------------------------------------------


def espeak(text: str, voice: str, wpm: int, pitch: int) -> np.ndarray:
    """``text`` spoken by espeak-ng, as float32 samples at 16 kHz."""
    return _samples(_run(["espeak-ng", "-v", voice, "-s", str(wpm), "-p", str(pitch), "--stdout", text]))


def speak(text: str, voice: str, wpm: int, pitch: int) -> np.ndarray:
    """``text`` spoken by ``voice``: an espeak-ng voice, ``flite:NAME`` or ``festival:VOICE``.

    Speed is given as words per minute; flite and festival take it as a stretch of their own
    durations (1.0 at about 165 wpm), and pitch (0-100, espeak's scale) as a mean F0 for flite.
    """
    engine, _, name = voice.partition(":")
    stretch = round(165 / wpm, 3)
    if engine == "flite":
        f0 = 80 + pitch  # Hz
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "x.wav"
            _run(
                [
                    "flite",
                    "-voice",
                    name,
                    "-t",
                    text,
                    "-o",
                    str(out),
                    "--setf",
                    f"duration_stretch={stretch}",
                    "--setf",
                    f"int_f0_target_mean={f0}",
                ]
            )
            return _samples(out.read_bytes())
    if engine == "festival":
        with tempfile.TemporaryDirectory() as tmp:
            src, out = Path(tmp) / "x.txt", Path(tmp) / "x.wav"
            src.write_text(text)
            _run(
                [
                    "text2wave",
                    "-eval",
                    f"({name})",
                    "-eval",
                    f"(Parameter.set 'Duration_Stretch {stretch})",
                    str(src),
                    "-o",
                    str(out),
                ]
            )
            return _samples(out.read_bytes())
    return espeak(text, voice, wpm, pitch)


def _run(cmd: list[str]) -> bytes:
    return subprocess.run(cmd, capture_output=True, check=True, timeout=60).stdout


def _samples(wav: bytes) -> np.ndarray:
    """A WAV file's samples as float32 at 16 kHz, silence trimmed."""
    with wave.open(io.BytesIO(wav)) as w:
        rate, raw = w.getframerate(), w.readframes(w.getnframes())
    x = np.frombuffer(raw, dtype="<i2").astype(np.float32) / 32768.0
    if rate != RATE:
        from faster_whisper.audio import decode_audio

        buf = io.BytesIO()
        with wave.open(buf, "wb") as w:
            w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
            w.writeframes(raw)
        buf.seek(0)
        x = decode_audio(buf, sampling_rate=RATE)
    return trim(x)


def trim(x: np.ndarray, floor: float = 1e-3) -> np.ndarray:
    loud = np.flatnonzero(np.abs(x) > floor)
    return x[loud[0] : loud[-1] + 1] if len(loud) else x


def can_speak(voice: str) -> bool:
    try:
        return len(speak("test", voice, 160, 50)) > RATE // 10
    except (subprocess.SubprocessError, OSError, wave.Error, EOFError):
        return False


def coloured_noise(n: int, colour: str, rng: np.random.Generator) -> np.ndarray:
    """White, pink (1/f) or brown (1/f^2) noise, unit RMS."""
    spectrum = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, 1 / RATE)
    f[0] = f[1]
    exponent = {"white": 0.0, "pink": 0.5, "brown": 1.0}[colour]
    x = np.fft.irfft(spectrum / f**exponent, n)
    return (x / (np.sqrt(np.mean(x**2)) + 1e-12)).astype(np.float32)


def hum(n: int, rng: np.random.Generator) -> np.ndarray:
    """Mains hum with harmonics over a fan's broadband rush, unit RMS."""
    t = np.arange(n) / RATE
    base = rng.choice([50.0, 60.0])
    x = sum(np.sin(2 * np.pi * base * k * t + rng.uniform(0, 6.3)) / k for k in range(1, 6))
    x = x + 0.5 * coloured_noise(n, "pink", rng)
    return (x / np.sqrt(np.mean(x**2))).astype(np.float32)


def babble(n: int, rng: np.random.Generator, voices: list[str]) -> np.ndarray:
    """Several people talking at once, none of them saying a command, unit RMS."""
    # other people's talk, some of it about places ("the table is broken again")
    about = [t.format(a="table", b="window", w="chess") for ts in pb.TALK_TEMPLATES.values() for t in ts]
    lines = pb.BACKGROUND["dev"] + pb.BACKGROUND["heldout"] + about
    x = np.zeros(n, dtype=np.float32)
    for _ in range(4):
        talk = np.concatenate(
            [
                speak(
                    str(rng.choice(lines)),
                    str(rng.choice(voices)),
                    int(rng.integers(140, 200)),
                    int(rng.integers(20, 80)),
                )
                for _ in range(3)
            ]
        )
        start = int(rng.integers(0, len(talk)))
        x += np.resize(np.roll(talk, -start), n)
    return (x / (np.sqrt(np.mean(x**2)) + 1e-12)).astype(np.float32)


def reverberate(x: np.ndarray, rt60: float, rng: np.random.Generator) -> np.ndarray:
    """Convolution with an exponentially decaying noise tail (a diffuse room of that RT60)."""
    if rt60 <= 0:
        return x
    n = int(rt60 * RATE)
    t = np.arange(n) / RATE
    tail = rng.standard_normal(n) * np.exp(-6.9 * t / rt60)  # -60 dB at rt60
    tail[: int(0.002 * RATE)] = 0.0
    rir = np.concatenate([[1.0], 0.4 * tail / np.sqrt(np.sum(tail**2))])
    size = len(x) + len(rir) - 1
    wet = np.fft.irfft(np.fft.rfft(x, size) * np.fft.rfft(rir, size), size)[: len(x) + n // 2]
    return wet.astype(np.float32)


def spoken(text: str, voice: str = "en-gb", wpm: int = 160) -> bytes:
    """``text`` said by ``voice`` (espeak-ng's, or ``flite:NAME`` / ``festival:VOICE``), as the 16 kHz
    WAV a headset sends (0.3 s of silence around it)."""
    x = speak(text, voice, wpm, 50)
    pad = np.zeros(int(0.3 * RATE), np.float32)
    return to_wav(np.concatenate([pad, x * 0.3 / max(1e-6, float(np.abs(x).max())), pad]))


def to_wav(x: np.ndarray) -> bytes:
    return pcm_wav((np.clip(x, -1, 1) * 32767).astype("<i2"))


def pcm_wav(pcm: np.ndarray, rate: int = RATE) -> bytes:
    """16-bit mono samples as a WAV file, sample for sample."""
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
        w.writeframes(pcm.astype("<i2").tobytes())
    return buf.getvalue()


# --- pointer traces ---------------------------------------------------------------------------


def floor_yaw_deg(at: tuple[float, float], target: tuple[float, float, float]) -> float:
    return math.degrees(math.atan2(target[0] - at[0], target[2] - at[1]))


def trace(spots: list[tuple[float, float]], voice_s: float, rng: random.Random, settled: bool = False) -> list[dict]:
    """Samples every 0.1 s over the voice: a transit to each spot, then a dwell with 2 cm jitter.

    ``settled``: the pointer starts within a few steps of the first spot, as a person who points
    and then speaks ("fridge", 0.6 s of voice, still rests on its spot).
    """
    n = max(1, int(voice_s / 0.1))
    per = n / len(spots)
    x, z = rng.uniform(-2, 2), rng.uniform(-2, 2)
    if settled:
        reach = 0.45 * max(1.0, per / 3) / 2.83  # a third of the first spot's samples in transit, at most
        x, z = spots[0][0] + x * reach, spots[0][1] + z * reach
    out = []
    for i in range(n):
        k = min(len(spots) - 1, int(i / per))
        sx, sz = spots[k]
        step = 0.45
        dx, dz = sx - x, sz - z
        dist = math.hypot(dx, dz)
        if dist > step:  # still on the way
            x, z = x + dx / dist * step, z + dz / dist * step
            px, pz = x, z
        else:
            x, z = sx, sz
            px, pz = sx + rng.gauss(0, 0.02), sz + rng.gauss(0, 0.02)
        out.append({"t": round(i * 0.1, 3), "x": round(px, 4), "y": 0.0, "z": round(pz, 4)})
    return out


def spread_spots(k: int, rng: random.Random) -> list[tuple[float, float]]:
    spots: list[tuple[float, float]] = []
    while len(spots) < k:
        p = (round(rng.uniform(-2.5, 2.5), 3), round(rng.uniform(-2.5, 2.5), 3))
        if all(math.hypot(p[0] - q[0], p[1] - q[1]) > 0.8 for q in spots):
            spots.append(p)
    return spots


# --- commands ---------------------------------------------------------------------------------


@dataclass
class Command:
    id: str
    mode: str
    text: str
    places: list[str]  # every place named, in spoken order, in the room or not
    labels: list[str]  # the names of the room's labels those places are (spoken order)
    kind: str  # add1/add2/add3/elsewhere/edit/keyword/background
    extra: dict = field(default_factory=dict)


def _say(label: str, aliases: tuple[str, ...], rng: random.Random) -> str:
    """How a person names the label: mostly its name, sometimes one of its aliases."""
    return rng.choice(aliases) if aliases and rng.random() < 0.4 else label


def _fill(template: str, spoken: list[str], split: str, rng: random.Random) -> str:
    # a template may have more slots than the command has places
    slots = dict(zip("abc", spoken, strict=False))
    text = template.format(**slots, f=rng.choice(pb.FILLERS[split]))
    return " ".join(text.split()).strip(" ,")


def commands(room: pb.Room, split: str, per_room: int, rng: random.Random) -> list[Command]:
    """A mix like a session's: mostly Add with one to three places, then the rest."""
    names = list(room.labels)
    elsewhere = [p for p in pb.ELSEWHERE if p not in room.labels]
    plan = (
        ["add1"] * 16
        + ["add2"] * 8
        + ["add3"] * 6
        + ["elsewhere"] * 6
        + ["edit"] * 6
        + ["keyword"] * 12
        + ["background"] * 7
    )
    kinds = [plan[i % len(plan)] for i in range(per_room)]
    out = []
    for i, kind in enumerate(kinds):
        cid = f"{split[0]}{room.name.replace(' ', '')[:6]}{i:03d}"
        if kind in ("add1", "add2", "add3", "elsewhere", "edit"):
            n = {"add1": 1, "add2": 2, "add3": 3, "edit": 1}.get(kind) or rng.choice([1, 2, 2, 3])
            chosen = rng.sample(names, n)
            if n >= 2 and rng.random() < 0.2:  # a place named twice
                chosen[-1] = chosen[0]
            places = list(chosen)
            if kind == "elsewhere":
                for j in rng.sample(range(n), rng.choice([1, n]) if n > 1 else 1):
                    places[j] = rng.choice(elsewhere)
            spoken = [_say(p, room.labels.get(p, ()), rng) for p in places]
            templates = pb.EDIT_TEMPLATES[split] if kind == "edit" else pb.ADD_TEMPLATES[split][n]
            mode = "edit" if kind == "edit" else "add"
            text = _fill(rng.choice(templates), spoken, split, rng)
            out.append(Command(cid, mode, text, places, [p for p in places if p in room.labels], kind))
        elif kind == "keyword":
            mode = rng.choice(["take", "go", "delete"])
            out.append(Command(cid, mode, rng.choice(pb.KEYWORD_TEMPLATES[split][mode]), [], [], kind))
        else:
            mode = rng.choice(["add", "add", "edit", "take", "go", "delete"])
            out.append(Command(cid, mode, rng.choice(pb.BACKGROUND[split]), [], [], kind))
    return out


def _word_of(name: str, rng: random.Random) -> str:
    """One word of a place's name, as talk might say it ("chess" of "chess board")."""
    return rng.choice(name.split())


def intent_commands(room: pb.Room, split: str, rng: random.Random) -> list[Command]:
    """Talk that names places (each talk shape once per mode it is said in) and commands in
    every shape of the split: what tells a request from talk about a place."""
    names = list(room.labels)
    out = []
    for k, template in enumerate(pb.TALK_TEMPLATES[split]):
        for mode in ("add", "edit", "delete"):
            a, b = rng.sample(names, 2)
            multi = [n for n in names if " " in n] or names
            text = _fill(template.replace("{w}", _word_of(rng.choice(multi), rng)), [a, b], split, rng)
            out.append(Command(f"{split[0]}talk{k:02d}{mode[:2]}", mode, text, [], [], "talk"))
    for k, template in enumerate(pb.COMMAND_SHAPES[split] * 2):
        n = 2 if "{b}" in template else 1
        chosen = rng.sample(names, n)
        spoken = [_say(p, room.labels.get(p, ()), rng) for p in chosen]
        mode = "edit" if n == 1 and rng.random() < 0.25 else "add"
        out.append(
            Command(f"{split[0]}cmd{k:02d}", mode, _fill(template, spoken, split, rng), chosen, chosen, f"add{n}")
        )
    return out


def near_misses(split: str, rng: random.Random) -> list[Command]:
    """Keyword-mode commands: each near miss twice, and each real keyword phrasing once."""
    out = []
    for mode, lines in pb.NEAR_MISSES[split].items():
        for k, line in enumerate(lines * 2):
            out.append(Command(f"{split[0]}near{mode[:2]}{k:02d}", mode, line, [], [], "background"))
        for k, line in enumerate(pb.KEYWORD_TEMPLATES[split][mode]):
            out.append(Command(f"{split[0]}near{mode[:2]}k{k}", mode, line, [], [], "keyword"))
    return out


def layout(room: pb.Room, rng: random.Random) -> dict:
    """The room's labels at random places around a 7 x 7 m floor, in the shared room.json format."""
    positions = {}
    for name in room.labels:
        angle = rng.uniform(-math.pi, math.pi)
        r = rng.uniform(2.5, 4.0)
        positions[name] = [
            round(r * math.sin(angle), 2),
            round(rng.uniform(0.0, 1.2), 2),
            round(r * math.cos(angle), 2),
        ]
    aliases = {name: list(a) for name, a in room.labels.items() if a}
    return {
        "frame": "image target, Unity axes (x right, y up, z forward), metres",
        "room": room.name,
        "labels": positions,
        "aliases": aliases,
    }


def render(cmd: Command, split: str, voices: list[str], rng: random.Random, nrng: np.random.Generator):
    voice = rng.choice(voices)
    wpm = rng.choice(pb.WPM[split])
    pitch = rng.randint(25, 75)
    speech = speak(cmd.text, voice, wpm, pitch)
    rt60 = rng.choice(pb.REVERB_RT60_S[split])
    speech = reverberate(speech, rt60, nrng)
    level = 10 ** (rng.uniform(-30, -18) / 20)  # speech RMS, dBFS
    speech = speech / (np.sqrt(np.mean(speech**2)) + 1e-12) * level
    x = np.concatenate([np.zeros(int(LEAD_S * RATE), np.float32), speech, np.zeros(int(TAIL_S * RATE), np.float32)])
    noise, snr = rng.choice(pb.NOISES[split]), None
    if noise is not None:
        snr = rng.choice(pb.SNR_DB[split])
        if noise == "hum":
            n = hum(len(x), nrng)
        elif noise == "babble":
            n = babble(len(x), nrng, voices)
        else:
            n = coloured_noise(len(x), noise, nrng)
        x = x + n * level / 10 ** (snr / 20)
    peak = np.max(np.abs(x))
    if peak > 0.99:
        x = x * 0.99 / peak
    return x, {"voice": voice, "wpm": wpm, "pitch": pitch, "rt60": rt60, "noise": noise or "none", "snr_db": snr}


def write_set(
    out: Path,
    room: pb.Room,
    split: str,
    per_room: int,
    seed: int,
    voices: list[str],
    near: bool = False,
    intent: bool = False,
) -> int:
    rng = random.Random(f"{seed}:{split}:{room.name}{':intent' if intent else ''}")
    nrng = np.random.default_rng(rng.getrandbits(32))
    folder = out / f"{split}-{'intent-' if intent else ''}{room.name.replace(' ', '')}"
    if folder.exists():
        shutil.rmtree(folder)
    (folder / "pointer").mkdir(parents=True)
    spec = layout(room, rng)
    (folder / "room.json").write_text(json.dumps(spec, indent=1))
    rows = ["id\twav\tmode\ttext\tlabels\tvoice\tkind\tnoise\tsnr_db\trt60\twpm"]
    if intent:
        cmds = intent_commands(room, split, rng)
    else:
        cmds = near_misses(split, rng) if near else commands(room, split, per_room, rng)
    for cmd in cmds:
        x, how = render(cmd, split, voices, rng, nrng)
        wav = f"{cmd.id}.wav"
        (folder / wav).write_bytes(to_wav(x))
        voice_s = len(x) / RATE - LEAD_S - TAIL_S
        k = max(1, len(cmd.places))
        spots = spread_spots(k, rng)
        truth = []
        # a command without places still gets one spot to point at
        for place, (sx, sz) in zip(cmd.places, spots, strict=False):
            target = spec["labels"].get(place)
            truth.append(
                {
                    "x": sx,
                    "y": 0.0,
                    "z": sz,
                    "label": place,
                    "yaw_deg": round(floor_yaw_deg((sx, sz), target), 3) if target else None,
                }
            )
        pointer = trace(spots, voice_s, rng, settled=intent)
        (folder / "pointer" / f"{cmd.id}.json").write_text(
            json.dumps(
                {
                    "id": cmd.id,
                    "wav": wav,
                    "mode": cmd.mode,
                    "text": cmd.text,
                    "labels": cmd.places,
                    "audio_s": round(len(x) / RATE, 3),
                    "pointer": pointer,
                    "truth": truth,
                    "kind": cmd.kind,
                    **how,
                }
            )
        )
        rows.append(
            "\t".join(
                str(v)
                for v in (
                    cmd.id,
                    wav,
                    cmd.mode,
                    cmd.text,
                    "|".join(cmd.labels),
                    how["voice"],
                    cmd.kind,
                    how["noise"],
                    how["snr_db"] if how["snr_db"] is not None else "",
                    how["rt60"],
                    how["wpm"],
                )
            )
        )
    (folder / "manifest.tsv").write_text("\n".join(rows) + "\n")
    return len(cmds)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--split", choices=["dev", "heldout"], action="append")
    ap.add_argument("--per-room", type=int, default=61)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--near-misses-only", action="store_true", help="only the keyword near-miss set")
    ap.add_argument(
        "--intent-only",
        action="store_true",
        help="only the sets of talk naming places and of commands in many shapes (espeak-ng, flite, festival)",
    )
    args = ap.parse_args(argv)
    for split in args.split or ["dev", "heldout"]:
        wanted = [v.name for v in pb.VOICES[split]] + (pb.OTHER_ENGINE_VOICES[split] if args.intent_only else [])
        voices = [v for v in wanted if can_speak(v)]
        missing = [v for v in wanted if v not in voices]
        if missing:
            print(f"{split}: skipping voices espeak-ng cannot speak here: {', '.join(missing)}", file=sys.stderr)
        rooms = pb.DEV_ROOMS if split == "dev" else pb.HELDOUT_ROOMS
        if args.intent_only:
            total = sum(write_set(args.out, room, split, 0, args.seed, voices, intent=True) for room in rooms)
            print(f"{split}: {total} talk and commands in {len(rooms)} rooms, voices {', '.join(voices)}")
            continue
        written = [] if args.near_misses_only else rooms
        total = sum(write_set(args.out, room, split, args.per_room, args.seed, voices) for room in written)
        # keyword near misses ("no" in go mode) in a set of their own, said in a room of the split
        total += write_set(args.out, pb.Room("nearmiss", rooms[0].labels), split, 0, args.seed, voices, near=True)
        print(f"{split}: {total} commands in {len(written)} rooms and a near-miss set, voices {', '.join(voices)}")


if __name__ == "__main__":
    main()
