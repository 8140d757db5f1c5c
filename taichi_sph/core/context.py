"""What the passes of one run share: the particle sets and their neighbour structures, the
kernels, the layout's calibrated constants, the live gravity, the wall guard and the step
statistics. The assembler (simulation/assembly.py) builds one per run; every method keeps a
reference to it.

One pass here is the same whatever the method: the end of a particle's step (the guard, the
write into the next buffers, the statistics). Each method owns the rest (its density sum
included: pressure/wcsph.py, pressure/dfsph.py).
"""

from dataclasses import dataclass

import taichi as ti

from .coefficients import Coefficients
from .stats import StepStats


@ti.data_oriented
@dataclass(eq=False)
class Context:
    spacing: float  # m, the start lattice's
    support_radius: float  # m, the support of every SPH kernel (kernels.support)
    mass: float  # kg per particle (per m of depth), the water's: rho0 times its area
    kernel_mass: float  # kg: a neighbour's weight in the spiky sums (reference.kernel_mass)
    rest_density: float  # kg/m^3 (on the device: physics.rest_density[None])
    fluid: object  # particles.FluidParticles
    boundary: object  # particles.BoundaryParticles
    kernels: object  # kernels.SmoothingKernels
    neighbours: object  # neighbours.NeighbourList of the fluid
    fluid_grid: object  # grid.NeighbourGrid of the fluid (re-binned with the lists)
    boundary_grid: object  # grid.WallGrids: the static walls' (binned once) and the moving ones'
    guard: object  # boundary.guard.WallGuard
    domain: tuple  # (w, h) m: the box [0, w] x [0, h]
    packing: str  # the start lattice ("hexagonal" or "square"), on which kernel sums are calibrated
    lattice_steps: (
        tuple | None
    )  # its (pitch, row) as laid out; None: nominal (a scene that starts dry)
    serial: (
        bool  # the arch is a CPU: serial loops (sorts, batches) are cheap and reproducible there
    )
    layout: dict  # the parameters that fix the layout (ParameterTable.layout_names), as built
    moving: object = None  # boundary.moving.MovingWalls where the scene moves walls or bodies

    def __post_init__(self):
        self.has_boundary = self.boundary.count > 0
        self.stats = StepStats()
        # 0-D fields rather than literals: gravity changes live, and a literal rest density
        # rounds the density ratio differently (fast math), which a square drop's shape
        # after 0.5 s is sensitive to (measured: roundness 0.74 instead of 0.76)
        # gravity is what the passes read; full_gravity the parameter's, which gravity reaches
        # at gravity_ramp (s) from the start (`ramp_gravity`)
        self.physics = Coefficients("gravity", "rest_density", "full_gravity", "gravity_ramp")

    @property
    def has_moving(self):
        """Whether the scene has moving walls or bodies (boundary/moving.py)."""
        return self.moving is not None

    @property
    def gravity(self):
        """The 0-D field of the gravitational acceleration (m/s^2, down the y axis)."""
        return self.physics.gravity

    def calibrate(self, params):
        g = params["gravity"]
        self.physics.set(
            gravity=g, full_gravity=g, gravity_ramp=params["gravity_ramp"],
            rest_density=params["rest_density"],
        )  # fmt: skip

    @ti.func
    def ramp_gravity(self, t):
        """The gravity at the run's time t: g (1 + sin((t / T - 1/2) pi)) / 2 while t < T =
        gravity_ramp, then g (Adami et al. 2012, section 6's hydrostatic tank: water laid out
        at rest and uncompressed is loaded smoothly, so it settles without ringing)."""
        c = self.physics
        g, ramp = c.full_gravity[None], c.gravity_ramp[None]
        if t < ramp:
            g *= 0.5 * (1.0 + ti.sin((t / ramp - 0.5) * ti.math.pi))
        c.gravity[None] = g

    @ti.func
    def move(self, i, x_new, v_new, a):
        """End particle i's step at x_new with v_new (a: its acceleration): the wall guard
        stops a move into a wall, the result goes to the next buffers, and the statistics
        take its speed, acceleration and list drift."""
        x, v = self.guard.enforce(self.fluid.x[i], x_new, v_new)
        self.fluid.x_next[i] = x
        self.fluid.v_next[i] = v
        self.fluid.id_next[i] = self.fluid.id[i]
        speed = v.norm()
        stats = self.stats
        ti.atomic_max(stats.max_speed[None], speed)
        ti.atomic_max(stats.max_acceleration[None], a.norm())
        ti.atomic_max(stats.outgrown[None], ti.cast(self.neighbours.outgrown(i, x), ti.f32))
        if not (speed < 1e30):  # NaN compares false
            stats.non_finite[None] += 1.0
