"""What can happen to labels, beacons, navigations and studies, as recorded facts.

An event is named for what happened. Its payload carries enough (including the previous values)
that its compensating event can be derived from the event alone, so undo never needs a replay.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any


class StreamType(StrEnum):
    LABEL = "label"
    BEACON = "beacon"
    NAVIGATION = "navigation"
    STUDY = "study"
    TRIAL = "trial"


class EventType(StrEnum):
    LABEL_CREATED = "LabelCreated"
    LABEL_RENAMED = "LabelRenamed"
    LABEL_ALIASES_CHANGED = "LabelAliasesChanged"
    LABEL_MOVED = "LabelMoved"
    LABEL_DELETED = "LabelDeleted"
    LABEL_RESTORED = "LabelRestored"
    BEACON_CREATED = "BeaconCreated"
    BEACON_MOVED = "BeaconMoved"
    BEACON_DELETED = "BeaconDeleted"
    BEACON_RESTORED = "BeaconRestored"
    NAVIGATION_REQUESTED = "NavigationRequested"
    NAVIGATION_CANCEL_REQUESTED = "NavigationCancelRequested"
    NAVIGATION_ACCEPTED = "NavigationAccepted"
    NAVIGATION_REJECTED = "NavigationRejected"
    NAVIGATION_PROGRESSED = "NavigationProgressed"
    NAVIGATION_SUCCEEDED = "NavigationSucceeded"
    NAVIGATION_FAILED = "NavigationFailed"
    NAVIGATION_CANCELED = "NavigationCanceled"
    NAVIGATION_REPLACED = "NavigationReplaced"  # the robot was given a newer goal before this one ended
    NAVIGATION_SENT = "NavigationSent"
    STUDY_CREATED = "StudyCreated"
    PARTICIPANT_REGISTERED = "ParticipantRegistered"
    PARTICIPANT_WITHDRAWN = "ParticipantWithdrawn"
    QUESTIONNAIRE_ANSWERED = "QuestionnaireAnswered"
    TRIAL_STARTED = "TrialStarted"
    COMMAND_HEARD = "CommandHeard"
    TRIAL_ENDED = "TrialEnded"
    CONSENT_RECORDED = "ConsentRecorded"
    PROMPT_SENT = "PromptSent"
    PROMPT_DONE = "PromptDone"


# Streams whose events a person takes back with undo; the others are cancelled (navigations) or
# are a study's record, which stays as it happened.
UNDOABLE = frozenset({StreamType.LABEL, StreamType.BEACON})

# The payload schema each event type is written with today; older ones are upcast on read.
CURRENT_SCHEMA: dict[str, int] = {t.value: 1 for t in EventType}
CURRENT_SCHEMA[EventType.BEACON_CREATED] = 2
CURRENT_SCHEMA[EventType.COMMAND_HEARD] = 2


@dataclass(frozen=True, slots=True)
class NewEvent:
    """An event decided by the domain, not yet recorded. ``version`` is its place in the stream."""

    stream_id: str
    stream_type: StreamType
    version: int
    type: EventType
    payload: dict[str, Any]
    undoes_seq: int | None = None
    schema_version: int = field(default=0)

    def __post_init__(self) -> None:
        if not self.schema_version:
            object.__setattr__(self, "schema_version", CURRENT_SCHEMA[self.type])


class Role(StrEnum):
    """What a token may do: viewers read; headsets edit labels and beacons; the daemon reports robot
    state; admins do everything."""

    ADMIN = "admin"
    HEADSET = "headset"
    DAEMON = "daemon"
    VIEWER = "viewer"


@dataclass(frozen=True, slots=True)
class Actor:
    """Who caused a change: a token's name and role (or a local operator for CLI work).

    ``robot``: the one robot a daemon token speaks for, or None (any robot); not part of who it
    is, so not recorded with its events."""

    name: str
    role: str
    robot: str | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class EventMeta:
    actor: Actor
    recorded_at: str  # ISO 8601 UTC
    correlation_id: str | None = None
    idempotency_key: str | None = None
    undoes_seq: int | None = None


@dataclass(frozen=True, slots=True)
class RecordedEvent:
    """An event as the log holds it, after upcasting to the current payload schema."""

    seq: int
    stream_id: str
    stream_type: StreamType
    version: int
    type: EventType
    schema_version: int
    payload: dict[str, Any]
    meta: EventMeta

    def as_dict(self) -> dict[str, Any]:
        return {
            "seq": self.seq,
            "stream_id": self.stream_id,
            "stream_type": self.stream_type.value,
            "version": self.version,
            "type": self.type.value,
            "schema_version": self.schema_version,
            "payload": self.payload,
            "metadata": {
                "actor": {"name": self.meta.actor.name, "role": self.meta.actor.role},
                "recorded_at": self.meta.recorded_at,
                "correlation_id": self.meta.correlation_id,
                "idempotency_key": self.meta.idempotency_key,
                "undoes": self.meta.undoes_seq,
            },
        }
