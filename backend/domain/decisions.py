"""Commands decided against current state: each returns the events to record, or raises.

Nothing here reads or writes storage; the caller loads the states and records the result
in one transaction.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable

from .errors import Conflict, InvalidInput
from .events import EventType, NewEvent, RecordedEvent, StreamType
from .geometry import Quat, Vec3, facing, normalised
from .state import TERMINAL_STATUSES, BeaconState, LabelState, NavigationState, State, name_key

NAME_MAX = 64
ALIASES_MAX = 16
_SPACES = re.compile(r"\s+")


class _Unset:
    """Marks a field a PATCH leaves as it is (distinct from an explicit null)."""

    def __repr__(self) -> str:
        return "UNSET"


UNSET = _Unset()


# Characters that reorder or hide text (bidi overrides and isolates): a name must read as it is.
_BIDI_CONTROLS = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def clean_name(raw: str, what: str = "name") -> str:
    name = _SPACES.sub(" ", raw).strip()
    if not 1 <= len(name) <= NAME_MAX:
        raise InvalidInput(f"{what} must be 1 to {NAME_MAX} characters after trimming spaces; got {len(name)}")
    for ch in name:
        if ch in _BIDI_CONTROLS:
            raise InvalidInput(f"{what} must not hold bidirectional control characters (U+{ord(ch):04X})")
        if unicodedata.category(ch) == "Cc":
            raise InvalidInput(f"{what} must not hold control characters (U+{ord(ch):04X})")
    if all(unicodedata.category(ch) in ("Cf", "Zs", "Zl", "Zp", "Mn") for ch in name):
        raise InvalidInput(f"{what} must hold a visible character, not only spaces, marks or zero-width characters")
    return name


def clean_aliases(raw: Iterable[str], own_name: str) -> list[str]:
    aliases: list[str] = []
    seen = {name_key(own_name)}
    for a in raw:
        alias = clean_name(a, "alias")
        if name_key(alias) not in seen:
            seen.add(name_key(alias))
            aliases.append(alias)
    if len(aliases) > ALIASES_MAX:
        raise InvalidInput(f"a label takes at most {ALIASES_MAX} aliases")
    return aliases


def _check_names_free(label_id: str, names: Iterable[str], live: Iterable[LabelState]) -> None:
    """A spoken name must pick out one label, so names and aliases are unique across live labels."""
    taken: dict[str, LabelState] = {}
    for other in live:
        if other.id == label_id or other.deleted:
            continue
        for n in (other.name, *other.aliases):
            taken[name_key(n)] = other
    for n in names:
        owner = taken.get(name_key(n))
        if owner is not None:
            raise Conflict(
                f"'{n}' already names label '{owner.name}' ({owner.id}); label names and aliases must be unique",
                label_id=owner.id,
            )


def _label_event(state_or_id: LabelState | str, version: int, etype: EventType, payload: dict) -> NewEvent:
    sid = state_or_id if isinstance(state_or_id, str) else state_or_id.id
    return NewEvent(sid, StreamType.LABEL, version, etype, payload)


def create_label(label_id: str, name: str, aliases: Iterable[str], position: Vec3, live: list[LabelState]) -> NewEvent:
    name = clean_name(name)
    alias_list = clean_aliases(aliases, name)
    _check_names_free(label_id, [name, *alias_list], live)
    return _label_event(
        label_id, 1, EventType.LABEL_CREATED, {"name": name, "aliases": alias_list, "position": position.as_dict()}
    )


def change_label(
    state: LabelState,
    live: list[LabelState],
    *,
    name: str | _Unset = UNSET,
    aliases: Iterable[str] | _Unset = UNSET,
    position: Vec3 | _Unset = UNSET,
) -> list[NewEvent]:
    """One event per attribute that really changes; an unchanged PATCH records nothing."""
    events: list[NewEvent] = []
    version = state.version
    new_name = state.name if isinstance(name, _Unset) else clean_name(name)
    new_aliases = list(state.aliases) if isinstance(aliases, _Unset) else clean_aliases(aliases, new_name)
    if new_name != state.name or new_aliases != list(state.aliases):
        _check_names_free(state.id, [new_name, *new_aliases], live)
    if new_name != state.name:
        version += 1
        events.append(
            _label_event(state, version, EventType.LABEL_RENAMED, {"name": new_name, "previous_name": state.name})
        )
    if new_aliases != list(state.aliases):
        version += 1
        events.append(
            _label_event(
                state,
                version,
                EventType.LABEL_ALIASES_CHANGED,
                {"aliases": new_aliases, "previous_aliases": list(state.aliases)},
            )
        )
    if not isinstance(position, _Unset) and position != state.position:
        version += 1
        events.append(
            _label_event(
                state,
                version,
                EventType.LABEL_MOVED,
                {"position": position.as_dict(), "previous_position": state.position.as_dict()},
            )
        )
    return events


def delete_label(state: LabelState) -> NewEvent:
    return _label_event(state, state.version + 1, EventType.LABEL_DELETED, {})


def create_beacon(beacon_id: str, position: Vec3, rotation: Quat | None, label: LabelState | None) -> NewEvent:
    """A rotation given wins; without one the beacon faces its label across the floor."""
    if rotation is not None:
        rot = normalised(rotation)
    elif label is not None:
        rot = facing(position, label.position)
    else:
        raise InvalidInput("a beacon needs a rotation, or a label_id to face")
    payload = {
        "position": position.as_dict(),
        "rotation": rot.as_dict(),
        "label_id": label.id if label else None,
    }
    return NewEvent(beacon_id, StreamType.BEACON, 1, EventType.BEACON_CREATED, payload)


def move_beacon(
    state: BeaconState,
    *,
    position: Vec3 | _Unset = UNSET,
    rotation: Quat | _Unset = UNSET,
    label: LabelState | None | _Unset = UNSET,
    current_label: LabelState | None = None,
) -> list[NewEvent]:
    """Re-pose a beacon. One that faces a label keeps facing it when moved, unless a rotation is given.

    ``label`` None stops facing a label; ``current_label`` is the live label the beacon faces now.
    """
    new_pos = state.position if isinstance(position, _Unset) else position
    if isinstance(label, _Unset):
        new_label_id, aim_at = state.label_id, current_label
    else:
        new_label_id, aim_at = (label.id if label else None), label
    if not isinstance(rotation, _Unset):
        rot = normalised(rotation)
    elif aim_at is not None and (new_pos != state.position or new_label_id != state.label_id):
        rot = facing(new_pos, aim_at.position)
    else:
        rot = state.rotation
    if new_pos == state.position and rot == state.rotation and new_label_id == state.label_id:
        return []
    payload = {
        "position": new_pos.as_dict(),
        "rotation": rot.as_dict(),
        "label_id": new_label_id,
        "previous_position": state.position.as_dict(),
        "previous_rotation": state.rotation.as_dict(),
        "previous_label_id": state.label_id,
    }
    return [NewEvent(state.id, StreamType.BEACON, state.version + 1, EventType.BEACON_MOVED, payload)]


def delete_beacon(state: BeaconState) -> NewEvent:
    return NewEvent(state.id, StreamType.BEACON, state.version + 1, EventType.BEACON_DELETED, {})


_SWAPPED = {
    EventType.LABEL_RENAMED: (("name", "previous_name"),),
    EventType.LABEL_ALIASES_CHANGED: (("aliases", "previous_aliases"),),
    EventType.LABEL_MOVED: (("position", "previous_position"),),
    EventType.BEACON_MOVED: (
        ("position", "previous_position"),
        ("rotation", "previous_rotation"),
        ("label_id", "previous_label_id"),
    ),
}
_OPPOSITE = {
    EventType.LABEL_CREATED: EventType.LABEL_DELETED,
    EventType.LABEL_RESTORED: EventType.LABEL_DELETED,
    EventType.LABEL_DELETED: EventType.LABEL_RESTORED,
    EventType.BEACON_CREATED: EventType.BEACON_DELETED,
    EventType.BEACON_RESTORED: EventType.BEACON_DELETED,
    EventType.BEACON_DELETED: EventType.BEACON_RESTORED,
}


def compensate(ev: RecordedEvent, state: State, live_labels: list[LabelState]) -> NewEvent:
    """The event that takes ``ev`` back, appended after ``state`` (the stream's state now).

    The caller checks that nothing else happened on the stream since ``ev``. Undoing a
    compensating event is itself a compensation, which is how redo works.
    """
    if ev.stream_type is StreamType.NAVIGATION:
        raise Conflict(f"event {ev.seq} is a navigation report; navigations are cancelled, not undone")
    if ev.type in _SWAPPED:
        payload = dict(ev.payload)
        for now, before in _SWAPPED[ev.type]:
            payload[now], payload[before] = ev.payload[before], ev.payload[now]
        etype = ev.type
    else:
        etype, payload = _OPPOSITE[ev.type], {}
    if isinstance(state, LabelState):
        restoring = etype is EventType.LABEL_RESTORED
        if restoring or etype in (EventType.LABEL_RENAMED, EventType.LABEL_ALIASES_CHANGED):
            name = payload.get("name", state.name)
            aliases = payload.get("aliases", list(state.aliases))
            _check_names_free(state.id, [name, *aliases], live_labels)
    return NewEvent(ev.stream_id, ev.stream_type, state.version + 1, etype, payload, undoes_seq=ev.seq)



# --- navigation -----------------------------------------------------------------------------

# Which robot-side report may follow which status. Terminal statuses take no further reports.
_REPORT_FROM = {
    EventType.NAVIGATION_ACCEPTED: {"requested"},
    EventType.NAVIGATION_REJECTED: {"requested"},
    EventType.NAVIGATION_SENT: {"requested"},
    EventType.NAVIGATION_PROGRESSED: {"requested", "accepted", "active"},
    EventType.NAVIGATION_SUCCEEDED: {"requested", "accepted", "active"},
    EventType.NAVIGATION_FAILED: {"requested", "accepted", "active"},
    EventType.NAVIGATION_CANCELED: {"requested", "accepted", "active"},
}
REPORTS = {
    "accepted": EventType.NAVIGATION_ACCEPTED,
    "rejected": EventType.NAVIGATION_REJECTED,
    "sent": EventType.NAVIGATION_SENT,
    "active": EventType.NAVIGATION_PROGRESSED,
    "succeeded": EventType.NAVIGATION_SUCCEEDED,
    "failed": EventType.NAVIGATION_FAILED,
    "canceled": EventType.NAVIGATION_CANCELED,
}


def request_navigation(navigation_id: str, beacon: BeaconState, robot_id: str | None) -> NewEvent:
    """Go: the goal is the beacon's pose now; moving the beacon later does not redirect this robot."""
    payload = {
        "beacon_id": beacon.id,
        "robot_id": robot_id,
        "position": beacon.position.as_dict(),
        "rotation": beacon.rotation.as_dict(),
    }
    return NewEvent(navigation_id, StreamType.NAVIGATION, 1, EventType.NAVIGATION_REQUESTED, payload)


def cancel_navigation(state: NavigationState) -> list[NewEvent]:
    if state.status in TERMINAL_STATUSES:
        raise Conflict(f"navigation {state.id} is {state.status} already; there is nothing to cancel")
    if state.cancel_requested:
        return []
    return [NewEvent(state.id, StreamType.NAVIGATION, state.version + 1, EventType.NAVIGATION_CANCEL_REQUESTED, {})]


def report_navigation(state: NavigationState, status: str, details: dict) -> NewEvent:
    etype = REPORTS.get(status)
    if etype is None:
        raise InvalidInput(f"status must be one of {', '.join(REPORTS)}")
    if state.status not in _REPORT_FROM[etype]:
        raise Conflict(f"navigation {state.id} is {state.status}; it cannot become {status}", navigation_status=state.status)
    return NewEvent(state.id, StreamType.NAVIGATION, state.version + 1, etype, details)
