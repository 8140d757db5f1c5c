"""Two throwaway methods, each as a newcomer would write it in its own file, to show that a
method is its file plus one registry line (tests/test_a_third_method.py registers them).

- TimeStepLinearEOS: weakly compressible SPH with a linear equation of state,
  p = rho0 c^2 (rho / rho0 - 1) (Cole's with gamma = 1; Morris et al. 1997), everything
  else WCSPH's.
- SurfaceTension_ShortCohesion: a pairwise cohesion a_i = -k sum_j (x_i - x_j) W(r_ij) at
  the SPH support with eq. 6's kernel, k from sigma by Becker's Kirkwood-Buff factor:
  symmetric, so it keeps momentum.
"""

import taichi as ti

from taichi_sph.core import reference
from taichi_sph.forces.surface_tension.base import SurfaceTension
from taichi_sph.forces.surface_tension.becker2007 import cohesion_line_tension_factor
from taichi_sph.pressure.wcsph import TimeStepWCSPH


@ti.data_oriented
class TimeStepLinearEOS(TimeStepWCSPH):
    PARAMS = {}  # WCSPH's sound_speed and alpha, declared there
    QUALITY = {}
    BENCH_SETTINGS = ()

    @ti.func
    def equation_of_state(self, ratio):
        """p = rho0 c^2 (rho / rho0 - 1), clamped at 0; B = rho0 c^2 / 7, so rho0 c^2 = 7 B."""
        return ti.max(7.0 * self.c.stiffness[None] * (ratio - 1.0), 0.0)

    @ti.func
    def density_of_pressure(self, p):
        return self.context.physics.rest_density[None] * (1.0 + p / (7.0 * self.c.stiffness[None]))


@ti.data_oriented
class SurfaceTension_ShortCohesion(SurfaceTension):
    pair_term = True

    def __init__(self, context):
        super().__init__(context, "cohesion")

    def calibrate(self, params):
        super().calibrate(params)
        ctx = self.context
        factor = cohesion_line_tension_factor(reference.quartic, ctx.spacing, ctx.support_radius)
        self.c.cohesion[None] = params["sigma"] / (ctx.kernel_mass / ctx.spacing**2 * factor)

    @ti.func
    def pair(self, i, j, x_ij, r2, r):
        return -self.c.cohesion[None] * self.context.kernels.quartic(r2) * x_ij
