"""A test stand-in for weldsph.solver, used only while the native solver is not built here.

It follows the solver's Python API (Scene.dam_break / from_dict, Simulation.step / advance /
get / export_quantized, SolverError) with a trivial physics: particles fall under gravity and
bounce in the domain box. The service tests exercise the service, not the physics; once
`import weldsph.solver` works, the tests use the real solver and this file is not loaded.
"""

from __future__ import annotations

import sys
import types

import numpy as np


class SolverError(RuntimeError):
    pass


class Scene:
    def __init__(self, d: dict):
        self.d = d

    @staticmethod
    def dam_break(spacing: float = 0.05, **_):
        return Scene({"spacing": spacing, "domain": {"min": [0.0, 0.0, 0.0], "max": [1.0, 0.5, 1.0]},
                      "fluid": {"min": [0.0, 0.0, 0.0], "max": [0.4, 0.5, 0.6]}})

    @staticmethod
    def from_dict(d: dict):
        if "domain" not in d:
            raise SolverError("scene: missing key 'domain'")
        return Scene(dict(d))

    def to_dict(self) -> dict:
        return dict(self.d)


class Simulation:
    def __init__(self, scene: Scene, backend: str = "auto"):
        if backend not in ("auto", "cpu"):
            raise SolverError(f"backend {backend!r} is not available")
        d = scene.d
        h = float(d.get("spacing", 0.05))
        lo, hi = np.array(d["fluid"]["min"]), np.array(d["fluid"]["max"])
        axes = [np.arange(lo[i] + h / 2, hi[i], h) for i in range(3)]
        g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        self.pos = g.astype(np.float64)
        self.vel = np.zeros_like(self.pos)
        self.box = (np.array(d["domain"]["min"], float), np.array(d["domain"]["max"], float))
        self.count = len(self.pos)
        self.dt = 2e-3
        self.time = 0.0
        self.fail_after = d.get("fail_after_s")

    def step(self, n: int = 1) -> None:
        lo, hi = self.box
        for _ in range(int(n)):
            self.vel[:, 2] -= 9.81 * self.dt
            self.pos += self.vel * self.dt
            below, above = self.pos < lo, self.pos > hi
            self.vel[below | above] *= -0.5
            self.pos = np.clip(self.pos, lo, hi)
            self.time += self.dt
            if self.fail_after is not None and self.time > self.fail_after:
                raise SolverError(f"non-finite density at step {round(self.time / self.dt)}, "
                                  "particle 0")

    def advance(self, duration: float) -> int:
        n = max(1, int(round(duration / self.dt)))
        self.step(n)
        return n

    def get(self, name: str):
        if name == "position":
            return self.pos.astype(np.float32)
        if name == "id":
            return np.arange(self.count, dtype=np.uint32)
        raise KeyError(name)

    def export_quantized(self, lo, hi):
        q = np.rint((self.pos - lo) / (np.asarray(hi) - lo) * 65535)
        return np.clip(q, 0, 65535).astype(np.uint16)

    def timings(self) -> dict:
        return {}


def install() -> bool:
    """Register the stand-in as weldsph.solver when the real one cannot be imported."""
    try:
        import weldsph.solver
        if hasattr(weldsph.solver, "Simulation"):
            return False
    except ImportError:
        pass
    import weldsph
    mod = types.ModuleType("weldsph.solver")
    mod.Scene, mod.Simulation, mod.SolverError = Scene, Simulation, SolverError
    mod.available_backends = lambda: ["cpu"]
    mod.STAND_IN = True
    sys.modules["weldsph.solver"] = mod
    weldsph.solver = mod
    return True
