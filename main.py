"""taichi_sph command line: python main.py --help"""

import sys

from taichi_sph.cli import main

if __name__ == "__main__":
    sys.exit(main())
