"""Viscosity: the paper's eq. 10, Mueller et al. 2003's Laplacian kernel in its symmetric form."""

import taichi as ti

from ..config.param import Param
from ..core.coefficients import Coefficients
from ..core.timestep import NO_LIMIT
from .base import Force
from .drag import laplacian_drag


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
        self.c.dynamic_viscosity[None] = params["viscosity"] * params["rest_density"]
        self.c.kinematic_viscosity[None] = params["viscosity"]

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
        """dt <= 0.125 h^2 / nu, h the smoothing length."""
        dt = NO_LIMIT
        if self.c.kinematic_viscosity[None] > 0.0:
            dt = 0.125 * smoothing_length * smoothing_length / self.c.kinematic_viscosity[None]
        return dt
