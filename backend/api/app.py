"""The FastAPI application: routers, problem handlers, limits and the store's lifetime."""

from __future__ import annotations

import asyncio
from contextlib import asynccontextmanager

from fastapi import FastAPI

from .. import __version__
from ..settings import Settings
from ..store.event_store import EventStore
from ..store.tokens import TokenRepository
from . import problems
from .limits import BodySizeLimit
from .routes import beacons, events, health, labels, state
from .signal import CommitSignal


def create_app(settings: Settings | None = None) -> FastAPI:
    """An app over ``settings.db``, which must already be at the current schema."""
    settings = settings or Settings()
    store = EventStore(settings.db)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        signal = CommitSignal(asyncio.get_running_loop())
        app.state.commit_signal = signal
        store.on_commit(signal.notify)
        try:
            yield
        finally:
            store.dispose()

    app = FastAPI(
        title="MRPoS",
        version=__version__,
        summary="MR-labels and MR-beacons as events, in the Vuforia image-target frame (Unity axes, metres).",
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.store = store
    app.state.tokens = TokenRepository(store.engine)
    problems.install(app)
    for module in (health, labels, beacons, events, state):
        app.include_router(module.router)
    app.add_middleware(BodySizeLimit, limit=settings.max_body_bytes)
    return app
