"""Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012, "Versatile rigid-fluid coupling for
incompressible SPH": wall particles that add their volume to the fluid's density sum and push
back with the mirrored pressure of the fluid particle they meet (p_b = p_i), as SPlisHSPlasH's
BoundaryModel_Akinci2012. Used by DFSPH, whose pressure is the solve's unknown: the wall enters
the solve's matrix through the summed wall gradient, so the bottom row's own density
constraint holds the column up.

Departures from SPlisHSPlasH (and Akinci's eq. 10), which push with p~_i V_b grad W_ib, once:
- The symmetric form, m_b (p_i / rho_i^2 + p_b / rho_b^2) = (p~_i + p~_b) V_b, as a fluid pair.
  With the factor 1 a uniform pressure pushes a particle next to a wall into it (the fluid's
  pairs push it by 2 p~ |sum_j V grad W_ij| against the wall's p~ |sum_b V_b grad W_ib|, the
  two sums equal on a full support), so the bottom row sinks towards the floor and carries the
  column.
- The mirrored pressure with its hydrostatic part, p~_b = p~_i + g (y_i - y_b) (as Adami et
  al. 2012's eq. 27 does for WCSPH's walls), not p~_b = p~_i: with a uniform mirror a particle
  by a side wall gets half the buoyancy of its neighbours, and the first column slid along
  the wall at 0.06-0.13 m/s.
- The mirror's hydrostatic part, which does not depend on p~, is a term fixed for the step
  in the density solve's pressure acceleration. Its p~ part is in the solve (its diagonal
  re-derived to match), unless `wall_pressure_lag` > 0: then only the variational share
  p~_i V_b grad W_ib (the wall pair in the constraint of i alone, the operator symmetric)
  depends on the unknown and the rest, (f - 1) p~_lag, joins the fixed term, from i's p~
  smoothed over the lag. With the whole mirror in the solve the force is not the
  constraint's gradient, and a 40-spacing-deep tank never came to rest (2.3 m/s); with a lag
  of 0.1-0.5 s it sits still (0.02-0.06 m/s; 0 or 0.02 s rang at 0.7-3 m/s: a lagging push
  feeds an oscillation) but the interior's pressure error is larger (docs/walls.md).
`wall_pressure_factor` f scales the pair as (f p~ + (f - 1) g (y_i - y_b)) V_b grad W_ib: 2
is the above, 1 is SPlisHSPlasH's. Measured on a 0.4 m x 0.2 m tank at rest, 1 s settled
then 0.5 s averaged (docs/walls.md), at 1 cm and 6.3 mm, the pressure's RMS error (of rho0 g
H) and the fastest particle: factor 1, 18.8 and 14.6 % (the floor rows +22 %), 0.031 and 0.020 m/s;
factor 2 with a uniform mirror, 3.4 and 2.5 %, 0.13 and 0.06 m/s; factor 2 with the
hydrostatic mirror, 3.0-4.3 and 2.7-2.8 % (floor rows -1.4 and -0.5 %), 0.025 and 0.017-0.033
m/s (those three with the whole mirror in the solve).
"""

import taichi as ti

from ..core import reference
from ..core.coefficients import Coefficients
from ..core.fields import Fields

# The lagged p~ stays within this many spacings of hydrostatic head above the particle's own:
# a fall that large is the water leaving, not noise (at rest a tank's p~ strays by about a
# spacing's head). Measured (docs/dfsph.md, 3,000 particles): the dam break's front 2.3 % ahead
# of WCSPH's at 0.05 s without it, 0.9-1.1 % with 20 (the whole mirror in the solve: 0.9-1.1 %);
# from warm_start 0.85, a cap at the particle's own p~ or 3 spacings above it put the front
# within 1.6 % but rang a 40-spacing tank at 0.16-0.31 m/s; at 20 it sat still.
LAG_SLACK = 20.0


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
        size = max(1, context.fluid.capacity)
        self.moving = context.has_moving
        self.slack = LAG_SLACK * spacing  # m of water
        with Fields() as fields:
            self.gradient = fields.vector(2, ti.f32, size)
            # the mirror's terms fixed for the step (`pressure_acceleration`), summed once a step
            self.fixed = fields.vector(2, ti.f32, size)
            # sum_b V_b v_b . grad W_ib: the moving walls' share of the density rate
            self.wall_motion = fields.scalar(ti.f32, size if self.moving else 1)
        # the wall pair's pressure factor f (1 to 2), its share in the solve, the lag (s)
        self.c = Coefficients("factor", "share", "lag")
        # each particle's p~ smoothed over the lag: what the mirror's lagged part pushes with
        self.lagged, self.lagged_next = context.fluid.carry()

    def calibrate(self, params):
        factor, lag = params["wall_pressure_factor"], params["wall_pressure_lag"]
        self.c.set(factor=factor, lag=lag, share=factor if lag == 0.0 else 1.0)

    @ti.func
    def sums(self, i):
        """(sum_b V_b W_ib, the wall gradient's x and y, the wall neighbours) of fluid particle
        i, as one vector; stores the wall gradient for `pressure_acceleration` and
        `density_rate`, and the mirror's fixed terms for the step: (f - s) p~_lag sum_b V_b
        grad W_ib + (f - 1) g sum_b V_b (y_i - y_b) grad W_ib (`pressure_acceleration`)."""
        ctx = self.context
        walls = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        if ti.static(ctx.has_boundary):
            ctx.boundary_grid.for_each_neighbour(i, ctx.fluid.x[i], self._sums_pair, walls)
        gradient, head = ti.Vector([walls[1], walls[2]]), ti.Vector([walls[4], walls[5]])
        c = self.c
        self.gradient[i] = gradient
        self.fixed[i] = (c.factor[None] - c.share[None]) * self.lagged[i] * gradient + (
            c.factor[None] - 1.0
        ) * ctx.gravity[None] * head
        if ti.static(self.moving):
            self.wall_motion[i] = walls[6]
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
            dy = x_ib[1]
            motion = 0.0
            if ti.static(self.moving):
                motion = ctx.boundary.v[b].dot(g)
            walls += ti.Vector(
                [volume * ctx.kernels.cubic(r), g[0], g[1], 1.0, dy * g[0], dy * g[1], motion]
            )

    @ti.func
    def pressure_acceleration(self, i, p_i, fixed: ti.template()):
        """-sum_b (s p~_i + (f - s) p~_lag + (f - 1) g (y_i - y_b)) V_b grad W_ib: the walls'
        mirrored pressure on i for the solve's unknown p~ = rho0 p / rho^2. s, the share that
        depends on p~, is f without a lag (the whole mirror in the solve), else 1 (the
        variational share, each wall pair in the constraint of i alone). The rest is fixed for
        the step, and only with `fixed` (the density solve's; the divergence solve's p~ is a
        velocity correction's): the hydrostatic part, and with a lag the part beyond 1 from
        i's p~ smoothed over it."""
        a = -self.c.share[None] * p_i * self.gradient[i]
        if ti.static(fixed):
            a -= self.fixed[i]  # summed once a step (`sums`)
        return a

    @ti.func
    def follow(self, i, p_i, dt):
        """The smoothed p~ after a step of dt that ended at p_i: its exponential average over
        the lag, but never above p_i by more than the hydrostatic head of LAG_SLACK spacings."""
        w = ti.min(1.0, dt / ti.max(self.c.lag[None], 1e-9))
        smoothed = self.lagged[i] + w * (p_i - self.lagged[i])
        head = ti.abs(self.context.gravity[None]) * self.slack
        self.lagged_next[i] = ti.min(smoothed, p_i + head)

    @ti.func
    def pair_pressure_acceleration(self, i, b, p_i, head: ti.template()):
        """Wall particle b's share of `pressure_acceleration` (0 past the support)."""
        ctx = self.context
        a = ti.Vector([0.0, 0.0])
        x_ib = ctx.fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < ctx.kernels.support2:
            volume = self.volume_per_mass * ctx.boundary.mass[b]
            c = self.c
            p = c.share[None] * p_i
            if ti.static(head):
                p += (c.factor[None] - c.share[None]) * self.lagged[i]
                p += (c.factor[None] - 1.0) * ctx.gravity[None] * x_ib[1]
            a = -p * volume * ctx.kernels.cubic_gradient_factor(ti.sqrt(r2)) * x_ib
        return a

    @ti.func
    def diagonal(self, i, gradient, pair_squares):
        """The solve's diagonal, -d(rho_i / rho0)/d p~_i over dt^2: (sum_j V grad W_ij +
        s sum_b V_b grad W_ib) . (sum_j V grad W_ij + sum_b V_b grad W_ib) + sum_j |V grad
        W_ij|^2 with s the walls' share in the solve (`pressure_acceleration`; the fixed push
        has none), `gradient` the fluid's and walls' sum and `pair_squares` the last (B&K 2017
        eq. 11 is s = 1, |gradient|^2 + pair_squares)."""
        wall = self.gradient[i]
        return (gradient + (self.c.share[None] - 1.0) * wall).dot(gradient) + pair_squares

    @ti.func
    def density_rate(self, i, u_i, moving: ti.template()):
        """sum_b V_b (u_i - u_b) . grad W_ib: the walls' part of the rate of change of
        rho_i / rho0 under the velocity field u, with u_b the walls' velocity where `moving`
        (u a velocity), else 0 (u an acceleration of the fluid's alone)."""
        rate = u_i.dot(self.gradient[i])
        if ti.static(moving and self.moving):
            rate -= self.wall_motion[i]
        return rate
