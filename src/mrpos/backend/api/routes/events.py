"""/v1/events: the audit log, its live stream, and undo of a single event."""

from __future__ import annotations

import json
import re
from collections.abc import AsyncIterator, Callable
from typing import Annotated

from fastapi import APIRouter, Header, Path, Query
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse
from sse_starlette import EventSourceResponse, ServerSentEvent

from ...domain.events import EventType, RecordedEvent
from ...domain.state import State
from ...services import history
from ...store import recorder
from ...wire import Event, EventPage
from ..deps import CommitSignalDep, Credentials, EditorWrite, Reader, SettingsDep, StoreDep, StreamsDep, TokensDep
from ..problems import Problem
from ..schemas import UndoResult
from ..signal import wait
from ..writes import Answer

router = APIRouter(prefix="/v1", tags=["events"])

_STREAM_BATCH = 500
MAX_SEQ = 2**63 - 1  # SQLite's largest integer: a seq beyond it names no event and cannot be queried
Seq = Annotated[int, Path(ge=1, le=MAX_SEQ, description="global sequence number of an event")]
_DIGITS = re.compile(r"[0-9]{1,19}")


@router.get("/events", response_model=EventPage)
def list_events(
    store: StoreDep,
    _: Reader,
    after: int = Query(0, ge=0, le=MAX_SEQ, description="only events with seq greater than this"),
    limit: int = Query(100, ge=1, le=1000),
    stream_id: str | None = Query(None, max_length=64),
    type: list[EventType] | None = Query(None, description="event type(s), e.g. BeaconCreated; an unknown one is 422"),
    actor: str | None = Query(None, max_length=64, description="token name that made the change"),
) -> EventPage:
    with store.read() as tx:
        types = [t.value for t in type] if type else None
        events = recorder.read(tx.conn, after=after, limit=limit, stream_id=stream_id, types=types, actor=actor)
        head = recorder.head(tx.conn)
    more = len(events) == limit and events[-1].seq < head
    return EventPage(
        log=store.log_id, events=[Event.of(e) for e in events], head=head, next_after=events[-1].seq if more else None
    )


def _cursor(after: int | None, last_event_id: str | None) -> int:
    if last_event_id is not None:
        text = last_event_id.strip()
        # ASCII digits only: str.isdigit() also admits "²", which int() refuses
        if not _DIGITS.fullmatch(text) or int(text) > MAX_SEQ:
            raise Problem(
                400, "bad-last-event-id", f"Last-Event-ID must be an event seq (0 to {MAX_SEQ}); got {last_event_id!r}"
            )
        return int(text)
    return after or 0


class _Held:
    """A stream's messages with its slot, given back however the stream ends (sse-starlette
    closes its body iterator on every end, a client gone included)."""

    def __init__(self, messages: AsyncIterator[ServerSentEvent], give_back: Callable[[], None]):
        self._messages, self._give_back = messages, give_back

    def __aiter__(self) -> _Held:
        return self

    async def __anext__(self) -> ServerSentEvent:
        return await anext(self._messages)

    async def aclose(self) -> None:
        try:
            await self._messages.aclose()  # type: ignore[attr-defined]
        finally:
            self._give_back()


@router.get(
    "/events/stream",
    response_class=EventSourceResponse,
    responses={429: {"description": "this token already holds its most open streams"}},
)
async def stream_events(
    store: StoreDep,
    signal: CommitSignalDep,
    settings: SettingsDep,
    tokens: TokensDep,
    streams: StreamsDep,
    actor: Reader,
    creds: Credentials,
    after: int | None = Query(None, ge=0, le=MAX_SEQ, description="start after this seq (default: the beginning)"),
    last_event_id: Annotated[
        str | None,
        # stated, not enforced by FastAPI: _cursor answers its own 400, which names the header
        Header(alias="Last-Event-ID", json_schema_extra={"pattern": r"^[0-9]{1,18}$"}),
    ] = None,
) -> EventSourceResponse:
    """Server-Sent Events: every event after the cursor, then new ones as they commit.

    Each message has ``id`` = seq (so reconnecting with Last-Event-ID resumes), ``event`` = the
    event type, and ``data`` = the event as JSON (the shape of GET /v1/events items). A token may
    hold a few streams open at once (``max_streams_per_token``); a revoked token's stream ends.
    """
    cursor = _cursor(after, last_event_id)
    token = creds.credentials if creds else ""
    # Wake-ups come from the server's one commit watcher, a revocation by the CLI included; on
    # PostgreSQL a revocation is not NOTIFYed, so there the token is also re-checked each second.
    check_s = 1.0 if store.postgres else None

    def page(after_seq: int) -> list[RecordedEvent]:
        with store.read() as tx:
            return recorder.read(tx.conn, after=after_seq, limit=_STREAM_BATCH)

    async def messages() -> AsyncIterator[ServerSentEvent]:
        nonlocal cursor
        read_log = True  # first the history after the cursor; later, when the signal says so
        while True:
            woken, heard = signal.waiter(), signal.elsewhere  # both before reading: nothing slips between
            fresh = signal.since(cursor)
            if fresh:  # commits already in memory: no read for each subscriber
                for ev, data in fresh:
                    yield ServerSentEvent(data=data, id=str(ev.seq), event=ev.type.value)
                    cursor = ev.seq
                continue
            if read_log or fresh is None:
                batch = await run_in_threadpool(page, cursor)
                for ev in batch:
                    yield ServerSentEvent(data=json.dumps(ev.as_dict()), id=str(ev.seq), event=ev.type.value)
                    cursor = ev.seq
                if len(batch) == _STREAM_BATCH:
                    continue
            await wait(woken, check_s)
            read_log = signal.elsewhere != heard  # the watcher could not hand the events over itself
            if tokens.authenticate(token) is None:  # answered from memory until the database changes
                return

    give_back = streams.take(actor.name)
    return EventSourceResponse(_Held(messages(), give_back), ping=settings.sse_ping_s)


@router.get("/events/{seq}", response_model=Event)
def get_event(seq: Seq, store: StoreDep, _: Reader) -> Event:
    with store.read() as tx:
        return Event.of(history.event(tx, seq))


def _undo_answer(done: list[tuple[RecordedEvent, State]]) -> Answer:
    result = UndoResult(undone=[undo.meta.undoes_seq for undo, _ in done], events=[Event.of(undo) for undo, _ in done])
    return Answer(200, result.model_dump(mode="json"))


@router.post("/events/{seq}/undo", response_model=UndoResult)
async def undo_event(seq: Seq, write: EditorWrite) -> JSONResponse:
    """Append the compensating event of event ``seq``; undoing an undo is a redo."""
    return await write.submit(lambda tx: _undo_answer(history.undo_events(tx, [history.event(tx, seq)])))


@router.post("/undo", response_model=UndoResult)
async def undo_own_latest(write: EditorWrite) -> JSONResponse:
    """Undo the caller's own most recent change still in effect (every event of that request)."""
    return await write.submit(lambda tx: _undo_answer(history.undo_events(tx, history.latest_own_change(tx))))
