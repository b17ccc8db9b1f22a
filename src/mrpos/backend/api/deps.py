"""Dependencies the routers share, as ``Annotated`` aliases.

No ``from __future__ import annotations`` here: FastAPI must see the closures' real annotations.
"""

import hashlib
import json
import re
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Annotated, TypeVar

from fastapi import Depends, Header, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from ..domain.events import Actor, Role
from ..domain.report import ReportWriter
from ..inference.models import Models
from ..services.asks import Asks
from ..services.drafts import Drafts
from ..services.robots import RobotRegistry
from ..settings import Settings
from ..store.event_store import EventStore
from ..store.tokens import TokenRepository
from .holdings import StreamSlots
from .problems import Problem
from .signal import CommitSignal
from .snapshots import Snapshots
from .turns import SpeechTurns
from .writes import Writer

T = TypeVar("T")

_bearer = HTTPBearer(auto_error=False, description="a token from `mrpos token create`")


# Dependencies are async: FastAPI runs a sync one in a worker thread, and a thread hop per
# dependency cost more than the work itself. The one that touches SQLite (_actor) does a single
# indexed read on a WAL database, which never waits for writers.
@dataclass
class Services:
    """What the composition root (app.py) builds once per app and the routes are given, each
    through its own dependency below: the only reader of ``app.state``."""

    settings: Settings
    store: EventStore
    tokens: TokenRepository
    models: Models
    robots: RobotRegistry
    snapshots: Snapshots
    asks: Asks  # the questions asked instead of dropping a command, per token
    drafts: Drafts  # commands heard while their voice was closing, per token
    streams: StreamSlots
    speech_turns: SpeechTurns
    reports: ReportWriter  # a study report's files (the adapter: mrpos.backend.reports)
    commit_signal: CommitSignal | None = None  # made by the lifespan, on the running loop


def _services(request: Request) -> Services:
    found: Services = request.app.state.services
    return found


ServicesDep = Annotated[Services, Depends(_services)]


def _part(pick: Callable[[Services], T]) -> Callable[[Services], Awaitable[T]]:
    """A dependency handing out one part of the Services."""

    async def part(s: ServicesDep) -> T:
        return pick(s)

    return part


def _signal(s: Services) -> CommitSignal:
    if s.commit_signal is None:
        raise RuntimeError("the commit signal is made when the app starts (its lifespan)")
    return s.commit_signal


StoreDep = Annotated[EventStore, Depends(_part(lambda s: s.store))]
TokensDep = Annotated[TokenRepository, Depends(_part(lambda s: s.tokens))]
SettingsDep = Annotated[Settings, Depends(_part(lambda s: s.settings))]
ModelsDep = Annotated[Models, Depends(_part(lambda s: s.models))]
RobotsDep = Annotated[RobotRegistry, Depends(_part(lambda s: s.robots))]
SnapshotsDep = Annotated[Snapshots, Depends(_part(lambda s: s.snapshots))]
AsksDep = Annotated[Asks, Depends(_part(lambda s: s.asks))]
DraftsDep = Annotated[Drafts, Depends(_part(lambda s: s.drafts))]
ReportsDep = Annotated[ReportWriter, Depends(_part(lambda s: s.reports))]
StreamsDep = Annotated[StreamSlots, Depends(_part(lambda s: s.streams))]
SpeechTurnsDep = Annotated[SpeechTurns, Depends(_part(lambda s: s.speech_turns))]
CommitSignalDep = Annotated[CommitSignal, Depends(_part(_signal))]


# The bearer token as sent (None without one): who is asking, and what a stream re-checks.
Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]


def identify(tokens: TokenRepository, token: str | None) -> Actor:
    """Who a bearer token stands for; a 401 problem when there is none or it is unknown or revoked."""
    challenge = {"WWW-Authenticate": "Bearer"}
    if token is None:
        raise Problem(401, "unauthenticated", "send Authorization: Bearer <token>", headers=challenge)
    actor = tokens.authenticate(token)
    if actor is None:
        raise Problem(401, "unauthenticated", "the token is unknown or revoked", headers=challenge)
    return actor


async def _actor(tokens: TokensDep, creds: Credentials) -> Actor:
    return identify(tokens, creds.credentials if creds else None)


def require(*roles: Role) -> Callable[..., Awaitable[Actor]]:
    allowed = {r.value for r in roles}

    async def check(actor: Annotated[Actor, Depends(_actor)]) -> Actor:
        if actor.role not in allowed:
            raise Problem(
                403,
                "forbidden",
                f"role '{actor.role}' may not do this; it needs one of: {', '.join(sorted(allowed))}",
            )
        return actor

    return check


def speaks_for(actor: Actor, robot_id: str) -> None:
    """A daemon token bound to a robot reports on that robot only."""
    if actor.robot is not None and actor.robot != robot_id:
        raise Problem(403, "forbidden", f"this daemon's token speaks for robot {actor.robot}, not {robot_id}")


# Who may do what (see Role).
Reader = Annotated[Actor, Depends(require(Role.VIEWER, Role.HEADSET, Role.DAEMON, Role.ADMIN))]
Editor = Annotated[Actor, Depends(require(Role.HEADSET, Role.ADMIN))]
RobotSide = Annotated[Actor, Depends(require(Role.DAEMON, Role.ADMIN))]
Admin = Annotated[Actor, Depends(require(Role.ADMIN))]

_ETAG = re.compile(r'^\s*(?:W/)?"?(\d+)"?\s*$')


def etag(version: int) -> str:
    return f'"{version}"'


async def _expected_version(
    if_match: Annotated[
        str | None,
        Header(alias="If-Match", pattern=r'^\s*(\*|(W/)?"?\d+"?)\s*$', description='the ETag you read, e.g. "3", or *'),
    ] = None,
) -> int | None:
    """The stream version a writer last saw, from ``If-Match`` (an ETag we sent, or ``*``)."""
    if if_match is None or if_match.strip() == "*":
        return None
    m = _ETAG.match(if_match)
    if not m:
        raise Problem(400, "bad-if-match", f'If-Match must be an ETag this API sent, like "3"; got {if_match!r}')
    return int(m.group(1))


ExpectedVersion = Annotated[int | None, Depends(_expected_version)]
IdempotencyKey = Annotated[
    str | None,
    Header(
        alias="Idempotency-Key",
        min_length=1,
        max_length=255,
        description="retrying a write with the same key returns the first answer and records nothing more",
    ),
]
CorrelationId = Annotated[
    str | None,
    Header(alias="X-Correlation-ID", max_length=128, description="ties the recorded events to a client action"),
]


async def _fingerprint(request: Request) -> str:
    """What makes two requests 'the same request' for an idempotency key."""
    h = hashlib.sha256(f"{request.method} {request.url.path}\n".encode())
    if request.headers.get("content-type", "").startswith(("multipart/form-data", "application/x-www-form-urlencoded")):
        # FastAPI has parsed the form already (the raw stream is gone); hash its parts instead.
        form = await request.form()
        for key, value in sorted(form.multi_items(), key=lambda kv: kv[0]):
            h.update(key.encode() + b"=")
            if isinstance(value, str):
                h.update(value.encode())
            else:
                await value.seek(0)
                h.update(await value.read())
                await value.seek(0)
        return h.hexdigest()
    raw = await request.body()
    try:
        canonical = json.dumps(json.loads(raw), sort_keys=True) if raw else ""
    except (ValueError, RecursionError):  # not JSON, or nested deeper than the parser goes
        canonical = raw.decode("latin-1")
    h.update(canonical.encode())
    return h.hexdigest()


Fingerprint = Annotated[str, Depends(_fingerprint)]

# Query parameters a route takes as lists; any other may be given once (a repeated one is more
# likely a client bug than a choice to be made silently).
LIST_PARAMETERS = frozenset({"type", "status"})


async def single_query_values(request: Request) -> None:
    seen: dict[str, int] = {}
    for key, _ in request.query_params.multi_items():
        seen[key] = seen.get(key, 0) + 1
    for key, count in seen.items():
        if count > 1 and key not in LIST_PARAMETERS:
            raise Problem(
                422, "repeated-parameter", f"query parameter '{key}' may be given once; it was given {count} times"
            )


def writer(*roles: Role) -> Callable[..., Awaitable[Writer]]:
    async def make(
        store: StoreDep,
        actor: Annotated[Actor, Depends(require(*roles))],
        fingerprint: Fingerprint,
        key: IdempotencyKey = None,
        correlation_id: CorrelationId = None,
    ) -> Writer:
        return Writer(store, actor, key, fingerprint, correlation_id)

    return make


EditorWrite = Annotated[Writer, Depends(writer(Role.HEADSET, Role.ADMIN))]
AdminWrite = Annotated[Writer, Depends(writer(Role.ADMIN))]
RobotSideWrite = Annotated[Writer, Depends(writer(Role.DAEMON, Role.ADMIN))]
