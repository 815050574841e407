"""Welding data/geometry tests: pure Python + numpy, no native module needed, so weldsph is
importable from server/ even before `make build` installs it."""
import importlib.util
import sys
from pathlib import Path

if importlib.util.find_spec("weldsph") is None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "server"))
