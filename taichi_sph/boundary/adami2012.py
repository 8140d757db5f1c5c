"""Adami, Hu & Adams 2012, "A generalized wall boundary condition for smoothed particle
hydrodynamics": each wall particle takes the pressure extrapolated from the fluid around it,
with the hydrostatic correction (their eq. 27), and the density of that pressure by the
inverted equation of state (eq. 28), so that a particle pressed towards a wall meets the
pressure of the water behind it.

Departure from Akinci et al. 2012 (one layer, mirrored pressure): with mirroring the wall
pushes with the bottom particle's own pressure, so a bottom row pressed by the higher
pressure above it is pushed into the floor instead of back. Used by WCSPH, whose pressure is a
function of the density: the solver hands `extrapolate` the inverse of its equation of state.
"""

import taichi as ti

from ..core.fields import Fields


@ti.data_oriented
class BoundaryPressure_Adami2012:
    """Pressure and density of the wall particles, extrapolated on the wet ones only."""

    def __init__(self, context):
        self.context = context
        size = max(1, context.boundary.count)
        with Fields() as fields:
            self.p = fields.scalar(ti.f32, size)
            self.rho = fields.scalar(ti.f32, size)
            self.wet = fields.scalar(ti.i32, size)  # 1: fluid within a neighbour list's reach
            self.wet_index = fields.scalar(ti.i32, size)  # the wet ones, first wet_count entries
            self.wet_count = fields.scalar(ti.i32)
            # 1: fluid within a support in this step's extrapolation (0: dry, or not extrapolated
            # since the lists found none within their reach)
            self.wet_now = fields.scalar(ti.i32, size)
        # the moving walls' particles (after the static ones): while their groups move they
        # are extrapolated every step; at rest they keep to the wet list like the static ones
        self.static_count = context.boundary.static_count

    @ti.func
    def find_wet(self, nb):
        """List the wall particles with fluid within a neighbour list's reach: until the next
        rebuild no others can come within the support of any fluid, as long as the walls do
        not move. The rest keep p = 0 and the rest density. (Most of a scene's wall particles
        are dry: the bucket's 966 at 625 particles took a fifth of a step.) A moving group's
        particles count from here until it moves (`boundary.moved`)."""
        boundary = self.context.boundary
        nb = ti.min(nb, boundary.in_use[None])
        for b in range(nb):
            found = 0
            self.context.fluid_grid.for_each_neighbour(
                b, boundary.x[b], self._fluid_in_reach, found
            )
            self.wet[b], self.wet_now[b] = found, found
            boundary.displaced[b] = 0
            if not found:
                self.p[b], self.rho[b] = 0.0, self.context.physics.rest_density[None]
        if nb > 0:
            self.wet_count[None] = 0
            boundary.moved[None] = 0
        if ti.static(self.context.serial):
            ti.loop_config(serialize=True)  # in wall order, so runs are reproducible
            for b in range(nb):
                if self.wet[b]:
                    self.wet_index[self.wet_count[None]] = b
                    self.wet_count[None] += 1
        else:  # any order: each wall particle's pressure is its own sum
            for b in range(nb):
                if self.wet[b]:
                    self.wet_index[ti.atomic_add(self.wet_count[None], 1)] = b

    @ti.func
    def _fluid_in_reach(self, b, f, found: ti.template()):
        x_bf = self.context.boundary.x[b] - self.context.fluid.x[f]
        if x_bf.dot(x_bf) < self.context.neighbours.reach2:
            found = 1  # noqa: F841 (a ti.template() argument: the assignment is the caller's)

    @ti.func
    def extrapolate(self, live, density_of: ti.template()):
        """Eq. 27, p_b = sum_f (p_f + rho_f g (y_f - y_b)) W_bf / sum_f W_bf, on the wet wall
        particles (none where `live` is 0); then rho_b = density_of(p_b), the solver's
        equation of state inverted (eq. 28). A moving particle that has moved since the lists
        (`boundary.displaced`) takes part whether listed or not (its own fluid scan finds out
        whether water is near); one of a still group keeps to the wet list, as a static one."""
        wet = self.wet_count[None]
        boundary = self.context.boundary
        moving = ti.select(boundary.moved[None] > 0, boundary.in_use[None] - self.static_count, 0)
        for w in range(ti.select(live > 0, wet + moving, 0)):
            b = self.static_count + w - wet
            if w < wet:
                b = self.wet_index[w]
            if (w < wet) == (boundary.displaced[b] == 0):  # listed and still, or displaced
                acc = ti.Vector([0.0, 0.0])
                self.context.fluid_grid.for_each_neighbour(
                    b, self.context.boundary.x[b], self._extrapolate_pressure, acc
                )
                p = 0.0
                if acc[1] > 0.0:
                    p = ti.max(acc[0] / acc[1], 0.0)
                self.wet_now[b] = ti.select(acc[1] > 0.0, 1, 0)
                self.p[b] = p
                self.rho[b] = density_of(p)

    @ti.func
    def _extrapolate_pressure(self, b, f, acc: ti.template()):
        ctx = self.context
        x_bf = ctx.boundary.x[b] - ctx.fluid.x[f]
        w = ctx.kernels.quartic(x_bf.dot(x_bf))
        acc += w * ti.Vector([ctx.fluid.p[f] - ctx.fluid.rho[f] * ctx.gravity[None] * x_bf[1], 1.0])
