"""Spoken-command sets in the format of ../shared/speech: a manifest, a room, pointer traces."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from mrpos.backend.domain.geometry import Vec3
from mrpos.backend.domain.state import LabelState

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "src" / "mrpos"  # the packages: backend, daemon, migrations
SHARED = REPO.parent / "shared"
SPEECH = SHARED / "speech"
SPEECH_ROOM2 = SHARED / "speech-room2"


@dataclass
class Utterance:
    id: str
    wav: Path
    mode: str
    text: str
    labels: list[str]  # every place named, in spoken order; those not in the room create nothing
    voice: str
    pointer: list[dict]
    truth: list[dict]
    meta: dict = field(default_factory=dict)  # generated sets: kind, noise, snr_db, rt60, wpm

    def expected(self, room: Room) -> list[str]:
        """The labels the command must produce: the named places the room has, in spoken order."""
        return [x for x in self.labels if x in room.labels]


@dataclass(frozen=True)
class Room:
    labels: dict[str, tuple[float, float, float]]
    aliases: dict[str, tuple[str, ...]]

    def label_states(self, created_by: str = "corpus") -> list[LabelState]:
        """The room as the domain's label states (ids = names), for code that reads labels directly."""
        return [
            LabelState(
                id=n,
                name=n,
                aliases=tuple(self.aliases.get(n, ())),
                position=Vec3(*p),
                version=1,
                deleted=False,
                created_by=created_by,
                created_seq=1,
                updated_seq=1,
                created_at="",
                updated_at="",
            )
            for n, p in self.labels.items()
        ]

    def label_bodies(self) -> list[dict]:
        """The room as POST /v1/labels bodies."""
        return [
            {"name": n, "position": dict(zip("xyz", p, strict=True)), "aliases": list(self.aliases.get(n, ()))}
            for n, p in self.labels.items()
        ]


@dataclass
class SpeechSet:
    name: str
    folder: Path
    room: Room
    utterances: list[Utterance]


@lru_cache(maxsize=64)
def load_set(folder: Path, name: str | None = None) -> SpeechSet:
    spec = json.loads((folder / "room.json").read_text())
    room = Room(
        {n: tuple(p) for n, p in spec["labels"].items()}, {n: tuple(a) for n, a in spec.get("aliases", {}).items()}
    )
    out = []
    with open(folder / "manifest.tsv") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            trace = json.loads((folder / "pointer" / f"{row['id']}.json").read_text())
            places = trace.get("labels")
            if places is None:  # the first shared set lists only the room's labels
                places = [x for x in row["labels"].split("|") if x]
            meta = {k: trace[k] for k in ("kind", "noise", "snr_db", "rt60", "wpm") if k in trace}
            out.append(
                Utterance(
                    row["id"],
                    folder / row["wav"],
                    row["mode"],
                    row["text"],
                    places,
                    row["voice"],
                    trace["pointer"],
                    trace["truth"],
                    meta,
                )
            )
    return SpeechSet(name or folder.name, folder, room, out)


def generated_sets(root: Path, split: str) -> list[SpeechSet]:
    """The sets tests.support.speechgen wrote under ``root`` for ``split`` (one per room)."""
    return [load_set(d) for d in sorted(root.glob(f"{split}-*")) if (d / "manifest.tsv").exists()]


def utterances() -> list[Utterance]:
    """The shared corpus: spoken commands with their pointer traces and true beacon poses."""
    return load_set(SPEECH).utterances


def utterance(uid: str) -> Utterance:
    return next(u for u in utterances() if u.id == uid)
