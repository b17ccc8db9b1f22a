"""Which extractor decides a command's places: a setting of the server, so kept apart from the
extractors themselves (the CLI reads the settings on a robot computer that has no models)."""

from __future__ import annotations

from enum import StrEnum


class Strategy(StrEnum):
    VERIFIED = "verified"
    MATCHER = "matcher"
    LLM = "llm"
    HYBRID = "hybrid"
