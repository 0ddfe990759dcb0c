"""README's second command: set up `.venv` with every extra and run the whole test suite.

Extra arguments go to pytest (for example `-k design` or `-x`).
"""

import sys

from bootstrap import ensure, run

if __name__ == "__main__":
    python = ensure("sim,server,log,scale,calibrate,dev,rerun")
    sys.exit(run(python, ["-m", "pytest", *sys.argv[1:]]))
