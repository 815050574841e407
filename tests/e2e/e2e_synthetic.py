"""Synthetic decoded snapshots for rendering tests: a steel plate of particles on a grid with
a molten pool (hot, liquid, slightly domed) where the torch is. Scene axes as the solver's:
metres, z up."""

from __future__ import annotations

import math


def plate_frame(*, length=0.04, width=0.02, thickness=0.004, spacing=0.001,
                pool_center=(0.0, 0.0), pool_radius=0.004, pool_temperature=2100.0, t=0.0):
    ids, pos, temp, phase = [], [], [], []
    nx, ny, nz = (round(length / spacing), round(width / spacing), round(thickness / spacing))
    k = 0
    for ix in range(nx):
        x = -length / 2 + (ix + 0.5) * spacing
        for iy in range(ny):
            y = -width / 2 + (iy + 0.5) * spacing
            r = math.hypot(x - pool_center[0], y - pool_center[1])
            for iz in range(nz):
                z = (iz + 0.5) * spacing
                hot = r < pool_radius
                if hot and iz == nz - 1:
                    z += 0.0006 * (1 - (r / pool_radius) ** 2)  # domed pool surface
                T = 300.0 + (pool_temperature - 300.0) * math.exp(-((r / (1.6 * pool_radius)) ** 2))
                ids.append(k)
                pos.extend((x, y, z))
                temp.append(T)
                phase.append(2 if hot else 0)
                k += 1
    return {"t": t, "ids": ids, "positions": pos, "temperature": temp, "phase": phase,
            "box_lo": [-length / 2, -width / 2, 0.0], "box_hi": [length / 2, width / 2, thickness * 2],
            "spacing": spacing}
