"""Audit, time travel and undo. Undo appends compensating events; the log is never rewritten."""

from __future__ import annotations

from ..domain.decisions import compensate
from ..domain.errors import Conflict, NotFound
from ..domain.events import UNDOABLE, RecordedEvent
from ..domain.state import State, World
from ..store import projector, queries, recorder
from ..store.event_store import Tx

# How far back POST /v1/undo looks for the caller's latest change, in events of that caller.
_UNDO_SCAN_PAGE = 200


def event(tx: Tx, seq: int) -> RecordedEvent:
    ev = recorder.get(tx.conn, seq)
    if ev is None:
        raise NotFound(f"no event with seq {seq}")
    return ev


def state_at(tx: Tx, seq: int | None) -> World:
    """Live labels and beacons after event ``seq`` (now, when None)."""
    head = recorder.head(tx.conn)
    if seq is None:
        return World(
            {s.id: s for s in queries.list_labels(tx.conn)},
            {s.id: s for s in queries.list_beacons(tx.conn)},
            head,
        )
    if seq > head:
        raise NotFound(f"the log ends at event {head}; there is no state after event {seq} yet")
    return projector.replay(tx.conn, seq)


def _undo_depth(tx: Tx, ev: RecordedEvent) -> int:
    """0 for an original change, 1 for its undo, 2 for the redo, ..."""
    depth = 0
    while ev.meta.undoes_seq is not None:
        ev = event(tx, ev.meta.undoes_seq)
        depth += 1
    return depth


def _in_effect(events: list[RecordedEvent]) -> list[RecordedEvent]:
    """``events`` less each change that is followed by its own undo: together they changed nothing."""
    left = {e.seq: e for e in events}
    for e in events:
        if e.meta.undoes_seq in left and e.seq in left:
            del left[e.meta.undoes_seq], left[e.seq]
    return list(left.values())


def undo_events(tx: Tx, targets: list[RecordedEvent]) -> list[tuple[RecordedEvent, State]]:
    """Take back ``targets`` (one change, possibly several events) newest first, atomically.

    Each target must still be in effect, and no change still in effect outside ``targets`` may
    have happened on its stream since: undoing under a later change would silently discard it.
    (A later change followed by its own undo does not count: together they changed nothing.)
    """
    target_seqs = {t.seq for t in targets}
    ours: set[int] = set()
    done: list[tuple[RecordedEvent, State]] = []
    for ev in sorted(targets, key=lambda e: e.seq, reverse=True):
        already = recorder.undo_of(tx.conn, ev.seq)
        if already is not None:
            raise Conflict(
                f"event {ev.seq} was already undone by event {already.seq}; undo {already.seq} to redo it",
                undone_by=already.seq,
            )
        later = _in_effect(
            [
                e
                for e in recorder.read(tx.conn, stream_id=ev.stream_id, after=ev.seq)
                if e.seq not in target_seqs and e.seq not in ours
            ]
        )
        if later:
            listed = ", ".join(f"{e.seq} ({e.type})" for e in later)
            raise Conflict(
                f"event {ev.seq} is not the latest on {ev.stream_type} {ev.stream_id}: later events {listed} "
                "must be undone first",
                later_events=[e.seq for e in later],
            )
        state = queries.get_stream(tx.conn, ev.stream_type, ev.stream_id)
        assert state is not None
        [new_state] = tx.record([compensate(ev, state, queries.list_labels(tx.conn))])
        undo = tx.recorded[-1]
        ours.add(undo.seq)
        done.append((undo, new_state))
    return done


def _undoable(tx: Tx, ev: RecordedEvent) -> bool:
    """Whether undo may take ``ev`` back: an edit ("undo" takes back edits; a robot on its way is
    cancelled, a study's record stays), neither an undo itself nor undone since."""
    return ev.stream_type in UNDOABLE and _undo_depth(tx, ev) % 2 == 0 and recorder.undo_of(tx.conn, ev.seq) is None


def latest_own_change(tx: Tx) -> list[RecordedEvent]:
    """The caller's most recent change still in effect: all its events from that one request.

    Undo events themselves are skipped (so repeated undo walks further back), redos are not.
    """
    assert tx.actor is not None
    before: int | None = None
    while True:
        page = recorder.read(tx.conn, actor=tx.actor.name, until=before, limit=_UNDO_SCAN_PAGE, descending=True)
        for ev in page:
            if not _undoable(tx, ev):
                continue
            if ev.meta.correlation_id is None:
                return [ev]
            same_request = recorder.read(tx.conn, actor=tx.actor.name, correlation_id=ev.meta.correlation_id)
            return [e for e in same_request if _undoable(tx, e)]
        if len(page) < _UNDO_SCAN_PAGE:
            raise NotFound(f"{tx.actor.name} has no change left to undo")
        before = page[-1].seq - 1
