"""Running the gateway under uvicorn (WebSocket per-message deflate off: frames are compressed)."""

from __future__ import annotations

import uvicorn

from weldsph.config import Settings

from .app import create_app


def uvicorn_config(settings: Settings, app=None, log_level: str = "info") -> uvicorn.Config:
    return uvicorn.Config(app or create_app(settings), host=settings.host, port=settings.port,
                          ws_per_message_deflate=False, ws_max_size=1 << 20,
                          log_level=log_level, lifespan="on")


def run_gateway(settings: Settings, log_level: str = "info") -> None:
    print(f"weldsph gateway on http://{settings.host}:{settings.port} "
          f"(OpenAPI at /docs, db {settings.db_path})", flush=True)
    uvicorn.Server(uvicorn_config(settings, log_level=log_level)).run()
