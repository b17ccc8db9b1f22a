"""Adapters for the models: audio decoding, speech-to-text, label extraction."""
