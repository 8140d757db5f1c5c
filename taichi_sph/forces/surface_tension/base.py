"""What every surface-tension model shares: the physical sigma (N/m, a core parameter, so
a model switch keeps the same physics), the capillary time-step limit, and the pressure the
model itself carries in the bulk, which `python main.py validate` adds to the SPH pressure."""

import math

import taichi as ti

from ...core.coefficients import Coefficients
from ...core.timestep import NO_LIMIT
from ..base import Force


@ti.data_oriented
class SurfaceTension(Force):
    limit_name = "capillary"
    # The capillary limit's fraction of Brackbill's bound sqrt(rho h^3 / (2 pi sigma)), h the
    # smoothing length. Measured on the square drop with DFSPH (1 s; the 625-particle drop):
    # at 0.25 Becker ran 0.34 and Brackbill 0.59 times real time (roundness 0.981, 0.961); at
    # 0.5, 0.57 and 1.35 times (0.966, 0.975), and both held at 100 x sigma; at 1.0 Brackbill
    # fell to 0.946. So 0.5: half the stability edge Brackbill's roundness shows.
    CAPILLARY = 0.5

    def __init__(self, context, *coefficients):
        super().__init__(context)
        self.c = Coefficients("sigma", *coefficients)

    def calibrate(self, params):
        self.c.sigma[None] = params["sigma"]

    def bulk_pressure(self, x, inner):
        """The mean pressure (Pa) the model's own force holds at the particles `inner` of the
        positions x (n, 2), beyond the SPH pressure: 0 for a surface force; a pairwise cohesion
        pulls the bulk together too (becker2007.py)."""
        return 0.0

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """dt <= CAPILLARY sqrt(rho h^3 / (2 pi sigma)), h the smoothing length (Brackbill et
        al. 1992)."""
        dt = NO_LIMIT
        if self.c.sigma[None] > 0.0:
            rho, sigma = self.context.physics.rest_density[None], self.c.sigma[None]
            dt = self.CAPILLARY * ti.sqrt(rho * smoothing_length**3 / (2.0 * math.pi * sigma))
        return dt
