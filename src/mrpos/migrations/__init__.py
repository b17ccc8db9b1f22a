"""Alembic migrations of the MRPoS database (``mrpos db upgrade`` applies them)."""
