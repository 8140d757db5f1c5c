"""Viscosity: the paper's eq. 10, Mueller et al. 2003's Laplacian kernel in its symmetric form."""

import taichi as ti

from ..config.param import Param
from ..core.coefficients import Coefficients
from ..core.timestep import NO_LIMIT
from .base import Force
from .drag import laplacian_drag

# The explicit step's bound on the viscosity, dt <= VISCOUS h^2 / nu (h the smoothing length,
# half the support). Derived, not the textbook 0.125 (Morris et al. 1997): the term is the
# discrete diffusion dv_i/dt = nu sum_j V (v_j - v_i) lap W_ij (walls add to the diagonal), and
# an explicit step of it is stable while dt nu lambda_max <= 2. Gershgorin's bound, lambda <=
# 2 sum_j V lap W_ij, holds for any neighbourhood a lattice's: 2 / that is 0.40 h^2 / nu (square)
# and 0.45 (hexagonal) at a support of 2 spacings, 0.34 and 0.39 at 3; the uniform lattice's
# highest Fourier mode gives 0.58 and 0.68 (tests/forces/test_viscosity.py computes them).
# 0.2 keeps half the smallest bound as a margin. Measured: where it binds (the drop scene's
# nu = 1e-4), Brackbill's and Akinci's drops took 1,250 steps a second at 0.125 and 946 at
# 0.25, the default scenes none fewer (CFL binds them).
VISCOUS = 0.2


@ti.data_oriented
class Viscosity_Mueller2003(Force):
    """a_i = mu / rho_i sum_j m_j (v_j - v_i) / rho_j lap W_ij (eq. 10, with its 2D constant
    40 / (pi h^5)); walls add a no-slip drag, the same term with v_b the wall's velocity."""

    PARAMS = {
        "viscosity": Param(
            float, 1e-3, 0.0, 1e3, "m^2/s", "kinematic viscosity", tune=("times", 1.25)
        )
    }
    pair_term = wall_term = True
    limit_name = "viscous"

    def __init__(self, context):
        super().__init__(context)
        self.c = Coefficients("dynamic_viscosity", "kinematic_viscosity")

    def calibrate(self, params):
        self.c.set(dynamic_viscosity=params["viscosity"] * params["rest_density"],
                   kinematic_viscosity=params["viscosity"])  # fmt: skip

    @ti.func
    def pair(self, i, j, x_ij, r2, r):
        return laplacian_drag(self.context, i, j, r, self.c.dynamic_viscosity[None])

    @ti.func
    def wall_pair(self, i, b, x_ib, r2, r, rho_b):
        fluid, mb = self.context.fluid, self.context.boundary.mass[b]
        mu, kernels = self.c.dynamic_viscosity[None], self.context.kernels
        v_ib = fluid.v[i] - self.context.boundary.v[b]
        return -(mu * mb / (fluid.rho[i] * rho_b) * kernels.viscosity_laplacian(r) * v_ib)

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """dt <= VISCOUS h^2 / nu, h the smoothing length (the module's VISCOUS)."""
        dt = NO_LIMIT
        if self.c.kinematic_viscosity[None] > 0.0:
            dt = VISCOUS * smoothing_length * smoothing_length / self.c.kinematic_viscosity[None]
        return dt
