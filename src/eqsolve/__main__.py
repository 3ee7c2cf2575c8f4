"""`python -m eqsolve`: the same as the console script."""

import sys

from eqsolve.cli import main

if __name__ == "__main__":
    sys.exit(main())
