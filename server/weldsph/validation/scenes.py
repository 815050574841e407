"""Small scene builders shared by the validation cases and the stability matrix."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

import numpy as np

from ..solver import Body, Domain, Scene, SolverSettings
from ..solver.thermal import write_material_library
from .references import CP, K, MELT, RHO


@functools.lru_cache(maxsize=None)
def const_library() -> str:
    """A material library file with the constant-property metals of the analytic references."""
    common = {"base": "mild_steel", "density": RHO, "density_liquid": RHO, "conductivity_liquid": K,
              "specific_heat_liquid": CP, "conductivity_table": [[300.0, K], [900.0, K]],
              "specific_heat_table": [[300.0, CP], [900.0, CP]]}
    path = Path(tempfile.mkdtemp(prefix="weldsph-validation-")) / "const.toml"
    write_material_library(path, {
        "const_melt": dict(common, id=200, name="constant-property metal (melts at 1000 K)", **MELT),
        "const_solid": dict(common, id=201, name="constant-property metal (solid)", solidus=4000.0,
                            liquidus=4100.0, boiling_point=6000.0,
                            conductivity_table=[[300.0, K], [3900.0, K]],
                            specific_heat_table=[[300.0, CP], [3900.0, CP]]),
    })
    return str(path)


def heat_scene(bodies, spacing, thermal, lo, hi, dt_max=0.05, name="heat", **solver):
    """Bodies at rest (no gravity) with a thermal section; where every body is static, one
    insulated fluid particle in a far corner makes it a valid scene."""
    settings = SolverSettings(spacing=spacing, gravity=[0.0, 0.0, 0.0], dt_max=dt_max, **solver)
    bodies = list(bodies)
    thermal = dict(thermal)
    if not any(b.kind == "fluid" for b in bodies):
        corner = np.asarray(lo, float) + 0.5 * spacing
        bodies.append(Body("fluid", corner[None, :], name="probe"))
        thermal["bodies"] = dict(thermal.get("bodies", {}), probe={"conducts_heat": False})
    return Scene(settings, Domain.box(lo, hi), bodies=bodies, name=name, sections={"thermal": thermal})


def bar_bodies(kind, length, width, spacing, names=("left", "right")):
    """Two bars [-length, 0] and [0, length] along x with a square cross-section."""
    return [Body.box(kind, [-length, 0, 0], [0, width, width], spacing, name=names[0]),
            Body.box(kind, [0, 0, 0], [length, width, width], spacing, name=names[1])]
