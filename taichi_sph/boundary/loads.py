"""The water's force on each solid, in N per metre of depth (2D): by Newton's third law,
F_s = -sum_i m_i sum_(b in s) a_ib, where a_ib is the acceleration wall particle b gives fluid
particle i in the solver's step: its pressure term (each solver's wall law: Adami's
extrapolated pressure for WCSPH, Akinci's mirrored one for DFSPH) and the non-pressure forces'
wall terms (the viscosity's friction), with m_i the water's mass (rho0 times a particle's
area, not the kernel mass of the sums). The solids are those of boundary/sampling.py
(`solid_names`): the domain's walls, the scene's solids, then its bodies.

`measure` is a pass over the fluid's wall neighbours, run when asked, from the state the last
step left (its pressures, the positions and velocities it moved to); a coupled body would call
`add` inside its step instead.
"""

import taichi as ti

from ..core.fields import Fields


@ti.data_oriented
class WallLoads:
    """The force on each solid, summed by `measure`."""

    def __init__(self, context, names):
        self.context, self.names = context, tuple(names)
        with Fields() as fields:
            self.force = fields.vector(2, ti.f32, max(1, len(self.names)))

    def forces(self, count, dt, solver, forces):
        """{solid name: (Fx, Fy)} in N/m, in `names`'s order, of the `count` live particles
        after a step of `dt`."""
        if not self.names:
            return {}
        if dt <= 0.0:  # no step taken yet: nothing has pushed
            return dict.fromkeys(self.names, (0.0, 0.0))
        self.measure(count, dt, solver, forces)
        values = self.force.to_numpy().tolist()
        return {name: tuple(values[k]) for k, name in enumerate(self.names)}

    @ti.kernel
    def measure(self, n: ti.i32, dt: ti.f32, solver: ti.template(), forces: ti.template()):
        for s in self.force:
            self.force[s] = ti.Vector([0.0, 0.0])
        if ti.static(self.context.has_moving):
            self.context.moving.mark(n)  # the moving walls as the last step left them
        self.add(n, dt, solver, forces)

    @ti.func
    def add(self, n, dt, solver: ti.template(), forces: ti.template()):
        """Add each solid's share of the step's wall accelerations on fluid 0..n-1 (solver's
        `wall_acceleration`), as forces on the solids."""
        ctx = self.context
        if ti.static(ctx.has_boundary):
            for i in range(n):
                unused = 0
                ctx.boundary_grid.for_each_neighbour(
                    i, ctx.fluid.x[i], ti.static(self._pair(dt, solver, forces)), unused
                )

    def _pair(self, dt, solver, forces):
        ctx = self.context

        @ti.func
        def pair(i, b, unused: ti.template()):
            a = solver.wall_acceleration(i, b, dt, forces)
            self.force[ctx.boundary.solid[b]] -= ctx.mass * a

        return pair
