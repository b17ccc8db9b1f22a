"""Checks shared by the label and beacon use cases."""

from __future__ import annotations

from ..domain.errors import NotFound, VersionMismatch
from ..domain.state import State


def require_live(state: State | None, kind: str, stream_id: str) -> State:
    if state is None:
        raise NotFound(f"no {kind} with id {stream_id}")
    if state.deleted:
        raise NotFound(
            f"{kind} {stream_id} was deleted at event {state.updated_seq}; "
            f"POST /v1/events/{state.updated_seq}/undo restores it",
            deleted_seq=state.updated_seq,
        )
    return state


def check_version(state: State, expected: int | None) -> None:
    """Optimistic concurrency: a writer that read version N may only change a stream still at N."""
    if expected is not None and expected != state.version:
        raise VersionMismatch(
            f"{state.id} is at version {state.version}, not {expected}: it changed since you read it; "
            "fetch it again and retry",
            expected=expected,
            actual=state.version,
        )
