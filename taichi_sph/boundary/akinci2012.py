"""Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012, "Versatile rigid-fluid coupling for
incompressible SPH": wall particles that add their volume to the fluid's density sum and push
back with the mirrored pressure of the fluid particle they meet (p_b = p_i), as SPlisHSPlasH's
BoundaryModel_Akinci2012. Used by DFSPH, whose pressure is the solve's unknown: the wall enters
the solve's matrix through the summed wall gradient, so the bottom row's own density
constraint holds the column up.

Departure from SPlisHSPlasH (and Akinci's eq. 10), which push with p~_i V_b grad W_ib, once:
the wall pair's pressure term is `wall_pressure_factor` times that. Factor 2 is Monaghan's
symmetric form with the mirrored pressure, m_b (p_i / rho_i^2 + p_b / rho_b^2) = 2 p~_i V_b, as
a fluid pair of equal pressures: a uniform pressure then pushes a particle next to a wall
neither way. With factor 1 the fluid's pairs push it by 2 p~ |sum_j V grad W_ij| towards the
wall against the wall's p~ |sum_b V_b grad W_ib| (the two sums equal on a full support), so
the bottom row sinks towards the floor and carries the column. But with factor 2 nothing
presses the first layer to the wall's lattice and it slides along it. Measured on a 0.4 m x
0.2 m tank at rest, 1 s settled then 0.5 s averaged (docs/walls.md), at 1 cm and 6.3 mm:
factor 1 (the default), pressure RMS 18.8 and 14.6 % of rho0 g H (the floor rows' mean +22 %,
the bulk's RMS 4.0 and 2.8 %), the fastest particle 0.031 and 0.020 m/s; factor 2, RMS 3.4 and
2.5 % (floor rows 0 %, bulk 2.7 and 2.4 %), but 0.13 and 0.06 m/s, the first column sliding
along the side walls. Between them no factor was better on both counts: 1.5 made the bulk
worse (6.7 and 7.6 %), 1.75 was still with Taichi's optimisations on and boiled (0.57 m/s)
with them off.
The solve's diagonal is re-derived for the factor (`diagonal`): doubling without it made the
tank worse (29 %, the issue's measurement).

Each wall particle's volume is Akinci's V_b = 1 / sum_b' W_bb' over its wall neighbours: the
band of wall particles (sampling.py) covers a full support on a square lattice, so the sum is
that lattice's, and V_b is its cell over the lattice sum of the cubic spline, the kernel of the
solver that uses these walls. The walls are at rest, so they add nothing to a rate of change
of density but u_i . sum_b V_b grad W_ib.
"""

import taichi as ti

from ..core import reference
from ..core.coefficients import Coefficients


@ti.data_oriented
class BoundaryModel_Akinci2012:
    """The wall sums of each fluid particle with the cubic spline: sum_b V_b W_ib, the wall
    gradient sum_b V_b grad W_ib (kept per particle for the solve's iterations) and the count
    of wall neighbours."""

    def __init__(self, context):
        self.context = context
        spacing, support = context.spacing, context.support_radius
        # V_b per kg of wall mass: its cell (mass_b / m of spacing^2) over the square lattice's sum
        self.volume_per_mass = 1.0 / (
            context.kernel_mass * reference.lattice_sum(reference.cubic, spacing, support, "square")
        )
        self.gradient = ti.Vector.field(2, ti.f32, shape=max(1, context.fluid.capacity))
        self.c = Coefficients("factor")  # the wall pair's pressure factor, 1 to 2

    def calibrate(self, params):
        self.c.factor[None] = params["wall_pressure_factor"]

    @ti.func
    def sums(self, i):
        """(sum_b V_b W_ib, the wall gradient's x and y, the wall neighbours) of fluid particle
        i, as one vector; stores the wall gradient for `pressure_acceleration` and
        `density_rate`."""
        ctx = self.context
        walls = ti.Vector([0.0, 0.0, 0.0, 0.0])
        if ti.static(ctx.has_boundary):
            ctx.boundary_grid.for_each_neighbour(i, ctx.fluid.x[i], self._sums_pair, walls)
        self.gradient[i] = ti.Vector([walls[1], walls[2]])
        return walls

    @ti.func
    def _sums_pair(self, i, b, walls: ti.template()):
        ctx = self.context
        x_ib = ctx.fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < ctx.kernels.support2:
            r = ti.sqrt(r2)
            volume = self.volume_per_mass * ctx.boundary.mass[b]
            g = volume * ctx.kernels.cubic_gradient_factor(r) * x_ib
            walls += ti.Vector([volume * ctx.kernels.cubic(r), g[0], g[1], 1.0])

    @ti.func
    def pressure_acceleration(self, i, p_i):
        """-f p~_i sum_b V_b grad W_ib, f = wall_pressure_factor: the mirrored pressure (p_b =
        p_i) of the walls on i (f = 2 is the symmetric form), for the unknown p~ = rho0 p / rho^2
        of the solve."""
        return -self.c.factor[None] * p_i * self.gradient[i]

    @ti.func
    def pair_pressure_acceleration(self, i, b, p_i):
        """-f p~_i V_b grad W_ib: wall particle b's share of `pressure_acceleration` (0 past the
        support)."""
        ctx = self.context
        a = ti.Vector([0.0, 0.0])
        x_ib = ctx.fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < ctx.kernels.support2:
            volume = self.volume_per_mass * ctx.boundary.mass[b]
            a = (
                -self.c.factor[None]
                * p_i
                * volume
                * ctx.kernels.cubic_gradient_factor(ti.sqrt(r2))
                * x_ib
            )
        return a

    @ti.func
    def diagonal(self, i, gradient, pair_squares):
        """The solve's diagonal, -d(rho_i / rho0)/d p~_i over dt^2: (sum_j V grad W_ij +
        2 sum_b V_b grad W_ib) . (sum_j V grad W_ij + sum_b V_b grad W_ib) + sum_j |V grad
        W_ij|^2 for f = 2, (f - 1) times the wall sum in general, with `gradient` the fluid's and
        walls' sum and `pair_squares` the last (B&K 2017 eq. 11 is f = 1, |gradient|^2 +
        pair_squares)."""
        wall = self.gradient[i]
        return (gradient + (self.c.factor[None] - 1.0) * wall).dot(gradient) + pair_squares

    @ti.func
    def density_rate(self, i, u_i):
        """u_i . sum_b V_b grad W_ib: the walls' part of the rate of change of rho_i / rho0
        under the velocity field u (walls at rest)."""
        return u_i.dot(self.gradient[i])
