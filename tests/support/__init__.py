"""Helpers shared by the tests and the benchmarks: no fixtures, no side effects on import."""
