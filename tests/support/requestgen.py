"""The request model's data and fit: requests and talk voiced, heard by the recognisers, learnt.

    python -m tests.support.requestgen hear [--per-room N] [--out tests/support/request-heard.tsv]
    python -m tests.support.requestgen fit [--data tests/support/request-heard.tsv]

``hear`` writes sentences in many shapes — requests with one to four places, edits, and talk that
names the room's places (statements, questions, places as where something is, people doing
things) — in the development rooms and three rooms of its own (never the held-out rooms, their
phrasings or voices), voices each with the development voices (espeak-ng, flite's kal16) at their
speeds, noise and reverberation, and has tiny.en and base hear each one with the room's names as
prompt. What they heard goes through the real extraction (names verified against the audio,
misheard relations tried), and the evidence the request model would weigh is written as one row:
the frozen data, committed. ``fit`` learns the model from it (src/mrpos/backend/data/request-model.json);
``tests/inference/test_requests.py`` fits it again and compares with the shipped file.

The rows of two rooms are the validation split: the thresholds are chosen on them (the model
itself never sees them), and the held-out corpus of bench/voice_pipeline.py judges the result.
"""

from __future__ import annotations

import argparse
import json
import random
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mrpos.backend.inference import requests
from mrpos.backend.inference.requests import Evidence, Thresholds

from . import phrasebook as pb
from .corpus import SRC

DATA = Path(__file__).with_name("request-heard.tsv")
MODEL = SRC / "backend" / "data" / requests.MODEL_FILE
VALIDATION_ROOMS = ("ward", "studio")
COLUMNS = ("id", "split", "room", "recogniser", "request", "pointed", "voice", "noise", "said", "heard", "places")

ROOMS = [
    *pb.DEV_ROOMS,
    pb.Room(
        "library",
        {
            "reading desk": (),
            "card catalog": ("catalogue",),
            "return slot": (),
            "atlas stand": (),
            "reference shelf": (),
            "study carrel": ("carrel",),
            "tissue box": (),
        },
    ),
    pb.Room(
        "gym",
        {
            "treadmill": (),
            "rowing machine": ("rower",),
            "squat rack": (),
            "water fountain": (),
            "locker": (),
            "yoga mat": ("mat",),
            "flower pot": (),
        },
    ),
    pb.Room(
        "studio",
        {
            "microphone": ("mic",),
            "mixing desk": ("mixer",),
            "drum kit": ("drums",),
            "speaker": (),
            "guitar amp": ("amp",),
            "sound booth": (),
            "water bottle": (),
        },
    ),
]

# Requests as people say them: {a}..{d} places in spoken order, {f} a filler or nothing.
REQUESTS = {
    1: [
        *pb.ADD_TEMPLATES["dev"][1],
        *[t for t in pb.COMMAND_SHAPES["dev"] if "{b}" not in t],
        "make one here facing the {a}",
        "an object here facing the {a}",
        "place a beacon facing the {a} please",
        "set one here looking toward the {a}",
        "put a goal here, facing the {a}",
        "{f} one here facing the {a}",
        "here facing the {a}",
        "facing the {a}",
        "toward the {a}",
        "a beacon facing the {a}",
        "create a goal facing the {a}",
        "make a point here that faces the {a}",
        "put one right here, {f} looking at the {a}",
        "one here, {f} the {a}",
        "the {a}",
        "{a} please",
        "place one here toward the {a} please",
        "add one facing the {a}",
        "I need one here facing the {a}",
        "can you make one here facing the {a}",
        "please put a marker here facing the {a}",
        "set a goal pointing at the {a}",
        "one here, turned to the {a}",
        "make a beacon, {f} facing the {a}",
        "go here facing the {a}",
        "stand here facing the {a}",
        "one here, looking toward the {a}",
        "a goal here that looks at the {a}",
        "point it at the {a}",
        "aim it at the {a}",
        "have it face the {a}",
        "this spot, facing the {a}",
        "make it face the {a}",
        "I'd like one here facing the {a}",
        "could you add one here toward the {a}",
        "set a beacon that points to the {a}",
    ],
    2: [
        *pb.ADD_TEMPLATES["dev"][2],
        "make two: the {a} and the {b}",
        "one facing the {a}, one facing the {b}",
        "the {a} and the {b}",
        "make one facing the {a} and another facing the {b}",
        "first one toward the {a}, second toward the {b}",
        "two beacons, facing the {a} and the {b}",
        "{a}, {b}",
        "one here looking at the {a}, {f} one here looking at the {b}",
        "this one the {a}, that one the {b}",
        "one to the {a} and one to the {b}",
    ],
    3: [
        *pb.ADD_TEMPLATES["dev"][3],
        "the {a}, the {b} and the {c}",
        "make three, facing the {a}, the {b} and the {c}",
        "one toward the {a}, one toward the {b}, one toward the {c}",
        "one facing the {a}, then the {b}, {f} then the {c}",
        "facing the {a}, the {b}, and the {c}",
    ],
    4: [
        "make four: the {a}, the {b}, the {c} and the {d}",
        "one facing the {a}, one facing the {b}, one facing the {c} and one facing the {d}",
    ],
}
EDITS = [
    *pb.EDIT_TEMPLATES["dev"],
    "now facing the {a}",
    "here instead, facing the {a}",
    "move this one so it faces the {a}",
    "put it here looking at the {a}",
    "turn it toward the {a}",
]
# Talk that names the room's places: none of it asks for a beacon.
TALK = [
    *pb.TALK_TEMPLATES["dev"],
    "the {a} is broken",
    "is the {a} on?",
    "who left the {a} open",
    "the {a} is over there",
    "I put my cup by the {a}",
    "the {a} was moved yesterday",
    "can you fix the {a}",
    "where is the {a}",
    "have you cleaned the {a}",
    "is anyone using the {a}",
    "the {a} is next to the {b}",
    "I was sitting at the {a}",
    "let's meet near the {a}",
    "the {a} smells funny",
    "my keys are on the {a}",
    "we should buy a new {a}",
    "the {a} makes a weird noise",
    "did someone turn on the {a}",
    "I love the new {a}",
    "there's a problem with the {a}",
    "he fell asleep on the {a}",
    "look at the {a}, it's so dirty",
    "is the {a} facing the {b}?",
    "why is the {a} here",
    "the {a} faces the {b}",
    "she turned toward the {a} and laughed",
    "they're looking at the {a}",
    "don't touch the {a}",
    "the {a} needs to be replaced",
    "move the {a} over here",
    "it's getting cold near the {a}",
    "I'm going to the {a}",
    "the {a} and the {b} are both dirty",
    "somebody took my chair from the {a}",
    "what's wrong with the {a}?",
    "I can't find the {a}",
    "we talked about the {a} yesterday",
    "the kids broke the {a}",
    "turn on the {a}",
    "can you bring me the {a}",
    "I'll put the {a} in the corner",
    "the {a} goes next to the {b}",
    "let's move the {a} later",
    "did you put the {a} back",
    "we need to clean the {a} and the {b}",
    "where should the {a} go",
    "I don't like the {a} there",
    "the {a} is facing the wrong way",
    "leave the {a} alone",
    "is that the new {a}",
    "the light on the {a} is blinking",
    "here's the {a} you asked for",
    "put your bag on the {a}",
    "look, the {a} is moving",
    "I'm looking for the {a}",
    "stop touching the {a}",
    "oh, the {a} again",
    "that {a} is so old",
    "the {a}, the {b}, everything is dusty",
    "remember to check the {a}",
    "have a look at the {a} later",
    "the robot bumped into the {a}",
    "send me a photo of the {a}",
]


@dataclass(frozen=True)
class Sentence:
    text: str
    places: list[str]  # places named, in spoken order
    request: bool
    mode: str


def sentences(room: pb.Room, rng: random.Random, per_room: int) -> list[Sentence]:
    names = list(room.labels)
    out = []
    fillers = pb.FILLERS["dev"]

    def fill(template: str, spoken: list[str]) -> str:
        text = template.format(**dict(zip("abcd", spoken, strict=False)), f=rng.choice(fillers))
        return " ".join(text.split()).strip(" ,")

    def say(p: str) -> str:
        aliases = room.labels[p]
        return rng.choice(aliases) if aliases and rng.random() < 0.3 else p

    for k in range(per_room):
        shape = k % 10
        if shape < 5:  # requests, one to four places
            n = rng.choice([1, 1, 1, 2, 2, 3, 4]) if shape else 1
            chosen = rng.sample(names, n)
            out.append(Sentence(fill(rng.choice(REQUESTS[n]), [say(p) for p in chosen]), chosen, True, "add"))
        elif shape == 5:
            [p] = rng.sample(names, 1)
            out.append(Sentence(fill(rng.choice(EDITS), [say(p)]), [p], True, "edit"))
        else:
            a, b = rng.sample(names, 2)
            template = rng.choice(TALK).replace("{w}", rng.choice(a.split()))
            out.append(Sentence(fill(template, [a, b]), [], False, rng.choice(["add", "add", "edit"])))
    return out


def hear(out: Path, per_room: int, seed: int) -> int:
    """Voices every sentence, has both recognisers hear it, and writes what extraction saw."""
    from mrpos.backend.inference.audio import Audio
    from mrpos.backend.inference.command import Command
    from mrpos.backend.inference.extract import VerifiedExtractor
    from mrpos.backend.inference.hearing import Hearing
    from mrpos.backend.inference.listen import stt_prompt
    from mrpos.backend.inference.models import Models
    from mrpos.backend.settings import Settings

    from . import speechgen
    from .corpus import Room as CorpusRoom

    settings = Settings(stt_second_model="base")
    models = Models(settings)
    recognisers = {"tiny.en": models.stt, "base": models.second_stt}
    wanted = [v.name for v in pb.VOICES["dev"]] + pb.OTHER_ENGINE_VOICES["dev"]
    voices = [v for v in wanted if speechgen.can_speak(v)]
    print(f"voices: {', '.join(voices)}", file=sys.stderr)
    rows = ["\t".join(COLUMNS)]
    extractor = VerifiedExtractor()
    for room in ROOMS:
        rng = random.Random(f"{seed}:{room.name}")
        nrng = np.random.default_rng(rng.getrandbits(32))
        spec = speechgen.layout(room, rng)
        aliases = {n: tuple(a) for n, a in spec["aliases"].items()}
        labels = CorpusRoom({n: tuple(p) for n, p in spec["labels"].items()}, aliases).label_states("requestgen")
        prompt = stt_prompt(labels)
        split = "val" if room.name in VALIDATION_ROOMS else "train"
        for k, s in enumerate(sentences(room, rng, per_room)):
            cmd = speechgen.Command(f"r{room.name[:5]}{k:03d}", s.mode, s.text, s.places, s.places, "request")
            x, how = speechgen.render(cmd, "dev", voices, rng, nrng)
            audio = Audio(x.astype(np.float32), 16_000, 1)
            pointed = len(s.places) if s.request else rng.choice([0, 1, 1, 1, 2])
            first = Hearing.of(models.stt, audio, prompt)
            for name, stt in recognisers.items():
                assert stt is not None
                hearing = first if stt is models.stt else first.heard_by(stt)
                got = extractor.extract(hearing.transcript, labels, Command(hearing).judge(), pointed or None)
                e = got.evidence
                if e is None:
                    continue  # no place named: nothing for the model to weigh
                rows.append(
                    "\t".join(
                        [
                            f"{cmd.id}-{name}",
                            split,
                            room.name,
                            name,
                            "1" if s.request else "0",
                            str(pointed),
                            how["voice"],
                            f"{how['noise']}@{how['snr_db']}",
                            s.text,
                            e.text,
                            json.dumps([list(p) for p in e.places]),
                        ]
                    )
                )
            print(f"{room.name} {k + 1}/{per_room}", file=sys.stderr, end="\r")
    out.write_text("\n".join(rows) + "\n")
    return len(rows) - 1


@dataclass(frozen=True)
class Row:
    split: str
    request: bool
    evidence: Evidence


def load(path: Path = DATA) -> list[Row]:
    lines = path.read_text().splitlines()
    assert tuple(lines[0].split("\t")) == COLUMNS, "unexpected columns"
    out = []
    for line in lines[1:]:
        v = dict(zip(COLUMNS, line.split("\t"), strict=True))
        places = tuple((int(a), int(b)) for a, b in json.loads(v["places"]))
        pointed = int(v["pointed"])
        out.append(Row(v["split"], v["request"] == "1", Evidence(v["heard"], places, pointed or None)))
    return out


# What the thresholds must hold on the validation split (among sentences the grammar took no
# place of, where the model decides): talk acted on, and asked about, at most these shares. The
# doubt (below it a request the grammar took is talk-like: asked about when held, left alone when
# overheard) is the highest of 0, 0.05, ..., 0.5 at most half the lowest score of a request of the
# validation split that the grammar took: a margin for sentences the choice never saw.
TALK_ACTED_HOLD = 0.05
TALK_ACTED_LISTENING = 0.0
TALK_ASKED_LISTENING = 0.05
# Overheard talk that acts costs far more than a question: acting on voice activity alone needs
# the model to be at least this sure (talk at most 1 in 10 of what acts), whatever the data allow.
ACT_LISTENING_AT_LEAST = 0.9


def choose_thresholds(model: requests.RequestModel, val: list[Row]) -> Thresholds:
    """The lowest thresholds whose talk shares on ``val`` stay within the targets above."""
    from mrpos.backend.inference import intent
    from mrpos.backend.inference.spans import Transcript

    taken = {id(r) for r in val if intent.judge(Transcript(r.evidence.text), list(r.evidence.places)).targets}
    undecided = [r for r in val if id(r) not in taken]
    talk = sorted((model.probability(r.evidence) for r in undecided if not r.request), reverse=True)
    # the grammar's requests: the doubt stays below every one of them
    lowest_request = min((model.probability(r.evidence) for r in val if id(r) in taken and r.request), default=0.0)
    doubt = max((t / 20 for t in range(11) if t / 20 <= lowest_request / 2), default=0.0)

    def lowest(share: float) -> float:
        """The lowest threshold that lets at most ``share`` of the talk through (never below 0.5)."""
        allowed = int(share * len(talk))
        above = talk[allowed] if allowed < len(talk) else 0.0  # the first talk that must stay below
        return round(max(0.5, above + 1e-6), 6)

    act_hold = lowest(TALK_ACTED_HOLD)
    act_listening = max(act_hold, lowest(TALK_ACTED_LISTENING), ACT_LISTENING_AT_LEAST)
    ask_listening = min(act_listening, lowest(TALK_ASKED_LISTENING))
    # held: what is surer than the listening question's threshold, but not sure enough to act, is asked too
    ask_hold = min(act_hold, ask_listening)
    return Thresholds(act_hold, ask_hold, act_listening, ask_listening, round(doubt, 6))


def fit(data: Path = DATA) -> requests.RequestModel:
    rows = load(data)
    train = [r for r in rows if r.split == "train"]
    val = [r for r in rows if r.split == "val"]
    provisional = requests.fit([(r.evidence, r.request) for r in train], Thresholds(1.0, 1.0, 1.0, 1.0))
    return requests.fit([(r.evidence, r.request) for r in train], choose_thresholds(provisional, val))


def meta(data: Path = DATA) -> dict:
    rows = load(data)
    return {
        "data": data.name,
        "rows": {s: sum(r.split == s for r in rows) for s in ("train", "val")},
        "made_by": "python -m tests.support.requestgen fit",
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    h = sub.add_parser("hear")
    h.add_argument("--out", type=Path, default=DATA)
    h.add_argument("--per-room", type=int, default=200)
    h.add_argument("--seed", type=int, default=3)
    f = sub.add_parser("fit")
    f.add_argument("--data", type=Path, default=DATA)
    f.add_argument("--out", type=Path, default=MODEL)
    args = ap.parse_args(argv)
    if args.what == "hear":
        n = hear(args.out, args.per_room, args.seed)
        print(f"{n} rows written to {args.out}")
    else:
        model = fit(args.data)
        args.out.write_text(model.to_json(meta(args.data)))
        print(f"{len(model.weights)} weights, thresholds {model.thresholds}, written to {args.out}")


if __name__ == "__main__":
    main()
