"""The HTTP plumbing every request passes through before a route sees it — the token gate, body
limits, HEAD as GET, security headers — and the accept loop's guard on the server's connections.
The resources themselves are in ``routes/``."""
