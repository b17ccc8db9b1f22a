"""A study of ways to place robot goals, as the paper ran one: conditions in a counterbalanced
order per participant, stages with ground-truth targets, and what a trial cost and how close it
came — a pure function of the events the trial's token caused between its start and its end.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import datetime
from enum import StrEnum

from .errors import InvalidInput
from .events import EventType, RecordedEvent, StreamType
from .geometry import Vec3, yaw_of
from .payloads import Instruction, StageTarget, StudyStage
from .state import BeaconState, HeardCommand, apply


class Condition(StrEnum):
    """How beacons are placed in a trial: by speech and pointing, or by hand (the paper's
    baseline role: point, press, then set the heading)."""

    MRPOS = "mrpos"
    MANUAL = "manual"


class Step(StrEnum):
    """What the experimenter sends the participant's device to show."""

    INSTRUCTIONS = "instructions"  # the next trial's, per stage and condition (the study carries them)
    CALIBRATION = "calibration"  # the paper's voice calibration: "Make an object here facing {place}"
    SUS = "sus"
    NASA_TLX = "nasa-tlx"
    DEMOGRAPHICS = "demographics"
    OVERALL = "overall"
    NONE = "none"  # nothing: the device's panel closes


SHEET_STEPS = frozenset({Step.SUS, Step.NASA_TLX, Step.DEMOGRAPHICS, Step.OVERALL})
AFTER_A_CONDITION = frozenset({Step.SUS, Step.NASA_TLX})  # the others are once per participant


def calibration_prompts(places: Iterable[str]) -> list[str]:
    """The paper's voice calibration: each place once, in its form."""
    return [f"Make an object here facing {p}" for p in dict.fromkeys(places)]


def instruction_for(instructions: Sequence[Instruction], condition: str, stage: str | None) -> str | None:
    """The study's instruction for a trial: the stage's own for the condition, else the condition's."""
    own = [i for i in instructions if i.condition == condition and i.stage == stage and stage is not None]
    general = [i for i in instructions if i.condition == condition and i.stage is None]
    found = own or general
    return found[0].text if found else None


def standing_facing(place: Vec3, yaw_deg: float, distance_m: float) -> Vec3:
    """The floor spot ``distance_m`` from ``place`` from which heading ``yaw_deg`` faces it (a
    stage's target is written as the place it faces, its heading and how far off it stands)."""
    yaw = math.radians(yaw_deg)
    return Vec3(place.x - distance_m * math.sin(yaw), 0.0, place.z - distance_m * math.cos(yaw))


def balanced_orders(conditions: Sequence[str]) -> list[tuple[str, ...]]:
    """The rows of a balanced Latin square (Williams 1949) over ``conditions``: each condition
    comes first equally often, and each follows each other equally often. Two conditions
    alternate; an odd number needs the square and its mirror (2n rows)."""
    n = len(conditions)
    first = [0]
    for k in range(1, n):
        first.append((k + 1) // 2 if k % 2 else n - k // 2)
    rows = [tuple(conditions[(c + i) % n] for c in first) for i in range(n)]
    if n % 2:
        rows += [tuple(reversed(r)) for r in rows]
    return rows


def order_for(conditions: Sequence[str], participant_index: int) -> tuple[str, ...]:
    """The conditions in the order the ``participant_index``-th participant (from 0) meets them."""
    rows = balanced_orders(conditions)
    return rows[participant_index % len(rows)]


def allocation(conditions: Sequence[str], seed: int, slot: int) -> tuple[str, ...]:
    """The order of allocation ``slot`` (from 0) in a study allocated with ``seed``: permuted
    blocks, each block every row of the balanced square once in an order drawn from the seed, so
    that any whole number of blocks is balanced and the next order cannot be guessed."""
    import random

    rows = balanced_orders(conditions)
    block, at = divmod(slot, len(rows))
    shuffled = list(rows)
    random.Random(f"mrpos allocation {seed} block {block}").shuffle(shuffled)
    return shuffled[at]


def free_slot(taken: Iterable[int]) -> int:
    """The first allocation slot nobody active holds: a withdrawn participant's slot goes to the
    next one registered, so the active participants stay balanced."""
    held = set(taken)
    return next(k for k in range(len(held) + 1) if k not in held)


@dataclass(frozen=True, slots=True)
class TargetResult:
    target: int  # its index in the stage
    beacon_id: str | None  # None: missing
    location_error_m: float | None
    rotation_error_deg: float | None


@dataclass(frozen=True, slots=True)
class TrialMetrics:
    duration_s: float  # completion time: the trial's start to its end
    adds: int
    edits: int
    undos: int
    deletes: int
    ignored: int
    targets: tuple[TargetResult, ...]
    missing: int
    extra: int
    # the paper's "time required to generate all MR-beacons": for spoken commands, each one's voice
    # plus processing, summed (ignored ones too: they cost the participant that time); for
    # placements and moves by hand, each gesture's press to release; None where nothing was timed
    generation_s: float | None = None
    breakdown: CommandBreakdown | None = None  # the paper's Table V for this trial's commands
    refused: int = 0  # spoken commands a manual trial refused (attempts: they cost time, change nothing)

    @property
    def location_errors(self) -> list[float]:
        return [t.location_error_m for t in self.targets if t.location_error_m is not None]

    @property
    def rotation_errors(self) -> list[float]:
        return [t.rotation_error_deg for t in self.targets if t.rotation_error_deg is not None]

    @property
    def location_error_mean(self) -> float | None:
        """Over the targets that have a beacon; None when none has."""
        errors = self.location_errors
        return sum(errors) / len(errors) if errors else None

    @property
    def rotation_error_mean(self) -> float | None:
        errors = self.rotation_errors
        return sum(errors) / len(errors) if errors else None


# a spoken command in these modes is one Add or one Edit action, however many beacons it makes;
# by the paper's count only when it made or moved them (a yes to a question is the action the
# question asked about: it counts by what it did)
ADD_MODES = frozenset({"add"})
EDIT_MODES = frozenset({"edit"})
ANSWER_MODE = "yes"  # what a trial records for the yes to a question
REFUSED = "refused"  # the outcome of a spoken command in a manual trial: an attempt the server refused
PERFORMED = {"created": ADD_MODES, "moved": EDIT_MODES}


def _counts(c: HeardCommand, count_ignored: bool) -> tuple[int, int]:
    """The (adds, edits) one spoken command counts for."""
    if count_ignored:  # every attempt counts, and a yes is part of the attempt it answers
        return int(c.mode in ADD_MODES), int(c.mode in EDIT_MODES)
    mode = {"created": "add", "moved": "edit"}.get(c.outcome) if c.mode == ANSWER_MODE else c.mode
    performed = c.outcome in PERFORMED and mode in PERFORMED[c.outcome]
    return int(performed and mode in ADD_MODES), int(performed and mode in EDIT_MODES)


def rotation_error_deg(yaw_deg: float, target_yaw_deg: float) -> float:
    """The angle between two headings, in [0, 180]."""
    d = (yaw_deg - target_yaw_deg) % 360.0
    return min(d, 360.0 - d)


def seconds_between(start_iso: str, end_iso: str) -> float:
    return (datetime.fromisoformat(end_iso) - datetime.fromisoformat(start_iso)).total_seconds()


def trial_metrics(
    actor: str,
    started_at: str,
    ended_at: str,
    events: Iterable[RecordedEvent],
    commands: Sequence[HeardCommand],
    targets: Sequence[StageTarget],
    count_ignored: bool = False,
) -> TrialMetrics:
    """What a trial cost and how close it came. ``count_ignored``: the study's declared rule,
    whether spoken commands that made or moved nothing count as actions.

    ``events``: the log between the trial's start and its end (or now, while it runs), in order;
    only the changes ``actor`` (the trial's token) made count. ``commands``: what it said, in
    order. A beacon event that shares a command's correlation id was made by that command; any
    other is a manual action: each beacon placed an Add, each move an Edit. The beacons scored
    are those the trial created and left standing; each target gets the one of them that a
    one-to-one assignment by least total floor distance gives it (Hungarian), so a spare beacon
    near a target never hides a missing one.
    """
    spoken = {c.correlation_id for c in commands if c.correlation_id is not None}
    counted = [_counts(c, count_ignored) for c in commands]
    adds = sum(a for a, _ in counted)
    edits = sum(e for _, e in counted)
    undo_requests: set[str | int] = set()
    deletes = 0
    by_hand_s: list[float] = []  # each timed placement or move by hand: press to release
    made: dict[str, BeaconState] = {}
    for ev in events:
        if ev.stream_type is not StreamType.BEACON:
            continue
        if ev.stream_id in made:  # a beacon of the trial: whoever changed it, it ends as it was left
            made[ev.stream_id] = apply(made[ev.stream_id], ev)  # type: ignore[assignment]
        if ev.meta.actor.name != actor:
            continue
        if ev.type is EventType.BEACON_CREATED and ev.stream_id not in made:
            made[ev.stream_id] = apply(None, ev)  # type: ignore[assignment]
        if ev.meta.undoes_seq is not None:
            undo_requests.add(ev.meta.correlation_id or ev.seq)  # one undo may take back several events
            continue
        by_hand = ev.meta.correlation_id is None or ev.meta.correlation_id not in spoken
        if ev.type is EventType.BEACON_CREATED and by_hand:
            adds += 1
        elif ev.type is EventType.BEACON_MOVED and by_hand:
            edits += 1
        if by_hand and (took := ev.payload.get("placed_in_s")) is not None:
            by_hand_s.append(float(took))
        elif ev.type is EventType.BEACON_DELETED:
            deletes += 1
    standing = [b for b in made.values() if not b.deleted]
    results = _assign(targets, standing)
    matched = sum(r.beacon_id is not None for r in results)
    return TrialMetrics(
        duration_s=seconds_between(started_at, ended_at),
        adds=adds,
        edits=edits,
        undos=len(undo_requests),
        deletes=deletes,
        ignored=sum(c.outcome == "ignored" for c in commands),
        refused=sum(c.outcome == REFUSED for c in commands),
        targets=tuple(results),
        missing=len(targets) - matched,
        extra=len(standing) - matched,
        generation_s=_generation(breakdown := CommandBreakdown.of(commands), by_hand_s),
        breakdown=breakdown,
    )


def _generation(spoken: CommandBreakdown | None, by_hand_s: Sequence[float]) -> float | None:
    if spoken is None and not by_hand_s:
        return None
    return (spoken.generation_s if spoken else 0.0) + sum(by_hand_s)


@dataclass(frozen=True, slots=True)
class CommandBreakdown:
    """A trial's spoken commands' times summed (s), as the paper's Table V breaks them down."""

    commands: int
    voice_s: float
    voice_heard_s: float | None  # None unless every command's was measured
    stt_s: float
    extract_s: float
    clustering_s: float
    server_s: float
    ahead_s: float = 0.0  # of stt_s and extract_s, what drafts did within voice_s

    @property
    def generation_s(self) -> float:
        return self.voice_s + self.stt_s + self.extract_s + self.clustering_s - self.ahead_s

    @classmethod
    def of(cls, commands: Sequence[HeardCommand]) -> CommandBreakdown | None:
        timed = [c.timing for c in commands if c.timing is not None]
        if not timed:
            return None
        heard = [t.voice_heard_s for t in timed]
        return cls(
            len(timed),
            sum(t.voice_s for t in timed),
            None if any(h is None for h in heard) else sum(h for h in heard if h is not None),
            sum(t.stt_s for t in timed),
            sum(t.extract_s for t in timed),
            sum(t.clustering_s for t in timed),
            sum(t.total_s for t in timed),
            sum(t.ahead_s for t in timed),
        )


def _assign(targets: Sequence[StageTarget], beacons: Sequence[BeaconState]) -> list[TargetResult]:
    if not targets:
        return []
    if not beacons:
        return [TargetResult(i, None, None, None) for i in range(len(targets))]
    # scipy's optimiser is imported when a trial is scored, not with the domain (the CLI's start)
    import numpy as np
    from scipy.optimize import linear_sum_assignment

    cost = np.array(
        [[math.hypot(b.position.x - t.position.x, b.position.z - t.position.z) for b in beacons] for t in targets]
    )
    rows, cols = linear_sum_assignment(cost)
    by_target = dict(zip(rows.tolist(), cols.tolist(), strict=True))
    out = []
    for i, t in enumerate(targets):
        j = by_target.get(i)
        if j is None:
            out.append(TargetResult(i, None, None, None))
            continue
        b = beacons[j]
        yaw = math.degrees(yaw_of(b.rotation))
        out.append(TargetResult(i, b.id, float(cost[i, j]), rotation_error_deg(yaw, t.yaw_deg)))
    return out


def check_stage(stage: StudyStage) -> None:
    """A stage's targets stand on the floor and have a finite heading."""
    if not stage.name.strip():
        raise InvalidInput("a stage needs a name")
    if not stage.targets:
        raise InvalidInput(f"stage {stage.name!r} has no targets")
    for t in stage.targets:
        if not all(math.isfinite(v) for v in (t.position.x, t.position.y, t.position.z, t.yaw_deg)):
            raise InvalidInput(f"stage {stage.name!r}: a target's position and yaw must be finite numbers")
