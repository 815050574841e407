"""Running the gateway under uvicorn.

WebSocket per-message deflate is off (frames are compressed already). The listening socket is
made here with a fixed kernel send buffer, which every accepted connection inherits: it bounds
what the kernel holds for a client that stops reading (Linux would otherwise grow it to 4 MB,
seconds of stream), so a slow client backs up quickly and gets frames dropped instead.
"""

from __future__ import annotations

import socket

import uvicorn

from weldsph.config import Settings

from .app import create_app


def uvicorn_config(settings: Settings, app=None, log_level: str = "info") -> uvicorn.Config:
    return uvicorn.Config(app or create_app(settings), host=settings.host, port=settings.port,
                          ws_per_message_deflate=False, ws_max_size=1 << 20,
                          log_level=log_level, lifespan="on")


def listening_socket(settings: Settings) -> socket.socket:
    family = socket.AF_INET6 if ":" in settings.host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, settings.ws_send_buffer_bytes)
    sock.bind((settings.host, settings.port))
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def serve(server: uvicorn.Server, settings: Settings) -> None:
    """Run `server` on a listening socket with the bounded send buffer (blocks)."""
    sock = listening_socket(settings)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()


def run_gateway(settings: Settings, log_level: str = "info", app=None) -> None:
    print(f"weldsph gateway on http://{settings.host}:{settings.port} "
          f"(OpenAPI at /docs, db {settings.db_path})", flush=True)
    serve(uvicorn.Server(uvicorn_config(settings, app=app, log_level=log_level)), settings)
