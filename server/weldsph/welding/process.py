"""Welding process parameters (torch, arc, wire) and presets for GMAW/MAG, GTAW and SMAW.

All values SI: A, V, m, m/s, K. Thermal (arc) efficiencies eta are the fraction of U*I that
enters the workpiece, from calorimetry:
  DuPont & Marder 1995 (J.N. DuPont, A.R. Marder, "Thermal efficiency of arc welding processes",
  Welding Journal 74(12) 406s-416s): GTAW 0.67-0.80, GMAW 0.80-0.85, SMAW 0.77-0.84, SAW 0.84-0.99;
  summarised in S. Kou, "Welding Metallurgy", 2nd ed., Wiley 2003, ch. 2.1 (Fig. 2.6).
The presets take the lower-middle of those ranges (GMAW 0.80, GTAW 0.70, SMAW 0.75).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Mapping

PROCESSES = ("GMAW", "GTAW", "SMAW")
FILLER_MODES = ("hot", "cold", "none")


class ProcessError(ValueError):
    """Impossible or unsupported process parameters."""


# name: (low, high, inclusive_low, unit, why)
_RANGES = {
    "current": (1.0, 1000.0, True, "A", "arc welding currents are ~5..1000 A"),
    "voltage": (5.0, 80.0, True, "V", "arc voltages are ~8..45 V"),
    "efficiency": (0.0, 1.0, False, "-", "a fraction of U*I"),
    "wire_diameter": (0.2e-3, 8.0e-3, True, "m", "wires/electrodes are 0.6..6 mm"),
    "wire_feed_speed": (0.0, 0.5, True, "m/s", "0..30 m/min"),
    "travel_speed": (0.0, 0.2, True, "m/s", "0..12 m/min"),
    "ctwd": (0.0, 0.05, True, "m", "contact-tip-to-work distance 0..50 mm"),
    "filler_superheat": (0.0, 2000.0, True, "K", "droplet temperature above the liquidus"),
    "droplet_speed": (0.0, 20.0, True, "m/s", "metal-transfer droplet speed 0..~10 m/s"),
}


@dataclass(frozen=True)
class ProcessParams:
    """Torch and arc settings. `filler` is 'hot' (droplets at liquidus + filler_superheat, e.g.
    GMAW), 'cold' (wire fed at room temperature into the pool, e.g. GTAW with filler rod) or
    'none'. `wire_feed_speed` is the wire (or, for SMAW, the electrode core burn-off) speed."""

    process: str
    current: float          # A
    voltage: float          # V
    efficiency: float       # eta, -
    wire_diameter: float    # m
    wire_feed_speed: float  # m/s
    travel_speed: float     # m/s
    ctwd: float             # m
    shielding: str
    filler: str
    filler_superheat: float  # K above the filler material's liquidus
    droplet_speed: float     # m/s along the torch axis at detachment

    def __post_init__(self):
        validate_process(self)

    @property
    def arc_power(self) -> float:
        """U * I [W]."""
        return self.voltage * self.current

    @property
    def absorbed_power(self) -> float:
        """eta * U * I [W]: what the Goldak source deposits in the workpiece."""
        return self.efficiency * self.voltage * self.current

    @property
    def heat_input_per_length(self) -> float:
        """eta U I / v [J/m]; inf for a stationary torch."""
        return self.absorbed_power / self.travel_speed if self.travel_speed > 0 else math.inf

    @property
    def wire_volume_rate(self) -> float:
        """Deposited filler volume per second, pi d^2 / 4 * WFS [m^3/s] (0 without filler)."""
        if self.filler == "none":
            return 0.0
        return math.pi * self.wire_diameter ** 2 / 4.0 * self.wire_feed_speed

    def with_overrides(self, **overrides) -> "ProcessParams":
        known = {f.name for f in fields(self)}
        unknown = set(overrides) - known
        if unknown:
            raise ProcessError(f"unknown process parameter(s) {sorted(unknown)}; known: {sorted(known)}")
        return replace(self, **overrides)


def validate_process(p: ProcessParams) -> None:
    if p.process not in PROCESSES:
        raise ProcessError(f"process must be one of {PROCESSES}, got {p.process!r}")
    if p.filler not in FILLER_MODES:
        raise ProcessError(f"filler must be one of {FILLER_MODES}, got {p.filler!r}")
    for name, (lo, hi, incl, unit, why) in _RANGES.items():
        v = getattr(p, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ProcessError(f"{name} must be a finite number in {unit}, got {v!r}")
        ok = (lo <= v if incl else lo < v) and v <= hi
        if not ok:
            bracket = "[" if incl else "("
            raise ProcessError(f"{name} = {v} {unit} is impossible: expected {bracket}{lo}, {hi}] {unit} ({why})")
    if not isinstance(p.shielding, str):
        raise ProcessError(f"shielding must be a string, got {p.shielding!r}")
    if p.filler != "none" and p.wire_feed_speed <= 0:
        raise ProcessError(f"filler = '{p.filler}' needs wire_feed_speed > 0 (or set filler = 'none')")
    if p.process == "GTAW" and p.filler == "hot":
        raise ProcessError("GTAW does not melt its filler in the arc: use filler = 'cold' or 'none'")
    if p.process == "GMAW" and p.filler == "none":
        raise ProcessError("GMAW is a consumable-electrode process: filler cannot be 'none'")


PRESETS: Mapping[str, ProcessParams] = {
    # MAG of steel, 1.0 mm wire in spray/globular transition: 200 A / 24 V at ~8 m/min wire feed
    # (Lincoln Electric GMAW guide, ER70S-6 1.0 mm: 7-9 m/min at 180-220 A), 36 cm/min travel.
    "GMAW": ProcessParams(process="GMAW", current=200.0, voltage=24.0, efficiency=0.80,
                          wire_diameter=1.0e-3, wire_feed_speed=8.0 / 60.0, travel_speed=6.0e-3,
                          ctwd=15.0e-3, shielding="Ar-18%CO2 (M21)", filler="hot",
                          filler_superheat=600.0, droplet_speed=1.0),
    # TIG, 120 A DCEN / 12 V, autogenous by default (filler rod 1.6 mm cold when enabled).
    "GTAW": ProcessParams(process="GTAW", current=120.0, voltage=12.0, efficiency=0.70,
                          wire_diameter=1.6e-3, wire_feed_speed=0.0, travel_speed=2.0e-3,
                          ctwd=3.0e-3, shielding="Ar (I1)", filler="none",
                          filler_superheat=0.0, droplet_speed=0.0),
    # MMA, 3.2 mm E7018 at 120 A / 24 V; burn-off ~5 mm/s of core wire (~1.2 kg/h deposition).
    "SMAW": ProcessParams(process="SMAW", current=120.0, voltage=24.0, efficiency=0.75,
                          wire_diameter=3.2e-3, wire_feed_speed=5.0e-3, travel_speed=2.5e-3,
                          ctwd=3.0e-3, shielding="flux (rutile/basic coating)", filler="hot",
                          filler_superheat=500.0, droplet_speed=0.5),
}


def preset(name: str, **overrides) -> ProcessParams:
    """A process preset with optional overrides, e.g. preset('GMAW', current=250.0)."""
    key = str(name).upper()
    if key == "MAG" or key == "MIG":
        key = "GMAW"
    if key == "TIG":
        key = "GTAW"
    if key == "MMA":
        key = "SMAW"
    if key not in PRESETS:
        raise ProcessError(f"unknown process preset {name!r}; known: {sorted(PRESETS)} (aliases MIG/MAG, TIG, MMA)")
    return PRESETS[key].with_overrides(**overrides) if overrides else PRESETS[key]
