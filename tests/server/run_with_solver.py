"""Entry point for service processes started by the tests: `python run_with_solver.py <cli args>`.

Uses the real native solver when it is built, else the test stand-in (stand_in_solver.py).
"""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
try:
    import weldsph  # noqa: F401
except ImportError:
    sys.path.insert(0, str(HERE.parents[1] / "server"))

import stand_in_solver  # noqa: E402

stand_in_solver.install()
from weldsph.cli import main  # noqa: E402

sys.exit(main(sys.argv[1:]))
