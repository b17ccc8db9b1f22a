"""The web page's shortest-command cut-off (clients/web/src/vad.ts, minS), measured: the voiced
length the page's own VAD finds in the shared recordings, in generated one-word commands ("go",
"take", "delete" in every development and held-out voice and speed, noise and reverberation
mixed in), and in clicks and taps that must still be dropped.

Run: .venv/bin/python bench/vad_cutoff.py   (needs clients/web/node_modules: bash ops/setup.sh)
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine  # noqa: E402

from tests.support import phrasebook as pb  # noqa: E402
from tests.support import speechgen as sg  # noqa: E402

KEYWORDS = ("go", "take", "delete")
SHARED = ROOT.parent / "shared"


def keywords(out: Path, split: str, rng: random.Random, nrng: np.random.Generator) -> int:
    voices = [v.name for v in pb.VOICES[split] if sg.can_speak(v.name)] + pb.OTHER_ENGINE_VOICES[split]
    n = 0
    for voice in voices:
        for wpm in pb.WPM[split]:
            for word in KEYWORDS:
                x = sg.speak(word, voice, wpm, rng.randint(25, 75))
                x = sg.reverberate(x, rng.choice(pb.REVERB_RT60_S[split]), nrng)
                level = 10 ** (rng.uniform(-30, -18) / 20)
                x = x / (np.sqrt(np.mean(x**2)) + 1e-12) * level
                x = np.concatenate(
                    [np.zeros(int(0.5 * sg.RATE), np.float32), x, np.zeros(int(1.0 * sg.RATE), np.float32)]
                )
                noise = rng.choice([c for c in pb.NOISES[split] if c in ("pink", "white", "brown")] + [None])
                if noise:
                    x = x + sg.coloured_noise(len(x), noise, nrng) * level / 10 ** (rng.choice(pb.SNR_DB[split]) / 20)
                (out / f"{split}-{n:04d}.wav").write_bytes(sg.to_wav(np.clip(x, -0.99, 0.99)))
                n += 1
    return n


def clicks(out: Path, nrng: np.random.Generator) -> int:
    """Taps on a desk or headset, 10-80 ms, loud: decaying noise bursts."""
    n = 0
    for ms in (10, 20, 30, 40, 50, 60, 70, 80):
        for level_db in (-30, -20, -10):
            k = int(ms / 1000 * sg.RATE)
            burst = nrng.standard_normal(k) * np.exp(-np.arange(k) / (k / 3)) * 10 ** (level_db / 20)
            x = np.concatenate([np.zeros(int(0.5 * sg.RATE)), burst, np.zeros(sg.RATE)]).astype(np.float32)
            (out / f"click-{n:03d}.wav").write_bytes(sg.to_wav(x))
            n += 1
    return n


def main() -> None:
    rng, nrng = random.Random(7), np.random.default_rng(7)
    with tempfile.TemporaryDirectory() as tmp:
        sets = []
        for name in ("speech", "speech-room2"):
            if (SHARED / name).is_dir():
                sets.append(f"shared {name}={SHARED / name}=kept (every command)")
        for split in ("dev", "heldout"):
            d = Path(tmp) / f"kw-{split}"
            d.mkdir()
            n = keywords(d, split, rng, nrng)
            sets.append(f"generated go/take/delete, {split} voices ({n})={d}=kept")
        d = Path(tmp) / "clicks"
        d.mkdir()
        clicks(d, nrng)
        sets.append(f"clicks and taps 10-80 ms={d}=dropped")
        env = {**os.environ, "MRPOS_VAD_SETS": ";".join(sets)}
        r = subprocess.run(
            ["npx", "vitest", "run", "--config", "vitest.perf.config.ts", "perf/vad-cutoff.perf.ts"],
            cwd=ROOT / "clients" / "web",
            env=env,
            capture_output=True,
            text=True,
        )
        report = r.stdout + r.stderr
        table = [ln for ln in report.splitlines() if ln.startswith("|") or ln.startswith("VAD")]
        print(f"machine: {machine()}")
        print("\n".join(table) if table else report[-4000:])


if __name__ == "__main__":
    main()
