"""Welding data and geometry: materials, process, arc source, filler, paths, workpieces, export."""


def build_scene(spec: dict):
    """A solver Scene for a gateway weld spec (proto/bus.md); see weldsph.welding.run."""
    from .run import build_scene as _build
    return _build(spec)
