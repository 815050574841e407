"""Scenes and analytic references of the heat tests (SI units). Particles are fluid particles
at rest in zero gravity (the welding scenes' solid workpieces are fluid particles too), so the
fluid passes run but nothing moves; heat is what is under test."""

from __future__ import annotations

import time

import pytest

from weldsph.solver.thermal import write_material_library

# The analytic references and the heat-scene builders exist once, in weldsph.validation (the
# validation study runs the same cases at several resolutions); the tests use them from there.
from weldsph.validation.references import (ALPHA, CP, K, MELT, RHO, erfc_two_half_spaces,  # noqa: F401
                                           neumann_lambda, rosenthal_thick_plate)
from weldsph.validation.scenes import bar_bodies, heat_scene  # noqa: F401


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


def run_timed(sim, duration):
    t0 = time.perf_counter()
    sim.advance(duration)
    return time.perf_counter() - t0


@pytest.fixture(scope="session")
def const_library(tmp_path_factory):
    """A material library file with the constant-property test metals (import into a test module)."""
    return str(write_const_library(tmp_path_factory.mktemp("materials") / "const.toml"))
