"""Adapters that write what the domain computed: a study's report as files."""
