"""The process's models, built from settings on first use (or at start-up) and then kept."""

from __future__ import annotations

from functools import cached_property

from ..settings import Settings
from . import llm, stt
from .extract import HybridExtractor, LabelExtractor, LlmExtractor, MatcherExtractor, Strategy


class Models:
    def __init__(self, settings: Settings):
        self.settings = settings

    @cached_property
    def stt(self) -> stt.SpeechToText:
        s = self.settings
        return stt.load(
            stt.SttConfig(
                model=s.stt_model or stt.bundled_model(),
                cpu_threads=s.stt_threads,
                beam_size=s.stt_beam_size,
                vad=s.stt_vad,
                temperature_fallback=s.stt_temperature_fallback,
                fit_margin_s=s.stt_fit_margin_s,
            )
        )

    @cached_property
    def llm(self) -> LlmExtractor:
        s = self.settings
        return LlmExtractor(llm.load(llm.LlmConfig(model_path=s.llm_model or llm.bundled_model(), threads=s.llm_threads)))

    def extractor(self, strategy: str | None = None) -> LabelExtractor:
        match Strategy(strategy or self.settings.extractor):
            case Strategy.MATCHER:
                return MatcherExtractor()
            case Strategy.LLM:
                return self.llm
            case Strategy.HYBRID:
                return HybridExtractor(self.llm)

    def preload(self) -> None:
        """Load what the configured strategy uses now, so that the first command is not the slow one."""
        _ = self.stt
        if Strategy(self.settings.extractor) is not Strategy.MATCHER:
            _ = self.llm
