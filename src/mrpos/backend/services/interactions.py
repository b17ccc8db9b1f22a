"""The paper's interactions: speech + pointer samples -> Add, Take, Edit, Go, Delete.

Heavy work (speech to text, extraction, clustering) happens before the write transaction, so
the SQLite write lock is held only for the append itself.
"""

from __future__ import annotations

import math
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum

from ..domain import decisions, poses
from ..domain import payloads as P
from ..domain.errors import InvalidInput, NotFound
from ..domain.geometry import Vec3
from ..domain.pointer import Cluster, Sample, cluster, dwells
from ..domain.state import BeaconState, LabelState, NavigationState, TrialState
from ..domain.study import ANSWER_MODE, REFUSED
from ..inference import extract, keywords
from ..inference.audio import Audio
from ..inference.command import OUT_OF_TIME
from ..inference.keywords import Verdict
from ..inference.listen import Listener, Understood
from ..inference.models import Models
from ..inference.requests import Capture, Decision
from ..settings import Settings
from ..store import queries
from ..store.event_store import EventStore, Tx
from . import beacons, navigations, studies
from .asks import Asks, Question
from .drafts import Draft, Drafts
from .robots import RobotRegistry

LAST_SAMPLES = 5  # 0.5 s at 10 Hz: where the pointer rested as the command ended


class Mode(StrEnum):
    ADD = "add"
    TAKE = "take"
    EDIT = "edit"
    GO = "go"
    DELETE = "delete"


class Outcome(StrEnum):
    """What came of a command (the answer's ``outcome``)."""

    CREATED = "created"
    MOVED = "moved"
    SELECTED = "selected"
    DELETED = "deleted"
    NAVIGATING = "navigating"
    PREVIEW = "preview"
    IGNORED = "ignored"
    ASKED = "asked"  # the places it believes were meant, previewed: a yes makes them (asks.py)


@dataclass
class Timing:
    voice_s: float = 0.0
    voice_heard_s: float | None = None  # the voice as the server's detection heard it (in trials)
    stt_s: float = 0.0
    extract_s: float = 0.0
    clustering_s: float = 0.0
    total_s: float = 0.0
    # of stt_s and extract_s, what was done on the command's draft while its voice closed (within
    # voice_s, before total_s began): all of it where the command was answered from its draft
    ahead_s: float = 0.0


@dataclass
class Result:
    mode: Mode
    outcome: Outcome
    transcript: str
    timing: Timing
    reason: str | None = None
    labels: list[str] = field(default_factory=list)
    method: str | None = None
    beacons: list[BeaconState] = field(default_factory=list)
    candidates: list[poses.Pose] = field(default_factory=list)
    clusters: list[Cluster] = field(default_factory=list)
    navigation: NavigationState | None = None
    notes: list[str] = field(default_factory=list)  # how the speech was read: second model, rescored names
    question: Question | None = None  # outcome asked: what was asked, until when
    answers: Question | None = None  # the question this yes answered (its command was the Add or Edit)


def busy(notes: list[str]) -> str:
    """What an answer that acted on nothing adds when time ran out before every reading was
    tried: a busy server's drop is not silent, and saying it again may well work."""
    if any(n in (OUT_OF_TIME, extract.CUT_SHORT) for n in notes):
        return " — the server was busy and did not try every reading in time: say it again"
    return ""


def _floor_distance(a: Vec3 | Sample, b: Vec3 | Sample) -> float:
    return math.hypot(a.x - b.x, a.z - b.z)


def select_beacon(live: list[BeaconState], beacon_id: str | None, samples: list[Sample], radius: float) -> BeaconState:
    """The beacon the user acts on: the client's raycast hit if given, else the one pointed at."""
    if beacon_id is not None:
        return next(b for b in live if b.id == beacon_id)  # checked to exist on entry
    if not samples:
        raise InvalidInput("point at a beacon (pointer samples) or send the beacon_id your raycast hit")
    tail = samples[-LAST_SAMPLES:]
    at = Sample(0.0, sum(s.x for s in tail) / len(tail), 0.0, sum(s.z for s in tail) / len(tail))
    nearest = min(live, key=lambda b: _floor_distance(b.position, at), default=None)
    if nearest is None or _floor_distance(nearest.position, at) > radius:
        raise InvalidInput(
            f"no beacon within {radius:g} m of where the pointer rested (x={at.x:.2f}, z={at.z:.2f})",
        )
    return nearest


@dataclass
class Plan:
    """What one interaction decided: an answer now (``result``), or changes to record (``commit``,
    run by the caller inside its idempotent write transaction, returning the answer)."""

    result: Result | None = None
    commit: Callable[[Tx], Result] | None = None


class Interactions:
    """The heavy part (speech to text, extraction, clustering) runs in ``decide``, outside any
    write transaction, so the write lock is held only for the append that ``Plan.commit`` makes."""

    def __init__(
        self,
        store: EventStore,
        models: Models,
        settings: Settings,
        fleet: RobotRegistry | None = None,
        asks: Asks | None = None,
        actor: str = "",
        since: float | None = None,
    ):
        """``fleet``: the robots' registry, for a spoken Go (it names no robot: the nearest free one
        takes it). ``asks``: the open questions, by token (None: never ask, drop instead);
        ``actor``: whose command this is; ``since``: when its request came (the answer budget
        counts from then: listen.Listener)."""
        self.store, self.models, self.settings, self.fleet = store, models, settings, fleet
        self.asks, self.actor, self.since = asks, actor, since

    def decide(
        self,
        mode: Mode,
        audio: Audio,
        samples: list[Sample],
        beacon_id: str | None,
        dry_run: bool,
        robot_id: str | None = None,
        capture: Capture = Capture.LISTENING,
        draft: Draft | None = None,
    ) -> Plan:
        """``robot_id``: the robot a Go is for; None, the fleet's rule (navigations.go).
        ``capture``: how the client cut the voice (held Talk, or voice activity alone).
        ``draft``: the command's draft (drafts.py), answered from where only silence followed it."""
        with self.store.read() as tx:
            labels = queries.list_labels(tx.conn)
            live = queries.list_beacons(tx.conn)
        if beacon_id is not None and all(b.id != beacon_id for b in live):
            raise InvalidInput(f"beacon_id {beacon_id} is not a live beacon")
        timing = Timing(voice_s=audio.seconds)
        listener = Listener(self.models, self.settings, self.since)
        if mode in (Mode.ADD, Mode.EDIT):
            if not dry_run and self.asks is not None and self.asks.pending(self.actor) is not None:
                answered = self._answer(mode, listener, audio, timing)
                if answered is not None:
                    return answered
            return self._places(mode, listener, audio, labels, samples, beacon_id, dry_run, timing, capture, draft)
        if draft is not None and draft.stands_for(audio):
            heard = draft.understood
            timing.ahead_s = heard.stt_s
        else:
            heard = listener.keyword(mode.value, audio)
        timing.stt_s = heard.stt_s
        return self._keyword(mode, heard, live, beacon_id, samples, timing, robot_id)

    def _places(
        self,
        mode: Mode,
        listener: Listener,
        audio: Audio,
        labels: list[LabelState],
        samples: list[Sample],
        beacon_id: str | None,
        dry_run: bool,
        timing: Timing,
        capture: Capture = Capture.LISTENING,
        draft: Draft | None = None,
    ) -> Plan:
        """Add and Edit: beacons at the pointed spots, facing the places named."""
        t0 = time.perf_counter()
        clusters = cluster(samples, self.settings.d_th)
        timing.clustering_s = time.perf_counter() - t0
        pointed = dwells(clusters)
        if draft is not None and draft.stands_for(audio, labels, pointed):
            heard = draft.understood
            timing.ahead_s = heard.stt_s + heard.extract_s
        else:
            heard = listener.places(audio, labels, pointed)
        extraction = heard.extraction
        assert extraction is not None
        text = heard.transcript
        timing.stt_s, timing.extract_s = heard.stt_s, heard.extract_s
        notes = list(heard.notes)
        decision, weighed = extract.weighed(extraction, capture)
        held = "Talk held" if capture is Capture.HOLD else "voice activity"
        if dry_run or (decision is Decision.ASK and self.asks is None):
            # a preview, or nobody to answer a question: the grammar's answer stands
            decision = Decision.ACT if extraction.labels else Decision.IGNORE
        elif weighed is not extraction:  # the grammar heard talk; the request model weighs all (requests.py)
            how = "acted on" if decision is Decision.ACT else "asked about"
            notes = [n for n in notes if not n.endswith(f"not taken as a place to face: {extraction.not_asked}")]
            notes.append(
                f"the grammar read talk ({extraction.not_asked}); {how} as a request: "
                f"p = {extraction.p_request:.2f}, {held}"
            )
            extraction = weighed
        elif extraction.labels and decision is not Decision.ACT:  # the grammar's request, in words like talk
            notes.append(f"the grammar read a request, in words that sound like talk: p = {extraction.p_request:.2f}")
            if decision is Decision.IGNORE:
                why = "that sounded like talk about " + ", ".join(f"the {n}" for n in extraction.names)
                hint = "hold Talk and say it again to place one"
                reason = f"heard '{text}': {why} ({held}): {hint}{busy(notes)}"
                result = Result(mode, Outcome.IGNORED, text, timing, reason)
                return Plan(replace(result, labels=extraction.names, clusters=clusters, notes=notes))
        missing = ""
        if extraction.unknown:
            missing = "no place called " + " or ".join(f"'{u}'" for u in extraction.unknown) + " here"
        base = Result(
            mode=mode,
            outcome=Outcome.IGNORED,
            transcript=text,
            timing=timing,
            labels=extraction.names,
            method=extraction.method,
            clusters=clusters,
            notes=notes,
        )
        if not extraction.labels and extraction.not_asked is not None:
            example = labels[0].name if labels else "door"
            why = (
                f"that did not sound like a request for a beacon ({extraction.not_asked}): "
                f"say e.g. 'one here facing the {example}'"
            )
            return Plan(replace(base, reason=f"heard '{text}': {why}{busy(notes)}"))
        if not extraction.labels:
            known = ", ".join(label.name for label in labels) or "none yet"
            why = missing or "which names no known place"
            return Plan(replace(base, reason=f"heard '{text}': {why} (known: {known}){busy(notes)}"))
        taken = beacon_id
        if mode is Mode.EDIT:
            if taken is None:
                raise InvalidInput("edit needs the beacon_id that take selected")
            if len(extraction.labels) > 1:
                if decision is not Decision.ACT:  # a guess at talk is no reason to refuse the request
                    return Plan(replace(base, reason=f"heard '{text}': edit moves one beacon, to face one place"))
                raise InvalidInput(
                    f"edit moves one beacon, but {len(extraction.labels)} places were named: "
                    + ", ".join(extraction.names)
                )
        base = replace(base, reason=f"heard '{text}': {missing}" if missing else None)
        t0 = time.perf_counter()
        candidates = poses.calculate(
            extraction.labels, clusters, self.settings.floor_y, extraction.spots, extraction.named
        )
        timing.clustering_s += time.perf_counter() - t0
        if dry_run:
            return Plan(replace(base, outcome=Outcome.PREVIEW, candidates=candidates))
        if decision is Decision.ASK:
            assert self.asks is not None
            q = self.asks.ask(self.actor, mode.value, text, candidates, taken)
            return Plan(replace(base, outcome=Outcome.ASKED, candidates=candidates, question=q, reason=q.line()))
        return Plan(commit=_recorder(mode, base, candidates, taken))

    def draft(self, drafts: Drafts, mode: Mode, audio: Audio, samples: list[Sample], closes_in_s: float = 0.0) -> Draft:
        """A command's audio so far understood as the command itself is if only silence follows,
        kept for the actor in ``drafts`` (an add or edit with a question open is first heard for
        its yes; that hearing is not drafted). ``closes_in_s``: how long the client will wait in
        silence before it ends the command: the person waits from then, and so does the budget."""
        listener = Listener(self.models, self.settings, self.since)
        if mode not in (Mode.ADD, Mode.EDIT):
            understood = listener.keyword(mode.value, audio, lead_s=closes_in_s)
            return drafts.keep(self.actor, mode.value, audio, understood)
        with self.store.read() as tx:
            labels = queries.list_labels(tx.conn)
        pointed = dwells(cluster(samples, self.settings.d_th))
        understood = listener.places(audio, labels, pointed, lead_s=closes_in_s)
        return drafts.keep(self.actor, mode.value, audio, understood, labels, pointed)

    def _answer(self, mode: Mode, listener: Listener, audio: Audio, timing: Timing) -> Plan | None:
        """The answer to the open question: a yes records what was asked; anything else drops the
        question and is heard as a command of its own (None)."""
        assert self.asks is not None
        heard = listener.keyword("yes", audio)
        timing.stt_s = heard.stt_s
        judged = heard.judgement
        # a "yes" the second model doubts is no yes ("guess" heard "yes" in noise)
        doubted = (
            judged is not None and judged.verdict is Verdict.DOUBTFUL and keywords.commanded("yes", heard.transcript)
        )
        if doubted or not keywords.consented(heard.transcript):
            self.asks.take(self.actor)
            return None
        q = self.asks.take(self.actor)
        if q is None:  # answered twice at once, or timed out meanwhile
            return None
        return Plan(commit=confirmed(q, heard.transcript, timing))

    def _keyword(
        self,
        mode: Mode,
        heard: Understood,
        live: list[BeaconState],
        beacon_id: str | None,
        samples: list[Sample],
        timing: Timing,
        robot_id: str | None = None,
    ) -> Plan:
        """Take, Go and Delete: act on the pointed beacon only when the keyword was heard."""
        keyword, text, judged = mode.value, heard.transcript, heard.judgement
        assert judged is not None  # a keyword hearing is always judged
        if judged.verdict is not Verdict.HEARD:
            if judged.verdict is Verdict.DOUBTFUL:
                doubt = (
                    f"not sure I heard '{keyword}' ('{text}')"
                    if keywords.commanded(keyword, text)
                    else f"I heard '{text}', not a clear '{keyword}'"
                )
                why = f"{doubt}: say '{keyword}' again to {_WHAT[mode]}"
            else:
                why = f"heard '{text}', not '{keyword}': nothing was done"
            return Plan(
                Result(
                    mode=mode,
                    outcome=Outcome.IGNORED,
                    transcript=text,
                    timing=timing,
                    reason=why,
                    notes=[judged.how, *heard.notes],
                )
            )
        if mode is Mode.GO and keywords.tour(text):
            return self._tour(text, live, timing, robot_id)
        target = select_beacon(live, beacon_id, samples, self.settings.select_radius_m)
        if mode is Mode.TAKE:
            return Plan(Result(mode=mode, outcome=Outcome.SELECTED, transcript=text, timing=timing, beacons=[target]))

        def go(tx: Tx) -> Result:
            nav = navigations.go(tx, target.id, robot_id, self.fleet, self.settings.robot_stale_s)
            return Result(
                mode=mode, outcome=Outcome.NAVIGATING, transcript=text, timing=timing, beacons=[target], navigation=nav
            )

        def delete(tx: Tx) -> Result:
            gone = beacons.delete(tx, target.id, None)
            return Result(mode=mode, outcome=Outcome.DELETED, transcript=text, timing=timing, beacons=[gone])

        return Plan(commit=go if mode is Mode.GO else delete)

    def _tour(self, text: str, live: list[BeaconState], timing: Timing, robot_id: str | None) -> Plan:
        """ "Go through all of them": a route over every live beacon in the order they were made
        (the paper's Add makes its beacons in the order they were pointed at)."""
        stops = sorted(live, key=lambda b: b.created_seq)
        if len(stops) < 2:
            why = "there are no beacons" if not stops else "there is one beacon: point at it and say 'go'"
            reason = f"heard '{text}', a route through every beacon, but {why}"
            return Plan(Result(mode=Mode.GO, outcome=Outcome.IGNORED, transcript=text, timing=timing, reason=reason))
        made = len(stops)
        stops = stops[: P.ROUTE_MAX]
        covered = f"all {made} beacons" if made == len(stops) else f"the first {len(stops)} of {made} beacons"

        def route(tx: Tx) -> Result:
            ids = [b.id for b in stops]
            nav = navigations.route(tx, ids, robot_id, self.fleet, self.settings.robot_stale_s)
            return Result(
                mode=Mode.GO,
                outcome=Outcome.NAVIGATING,
                transcript=text,
                timing=timing,
                beacons=stops,
                navigation=nav,
                notes=[f"a route through {covered}, in the order they were made"],
            )

        return Plan(commit=route)


def _recorder(mode: Mode, base: Result, candidates: list[poses.Pose], taken: str | None) -> Callable[[Tx], Result]:
    """The write that makes the beacons (add) or moves the taken one (edit)."""

    def create(tx: Tx) -> Result:
        events = [decisions.create_beacon(str(uuid.uuid4()), p.position, p.rotation, p.label) for p in candidates]
        created = tx.record_as(BeaconState, events)
        return replace(base, outcome=Outcome.CREATED, beacons=created, candidates=candidates)

    def move(tx: Tx) -> Result:
        [p] = candidates
        assert taken is not None  # checked before asking or deciding
        try:
            moved = beacons.move(tx, taken, None, position=p.position, rotation=p.rotation, label_id=p.label.id)
        except NotFound as exc:
            raise InvalidInput(f"beacon_id: {exc.detail}") from None
        return replace(base, outcome=Outcome.MOVED, beacons=[moved], candidates=candidates)

    return create if mode is Mode.ADD else move


def confirmed(q: Question, answer: str, timing: Timing) -> Callable[[Tx], Result]:
    """The write a yes to ``q`` makes: what was asked, as if it had been acted on then."""
    mode = Mode(q.mode)
    base = Result(
        mode=mode,
        outcome=Outcome.IGNORED,
        transcript=answer,
        timing=timing,
        labels=list(q.labels),
        notes=[f"'{answer}': yes to '{q.line()}' (heard '{q.transcript}')"],
        answers=q,
    )
    return _recorder(mode, base, list(q.candidates), q.taken)


def heard_in_trial(tx: Tx, result: Result) -> Result:
    """Records the command in the trial running on the caller's token, if one runs: what was heard
    and what came of it, ignored ones too (a failed attempt is a cost of the method)."""
    beacon_ids = tuple(b.id for b in result.beacons)
    # a yes is no command of its own: the one it answers was recorded (and counted) when asked
    mode = ANSWER_MODE if result.answers is not None else result.mode.value
    t = result.timing
    timing = P.CommandTiming(t.voice_s, t.voice_heard_s, t.stt_s, t.extract_s, t.clustering_s, t.total_s, t.ahead_s)
    labels = tuple(result.labels)
    heard = P.CommandHeard(mode, result.outcome.value, result.transcript, result.reason, beacon_ids, labels, timing)
    studies.heard(tx, heard)
    return result


def running_trial(store: EventStore, actor_name: str) -> TrialState | None:
    """The trial running on this token, if any (then even an answer that changes nothing is recorded)."""
    with store.read() as tx:
        return studies.current(tx, actor_name)


SPOKEN_OFF = "this trial is a manual one: place and move beacons by hand; spoken commands are off until it ends"


def refused_in_trial(tx: Tx, mode: str) -> None:
    """Records a spoken command a manual trial refused: an attempt, which costs the participant too."""
    studies.heard(tx, P.CommandHeard(mode, REFUSED, "", SPOKEN_OFF))


_WHAT = {Mode.TAKE: "select the beacon", Mode.GO: "send the robot", Mode.DELETE: "delete the beacon"}
