import sys

from weldsph.bench.solver import main

sys.exit(main())
