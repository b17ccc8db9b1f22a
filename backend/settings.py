"""All configuration of the backend, from MRPOS_* environment variables or the CLI."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MRPOS_", extra="ignore")

    db: Path = Field(Path("mrpos.db"), description="SQLite database file")
    host: str = Field("127.0.0.1", description="address to serve on; 0.0.0.0 serves the LAN")
    port: int = Field(8000, ge=0, le=65535)
    max_body_bytes: int = Field(1_048_576, gt=0, description="largest JSON request body accepted")
    sse_poll_s: float = Field(0.5, gt=0, description="how often event streams look for writes by other processes")
    sse_ping_s: float = Field(15.0, gt=0, description="keep-alive comment interval on event streams")
    log_level: str = "info"
