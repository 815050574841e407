"""Protocol tests. weldsph is importable from server/ even before `make build` installs it (the
protocol needs no native module)."""
import importlib.util
import sys
from pathlib import Path

if importlib.util.find_spec("weldsph") is None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "server"))
