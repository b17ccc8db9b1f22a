"""Only commands act, on text alone: the generated corpus's talk and command shapes, every room of
each split with every filler, read by the intent grammar (src/mrpos/backend/inference/intent.py) with the
names written out. What the audio adds or loses is bench/voice_pipeline.py's; this isolates the
understanding. Held-out sentences are counted, never printed.

Run: .venv/bin/python bench/intent_text.py
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, table  # noqa: E402

from mrpos.backend.inference import intent  # noqa: E402
from mrpos.backend.inference.extract import forms_of  # noqa: E402
from mrpos.backend.inference.spans import Transcript, exact_mentions  # noqa: E402
from tests.support import phrasebook as pb  # noqa: E402
from tests.support.corpus import Room  # noqa: E402


def read(text: str, room: pb.Room) -> list[str]:
    labels = Room({n: (0.0, 0.0, 0.0) for n in room.labels}, dict(room.labels)).label_states("bench")
    t = Transcript(text)
    found = exact_mentions(t, forms_of(labels))
    reading = intent.judge(t, [(i, j) for i, j, _ in found])
    names = {label.id: label.name for label in labels}
    return [names[found[k][2].label_id] for k in reading.targets]


def count(split: str) -> dict[str, int]:
    rooms = pb.DEV_ROOMS if split == "dev" else pb.HELDOUT_ROOMS
    c = dict.fromkeys(("talk", "talk_acted", "cmd", "cmd_ok", "cmd_none"), 0)
    for room in rooms:
        names = list(room.labels)
        for k, template in enumerate(pb.TALK_TEMPLATES[split]):
            for n in range(len(names)):
                a, b = names[n], names[(n + k + 1) % len(names)]
                for word in {w for name in names for w in name.split()} if "{w}" in template else {""}:
                    c["talk"] += 1
                    c["talk_acted"] += bool(read(template.format(a=a, b=b, w=word), room))
        shapes = [*pb.COMMAND_SHAPES[split], *pb.EDIT_TEMPLATES[split]]
        shapes += [t for n in (1, 2, 3) for t in pb.ADD_TEMPLATES[split][n]]
        for template in shapes:
            for n in range(len(names)):
                a, b, c3 = names[n], names[(n + 3) % len(names)], names[(n + 5) % len(names)]
                spoken = [a, b, c3][: 1 + ("{b}" in template) + ("{c}" in template)]
                for filler in pb.FILLERS[split]:
                    for say in {(a, b), *((x, b) for x in room.labels[a])}:
                        text = " ".join(template.format(a=say[0], b=say[1], c=c3, f=filler).split()).strip(" ,")
                        got = read(text, room)
                        c["cmd"] += 1
                        c["cmd_ok"] += got == spoken
                        c["cmd_none"] += not got
    return c


def main() -> None:
    cols = {split: count(split) for split in ("dev", "heldout")}
    rows = [
        ("talk naming places: made a beacon (must be 0)", *(f"{c['talk_acted']}/{c['talk']}" for c in cols.values())),
        (
            "commands: exactly their places",
            *(f"{c['cmd_ok']}/{c['cmd']} = {100 * c['cmd_ok'] / c['cmd']:.1f} %" for c in cols.values()),
        ),
        ("commands: nothing taken (asked again)", *(str(c["cmd_none"]) for c in cols.values())),
    ]
    print(table([("text alone, every room and filler", *cols), *rows], f"Intent on text ({machine()})"))


if __name__ == "__main__":
    main()
