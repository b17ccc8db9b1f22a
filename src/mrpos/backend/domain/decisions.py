"""Commands decided against current state: each returns the events to record, or raises.

Nothing here reads or writes storage; the caller loads the states and records the result
in one transaction.
"""

from __future__ import annotations

import math
import re
import unicodedata
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from itertools import pairwise

from confusable_homoglyphs import categories, confusables

from . import payloads as P
from .errors import Conflict, Forbidden, InvalidInput
from .events import UNDOABLE, EventType, NewEvent, RecordedEvent, StreamType
from .geometry import Quat, Vec3, facing, normalised
from .payloads import ROUTE_MAX, new_event
from .state import (
    REPORTS,
    TERMINAL_STATUSES,
    BeaconState,
    LabelState,
    NavigationState,
    NavigationStatus,
    State,
    name_key,
)

NAME_MAX = 64
ALIASES_MAX = 16
_SPACES = re.compile(r"\s+")


class _Unset:
    """Marks a field a PATCH leaves as it is (distinct from an explicit null)."""

    def __repr__(self) -> str:
        return "UNSET"


UNSET = _Unset()


# Invisible characters that are not format characters (Cf): the combining grapheme joiner,
# Hangul fillers, variation selectors and Mongolian free variation selectors.
_INVISIBLE = frozenset(
    "\u034f\u115f\u1160\u3164\uffa0\u180b\u180c\u180d\u180f" + "".join(chr(c) for c in range(0xFE00, 0xFE10))
)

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
        if unicodedata.category(ch) == "Cf" or ch in _INVISIBLE:
            # "do\u200bor" reads as "door" but is another name: two places nobody can tell apart
            raise InvalidInput(
                f"{what} must not hold invisible characters: U+{ord(ch):04X} "
                f"({unicodedata.name(ch, 'unnamed')}) at position {name.index(ch) + 1}"
            )
    if all(unicodedata.category(ch) in ("Zs", "Zl", "Zp", "Mn") for ch in name):
        raise InvalidInput(f"{what} must hold a visible character, not only spaces or marks")
    for word in unicodedata.normalize("NFC", name).split(" "):  # "Cafe\u0301" is "Café": one script
        if confusables.is_dangerous(word):
            scripts = ", ".join(sorted(categories.unique_aliases(word) - {"COMMON", "INHERITED"}))
            raise InvalidInput(
                f"{what} mixes scripts in the word '{word}' ({scripts}) with letters that look alike: "
                "write each word in one script"
            )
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


def _label_event(state_or_id: LabelState | str, version: int, etype: EventType, payload: P.Payload) -> NewEvent:
    sid = state_or_id if isinstance(state_or_id, str) else state_or_id.id
    return new_event(sid, StreamType.LABEL, version, etype, payload)


def create_label(label_id: str, name: str, aliases: Iterable[str], position: Vec3, live: list[LabelState]) -> NewEvent:
    name = clean_name(name)
    alias_list = clean_aliases(aliases, name)
    _check_names_free(label_id, [name, *alias_list], live)
    return _label_event(
        label_id, 1, EventType.LABEL_CREATED, P.LabelCreated(name=name, aliases=tuple(alias_list), position=position)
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
        events.append(_label_event(state, version, EventType.LABEL_RENAMED, P.LabelRenamed(new_name, state.name)))
    if new_aliases != list(state.aliases):
        version += 1
        events.append(
            _label_event(
                state,
                version,
                EventType.LABEL_ALIASES_CHANGED,
                P.LabelAliasesChanged(tuple(new_aliases), state.aliases),
            )
        )
    if not isinstance(position, _Unset) and position != state.position:
        version += 1
        events.append(
            _label_event(
                state,
                version,
                EventType.LABEL_MOVED,
                P.LabelMoved(position, state.position),
            )
        )
    return events


def delete_label(state: LabelState) -> NewEvent:
    return _label_event(state, state.version + 1, EventType.LABEL_DELETED, P.Nothing())


def create_beacon(
    beacon_id: str, position: Vec3, rotation: Quat | None, label: LabelState | None, placed_in_s: float | None = None
) -> NewEvent:
    """A rotation given wins; without one the beacon faces its label across the floor.
    ``placed_in_s``: placed by hand, how long its gesture took (a study's generation time)."""
    if rotation is not None:
        rot = normalised(rotation)
    elif label is not None:
        rot = facing(position, label.position)
    else:
        raise InvalidInput("a beacon needs a rotation, or a label_id to face")
    payload = P.BeaconCreated(position, rot, label.id if label else None, placed_in_s)
    return new_event(beacon_id, StreamType.BEACON, 1, EventType.BEACON_CREATED, payload)


def move_beacon(
    state: BeaconState,
    *,
    position: Vec3 | _Unset = UNSET,
    rotation: Quat | _Unset = UNSET,
    label: LabelState | None | _Unset = UNSET,
    current_label: LabelState | None = None,
    placed_in_s: float | None = None,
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
    payload = P.BeaconMoved(new_pos, rot, new_label_id, state.position, state.rotation, state.label_id, placed_in_s)
    return [new_event(state.id, StreamType.BEACON, state.version + 1, EventType.BEACON_MOVED, payload)]


def delete_beacon(state: BeaconState) -> NewEvent:
    return new_event(state.id, StreamType.BEACON, state.version + 1, EventType.BEACON_DELETED, P.Nothing())


def restore_beacon(state: BeaconState) -> NewEvent:
    return new_event(state.id, StreamType.BEACON, state.version + 1, EventType.BEACON_RESTORED, P.Nothing())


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
    if ev.stream_type not in UNDOABLE:
        raise Conflict(f"event {ev.seq} is part of a study's record, which stays as it happened")
    reverse = P.reversed_change(P.decode(ev.type, ev.payload))
    if reverse is not None:
        etype, payload = ev.type, reverse
    else:
        etype, payload = _OPPOSITE[ev.type], P.Nothing()
    if isinstance(state, LabelState):
        if isinstance(payload, P.LabelRenamed):
            _check_names_free(state.id, [payload.name, *state.aliases], live_labels)
        elif isinstance(payload, P.LabelAliasesChanged):
            _check_names_free(state.id, [state.name, *payload.aliases], live_labels)
        elif etype is EventType.LABEL_RESTORED:
            _check_names_free(state.id, [state.name, *state.aliases], live_labels)
    return new_event(ev.stream_id, ev.stream_type, state.version + 1, etype, payload, undoes_seq=ev.seq)


# --- navigation -----------------------------------------------------------------------------

# Which robot-side report may follow which status. Terminal statuses take no further reports.
_OPEN = {NavigationStatus.REQUESTED, NavigationStatus.ACCEPTED, NavigationStatus.ACTIVE}
_REPORT_FROM = {
    EventType.NAVIGATION_ACCEPTED: {NavigationStatus.REQUESTED},
    EventType.NAVIGATION_REJECTED: {NavigationStatus.REQUESTED},
    EventType.NAVIGATION_SENT: {NavigationStatus.REQUESTED},
    EventType.NAVIGATION_PROGRESSED: _OPEN,
    EventType.NAVIGATION_SUCCEEDED: _OPEN,
    EventType.NAVIGATION_FAILED: _OPEN,
    EventType.NAVIGATION_CANCELED: _OPEN,
    EventType.NAVIGATION_REPLACED: _OPEN,
}


@dataclass(frozen=True)
class FleetRobot:
    """A robot a Go may be given to: where it is (target frame) and whether it is driving."""

    robot_id: str
    position: Vec3
    free: bool


NO_ROBOT_KNOWN = (
    "no robot has reported a pose lately (a robot reports one once it is localised: Nav2 needs an "
    "initial pose first): name the robot to send (robot_id), or wait until one reports"
)


@dataclass(frozen=True)
class Chosen:
    """The robot a Go that named none was given to, and how near it was measured."""

    robot_id: str
    distance_m: float
    measured: str  # "path on its map" or "straight line"
    free: bool

    def said(self) -> str:
        who = "nearest free robot" if self.free else "nearest robot (none is free)"
        return f"{who}, {self.distance_m:.1f} m by {self.measured}"


def choose_robot(
    goal: Vec3, fleet: Iterable[FleetRobot], path_m: Callable[[FleetRobot], float | None] | None = None
) -> Chosen:
    """Which robot a Go that names none is for, so that exactly one daemon takes it: the nearest
    free robot; none free, the nearest (it preempts only its own goal). With no robot known (none
    has reported a pose lately) nobody is sent: a Go every daemon took would send every robot.
    Nearness is the length of the robot's path on its own map where ``path_m`` gives one (walls
    between straight-line neighbours count), else the straight line in the target frame; the
    answer says which."""
    robots = list(fleet)
    if not robots:
        raise Conflict(NO_ROBOT_KNOWN)
    pool = [r for r in robots if r.free] or robots

    def measured(r: FleetRobot) -> Chosen:
        on_map = path_m(r) if path_m is not None else None
        if on_map is not None:
            return Chosen(r.robot_id, on_map, "path on its map", r.free)
        return Chosen(r.robot_id, math.hypot(r.position.x - goal.x, r.position.z - goal.z), "straight line", r.free)

    return min((measured(r) for r in pool), key=lambda c: (c.distance_m, c.robot_id))


def request_navigation(
    navigation_id: str, beacon: BeaconState, robot_id: str | None, chosen: str | None = None
) -> NewEvent:
    """Go: the goal is the beacon's pose now; moving the beacon later does not redirect this robot.
    ``chosen``: how the server chose the robot, where the request named none."""
    payload = P.NavigationRequested(
        beacon_id=beacon.id, robot_id=robot_id, position=beacon.position, rotation=beacon.rotation, chosen=chosen
    )
    return new_event(navigation_id, StreamType.NAVIGATION, 1, EventType.NAVIGATION_REQUESTED, payload)


def request_route(
    navigation_id: str, stops: list[BeaconState], robot_id: str | None, chosen: str | None = None
) -> NewEvent:
    """A route: the stops' poses now, in the order given; the robot ends at the last one."""
    if len(stops) < 2:
        raise InvalidInput("a route has two or more beacons; to send a robot to one, use its Go")
    if len(stops) > ROUTE_MAX:
        raise InvalidInput(f"a route has at most {ROUTE_MAX} beacons, not {len(stops)}")
    repeats = [b.id for a, b in pairwise(stops) if a.id == b.id]
    if repeats:
        raise InvalidInput(f"beacon {repeats[0]} follows itself in the route; a robot already there cannot go there")
    waypoints = tuple(P.Waypoint(b.id, b.position, b.rotation) for b in stops)
    last = stops[-1]
    payload = P.NavigationRequested(
        beacon_id=last.id,
        robot_id=robot_id,
        position=last.position,
        rotation=last.rotation,
        waypoints=waypoints,
        chosen=chosen,
    )
    return new_event(navigation_id, StreamType.NAVIGATION, 1, EventType.NAVIGATION_REQUESTED, payload)


def cancel_navigation(state: NavigationState) -> list[NewEvent]:
    if state.status in TERMINAL_STATUSES:
        raise Conflict(f"navigation {state.id} is {state.status} already; there is nothing to cancel")
    if state.cancel_requested:
        return []
    return [
        new_event(
            state.id, StreamType.NAVIGATION, state.version + 1, EventType.NAVIGATION_CANCEL_REQUESTED, P.Nothing()
        )
    ]


# Progress is recorded at most this often per navigation; reports in between are superseded by
# the next one (a daemon sends feedback as fast as Nav2 gives it, and each recorded one is an event
# every headset receives).
PROGRESS_EVERY_S = 1.0


def progress_superseded(
    state: NavigationState, status: NavigationStatus, seconds_since_update: float, waypoint: int | None = None
) -> bool:
    """Whether a progress report may be left unrecorded: the last one is still fresh, and it names
    the same stop of a route (a route's next stop is news however soon it comes: a short leg would
    otherwise go unreported)."""
    return (
        status is NavigationStatus.ACTIVE
        and state.status is NavigationStatus.ACTIVE
        and 0 <= seconds_since_update < PROGRESS_EVERY_S
        and waypoint == (state.feedback or {}).get("waypoint")
    )


def reporting_robot(state: NavigationState, named: str | None, bound: str | None) -> str | None:
    """The robot a report is about: the one its daemon's token is bound to, else the one it names.
    A navigation a robot has reported on is that robot's; no report may give it to another."""
    if bound is not None and named not in (None, bound):
        raise Forbidden(f"this daemon's token speaks for robot {bound}, not {named}")
    robot = bound or named
    if state.robot_id is not None and robot is not None and robot != state.robot_id:
        raise Forbidden(f"navigation {state.id} is robot {state.robot_id}'s; robot {robot} may not report on it")
    if bound is not None and state.robot_id is None and state.status is not NavigationStatus.REQUESTED:
        raise Forbidden(
            f"navigation {state.id} was taken up without naming a robot; robot {bound} may not report on it"
        )
    return robot


def report_navigation(state: NavigationState, status: NavigationStatus, report: P.NavigationReport) -> NewEvent:
    etype = REPORTS[status]
    if state.status not in _REPORT_FROM[etype]:
        raise Conflict(
            f"navigation {state.id} is {state.status}; it cannot become {status}", navigation_status=state.status
        )
    check_waypoint(state, report)
    return new_event(state.id, StreamType.NAVIGATION, state.version + 1, etype, report)


def check_waypoint(state: NavigationState, report: P.NavigationReport) -> None:
    """A report's stop must be one of the navigation's (a Go has one, stop 0)."""
    stops = len(state.waypoints) or 1
    if report.waypoint is not None and report.waypoint >= stops:
        raise InvalidInput(f"waypoint {report.waypoint}: navigation {state.id} has {stops} stop(s), counted from 0")
