"""Particle snapshots as VTK unstructured grids (.vtu, one "vertex" cell per particle, via
meshio) and a ParaView time-series index (.pvd) beside them.

    writer = SnapshotSeries("out/run1", prefix="particles")
    writer.write(t, positions, temperature=T, phase=phase, velocity=v, material_id=mat)
    ...                                    # out/run1/particles.pvd lists every snapshot written

The .pvd is rewritten after every snapshot, so it is valid even if a run is cut short. Open it
in ParaView, pick the "Point Gaussian" representation and colour by temperature.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np


class ExportError(ValueError):
    pass


def _point_data(n: int, fields: dict) -> dict[str, np.ndarray]:
    out = {}
    for name, value in fields.items():
        if value is None:
            continue
        a = np.asarray(value)
        if a.shape[:1] != (n,):
            raise ExportError(f"point field {name!r} has shape {a.shape}, expected ({n}, ...)")
        if a.dtype == bool:
            a = a.astype(np.uint8)
        elif a.dtype.kind == "f" and a.dtype != np.float64:
            a = a.astype(np.float32)
        elif a.dtype.kind in "iu" and a.dtype.itemsize > 4:
            a = a.astype(np.int32)
        out[name] = a
    return out


def write_vtu(path, positions, **point_data) -> Path:
    """One snapshot; point_data arrays have one row per particle (scalars or (N, 3) vectors)."""
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ExportError(f"positions must be (N, 3), got {pos.shape}")
    n = len(pos)
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))] if n else []
    mesh = meshio.Mesh(pos, cells, point_data=_point_data(n, point_data))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, mesh, file_format="vtu", binary=True, compression="zlib")
    return path


def read_vtu(path) -> meshio.Mesh:
    return meshio.read(path, file_format="vtu")


class SnapshotSeries:
    def __init__(self, folder, prefix: str = "particles"):
        if not prefix or any(c in prefix for c in "/\\"):
            raise ExportError(f"prefix must be a plain file name stem, got {prefix!r}")
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.prefix = prefix
        self.entries: list[tuple[float, str]] = []

    @property
    def pvd_path(self) -> Path:
        return self.folder / f"{self.prefix}.pvd"

    def write(self, time: float, positions, **point_data) -> Path:
        if not math.isfinite(time):
            raise ExportError(f"snapshot time must be finite, got {time}")
        if self.entries and time <= self.entries[-1][0]:
            raise ExportError(f"snapshot times must increase: {time} after {self.entries[-1][0]}")
        name = f"{self.prefix}_{len(self.entries):06d}.vtu"
        write_vtu(self.folder / name, positions, **point_data)
        self.entries.append((float(time), name))
        self._write_pvd()
        return self.folder / name

    def _write_pvd(self) -> None:
        lines = ['<?xml version="1.0"?>',
                 '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        lines += [f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(f)}/>' for t, f in self.entries]
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.pvd_path.with_suffix(".pvd.tmp")
        tmp.write_text("\n".join(lines))
        os.replace(tmp, self.pvd_path)


def read_pvd(path) -> list[tuple[float, Path]]:
    """(time, file) entries of a .pvd index, files resolved relative to it."""
    import xml.etree.ElementTree as ET

    path = Path(path)
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), path.parent / d.get("file")) for d in root.iter("DataSet")]
