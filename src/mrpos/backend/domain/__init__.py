"""The pure core: values, events, decisions and projections. No I/O lives here."""
