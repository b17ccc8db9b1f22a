"""The request model's data and fit: requests and talk voiced, heard by the recognisers, learnt.

    python -m tests.support.requestgen hear [--per-room N] [--out tests/support/request-heard.tsv]
    python -m tests.support.requestgen fit [--data tests/support/request-heard.tsv]
    python -m tests.support.requestgen tune [--data tests/support/request-heard.tsv]
    python -m tests.support.requestgen cv [--without s: ...]

``hear`` writes sentences in many shapes — requests with one to four places, edits, and talk that
names the room's places (statements, questions, places as where something is, people doing
things) — in the development rooms and three rooms of its own (never the held-out rooms, their
phrasings or voices), voices each with the development voices (espeak-ng, flite's kal16) at their
speeds, noise and reverberation, and has tiny.en and base hear each one with the room's names as
prompt. What they heard goes through the real extraction (names verified against the audio,
misheard relations tried), and the evidence the request model would weigh is written as one row
(with the audio's support for the best misheard relation not put in): the frozen data,
committed. ``fit`` learns the model from it (src/mrpos/backend/data/request-model.json);
``tests/inference/test_requests.py`` fits it again and compares with the shipped file.

The rows of two rooms are the validation split: the thresholds are chosen on them (the model
itself never sees them), and the held-out corpus of bench/voice_pipeline.py judges the result.
Every fifth phrasing of each list, and its sentence shape, is said only in those two rooms:
``tune`` picks the model's prior (``requests.L2``) by how well it weighs those, so that it is
chosen for phrasings nobody wrote into training, as a new user's will be.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import re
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
PER_ROOM, SEED = 300, 3  # what made the frozen data
COLUMNS = (
    "id",
    "split",
    "room",
    "recogniser",
    "request",
    "pointed",
    "voice",
    "noise",
    "phrasing",
    "said",
    "heard",
    "places",
    "relation",  # nats (Evidence.relation); empty: no misheard relation was tried
)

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
        "drop a beacon here facing the {a}",
        "mark this spot, facing the {a}",
        "new beacon here toward the {a}",
        "the robot should stop here facing the {a}",
        "I want the robot here, looking at the {a}",
        "can we have one here facing the {a}",
        "let's put one here facing the {a}",
        "would you place one facing the {a}",
        "make a waypoint here facing the {a}",
        "add a waypoint that looks toward the {a}",
        "one more here, facing the {a}",
        "another one here toward the {a}",
        "here please, facing the {a}",
        "right here, looking at the {a}",
        "this spot facing the {a}, thanks",
        "put a pin here facing the {a}",
        "a marker here pointing toward the {a}",
        "make one here, it should face the {a}",
        "one here so that it faces the {a}",
        "beacon here, the {a}",
        "over here facing the {a}",
        "there, facing the {a}",
        "place it there looking at the {a}",
        "make one that looks at the {a}",
        "facing toward the {a}",
        "looking at the {a}",
        "pointing at the {a}",
        "towards the {a} please",
        "{f} {f} one here, facing the {a}",
        "put a beacon here, {f} facing, {f} the {a}",
        "make one here facing the, {f} the {a}",
        "now one here facing the {a}",
        "let me put one here, facing the {a}",
        "set a target here facing the {a}",
        "target here, looking at the {a}",
        "a spot here facing the {a}, please",
        "one, facing the {a}",
        "create one here, towards the {a}",
        "I'd like a beacon here that faces the {a}",
        "we need one here facing the {a}",
        "a goal for the {a}",
        "put one down here, turned toward the {a}",
        "one here and have it look at the {a}",
        "the robot goes here, facing the {a}",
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
        "two here: one facing the {a}, one facing the {b}",
        "one looking at the {a}, another looking at the {b}",
        "the {a}, then the {b}",
        "{a} and {b}",
        "facing the {a} and facing the {b}",
        "make one toward the {a}, and one toward the {b}",
        "put two, facing the {a} and then the {b}",
        "first facing the {a}, second facing the {b}",
        "here the {a}, {f} and here the {b}",
        "one for the {a} and one for the {b}",
        "a beacon toward the {a}, then a beacon toward the {b}",
        "two goals, the {a} first and then the {b}",
    ],
    3: [
        *pb.ADD_TEMPLATES["dev"][3],
        "the {a}, the {b} and the {c}",
        "make three, facing the {a}, the {b} and the {c}",
        "one toward the {a}, one toward the {b}, one toward the {c}",
        "one facing the {a}, then the {b}, {f} then the {c}",
        "facing the {a}, the {b}, and the {c}",
        "{a}, {b}, {c}",
        "the {a}, then the {b}, then the {c}",
        "three beacons: {a}, {b}, {c}",
        "one for the {a}, one for the {b}, one for the {c}",
        "facing the {a}, then facing the {b}, then facing the {c}",
        "make one facing the {a}, another facing the {b}, and a third facing the {c}",
        "first the {a}, {f} next the {b}, and last the {c}",
        "three here, looking at the {a}, the {b} and the {c}",
    ],
    4: [
        "make four: the {a}, the {b}, the {c} and the {d}",
        "one facing the {a}, one facing the {b}, one facing the {c} and one facing the {d}",
        "four beacons: the {a}, the {b}, the {c}, the {d}",
        "the {a}, the {b}, the {c} and the {d}",
        "one toward the {a}, one toward the {b}, one toward the {c}, one toward the {d}",
        "{a}, {b}, {c} and {d}",
        "first the {a}, then the {b}, then the {c}, then the {d}",
        "four of them, facing the {a}, the {b}, the {c} and the {d}",
    ],
}
EDITS = [
    *pb.EDIT_TEMPLATES["dev"],
    "now facing the {a}",
    "here instead, facing the {a}",
    "move this one so it faces the {a}",
    "put it here looking at the {a}",
    "turn it toward the {a}",
    "move this here facing the {a}",
    "change it to face the {a}",
    "move that one here, toward the {a}",
    "this one should face the {a}",
    "make it look at the {a} instead",
    "put this one over here, facing the {a}",
    "rotate it to the {a}",
    "shift it here, looking at the {a}",
    "{f} no, facing the {a}",
    "actually make it face the {a}",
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
    "{f} the {a} is really old",
    "I think the {a} is over by the {b}",
    "we're out of paper near the {a}",
    "the {a} was here before",
    "oh no, the {a} fell over",
    "could you hand me the {a}",
    "wow, look at that {a}",
    "the {a} is facing the window",
    "I'll be at the {a} if you need me",
    "tell me when the {a} is free",
    "somebody's standing by the {a}",
    "maybe we should paint the {a}",
    "the {a} belongs to the lab next door",
    "I walked past the {a} this morning",
    "it's right next to the {a}",
    "was the {a} always there?",
    "put the {a} away please",
    "make sure the {a} is off",
    "one of us should check the {a}",
    "the one near the {a} is mine",
    "here, take the {a}",
    "I sat facing the {a} all day",
    "the {a} faces north",
    "we moved the {a} to face the {b}",
    "the {a} here is nicer than the {b}",
    "one of the {a} legs is loose",
    "how much did the {a} cost",
    "the {a} and the {b}, that's all we have",
    "go and ask her about the {a}",
    "the cat sleeps on the {a}",
    "I'm standing right here by the {a}",
    "we were waiting by the {a} for ages",
    "they stood next to the {a} and talked",
    "he parked his bike next to the {a}",
    "I usually stand near the {a}",
    "go and ask whoever is by the {a}",
    "stop leaning on the {a}",
    "she stays by the {a} most days",
    "wait, is that the {a}?",
]


# Words people put around what they say, requests and talk alike: the development split's and more
# of our own (never the held-out split's), so that a filler is no evidence either way.
FILLERS = [*pb.FILLERS["dev"], "like,", "alright,", "now,", "actually,", "erm,", "oh,", "yeah,", "hey,", "and"]
ENDINGS = ["please", "thanks", "thank you", "okay?", "now"]
# Every fifth phrasing of each list is kept out of training: only the validation rooms say it, so
# the thresholds are chosen, and the model judged, on sentences it has never seen the shape of.
UNSEEN_EVERY = 5


def unseen(k: int) -> bool:
    return k % UNSEEN_EVERY == UNSEEN_EVERY - 1


@dataclass(frozen=True)
class Sentence:
    text: str
    places: list[str]  # places named, in spoken order
    request: bool
    mode: str
    phrasing: str  # "seen" (a shape training has) or "unseen" (one only validation says)
    shape: str  # the phrasing it was made from, e.g. "face the {a}"


def sentences(room: pb.Room, rng: random.Random, per_room: int, validation: bool) -> list[Sentence]:
    names = list(room.labels)
    out = []

    def pick(templates: list[str]) -> tuple[str, str]:
        allowed = [
            (t, "unseen" if unseen(k) else "seen") for k, t in enumerate(templates) if validation or not unseen(k)
        ]
        return rng.choice(allowed)

    def fill(template: str, spoken: list[str]) -> str:
        slots = dict(zip("abcd", spoken, strict=False))
        text = re.sub(r"\{f\}", lambda _: rng.choice(FILLERS), template).format(**slots)
        if rng.random() < 0.2:
            text = f"{rng.choice(FILLERS)} {text}"
        if rng.random() < 0.15:
            text = f"{text.rstrip('?')}, {rng.choice(ENDINGS)}"
        return " ".join(text.split()).strip(" ,")

    def say(p: str) -> str:
        aliases = room.labels[p]
        return rng.choice(aliases) if aliases and rng.random() < 0.3 else p

    for k in range(per_room):
        shape = k % 10
        if shape < 5:  # requests, one to four places
            n = rng.choice([1, 1, 1, 2, 2, 3, 4]) if shape else 1
            chosen = rng.sample(names, n)
            template, phrasing = pick(REQUESTS[n])
            out.append(Sentence(fill(template, [say(p) for p in chosen]), chosen, True, "add", phrasing, template))
        elif shape == 5:
            [p] = rng.sample(names, 1)
            template, phrasing = pick(EDITS)
            out.append(Sentence(fill(template, [say(p)]), [p], True, "edit", phrasing, template))
        else:
            a, b = rng.sample(names, 2)
            made_from, phrasing = pick(TALK)
            template = made_from.replace("{w}", rng.choice(a.split()))
            text = fill(template, [a, b])
            out.append(Sentence(text, [], False, rng.choice(["add", "add", "edit"]), phrasing, made_from))
    return out


def hear(out: Path, per_room: int, seed: int, jobs: int = 1) -> int:
    """Voices every sentence, has both recognisers hear it, and writes what extraction saw (rooms
    shared among ``jobs`` processes; each room draws from its own seed, so the rows do not depend
    on how many)."""
    from concurrent.futures import ProcessPoolExecutor

    work = [(room, per_room, seed) for room in ROOMS]
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            parts = list(pool.map(_hear_room, *zip(*work, strict=True)))
    else:
        parts = [_hear_room(*w) for w in work]
    rows = ["\t".join(COLUMNS), *(row for part in parts for row in part)]
    out.write_text("\n".join(rows) + "\n")
    return len(rows) - 1


def _drawn(room: pb.Room, per_room: int, seed: int) -> tuple[random.Random, np.random.Generator, dict, list[Sentence]]:
    """A room's random draws in the order hearing makes them: the voices' and noise's generators
    (left where the sentences leave them), the room's layout and its sentences."""
    from . import speechgen

    rng = random.Random(f"{seed}:{room.name}")
    nrng = np.random.default_rng(rng.getrandbits(32))
    spec = speechgen.layout(room, rng)
    return rng, nrng, spec, sentences(room, rng, per_room, room.name in VALIDATION_ROOMS)


def shapes(per_room: int = PER_ROOM, seed: int = SEED) -> dict[tuple[str, str], str]:
    """(room, sentence said) -> the phrasing it was made from, drawn again as ``hear`` drew them
    (the frozen data has the sentence, not its phrasing)."""
    return {(room.name, s.text): s.shape for room in ROOMS for s in _drawn(room, per_room, seed)[3]}


def _hear_room(room: pb.Room, per_room: int, seed: int) -> list[str]:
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
    extractor = VerifiedExtractor()
    rng, nrng, spec, said = _drawn(room, per_room, seed)
    aliases = {n: tuple(a) for n, a in spec["aliases"].items()}
    labels = CorpusRoom({n: tuple(p) for n, p in spec["labels"].items()}, aliases).label_states("requestgen")
    prompt = stt_prompt(labels)
    split = "val" if room.name in VALIDATION_ROOMS else "train"
    rows = []
    for k, s in enumerate(said):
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
                        s.phrasing,
                        s.text,
                        e.text,
                        json.dumps([list(p) for p in e.places]),
                        "" if e.relation is None else f"{e.relation:.3f}",
                    ]
                )
            )
        print(f"{room.name} {k + 1}/{per_room}", file=sys.stderr, end="\r")
    return rows


@dataclass(frozen=True)
class Row:
    split: str
    request: bool
    evidence: Evidence
    phrasing: str  # "seen" or "unseen" (a shape only the validation rooms say)
    room: str
    said: str  # the sentence as written, before any voice said it

    def taken_by_grammar(self) -> bool:
        """Whether the sentence grammar took a place of it (then the model only doubts, never decides)."""
        from mrpos.backend.inference import intent
        from mrpos.backend.inference.spans import Transcript

        return bool(intent.judge(Transcript(self.evidence.text), list(self.evidence.places)).targets)


def auc(requests_p: list[float], talk_p: list[float]) -> float:
    """The area under the ROC curve: how often a request outscores a piece of talk (ties half)."""
    wins = sum((a > b) + 0.5 * (a == b) for a in requests_p for b in talk_p)
    return wins / (len(requests_p) * len(talk_p))


def load(path: Path = DATA) -> list[Row]:
    lines = path.read_text().splitlines()
    assert tuple(lines[0].split("\t")) == COLUMNS, "unexpected columns"
    out = []
    for line in lines[1:]:
        v = dict(zip(COLUMNS, line.split("\t"), strict=True))
        places = tuple((int(a), int(b)) for a, b in json.loads(v["places"]))
        pointed = int(v["pointed"])
        relation = float(v["relation"]) if v["relation"] else None
        evidence = Evidence(v["heard"], places, pointed or None, relation)
        out.append(Row(v["split"], v["request"] == "1", evidence, v["phrasing"], v["room"], v["said"]))
    return out


# What the thresholds must hold on the validation split's unseen phrasings (among sentences the
# grammar took no place of, where the model decides): talk acted on, and asked about, at most these
# shares. Only shapes training never saw count, as a new user's talk will be: talk of shapes it
# learnt scores lower, and pooled with it, unseen talk acted on twice the target (7 of 81 held).
# The doubt (below it a request the grammar took is talk-like: asked about when held, left alone
# when overheard) is the highest of 0, 0.05, ..., 0.5 at most half the lowest score of a request of
# the validation split that the grammar took: a margin for sentences the choice never saw.
TALK_ACTED_HOLD = 0.05
TALK_ACTED_LISTENING = 0.0
TALK_ASKED_LISTENING = 0.05
# Overheard talk that acts costs far more than a question: acting on voice activity alone needs
# the model to be at least this sure (talk at most 1 in 10 of what acts), whatever the data allow.
ACT_LISTENING_AT_LEAST = 0.9


def lowest_threshold(talk: list[float], share: float) -> float:
    """The lowest threshold that lets at most ``share`` of ``talk`` (scores, highest first) through,
    never below 0.5."""
    allowed = int(share * len(talk))
    above = talk[allowed] if allowed < len(talk) else 0.0  # the first talk that must stay below
    return round(max(0.5, above + 1e-6), 6)


def choose_thresholds(model: requests.RequestModel, val: list[Row]) -> Thresholds:
    """The lowest thresholds whose talk shares on ``val``'s unseen phrasings stay within the
    targets above, and the doubt from all of ``val``'s requests the grammar took."""
    taken = {id(r) for r in val if r.taken_by_grammar()}
    undecided = [r for r in val if id(r) not in taken]
    talk = sorted(
        (model.probability(r.evidence) for r in undecided if not r.request and r.phrasing == "unseen"), reverse=True
    )
    # the grammar's requests: the doubt stays below every one of them
    lowest_request = min((model.probability(r.evidence) for r in val if id(r) in taken and r.request), default=0.0)
    doubt = max((t / 20 for t in range(11) if t / 20 <= lowest_request / 2), default=0.0)
    act_hold = lowest_threshold(talk, TALK_ACTED_HOLD)
    act_listening = max(act_hold, lowest_threshold(talk, TALK_ACTED_LISTENING), ACT_LISTENING_AT_LEAST)
    ask_listening = min(act_listening, lowest_threshold(talk, TALK_ASKED_LISTENING))
    # held: what is surer than the listening question's threshold, but not sure enough to act, is asked too
    ask_hold = min(act_hold, ask_listening)
    return Thresholds(act_hold, ask_hold, act_listening, ask_listening, round(doubt, 6))


def fit(data: Path = DATA, l2: float = requests.L2) -> requests.RequestModel:
    rows = load(data)
    train = [(r.evidence, r.request) for r in rows if r.split == "train"]
    val = [r for r in rows if r.split == "val"]
    provisional = requests.fit(train, Thresholds(1.0, 1.0, 1.0, 1.0), l2)
    return requests.fit(train, choose_thresholds(provisional, val), l2)


L2_GRID = (0.3, 1.0, 3.0, 6.0, 10.0, 20.0)


def tune(data: Path = DATA) -> str:
    """Each prior on the grid, judged by the log loss on the validation rooms' unseen phrasings."""
    rows = load(data)
    train = [(r.evidence, r.request) for r in rows if r.split == "train"]
    held_back = [r for r in rows if r.split == "val" and r.phrasing == "unseen"]
    lines = ["L2     log loss on unseen phrasings"]
    for l2 in L2_GRID:
        model = requests.fit(train, Thresholds(1.0, 1.0, 1.0, 1.0), l2)
        p = [model.probability(r.evidence) for r in held_back]
        loss = -sum(math.log(max(1e-12, q if r.request else 1.0 - q)) for q, r in zip(p, held_back, strict=True))
        lines.append(f"{l2:<6} {loss / len(held_back):.4f}{'  (shipped)' if l2 == requests.L2 else ''}")
    return "\n".join(lines)


CV_FOLDS = 5
CV_DRAWS = 7


def cv(data: Path = DATA, l2: float = requests.L2, without: tuple[str, ...] = (), draws: int = CV_DRAWS) -> str:
    """The training rows cross-validated by phrasing: each fold's phrasings are kept from the model
    that weighs them, as a new user's are. Per draw of folds, the log loss, and where the grammar
    took no place, the share of requests that act when held at the threshold that lets 5 % of that
    talk act (what ``choose_thresholds`` holds). ``without``: feature kinds left out, to compare."""
    rows = [r for r in load(data) if r.split == "train"]
    shape = shapes()
    groups = [shape[(r.room, r.said)] for r in rows]
    undecided = [not r.taken_by_grammar() for r in rows]
    lines = [f"fold draw  log loss  requests acted at 5 % talk (of undecided: {sum(undecided)})"]
    losses, recalls = [], []
    for draw in range(draws):
        order = sorted(set(groups))
        random.Random(draw).shuffle(order)
        fold = {g: k % CV_FOLDS for k, g in enumerate(order)}
        p = [0.0] * len(rows)
        for f in range(CV_FOLDS):
            train = [(r.evidence, r.request) for r, g in zip(rows, groups, strict=True) if fold[g] != f]
            model = requests.fit(train, Thresholds(1.0, 1.0, 1.0, 1.0), l2, without)
            for k, g in enumerate(groups):
                if fold[g] == f:
                    p[k] = model.probability(rows[k].evidence)
        loss = -sum(math.log(max(1e-12, q if r.request else 1.0 - q)) for q, r in zip(p, rows, strict=True)) / len(rows)
        talk = sorted((q for q, r, u in zip(p, rows, undecided, strict=True) if u and not r.request), reverse=True)
        req = [q for q, r, u in zip(p, rows, undecided, strict=True) if u and r.request]
        threshold = lowest_threshold(talk, TALK_ACTED_HOLD)
        recall = sum(q >= threshold for q in req) / len(req)
        losses.append(loss)
        recalls.append(recall)
        lines.append(f"{draw:<10} {loss:.4f}    {recall:.3f} (threshold {threshold:.2f})")
    lines.append(f"{'mean':<10} {np.mean(losses):.4f}    {np.mean(recalls):.3f}")
    return "\n".join(lines)


def report(model: requests.RequestModel, val: list[Row]) -> str:
    """The validation rows as the fitted model weighs them, by phrasing: how often a request
    outscores talk, and, where the grammar took no place, requests and talk acted on when held."""
    lines = ["phrasing  requests  talk  AUC    undecided: requests acted (hold)  talk acted (hold / listening)"]
    t = model.thresholds
    for phrasing in ("seen", "unseen"):
        part = [r for r in val if r.phrasing == phrasing]
        req = [model.probability(r.evidence) for r in part if r.request]
        talk = [model.probability(r.evidence) for r in part if not r.request]
        if not req or not talk:
            continue
        undecided = [r for r in part if not r.taken_by_grammar()]
        ureq = [model.probability(r.evidence) for r in undecided if r.request]
        utalk = [model.probability(r.evidence) for r in undecided if not r.request]
        acted = sum(p >= t.act_hold for p in ureq)
        held, heard = sum(p >= t.act_hold for p in utalk), sum(p >= t.act_listening for p in utalk)
        lines.append(
            f"{phrasing:<9} {len(req):>8}  {len(talk):>4}  {auc(req, talk):.3f}  "
            f"{acted:>4} of {len(ureq):<27} {held} / {heard} of {len(utalk)}"
        )
    return "\n".join(lines)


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
    h.add_argument("--per-room", type=int, default=PER_ROOM)
    h.add_argument("--seed", type=int, default=SEED)
    h.add_argument("--jobs", type=int, default=1)
    f = sub.add_parser("fit")
    f.add_argument("--data", type=Path, default=DATA)
    f.add_argument("--out", type=Path, default=MODEL)
    t = sub.add_parser("tune")
    t.add_argument("--data", type=Path, default=DATA)
    c = sub.add_parser("cv")
    c.add_argument("--data", type=Path, default=DATA)
    c.add_argument("--without", nargs="*", default=[], help="feature kinds to leave out, e.g. s: c:")
    args = ap.parse_args(argv)
    if args.what == "hear":
        n = hear(args.out, args.per_room, args.seed, args.jobs)
        print(f"{n} rows written to {args.out}")
    elif args.what == "tune":
        print(tune(args.data))
    elif args.what == "cv":
        print(cv(args.data, without=tuple(args.without)))
    else:
        model = fit(args.data)
        args.out.write_text(model.to_json(meta(args.data)))
        print(f"{len(model.weights)} weights, thresholds {model.thresholds}, written to {args.out}")
        print(report(model, [r for r in load(args.data) if r.split == "val"]))


if __name__ == "__main__":
    main()
