import math

import numpy as np
import pytest

from weldsph.welding.filler import (FillerEmitter, FillerError, filler_particles_needed, nozzle_disc,
                                    particle_rate)
from weldsph.welding.materials import REFERENCE_TEMPERATURE, get_material
from weldsph.welding.paths import WeavePath
from weldsph.welding.process import preset

STEEL = get_material("mild_steel")


@pytest.mark.parametrize("spacing", [0.3e-3, 0.7e-3])
def test_mass_rate_over_a_weld(spacing):
    proc = preset("GMAW")
    path = WeavePath((0, 0, 0.005), (0.03, 0, 0.005), 0.006, 1e-3, 2.0)
    em = FillerEmitter(proc, STEEL, spacing)
    dt = 1e-3
    t = 0.0
    n = 0
    while t < path.duration - 1e-12:
        t1 = min(t + dt, path.duration)
        tip, axis = path.pose(t1)
        out = em.emit(t, t1, tip, axis, path.velocity(t1))
        n += len(out)
        t = t1
    expected = STEEL.density * math.pi * proc.wire_diameter ** 2 / 4 * proc.wire_feed_speed * path.duration
    assert n * STEEL.density * spacing ** 3 == pytest.approx(expected, rel=0.02)
    assert em.mass_emitted == pytest.approx(expected, rel=0.02)


def test_emitted_particles_are_hot_moving_with_the_torch_and_do_not_overlap():
    proc = preset("GMAW")
    h = 0.25e-3
    em = FillerEmitter(proc, STEEL, h)
    tip = np.array([0.01, 0.0, 0.005])
    axis = np.array([0.0, 0.0, -1.0])
    vt = np.array([0.006, 0.0, 0.0])
    out = em.emit(0.0, 0.05, tip, axis, vt)
    assert len(out) == int(particle_rate(proc, h) * 0.05)
    assert np.allclose(out.temperatures, STEEL.liquidus + proc.filler_superheat)
    assert np.allclose(out.enthalpies, STEEL.enthalpy(STEEL.liquidus + proc.filler_superheat), rtol=1e-6)
    assert np.allclose(out.velocities, vt + axis * proc.droplet_speed)
    # all within the nozzle disc laterally, below the tip along the axis
    lateral = np.linalg.norm(out.positions[:, :2] - tip[:2], axis=1)
    assert lateral.max() <= max(proc.wire_diameter / 2, h / 2) + 1e-7
    assert np.all(out.positions[:, 2] <= tip[2] + 1e-7)
    d = np.linalg.norm(out.positions[:, None, :] - out.positions[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 0.9 * h


def test_cold_filler_is_at_room_temperature():
    proc = preset("GTAW", filler="cold", wire_feed_speed=0.02)
    em = FillerEmitter(proc, STEEL, 0.5e-3)
    out = em.emit(0.0, 1.0, (0, 0, 0.003), (0, 0, -1))
    assert np.allclose(out.temperatures, REFERENCE_TEMPERATURE)


def test_capacity_stops_emission_with_an_event():
    proc = preset("GMAW")
    em = FillerEmitter(proc, STEEL, 0.5e-3, capacity=100)
    total = 0
    for k in range(100):
        total += len(em.emit(k * 0.01, (k + 1) * 0.01, (0, 0, 0.005), (0, 0, -1)))
    assert total == 100 and em.exhausted
    assert len(em.events) == 1 and "capacity of 100 particles" in em.events[0]


def test_capacity_reservation_covers_the_weld():
    proc = preset("GMAW")
    h = 0.5e-3
    need = filler_particles_needed(proc, h, 4.0)
    em = FillerEmitter(proc, STEEL, h, capacity=need)
    for k in range(400):
        em.emit(k * 0.01, (k + 1) * 0.01, (0, 0, 0.005), (0, 0, -1))
    assert not em.exhausted and em.emitted <= need
    assert filler_particles_needed(preset("GTAW"), h, 4.0) == 0


def test_nozzle_disc_and_errors():
    assert len(nozzle_disc(1.0e-3, 1.0e-3)) == 1
    assert len(nozzle_disc(1.0e-3, 0.25e-3)) == 13
    with pytest.raises(FillerError, match="filler = 'none'"):
        FillerEmitter(preset("GTAW"), STEEL, 0.5e-3)
    with pytest.raises(FillerError, match="spacing"):
        particle_rate(preset("GMAW"), 0.5)
