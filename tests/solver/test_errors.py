"""Bad input: scene validation, non-finite state, impossible settings, missing CUDA."""

import json

import numpy as np
import pytest

from weldsph import _core
from weldsph.solver import (Body, Domain, Scene, SceneError, Simulation, SolverError, SolverSettings,
                            available_backends, load_scene)


def small_dam(**kw):
    return Scene.dam_break(spacing=0.04, tank=(0.4, 0.08, 0.3), column=(0.12, None, 0.16), **kw)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["solver"].update(dt_max=-1), "solver.dt_max: must be > 0 s, got -1"),
    (lambda d: d["solver"].update(spacing=0), "solver.spacing: must be > 0 m, got 0"),
    (lambda d: d["solver"].update(method="sph"), "solver.method: must be one of"),
    (lambda d: d["solver"].update(timestep=1), "solver.timestep: unknown key"),
    (lambda d: d.update(colour="red"), "colour: unknown key"),
    (lambda d: d["fluid"].update(rest_density=-5.0), "fluid.rest_density: must be > 0 kg/m^3, got -5"),
    (lambda d: d["domain"].update(max=[0, 1]), "domain.max: must be a list of 3 numbers"),
    (lambda d: d["domain"]["faces"].update({"w+": {}}), "domain.faces.w+: unknown face"),
    (lambda d: d["domain"]["faces"]["x+"].update(restitution=2), "domain.faces.x+.restitution: must be <= 1"),
    (lambda d: d["bodies"][0].update(kind="lava"), "bodies[0].kind: must be one of"),
    (lambda d: d["bodies"][0].pop("lo"), "bodies[0].lo: required"),
    (lambda d: d.update(capacity=10), "capacity: "),
    (lambda d: d["solver"].update(dt_min=1.0, dt_max=0.1), "solver.dt_min: must be <= dt_max"),
    (lambda d: d.pop("domain"), "domain: required section is missing"),
])
def test_scene_validation(mutate, message):
    d = small_dam().to_dict()
    mutate(d)
    with pytest.raises(SceneError) as e:
        Scene.from_dict(d)
    assert message in str(e.value)


def test_capacity_message():
    d = small_dam().to_dict()
    d["capacity"] = 10
    with pytest.raises(SceneError, match=r"capacity: \d+ particles exceed the capacity of 10"):
        Scene.from_dict(d)


def test_scene_file_round_trip(tmp_path):
    scene = small_dam(method="wcsph")
    for suffix in (".toml", ".json"):
        path = tmp_path / f"scene{suffix}"
        scene.save(path)
        back = load_scene(path)
        assert back.to_dict() == scene.to_dict()
        assert back.particle_count() == scene.particle_count()


def test_scene_file_errors_name_file_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[solver]\nspacing = 0.02\ndt_max = -1\n[domain]\nmin=[0,0,0]\nmax=[1,1,1]\n')
    with pytest.raises(SceneError, match=r"bad.toml: solver.dt_max: must be > 0 s, got -1"):
        load_scene(path)
    path.write_text("[solver\n")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(path)
    (tmp_path / "s.json").write_text(json.dumps({"solver": {"spacing": 0.02}, "domain": {
        "min": [0, 0, 0], "max": [1, 1, 1]}, "bodies": [{"kind": "fluid", "shape": "box", "lo": [0, 0, 0],
                                                        "hi": [0.001, 0.001, 0.001]}]}))
    with pytest.raises(SceneError, match=r"bodies\[0\]: box smaller than one spacing"):
        load_scene(tmp_path / "s.json")


def test_explicit_points_body_round_trip():
    pts = np.random.default_rng(0).uniform(0, 0.1, size=(20, 3))
    scene = Scene(SolverSettings(spacing=0.02), Domain.box([0, 0, 0], [1, 1, 1]), bodies=[Body("fluid", pts)])
    back = Scene.from_dict(json.loads(json.dumps(scene.to_dict())))
    np.testing.assert_allclose(back.bodies[0].positions, pts.astype(np.float32))


def test_nan_position_names_step_particle_quantity(backend):
    sim = Simulation(small_dam(), backend=backend)
    sim.step(2)
    x = sim.get("position", include_dropped=True)
    x[7] = [np.nan, 0.1, 0.1]
    sim.set("position", x)
    with pytest.raises(SolverError, match=r"step 3 \(t = .* s\): particle 7: position is not finite") as e:
        sim.step(1)
    assert isinstance(e.value, RuntimeError)
    # never continues after a failure
    with pytest.raises(SolverError, match="cannot continue"):
        sim.step(1)


def test_nan_velocity_is_reported(backend):
    sim = Simulation(small_dam(method="wcsph"), backend=backend)
    v = sim.get("velocity", include_dropped=True)
    v[3] = [0.0, np.inf, 0.0]
    sim.set("velocity", v)
    with pytest.raises(SolverError, match=r"step 1 .*particle \d+: (velocity|position|density) is not finite"):
        sim.step(1)


def test_runaway_density_is_reported(backend):
    # Two fluid particles squeezed far below the spacing: the density limit trips at once.
    scene = small_dam(method="wcsph", density_limit=1.5)
    pos = scene.bodies[0].positions.copy()
    pos[1] = pos[0] + 1e-4
    pos[2] = pos[0] - 1e-4
    pos[3] = pos[0] + [0, 1e-4, 0]
    scene.bodies[0] = Body("fluid", pos, name="water")
    with pytest.raises(SolverError, match=r"particle \d+: runaway density: .* exceeds density_limit 1.5"):
        sim = Simulation(scene, backend=backend)
        sim.step(1)


def test_time_step_below_dt_min(backend):
    sim = Simulation(small_dam(method="wcsph", dt_min=1e-3, dt_max=2e-3), backend=backend)
    with pytest.raises(SolverError, match=r"step 1 .*time step .* \(limit 'sound'.*below dt_min 0.001 s"):
        sim.step(1)


def test_grid_too_large_is_clear(backend):
    scene = Scene(SolverSettings(spacing=0.001), Domain.box([0, 0, 0], [10, 0.1, 0.1]),
                  bodies=[Body.box("fluid", [0, 0, 0], [0.01, 0.01, 0.01], 0.001)])
    with pytest.raises(SolverError, match=r"grid: the domain spans .* cells .* along x"):
        Simulation(scene, backend=backend)


def test_unknown_backend():
    with pytest.raises(SolverError, match="unknown backend"):
        Simulation(small_dam(), backend="opencl")


def test_cuda_requested_where_absent():
    if "cuda" in available_backends():
        pytest.skip("a CUDA device is present here")
    with pytest.raises(SolverError, match="CUDA backend requested but"):
        Simulation(small_dam(), backend="cuda")
    assert _core.cuda_device_count() == 0
    assert available_backends() == ["cpu"]
    sim = Simulation(small_dam(), backend="auto")
    assert sim.backend == "cpu"
