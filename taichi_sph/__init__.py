"""taichi_sph: 2D weakly compressible SPH water in Taichi."""

import os

# Before taichi is imported: no daily network version check, no banner.
os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")

from .errors import ConfigError, SimulationDiverged, SPHError  # noqa: E402
from .simulation import Simulation  # noqa: E402

__all__ = ["Simulation", "SPHError", "ConfigError", "SimulationDiverged"]
