"""HTTP entry layer: FastAPI routers, one per resource, over the services."""

from .app import create_app

__all__ = ["create_app"]
