"""The gateway: FastAPI REST + WebSocket fan-out in front of the workers' Zenoh bus."""
