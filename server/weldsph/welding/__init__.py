"""Welding data and geometry: materials, process, arc source, filler, paths, workpieces, export."""
