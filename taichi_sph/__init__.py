"""taichi_sph: 2D SPH water in Taichi.

The package in layers, each importing only from those below it, data flowing one way
(scene -> particles -> passes -> frame -> file): config/ (parameters, scenes, errors, the
Taichi arch), core/ (kernels, particles, neighbour search, the clock and the stepper),
boundary/ (walls) and forces/ (viscosity, surface tension), pressure/ (the pressure solvers),
registry.py (the one list of methods and the parameter table), simulation/ (set-up and
`Simulation`, the public facade), io/ (drawing, files), app/ (the window), tools/ (bench,
paper, validate, soak, metrics), cli.py. docs/architecture.md draws it; tests/test_layers.py
keeps it so.
"""

import os

# Before taichi is imported: no daily network version check, no banner.
os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")

from .config import runtime as _runtime  # noqa: E402, F401  (first: it patches Taichi's decorators)
from .config.errors import ConfigError, SimulationDiverged, SPHError, TooManyFields  # noqa: E402
from .simulation import Simulation  # noqa: E402

__all__ = ["Simulation", "SPHError", "ConfigError", "SimulationDiverged", "TooManyFields"]
