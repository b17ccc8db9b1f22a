"""Running a write: one transaction for the events, the projections and the idempotency record."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from ..domain.events import Actor
from ..store.event_store import EventStore, Tx, WouldWait
from .problems import PROBLEM_JSON, Problem


@dataclass(frozen=True)
class Answer:
    status_code: int
    body: object
    etag: str | None = None
    location: str | None = None


def _respond(answer: Answer, *, replayed: bool = False) -> JSONResponse:
    headers = {}
    if answer.etag:
        headers["ETag"] = answer.etag
    if answer.location:
        headers["Location"] = answer.location
    if replayed:
        headers["Idempotent-Replayed"] = "true"
    # an answer that refuses (and records why, as a manual trial does a spoken command) is a problem
    media = PROBLEM_JSON if answer.status_code >= 400 else None
    return JSONResponse(answer.body, status_code=answer.status_code, headers=headers, media_type=media)


@dataclass(frozen=True)
class Writer:
    """A write request's context: who, with which idempotency key and correlation id."""

    store: EventStore
    actor: Actor
    idempotency_key: str | None
    fingerprint: str
    correlation_id: str | None

    def replay(self) -> JSONResponse | None:
        """The stored answer to this idempotency key, if any: lets slow requests skip their work."""
        if self.idempotency_key is None:
            return None
        with self.store.read() as tx:
            tx.actor = self.actor
            prior = tx.stored_answer(self.idempotency_key)
        if prior is None or prior.fingerprint != self.fingerprint:
            return None  # a mismatch is refused by run(), inside its transaction
        return _respond(Answer(prior.status_code, prior.body, prior.etag), replayed=True)

    async def submit(self, work: Callable[[Tx], Answer]) -> JSONResponse:
        """``run`` on the event loop itself when the write lock is free this instant, else in a
        worker thread that waits its turn.

        A write on SQLite is about 2 ms of work; handing it to a thread cost more than that (the
        hop, then the GIL passed back and forth at every statement while the loop served other
        requests), and 20 paced writers' median server time fell from 10-17 ms to 4-5 ms.
        """
        try:
            return self.run(work, wait=False)
        except WouldWait:
            return await run_in_threadpool(self.run, work)

    def run(self, work: Callable[[Tx], Answer], *, wait: bool = True) -> JSONResponse:
        """Do ``work`` once per idempotency key; anything it raises rolls the whole write back."""
        key = self.idempotency_key
        with self.store.write(self.actor, correlation_id=self.correlation_id, idempotency_key=key, wait=wait) as tx:
            if key is not None:
                prior = tx.stored_answer(key)
                if prior is not None:
                    if prior.fingerprint != self.fingerprint:
                        raise Problem(
                            422,
                            "idempotency-key-reused",
                            "this Idempotency-Key was used for a different request; use a new key for a new change",
                        )
                    return _respond(Answer(prior.status_code, prior.body, prior.etag), replayed=True)
            answer = work(tx)
            if key is not None:
                tx.store_answer(key, self.fingerprint, answer.status_code, answer.body, answer.etag)
        return _respond(answer)
