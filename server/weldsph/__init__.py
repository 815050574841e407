"""weldsph: real-time SPH welding simulator (solver, worker, gateway)."""

__version__ = "0.1.0"
