"""Running the server: the URLs it answers at (with the self-signed certificate of --tls), what a
person is told about them, and uvicorn."""

from __future__ import annotations

from pathlib import Path

from .api.middleware.connections import Guard, accept_backlog, connection_cap, raise_file_limit
from .store.engine import is_postgres
from .tls import Certificate, ensure_certificate, lan_addresses

ANY_ADDRESS = ("0.0.0.0", "::")
GRACEFUL_SHUTDOWN_S = 3  # what a request in flight still gets when the server is stopped


def state_dir(db: Path | str) -> Path:
    """Where this server keeps files of its own: next to a SQLite file, else the working folder."""
    return Path.cwd() if is_postgres(db) else Path(db).resolve().parent


def urls(host: str, port: int, tls: bool, db: Path | str) -> tuple[Certificate | None, list[str]]:
    """The certificate (made once, in the state folder) when ``tls``, and the URLs a phone or
    headset opens: every LAN address when serving on all of them."""
    if not tls:
        return None, [f"http://{'127.0.0.1' if host in ANY_ADDRESS else host}:{port}"]
    cert = ensure_certificate(state_dir(db) / "tls")
    hosts = lan_addresses() if host in ANY_ADDRESS else [host]
    return cert, [f"https://{h}:{port}" for h in hosts or ["127.0.0.1"]]


def describe_certificate(cert: Certificate | None) -> list[str]:
    if cert is None:
        return []
    return [
        f"  HTTPS     self-signed certificate {cert.cert}",
        f"            SHA-256 fingerprint {cert.fingerprint}",
        "            the browser warns once: check the fingerprint, then accept (docs/web.md: Quest 3 and Android)",
    ]


def serve(
    db: Path | str, host: str, port: int, log_level: str, cert: Certificate | None = None, access_log: bool = True
) -> None:
    import uvicorn

    from .api import create_app
    from .settings import Settings

    settings = Settings(db=db, host=host, port=port, log_level=log_level, access_log=access_log)
    files = raise_file_limit()
    guard = Guard(
        header_timeout_s=settings.header_timeout_s,
        max_header_bytes=settings.max_header_bytes,
        max_connections=settings.max_connections or connection_cap(files),
    )
    uvicorn.run(
        create_app(settings, long_running=True),
        host=host,
        port=port,
        log_level=log_level,
        access_log=access_log,
        # The standard library's loop, not uvloop: uvloop accepted about one new connection per
        # loop turn, so under 100 polling headsets a newcomer's first request waited up to 2 s
        # (bench/load.py: p99 1.0-1.2 s against 72-99 ms, at the same ~2,400 requests/s).
        loop="asyncio",
        http=guard.protocol(),
        backlog=accept_backlog(files),
        # Without a bound, a stop waits for every open connection to finish; a headset's or the
        # daemon's request caught mid-flight then held SIGTERM past 10 s (once in a CI run). The
        # event streams end by themselves within 0.5 s of a stop (sse-starlette).
        timeout_graceful_shutdown=GRACEFUL_SHUTDOWN_S,
        ssl_certfile=str(cert.cert) if cert else None,
        ssl_keyfile=str(cert.key) if cert else None,
    )
