"""The internal Zenoh bus between gateways and workers (contract: proto/bus.md)."""
