"""Whether a sentence asks for beacons facing the places it names, or only talks about them.

In Add and Edit mode people also talk: "the fridge is broken again", "see you by the door",
"who moved the chair?", "let's play chess later". Their words are heard right and name a place
of the room, but nobody asked for a beacon. A place is a target only where the sentence's shape
makes it one: a construction over the transcript, English grammar in closed word classes (no
word of any room or recording):

- **related**: the name is governed by a relation of facing — "facing the X", "toward X",
  "looking at the X", "pointing to the X", "turned to the X", "so it faces the X";
- **listed**: it continues a list after a related name — "..., and the Y", "then one the Y";
- **elliptic**: every other word of the sentence is command vocabulary — "make two, the X and
  the Y", "first the X, then the Y", "the X, this spot", the bare "X" after a pause;
- **placed**: no relation was heard, but the sentence places something *here* (or names a
  beacon, goal, marker ...) and nothing in it is talk — "here, throw the wing to please", where
  whisper misheard "toward the window": the relation word is what recognisers lose first.

Talk vetoes a name: a question ("who moved the X?", "is the X on?" — but "could you put one ..."
is a polite request), the name as a subject ("the X is broken"), the name governed by a place
preposition ("by the X", "next to the X", "at the X"), a person doing something ("he was looking
at the X", "I left it by the X"), "there is ...". A head that is also a noun relates nothing
after an article or a possessive ("take a look at the X", "my turn at the X"). A name that a
construction relates but talk vetoes makes the sentence *unclear*: nothing is done, and the
answer asks again.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from rapidfuzz import fuzz

from .spans import Transcript, phonetic

FILLERS = frozenset(
    "um umm uh uhh er erm hmm hm mm ah oh okay ok alright so well right now please just yeah yes".split()
)
DETERMINERS = frozenset("the a an this that these those my our your his her their its".split())
# Heads of a facing relation; the second set needs its particle ("turn to", not "turn off").
HEADS = frozenset("facing face faces faced toward towards oriented orientated aimed angled directed".split())
HEADS_WITH_PARTICLE = frozenset(
    "looking look looks looked pointing point points pointed turned turn turns turning aim aiming aims "
    "orient orienting".split()
)
PARTICLES = frozenset("at to toward towards into".split())  # not "on": "turn on the TV"
JOINS = frozenset("and then also plus or".split())
BEACONS = frozenset(
    "one ones beacon beacons goal goals marker markers spot spots point points pose poses waypoint waypoints "
    "target targets pin pins flag flags object objects location position".split()
)
COUNTS = frozenset(
    "one two three four five 1 2 3 4 5 first second third fourth last another next other each both".split()
)
MAKE = frozenset(
    "make put place add create set mark drop leave give have get move shift bring change turn want need".split()
)
FRAMES = frozenset("can could would will you i i'd i'll we we'll let's lets let us me like should shall".split())
DEICTIC = frozenset("here there".split())
# ("one" is not among them: "some ones", "this one is broken" are everyday talk)
PLACING = (
    DEICTIC | BEACONS | HEADS | HEADS_WITH_PARTICLE | frozenset("make put place add create set mark move shift".split())
) - {
    "one",
    "ones",
}
# Words a command is made of, besides names: a sentence of nothing else asks for beacons.
COMMAND_VOCABULARY = (
    FILLERS | DETERMINERS | HEADS | HEADS_WITH_PARTICLE | PARTICLES | JOINS | BEACONS | COUNTS | MAKE | FRAMES
) | frozenset("here there it them of over right again instead too as so".split())

WH = frozenset("who what where when why how which whose whom who's what's where's how's".split())
AUX = frozenset(
    """is are was were am be been do does did have has had will would can could should shall may might must
    isn't aren't wasn't weren't don't doesn't didn't haven't hasn't hadn't won't wouldn't can't couldn't
    shouldn't 'm 're 's""".split()
)
POLITE = frozenset("can could would will".split())
# Heads that are also everyday nouns ("your face", "a look", "my turn"), and the words after which
# they are nouns, not a relation. ("a point", "the spot" are beacons: BEACONS.)
NOUN_HEADS = frozenset("face faces look looks turn turns aim aims".split())
NOUN_MARKERS = frozenset("the a an my our your his her their its".split())
NEGATIONS = frozenset("don't not never no".split())
# auxiliaries that open a question ("is the X on?"); not "don't" ("don't forget, facing the X") nor "may"
INVERTED = frozenset(
    "is are was were am do does did have has had can could will would should shall isn't aren't wasn't "
    "weren't doesn't didn't haven't hasn't won't wouldn't can't couldn't".split()
)
COPULAS = frozenset("is are was were am been be did does do has have had isn't aren't wasn't weren't".split())
ASKED = frozenset("you we i someone somebody".split())
# What a subject is followed by: an auxiliary, or a verb of state or change.
AFTER_SUBJECT = AUX | frozenset(
    "looks seems needs keeps broke got goes went belongs smells works sounds fell feels stays sits stands "
    "makes made".split()
)
PEOPLE = frozenset(
    "i he she they we you someone somebody anyone anybody everyone nobody i'm he's she's they're we're you're "
    "i've we've they've i'd he'd she'd they'd i'll he'll she'll they'll".split()
)
# What a person does in a request ("I want one ...", "we need a goal ...", "you can put ...").
WANTS = frozenset("want wanna need needs like love can could would will should".split()) | MAKE
# Telling the robot where to be: "go stand by the X" is a request, "see you by the X" is not.
MOTION = frozenset("go stand wait park drive stay stop come".split())
OBJECTS = frozenset("me you us him her them i we he she they".split())
PLACE_PREPOSITIONS = frozenset(
    "by near beside behind in on under inside from into past around of with about than for off across between "
    "outside underneath above below through without at to".split()
)


class Intent(StrEnum):
    REQUEST = "request"  # some named place is a target
    TALK = "talk"  # places are named, none asked for
    UNCLEAR = "unclear"  # a construction relates a place, but the sentence is also talk


@dataclass(frozen=True)
class Reading:
    verdict: Intent
    targets: tuple[int, ...]  # indices of the place spans that are targets, in spoken order
    why: str  # how the sentence was read, for the answer's notes
    # for each place span: the construction that relates it (None: none) and what vetoes it
    # (None: nothing); the request model weighs these as evidence (requests.py)
    kinds: tuple[str | None, ...] = ()
    vetoes: tuple[str | None, ...] = ()


@dataclass(frozen=True)
class _Word:
    text: str
    token: int
    ends_clause: bool  # punctuation after it (",", ".", "?")


def _words(t: Transcript) -> list[_Word]:
    out = []
    for k, (token, norm) in enumerate(zip(t.tokens, t.norms, strict=True)):
        ws = norm.split()
        for n, w in enumerate(ws):
            last = n == len(ws) - 1
            out.append(_Word(w, k, last and token[-1:] in ",.;:?!…"))
    return out


def _before(ws: list[_Word], at: int) -> list[str]:
    """The words before word ``at`` in its clause, nearest first, determiners and fillers skipped
    up to the first word that is neither."""
    out = []
    k = at - 1
    # a comma after a relation does not end it ("looking at, the TV")
    while k >= 0 and (not ws[k].ends_clause or (k == at - 1 and ws[k].text in HEADS | PARTICLES)):
        out.append(ws[k].text)
        k -= 1
    while out and (out[0] in DETERMINERS or out[0] in FILLERS):
        out.pop(0)
    return out


def _related(before: list[str]) -> bool:
    if not before:
        return False
    if before[0] in HEADS:
        return _verb(before, 0)
    if len(before) > 1 and len(before[0]) <= 3 and before[0] not in PARTICLES and before[1] in HEADS:
        return _verb(before, 1)  # "facing but the window", "face as the bin": whisper's word for "the"
    if before[0] in PARTICLES and len(before) > 1:
        return ((before[1] in HEADS or before[1] in HEADS_WITH_PARTICLE) and _verb(before, 1)) or (
            before[0] in {"at", "to"} and before[1] in {"toward", "towards"}
        )
    return False


def _noun(word: str, previous: str | None) -> bool:
    """Whether a relation's head is a noun here: one that is also a noun, after an article or a
    possessive ("your face", "a turn")."""
    return word in NOUN_HEADS and previous in NOUN_MARKERS


def _verb(before: list[str], head: int) -> bool:
    """Whether the head at ``before[head]`` (words nearest first) relates as a verb."""
    return not _noun(before[head], before[head + 1] if head + 1 < len(before) else None)


def _question(ws: list[_Word]) -> bool:
    content = [w.text for w in ws if w.text not in FILLERS]
    if not content:
        return False
    first = content[0]
    if first in WH:
        return True
    if first in INVERTED:
        return not (first in POLITE and len(content) > 1 and content[1] in ASKED)
    return False


def _person_talks(ws: list[_Word], lo: int, hi: int) -> bool:
    """A person saying what somebody is, was or does ("he was looking", "I left it"), not what
    they want made ("I want one", "you can put one") — within words ``lo:hi``."""
    for k in range(lo, hi):
        w = ws[k].text
        if w in PEOPLE:
            nxt = ws[k + 1].text if k + 1 < hi else ""
            if w in ("i'd", "we'd") and nxt == "like":
                continue
            if w in ("i'll", "we'll", "you'll") and nxt in MAKE:
                continue
            if nxt in WANTS or nxt == "":
                continue
            return True
        if w in ("there's", "there") and k + 1 < len(ws) and (w == "there's" or ws[k + 1].text in AUX):
            return True  # "there is coffee by the kitchen": existence, not a place to put one
    return False


def _clause(ws: list[_Word], at: int) -> tuple[int, int]:
    lo = at
    while lo > 0 and not ws[lo - 1].ends_clause:
        lo -= 1
    hi = at
    while hi < len(ws) - 1 and not ws[hi].ends_clause:
        hi += 1
    return lo, hi + 1


def judge(t: Transcript, places: list[tuple[int, int]]) -> Reading:
    """Which of ``places`` (token spans of names, in spoken order) the sentence asks beacons to face."""
    if not places:
        return Reading(Intent.TALK, (), "no place named")
    ws = _words(t)
    first_word: dict[int, int] = {}
    last_word: dict[int, int] = {}
    for k, w in enumerate(ws):
        first_word.setdefault(w.token, k)
        last_word[w.token] = k
    spans_w: list[tuple[int, int] | None] = []  # each place's first and last word
    for i, j in places:
        tokens = [k for k in range(i, j) if k in first_word]
        spans_w.append((first_word[tokens[0]], last_word[tokens[-1]]) if tokens else None)
    in_name = {k for span in spans_w if span is not None for k in range(span[0], span[1] + 1)}
    others = [w.text for k, w in enumerate(ws) if k not in in_name]
    elliptic = all(w in COMMAND_VOCABULARY for w in others)
    asked = _question(ws)
    question_mark = t.text.endswith("?") and not _polite(ws)
    # a command's words anywhere outside the names ("here", "one", "put", "facing", "could you"):
    # weak evidence that survives a misheard relation ("One casing the monitor")
    placed = any(
        w.text in PLACING and not _noun(w.text, ws[k - 1].text if k and not ws[k - 1].ends_clause else None)
        for k, w in enumerate(ws)
        if k not in in_name
    ) or _polite(ws)
    # "don't put one facing the X", "never face the X"
    negated = any(
        w.text in NEGATIONS and k + 1 < len(ws) and ws[k + 1].text in MAKE | HEADS | HEADS_WITH_PARTICLE
        for k, w in enumerate(ws)
    )
    # weak evidence ("placed", "sent") needs a sentence with no talk in it at all
    clean = (
        not asked and not question_mark and not _person_talks(ws, 0, len(ws)) and not any(w in COPULAS for w in others)
    )
    content = [w.text for w in ws if w.text not in FILLERS]
    sent = bool(content) and content[0] in MOTION and not any(w in OBJECTS for w in others)
    # "Make free, the door, the window": a list of places in a sentence that makes something and
    # has no talk in it, with one word misheard (a count, mostly); "we need a new X" is no list
    unknown = {w for w in others if w not in COMMAND_VOCABULARY}
    listing = any(w in MAKE or w == "here" for w in others) or (bool(content) and content[0] in COUNTS)
    nearly_elliptic = len(unknown) == 1 and len(places) >= 2 and listing

    how: list[str | None] = []
    vetoed: list[str | None] = []
    for n, span in enumerate(spans_w):
        if span is None:
            how.append(None)
            vetoed.append("no words")
            continue
        a, b = span
        before = _before(ws, a)
        after = ws[b + 1].text if b + 1 < len(ws) and not ws[b].ends_clause else ""
        lo, hi = _clause(ws, a)
        faces = _related(before)
        if faces:  # what faces: the words since the last thing placed ("I go here facing ...")
            placed_at = [k for k in range(lo, a) if ws[k].text == "here" or ws[k].text in BEACONS]
            lo = max([lo, *(k + 1 for k in placed_at)])
            placed_before = any(w.text == "here" or w.text in BEACONS for w in ws[:a])
            if placed_before and lo < a and ws[lo].text == "i'm" and ws[lo + 1].text in HEADS | HEADS_WITH_PARTICLE:
                lo += 1  # "one here, I'm facing the X": whisper's "I'm" for "um"
        veto = None
        if asked or (question_mark and not faces):
            veto = "a question"
        elif after in AFTER_SUBJECT:
            veto = f"'{ws[a].text}' is what the sentence is about"
        elif _person_talks(ws, lo, hi):
            veto = "someone is telling what happens"
        elif negated:
            veto = "it says not to"
        elif n == len(spans_w) - 1 and len([w for w in ws[b + 1 :] if w.text not in COMMAND_VOCABULARY]) >= 2:
            veto = "the sentence goes on about something else"  # "... at the TV all morning"
        kind: str | None
        if faces:
            kind = "related"
        elif elliptic and len(places) >= 2:
            kind = "elliptic"  # "make the X, the Y and the Z", "make to (two) the X and the Y": a list
        elif nearly_elliptic:
            kind = "nearly elliptic"
        elif before and before[0] in PLACE_PREPOSITIONS:
            # "by the X": where something is, not what a beacon faces; unless the robot is sent there
            kind = "sent" if sent and clean else "located"
        elif before and before[0] in MAKE:
            kind = None  # "move the chair over here": the place is what is moved
        elif elliptic:
            kind = "elliptic"
        elif n > 0 and how[n - 1] in ("related", "listed") and _listed(ws, spans_w[n - 1], a):
            kind = "listed"
        elif placed:
            kind = "placed"
        else:
            kind = None
        how.append(kind)
        vetoed.append(veto)
    seen_kinds, seen_vetoes = tuple(how), tuple(_veto_kind(v) for v in vetoed)
    strong = any(k in ("related", "listed") and v is None for k, v in zip(how, vetoed, strict=True))
    targets = []
    for n, (kind_n, veto_n) in enumerate(zip(how, vetoed, strict=True)):
        if veto_n is not None or kind_n is None:
            continue
        if kind_n == "located":
            continue  # where something is; "put one by the X" does not say what it faces
        if kind_n in ("placed", "sent", "nearly elliptic") and (strong or not clean):
            continue  # a name next to a related one is described, not faced; talk spoils weak evidence
        targets.append(n)
    if targets:
        kinds = sorted({how[n] or "" for n in targets})
        return Reading(Intent.REQUEST, tuple(targets), "asked for: " + ", ".join(kinds), seen_kinds, seen_vetoes)
    making = any(w.text in MAKE for w in ws)
    doubts = [
        v or ("a place was named where something is, not what it faces" if k == "located" else "talk")
        for k, v in zip(how, vetoed, strict=True)
        if k in ("related", "listed", "elliptic", "nearly elliptic", "placed", "sent") or (k == "located" and making)
    ]
    if doubts:
        return Reading(Intent.UNCLEAR, (), doubts[0], seen_kinds, seen_vetoes)
    reasons = [v for v in vetoed if v]
    return Reading(
        Intent.TALK, (), reasons[0] if reasons else "the places are talked about, not faced", seen_kinds, seen_vetoes
    )


def _veto_kind(veto: str | None) -> str | None:
    """A veto's kind, without the words it quotes ("'fridge' is what the sentence is about")."""
    if veto is None:
        return None
    return "the subject" if veto.endswith("is what the sentence is about") else veto


def asking(t: Transcript) -> str | None:
    """Why no place of ``t`` can be a target, whatever it names, when that is clear from the
    sentence alone (a question: "who moved the X?"); None otherwise."""
    return "a question" if _question(_words(t)) else None


def _polite(ws: list[_Word]) -> bool:
    content = [w.text for w in ws if w.text not in FILLERS]
    return len(content) > 1 and content[0] in POLITE and content[1] in ASKED


def _listed(ws: list[_Word], previous: tuple[int, int] | None, at: int) -> bool:
    """Whether the words between a related name and this one join a list ("..., and this one the Y")."""
    if previous is None:
        return False
    prev_end = previous[1]
    between = [w.text for w in ws[prev_end + 1 : at]]
    joined = ws[prev_end].ends_clause or any(w in JOINS for w in between)
    return joined and all(w in COMMAND_VOCABULARY for w in between)


# --- relations misheard -------------------------------------------------------------------------
# The relation is what a recogniser loses first ("pacing, but window", "to want the printer"):
# the words before a name that look or sound like a relation are tried as one, and the audio
# decides (extract.py scores each guess against what was written).
RELATIONS = ("facing the", "toward the", "towards the", "looking at the", "face the")
RELATION_LOOKS = 55.0  # likeness (0-100, spelling or sound) the words need to be tried as a relation


def _like(words: str, relation: str) -> float:
    return max(fuzz.ratio(words, relation), fuzz.ratio(phonetic(words), phonetic(relation)))


def relation_guesses(t: Transcript, start: int, limit: int = 4) -> list[tuple[int, str]]:
    """Misheard relations before the name at token ``start``: (first token replaced, relation),
    the likeliest-looking first; the tokens replaced run up to the name."""
    found: dict[int, tuple[float, str]] = {}
    for s in range(max(0, start - 3), start):
        words = t.span(s, start)
        if not words or any(t.tokens[k][-1:] in ".?!;" for k in range(s, start - 1)):
            continue
        for relation in RELATIONS:
            like = _like(words, relation)
            if words != relation and like >= RELATION_LOOKS and like > found.get(s, (0.0, ""))[0]:
                found[s] = (like, relation)
    ranked = sorted(found.items(), key=lambda x: -x[1][0])
    return [(s, relation) for s, (_, relation) in ranked[:limit]]
