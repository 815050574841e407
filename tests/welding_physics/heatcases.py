"""Scenes and analytic references of the heat tests (SI units). Particles are fluid particles
at rest in zero gravity (the welding scenes' solid workpieces are fluid particles too), so the
fluid passes run but nothing moves; heat is what is under test."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings
from weldsph.solver.thermal import write_material_library

# Constant-property metal for the analytic references: rho 7800, k 30, cp 500 -> alpha 7.69e-6.
RHO, K, CP = 7800.0, 30.0, 500.0
ALPHA = K / (RHO * CP)
MELT = {"solidus": 1000.0, "liquidus": 1001.0, "latent_heat": 2.5e5}


def write_const_library(path):
    common = {"base": "mild_steel", "density": RHO, "density_liquid": RHO,
              "conductivity_liquid": K, "specific_heat_liquid": CP,
              "conductivity_table": [[300.0, K], [900.0, K]],
              "specific_heat_table": [[300.0, CP], [900.0, CP]]}
    return write_material_library(path, {
        # melts at 1000 K with a 1 K mushy range: the Stefan problem's metal
        "const_melt": dict(common, id=200, name="constant-property test metal (melts at 1000 K)", **MELT),
        # never melts in the tests: Rosenthal and erfc
        "const_solid": dict(common, id=201, name="constant-property test metal (solid)", solidus=4000.0,
                            liquidus=4100.0, boiling_point=6000.0,
                            conductivity_table=[[300.0, K], [3900.0, K]],
                            specific_heat_table=[[300.0, CP], [3900.0, CP]]),
        # four times the conductivity: the composite bar (harmonic mean across the interface)
        "const_solid_k4": dict(common, id=202, name="constant-property test metal, 4 k", solidus=4000.0,
                               liquidus=4100.0, boiling_point=6000.0, conductivity_liquid=4 * K,
                               conductivity_table=[[300.0, 4 * K], [3900.0, 4 * K]],
                               specific_heat_table=[[300.0, CP], [3900.0, CP]]),
    })


def heat_scene(bodies, spacing, thermal, lo, hi, dt_max=0.05, name="heat"):
    """Bodies at rest (no gravity) with a thermal section. A scene needs a fluid body: where all
    bodies are static ("boundary"), one fluid particle sits in a far corner (insulated), so the
    fluid passes cost nothing and heat is what the run measures."""
    solver = SolverSettings(spacing=spacing, gravity=[0.0, 0.0, 0.0], dt_max=dt_max)
    bodies = list(bodies)
    thermal = dict(thermal)
    if not any(b.kind == "fluid" for b in bodies):
        corner = np.asarray(lo, float) + 0.5 * spacing
        bodies.append(Body("fluid", corner[None, :], name="probe"))
        thermal["bodies"] = dict(thermal.get("bodies", {}), probe={"conducts_heat": False})
    return Scene(solver, Domain.box(lo, hi), bodies=bodies, name=name, sections={"thermal": thermal})


def bar_bodies(kind, length, width, spacing, names=("left", "right")):
    """Two bars [-length, 0] and [0, length] along x with a square cross-section."""
    return [Body.box(kind, [-length, 0, 0], [0, width, width], spacing, name=names[0]),
            Body.box(kind, [0, 0, 0], [length, width, width], spacing, name=names[1])]


def run_timed(sim, duration):
    t0 = time.perf_counter()
    sim.advance(duration)
    return time.perf_counter() - t0


def erfc_two_half_spaces(x, t, T_left, T_right):
    """Infinite bar, T_left for x < 0 and T_right for x > 0 at t = 0."""
    x = np.asarray(x, float)
    return T_right + 0.5 * (T_left - T_right) * np.vectorize(math.erfc)(x / (2.0 * math.sqrt(ALPHA * t)))


def neumann_lambda(stefan: float) -> float:
    """Root of lambda exp(lambda^2) erf(lambda) = St / sqrt(pi) (one-phase Stefan problem)."""
    lo, hi = 1e-6, 5.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid * math.exp(mid * mid) * math.erf(mid) < stefan / math.sqrt(math.pi):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def rosenthal_thick_plate(xi, y, z, power, speed, T0, thickness=None, width=None, images=3):
    """Quasi-steady temperature of a point source `power` moving at `speed` along +x on the
    surface (z = 0, body below) of a semi-infinite body: T0 + Q/(2 pi k R) exp(-v (xi + R) / (2 alpha)).
    With `thickness` (insulated bottom at z = -H) and `width` (insulated sides at y = +-W/2, the
    source on the mid-line), the images at z = 2 i H and y = j W make it the plate's solution."""
    xi, y, z = (np.asarray(a, float) for a in (xi, y, z))
    ni = images if thickness else 0
    nj = images if width else 0
    rise = np.zeros_like(xi)
    for i in range(-ni, ni + 1):
        for j in range(-nj, nj + 1):
            zz = z - 2.0 * i * (thickness or 0.0)
            yy = y - j * (width or 0.0)
            R = np.sqrt(xi * xi + yy * yy + zz * zz)
            rise += power / (2.0 * math.pi * K * R) * np.exp(-speed * (xi + R) / (2.0 * ALPHA))
    return T0 + rise


@pytest.fixture(scope="session")
def const_library(tmp_path_factory):
    """A material library file with the constant-property test metals (import into a test module)."""
    return str(write_const_library(tmp_path_factory.mktemp("materials") / "const.toml"))
