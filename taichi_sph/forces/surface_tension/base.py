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
    # smoothing length; each model sets its own. Measured on the square drop with DFSPH (625
    # particles, 1 s; 0.5 s at 100 x sigma), stop 27: at 0.5, 1, 2 and 4 every model held at
    # 100 x sigma (none beyond 1.5 R, roundness 0.94-0.98), so 4 is stable and 1 keeps a margin
    # of 4; at water's sigma from 1 up the viscous limit bound (1,251 steps a second against
    # 1,892 at 0.5) until it was derived (forces/viscosity.py: 946 at 1). Stop 24 had
    # Brackbill's roundness at 0.946 at 1; now 0.974. 0.5 here for a model that has not
    # measured its own (Becker's was 0.5 until stop 39: becker2007.py).
    CAPILLARY = 0.5
    adhesion = False  # True: it wets the walls at its `contact_angle` (validate's sessile drop)
    pairwise = False  # True: a pairwise cohesion, with a `film_tension` (validate's flat film)

    def __init__(self, context, *coefficients):
        super().__init__(context)
        self.c = Coefficients("sigma", *coefficients)

    def calibrate(self, params):
        self.c.set(sigma=params["sigma"])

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
