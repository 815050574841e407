"""Pass lists come from the scene; each pass is timed and counted."""

import numpy as np

from weldsph.solver import Body, Domain, Scene, Simulation, SolverSettings

THERMAL = ("heat", "thermal", "conduction", "enthalpy", "temperature", "phase")


def test_isothermal_scene_has_no_thermal_pass(backend):
    for method in ("dfsph", "wcsph"):
        sim = Simulation(Scene.dam_break(spacing=0.04, method=method, tank=(0.4, 0.08, 0.3),
                                         column=(0.12, None, 0.16)), backend=backend)
        passes = sim.pass_list()
        assert not [p for p in passes if any(t in p for t in THERMAL)], passes
        assert passes[0] == "boundary_volume" and "sort" in passes and passes[-1] == "checks"
        if method == "dfsph":
            assert passes[1:] == ["sort", "density_factor", "divergence_solve", "non_pressure_forces",
                                  "pressure_solve", "integrate", "checks"]
        else:
            assert passes[1:] == ["sort", "density", "forces", "integrate", "checks"]
        sim.step(3)
        t = sim.timings()
        assert set(t) == set(passes)
        assert t["sort"]["calls"] == 4 and t["boundary_volume"]["calls"] == 1
        assert all(v["ms"] >= 0 for v in t.values())
        sim.reset_timings()
        assert all(v["calls"] == 0 for v in sim.timings().values())


def test_scene_without_boundaries_or_divergence_solver(backend):
    s = 0.04
    scene = Scene(SolverSettings(spacing=s, divergence_solver=False), Domain.box([0, 0, 0], [0.4, 0.4, 0.4]),
                  bodies=[Body.box("fluid", [0, 0, 0], [0.2, 0.2, 0.2], s)])
    sim = Simulation(scene, backend=backend)
    assert "boundary_volume" not in sim.pass_list()
    assert "divergence_solve" not in sim.pass_list()
    sim.step(2)


def test_stats_and_quantized_export(backend):
    scene = Scene.dam_break(spacing=0.04, tank=(0.4, 0.08, 0.3), column=(0.12, None, 0.16))
    sim = Simulation(scene, backend=backend)
    sim.step(3)
    st = sim.stats()
    assert st["neighbours_avg"] > 10 and st["pressure_iterations"] >= 2
    assert st["dt_limit"] in ("cfl", "dt_max", "body_force", "viscous")
    lo, hi = np.asarray(scene.domain.min), np.asarray(scene.domain.max)
    q = sim.export_quantized(lo, hi, bits=16)
    x = sim.get("position")
    assert q.dtype == np.uint16 and q.shape == x.shape
    back = lo + q.astype(np.float64) / 65535.0 * (hi - lo)
    assert np.max(np.abs(back - x)) <= 0.5 * np.max(hi - lo) / 65535.0 + 1e-6
    q8 = sim.export_quantized(lo, hi, bits=8)
    assert q8.max() <= 255
