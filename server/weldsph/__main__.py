"""`python -m weldsph <command>`: see weldsph.cli."""

import sys

from weldsph.cli import main

sys.exit(main())
