"""Use cases: load state in a transaction, ask the domain, record what it decides."""
