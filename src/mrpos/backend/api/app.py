"""The FastAPI application: routers, problem handlers, limits and the store's lifetime."""

from __future__ import annotations

import asyncio
import gc
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import Depends, FastAPI

from .. import __version__
from ..inference.models import Models
from ..reports import files as report_files
from ..services.asks import Asks
from ..services.drafts import Drafts
from ..services.robots import MemoryRobotRegistry
from ..settings import Settings
from ..store.engine import is_postgres, make_engine
from ..store.event_store import EventStore
from ..store.notify import CommitListener
from ..store.robot_poses import TableRobotRegistry
from ..store.tokens import TokenRepository
from . import docs, openapi, problems, web
from .deps import Services, single_query_values
from .holdings import StreamSlots
from .middleware.connections import OncePerCause
from .middleware.gate import RedactTokens, TokenGate
from .middleware.head import HeadAsGet
from .middleware.headers import SecurityHeaders
from .middleware.limits import BodySizeLimit
from .routes import beacons, events, health, inference, labels, me, navigations, robots, state, studies
from .signal import CommitSignal, ElsewhereReader, watch_sqlite
from .snapshots import Snapshots
from .turns import SpeechTurns


def create_app(settings: Settings | None = None, *, long_running: bool = False) -> FastAPI:
    """An app over ``settings.db``, which must already be at the current schema.

    ``long_running``: a server process (not a test's client): once started, what exists then is
    moved out of the garbage collector's sight. A full collection over the models' and libraries'
    objects took 108 ms, in the middle of somebody's write; a frozen heap is never walked again.
    """
    settings = settings or Settings()
    engine = None
    if is_postgres(settings.db):
        engine = make_engine(settings.db, pool_size=settings.db_pool_size, max_overflow=settings.db_max_overflow)
    store = EventStore(settings.db, engine)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        signal = CommitSignal(asyncio.get_running_loop())
        services.commit_signal = signal
        store.on_commit(signal.notify)
        listener, watcher = None, None
        reader = ElsewhereReader(store, signal)
        if store.postgres:  # other replicas' commits, as they happen
            url = store.engine.url.render_as_string(hide_password=False)
            listener = CommitListener(url, reader, own_origin=store.origin)
            listener.start()
        elif store.changes is not None:
            watcher = asyncio.create_task(watch_sqlite(store.changes, reader, settings.sse_poll_s))
        if settings.preload_models:
            services.models.preload()
        if long_running:
            logging.getLogger("uvicorn.access").addFilter(RedactTokens())
            # an accept that fails for want of files: one line a minute, not a traceback a try
            asyncio.get_running_loop().set_exception_handler(
                OncePerCause(logging.getLogger("mrpos.connections")).loop_handler
            )
            gc.collect()
            gc.freeze()
        try:
            yield
        finally:
            if listener is not None:
                listener.close()
            if watcher is not None:
                watcher.cancel()
            store.dispose()

    app = FastAPI(
        dependencies=[Depends(single_query_values)],
        title="MRPoS",
        version=__version__,
        summary="MR-labels and MR-beacons as events, in the Vuforia image-target frame (Unity axes, metres).",
        lifespan=lifespan,
        docs_url=None,  # served offline by docs.install
        redoc_url=None,
    )
    services = Services(
        settings=settings,
        store=store,
        tokens=TokenRepository(store.engine, store.changes),
        models=Models(settings),
        # replicas of one PostgreSQL database share the robots' poses; one SQLite server keeps them in memory
        robots=TableRobotRegistry(store.engine) if store.postgres else MemoryRobotRegistry(),
        snapshots=Snapshots(store.changes),
        asks=Asks(),
        drafts=Drafts(),
        streams=StreamSlots(settings.max_streams_per_token),
        speech_turns=SpeechTurns(settings.max_commands_per_token, settings.max_commands_waiting),
        reports=report_files.write,
    )
    app.state.services = services  # read by api/deps.py alone
    problems.install(app)
    openapi.install(app)
    docs.install(app)
    for module in (health, me, inference, labels, beacons, navigations, robots, events, state, studies):
        app.include_router(module.router)
    uploads = {
        "/v1/stt": settings.max_upload_bytes,
        "/v1/interactions": settings.max_upload_bytes,
        "/v1/robots/*/map": settings.max_map_bytes,
    }
    app.add_middleware(
        BodySizeLimit,
        limit=settings.max_body_bytes,
        overrides=uploads,
        idle_s=settings.body_idle_s,
        total_s=settings.body_total_s,
    )
    app.add_middleware(  # outside the body limit: refused before it reads
        TokenGate, tokens=services.tokens, turns=services.speech_turns, speech_paths=inference.SPEECH_PATHS
    )
    app.add_middleware(HeadAsGet, routes=app)
    app.add_middleware(SecurityHeaders)  # outermost: problems, 413s and static files carry them too
    web.install(app, settings.web_dir)  # last: the page answers only what no API route does
    return app
