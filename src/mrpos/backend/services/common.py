"""Checks shared by the label and beacon use cases."""

from __future__ import annotations

from typing import TypeVar

from ..domain.errors import Conflict, NotFound, VersionMismatch
from ..domain.events import StreamType
from ..domain.state import Audited
from ..store import queries
from ..store.event_store import Tx

S = TypeVar("S", bound=Audited)


def require_live(state: S | None, kind: str, stream_id: str) -> S:
    if state is None:
        raise NotFound(f"no {kind} with id {stream_id}")
    if state.deleted:
        raise NotFound(
            f"{kind} {stream_id} was deleted at event {state.updated_seq}; "
            f"POST /v1/events/{state.updated_seq}/undo restores it",
            deleted_seq=state.updated_seq,
        )
    return state


def check_version(state: Audited, expected: int | None) -> None:
    """Optimistic concurrency: a writer that read version N may only change a stream still at N."""
    if expected is not None and expected != state.version:
        raise VersionMismatch(
            f"{state.id} is at version {state.version}, not {expected}: it changed since you read it; "
            "fetch it again and retry",
            expected=expected,
            actual=state.version,
        )


def for_write(state: S | None, kind: str, stream_id: str, expected: int | None) -> S:
    """The live state a change applies to. A stale If-Match is 412 even when the stream has
    been deleted since it was read: the precondition fails first (ten concurrent deletes with
    one ETag: one succeeds, nine are told their precondition no longer holds)."""
    if state is None:
        raise NotFound(f"no {kind} with id {stream_id}")
    check_version(state, expected)
    return require_live(state, kind, stream_id)


def require_free_id(tx: Tx, stream_id: str, kind: str) -> None:
    """A client-chosen id must not be one any stream already has, of whatever kind."""
    for stream_type in StreamType:
        if queries.get_stream(tx.conn, stream_type, stream_id) is not None:
            raise Conflict(
                f"the id {stream_id} is taken by a {stream_type.value}; give the new {kind} another id, or none",
                taken_by=stream_type.value,
            )
