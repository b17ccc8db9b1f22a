"""SQLite adapter: the event log, its projections, tokens and idempotency records."""
