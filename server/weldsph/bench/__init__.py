"""Benchmarks: `python -m weldsph.bench` (the SPH solver, `make bench`); codec: weldsph.bench.codec."""
