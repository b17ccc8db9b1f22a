"""The process's models, built from settings on first use (or at start-up) and then kept."""

from __future__ import annotations

from functools import cached_property

from ..settings import Settings, Strategy
from . import llm, stt
from .budget import SecondOpinionGate
from .extract import HybridExtractor, LabelExtractor, LlmExtractor, MatcherExtractor, VerifiedExtractor
from .stt import SpeechToText


def _stt_source(name: str) -> str:
    """A setting's model: empty for the embedded tiny.en, "base" for the embedded base, else as given."""
    if not name:
        return stt.bundled_model()
    if name in ("tiny.en", "base"):
        return stt.bundled_model(name)
    return name


class Models:
    def __init__(self, settings: Settings):
        self.settings = settings
        self.second_gate = SecondOpinionGate(settings.answer_budget_s)  # learns across commands

    def _stt_config(self, model: str) -> stt.SttConfig:
        s = self.settings
        return stt.SttConfig(
            model=model,
            cpu_threads=s.stt_threads,
            beam_size=s.stt_beam_size,
            vad=s.stt_vad,
            temperature_fallback=s.stt_temperature_fallback,
            fit_margin_s=s.stt_fit_margin_s,
        )

    @cached_property
    def stt(self) -> SpeechToText:
        return stt.load(self._stt_config(_stt_source(self.settings.stt_model)))

    @cached_property
    def second_stt(self) -> SpeechToText | None:
        """The larger model heard when the first is unsure; None when not configured."""
        name = self.settings.stt_second_model
        return stt.load(self._stt_config(_stt_source(name))) if name else None

    @cached_property
    def llm(self) -> LlmExtractor:
        s = self.settings
        model = llm.load(llm.LlmConfig(model_path=s.llm_model or llm.bundled_model(), threads=s.llm_threads))
        return LlmExtractor(model, budget_s=s.llm_budget_s)

    def extractor(self, strategy: str | None = None) -> LabelExtractor:
        match Strategy(strategy or self.settings.extractor):
            case Strategy.VERIFIED:
                return VerifiedExtractor()
            case Strategy.MATCHER:
                return MatcherExtractor()
            case Strategy.LLM:
                return self.llm
            case Strategy.HYBRID:
                return HybridExtractor(self.llm)

    def preload(self) -> None:
        """Load what the configuration uses now, so that the first command is not the slow one."""
        _ = self.stt
        _ = self.second_stt
        if Strategy(self.settings.extractor) in (Strategy.LLM, Strategy.HYBRID):
            _ = self.llm
