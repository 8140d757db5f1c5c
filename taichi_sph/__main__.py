"""python -m taichi_sph: the command line (the same as python main.py)."""

import sys

from .cli import main

if __name__ == "__main__":  # the window's worker process imports this module again (spawn)
    sys.exit(main())
