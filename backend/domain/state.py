"""Current state of each label and beacon, and the pure fold that derives it from events.

The SQLite projection, the rebuild command and time travel all use ``apply`` so that they can
never disagree about what a history means.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .events import EventType, RecordedEvent, StreamType
from .geometry import Quat, Vec3


@dataclass(frozen=True, slots=True, kw_only=True)
class Audited:
    """What every stream's state records about its own history."""

    id: str
    version: int
    deleted: bool
    created_by: str
    created_seq: int
    updated_seq: int
    created_at: str
    updated_at: str


@dataclass(frozen=True, slots=True, kw_only=True)
class LabelState(Audited):
    name: str
    aliases: tuple[str, ...]
    position: Vec3


@dataclass(frozen=True, slots=True, kw_only=True)
class BeaconState(Audited):
    position: Vec3
    rotation: Quat
    label_id: str | None


State = LabelState | BeaconState


def name_key(name: str) -> str:
    """The form in which two label names count as the same name."""
    return name.casefold()


def _created(ev: RecordedEvent) -> dict:
    return {
        "id": ev.stream_id,
        "version": ev.version,
        "deleted": False,
        "created_by": ev.meta.actor.name,
        "created_seq": ev.seq,
        "updated_seq": ev.seq,
        "created_at": ev.meta.recorded_at,
        "updated_at": ev.meta.recorded_at,
    }


def _touch(state, ev: RecordedEvent, **changes):
    return replace(state, version=ev.version, updated_seq=ev.seq, updated_at=ev.meta.recorded_at, **changes)


def apply(state: State | None, ev: RecordedEvent) -> State:
    """The state of ``ev``'s stream after ``ev``, given the state before it (None before creation)."""
    p = ev.payload
    match ev.type:
        case EventType.LABEL_CREATED:
            return LabelState(
                name=p["name"],
                aliases=tuple(p.get("aliases", ())),
                position=Vec3.from_dict(p["position"]),
                **_created(ev),
            )
        case EventType.BEACON_CREATED:
            return BeaconState(
                position=Vec3.from_dict(p["position"]),
                rotation=Quat.from_dict(p["rotation"]),
                label_id=p.get("label_id"),
                **_created(ev),
            )
    if state is None:
        raise ValueError(f"{ev.type} at seq {ev.seq} precedes the creation of stream {ev.stream_id}")
    match ev.type:
        case EventType.LABEL_RENAMED:
            return _touch(state, ev, name=p["name"])
        case EventType.LABEL_ALIASES_CHANGED:
            return _touch(state, ev, aliases=tuple(p["aliases"]))
        case EventType.LABEL_MOVED:
            return _touch(state, ev, position=Vec3.from_dict(p["position"]))
        case EventType.BEACON_MOVED:
            return _touch(
                state,
                ev,
                position=Vec3.from_dict(p["position"]),
                rotation=Quat.from_dict(p["rotation"]),
                label_id=p.get("label_id"),
            )
        case EventType.LABEL_DELETED | EventType.BEACON_DELETED:
            return _touch(state, ev, deleted=True)
        case EventType.LABEL_RESTORED | EventType.BEACON_RESTORED:
            return _touch(state, ev, deleted=False)
    raise ValueError(f"unknown event type {ev.type}")


@dataclass
class World:
    """Every stream's state after some prefix of the log (time travel, rebuild)."""

    labels: dict[str, LabelState]
    beacons: dict[str, BeaconState]
    seq: int = 0

    @classmethod
    def empty(cls) -> "World":
        return cls({}, {})

    def apply(self, ev: RecordedEvent) -> None:
        table = self.labels if ev.stream_type is StreamType.LABEL else self.beacons
        table[ev.stream_id] = apply(table.get(ev.stream_id), ev)
        self.seq = ev.seq
