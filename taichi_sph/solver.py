"""The weakly compressible SPH passes of one time step, and batches of steps.

A step bins and reorders the fluid when its neighbour lists have gone stale (grid.py,
neighbours.py), then runs the density pass (eqs. 5 and 8, summed with eq. 9's spiky
kernel), the wall-pressure pass, the colour-field passes when Brackbill is on, and one
force pass that also integrates (symplectic Euler). The time step is chosen on the
device (timestep.Clock), so a batch of steps needs no Python in between: small scenes run
a whole batch in one serial launch (a parallel loop costs more to start than 600
particles cost to update), large ones launch one step at a time with every loop parallel.
Choices that a run fixes (surface-tension model, gravity on or off, walls present) are
compile-time switches, so what a run does not use is not compiled; values a user may
change live (sigma, viscosity, sound speed, gravity) sit in 0-D fields.
"""

import taichi as ti

from . import surface_tension as st
from .neighbours import NeighbourList
from .surface_tension import ColourField
from .timestep import STEPS, Clock

STATS = ("max_speed", "max_acceleration", "max_density_ratio", "non_finite", "outgrown", "overflow")
# Weakly compressible means a few percent: past this the run has blown up.
DENSITY_RATIO_LIMIT = 1.5
# Below this many particles a batch of steps runs serially in one launch (measured, README).
SERIAL_CAPACITY = 8000
NEIGHBOURS_PER_PARTICLE = 64


@ti.data_oriented
class Coefficients:
    """Run-time constants of the passes, in SI units."""

    def __init__(self):
        names = ("rest_density", "stiffness", "dynamic_viscosity", "cohesion", "sigma", "normal_threshold", "gravity",
                 "artificial_viscosity", "sound_speed", "kinematic_viscosity", "time_step_factor", "fixed_time_step")
        for name in names:
            setattr(self, name, ti.field(ti.f32, shape=()))


@ti.data_oriented
class StepStats:
    """What the last step saw, one 0-D field each (named as in STATS): a parallel loop
    reduces into a 0-D field through per-thread copies, while every update of a vector
    field's component is a contended atomic (measured: half the step at 100k particles)."""

    def __init__(self):
        self.fields = tuple(ti.field(ti.f32, shape=()) for _ in STATS)
        for name, field in zip(STATS, self.fields):
            setattr(self, name, field)

    @ti.func
    def clear(self):
        for field in ti.static(self.fields):
            field[None] = 0.0

    @ti.kernel
    def restart(self, max_speed: ti.f32, max_acceleration: ti.f32):
        """As a first step needs them (its dt comes from them), with the lists stale."""
        self.clear()
        self.max_speed[None], self.max_acceleration[None] = max_speed, max_acceleration
        self.max_density_ratio[None], self.outgrown[None] = 1.0, 1.0

    @ti.kernel
    def invalidate_lists(self):
        """Particles were added: the next step rebuilds the neighbour lists."""
        self.outgrown[None] = 1.0

    @ti.kernel
    def _read(self) -> ti.types.vector(len(STATS), ti.f32):
        return ti.Vector([field[None] for field in ti.static(self.fields)])

    def read(self):
        """The statistics as a dict (one launch)."""
        return dict(zip(STATS, self._read().to_list()))


@ti.data_oriented
class WCSPHSolver:
    """Density, pressure, forces and integration over fluid and boundary particles."""

    def __init__(self, fluid, boundary, fluid_grid, boundary_grid, kernels, guard, mass, gradient_scale, skin):
        self.fluid, self.boundary, self.guard = fluid, boundary, guard
        self.mass, self.gradient_scale = float(mass), float(gradient_scale)  # fixed by the layout
        self.fluid_grid, self.boundary_grid, self.kernels = fluid_grid, boundary_grid, kernels
        self.has_boundary = boundary.count > 0
        self.serial = fluid.capacity <= SERIAL_CAPACITY
        self.c = Coefficients()
        self.clock = Clock(0.5 * kernels.h)
        self.neighbours = NeighbourList(fluid.x, fluid_grid, fluid.capacity, kernels.h + skin, skin,
                                        NEIGHBOURS_PER_PARTICLE)
        self.colour = ColourField(fluid, self.neighbours, kernels)
        self.stats = StepStats()

    def run(self, n, nb, max_steps, seconds, model, gravity_on):
        """Up to max_steps steps, ending after `seconds` (or early if the run diverges)."""
        if self.serial:
            self._run_serial(n, nb, max_steps, seconds, model, gravity_on)
            return
        self._begin(max_steps, seconds)
        taken = 0
        while True:  # until a launch takes no step: the batch is over
            self._step(n, nb, model, gravity_on)
            steps = int(self.clock.state[STEPS])
            if steps == taken:
                return
            taken = steps

    @ti.kernel
    def _begin(self, max_steps: ti.i32, seconds: ti.f32):
        self.clock.begin(max_steps, seconds)

    @ti.kernel
    def _run_serial(self, n: ti.i32, nb: ti.i32, max_steps: ti.i32, seconds: ti.f32, model: ti.template(),
                    gravity_on: ti.template()):
        """A batch in one launch: the steps' loops nest in this loop, so they run serially."""
        self.clock.begin(max_steps, seconds)
        ti.loop_config(serialize=True)
        for _ in range(max_steps):
            self._advance(n, nb, model, gravity_on)

    @ti.kernel
    def _step(self, n: ti.i32, nb: ti.i32, model: ti.template(), gravity_on: ti.template()):
        """One step of a batch, every loop of it parallel."""
        self._advance(n, nb, model, gravity_on)

    @ti.func
    def _advance(self, n, nb, model: ti.template(), gravity_on: ti.template()):
        """One step, or nothing once the batch is over: each loop runs over 0 items then."""
        stats = self.stats
        dt = self.clock.next_step(self.c, stats.max_speed[None], stats.max_acceleration[None], model != st.NONE)
        live = ti.select(dt > 0.0, n, 0)
        rebuild = ti.select(stats.outgrown[None] > 0.0, live, 0)
        if dt > 0.0:
            stats.clear()
        self.fluid_grid.place(self.fluid.x_next, rebuild)  # bin the moved particles by cell
        self.fluid.scatter(self.fluid_grid.destination, live, rebuild > 0)  # in cell order if binned
        self.neighbours.build(rebuild, stats.overflow)
        if ti.static(self.has_boundary):
            self.find_wet_walls(ti.select(rebuild > 0, nb, 0))
        self.density_pass(live)
        if ti.static(self.has_boundary):
            self.boundary_pressure(ti.select(dt > 0.0, self.boundary.wet_count[None], 0))
        if ti.static(model in st.COLOUR_FIELD_MODELS):
            self.colour.compute(self.mass, self.c.normal_threshold[None], live, model)
        self.force_pass(live, dt, model, gravity_on)
        if dt > 0.0:
            self.clock.finish_step(dt, self._diverged())

    @ti.func
    def _diverged(self):
        """1 where this step's statistics show a blown-up run (Simulation says which way)."""
        s = self.stats
        return (s.non_finite[None] > 0.0 or not s.max_speed[None] <= self.c.sound_speed[None]
                or s.max_density_ratio[None] > DENSITY_RATIO_LIMIT or s.overflow[None] > 0.0)

    # --- density and pressure -------------------------------------------------------
    @ti.func
    def density_pass(self, n):
        """rho_i = sum_j m_j W_ij over fluid and boundary (eq. 5); Tait pressure (eq. 8).

        Departure from eq. 5's kernel: W is eq. 9's spiky kernel, the one whose gradient the
        pressure force uses. With eq. 6's kernel here the pair is not variationally
        consistent and the stiff Tait equation pumps energy in (README, measured)."""
        for i in range(n):
            xi = self.fluid.x[i]
            rho = 0.0
            self.neighbours.for_each(i, self._fluid_density, rho)
            if ti.static(self.has_boundary):
                self.boundary_grid.for_each_neighbour(i, xi, self._boundary_density, rho)
            self.fluid.rho[i] = rho
            ratio = rho / self.c.rest_density[None]
            # Tait, eq. 8, B = rho0 c^2 / 7. Clamped at 0: free-surface particles lack
            # neighbours, and negative pressure there would clump them (tensile instability).
            self.fluid.p[i] = ti.max(self.c.stiffness[None] * (ratio**7 - 1.0), 0.0)
            ti.atomic_max(self.stats.max_density_ratio[None], ratio)

    @ti.func
    def _fluid_density(self, i, j, rho: ti.template()):
        dx = self.fluid.x[i] - self.fluid.x[j]
        rho += self.mass * self.kernels.spiky(ti.sqrt(dx.dot(dx)))  # 0 for the skin's entries

    @ti.func
    def _boundary_density(self, i, j, rho: ti.template()):
        dx = self.fluid.x[i] - self.boundary.x[j]
        r2 = dx.dot(dx)
        if r2 < self.kernels.h2:  # a 3 x 3 cell scan: most are out of reach, predictably
            rho += self.boundary.mass[j] * self.kernels.spiky(ti.sqrt(r2))

    # --- wall pressure ------------------------------------------------------------------
    @ti.func
    def find_wet_walls(self, nb):
        """List the wall particles with fluid within a neighbour list's reach: until the next
        rebuild no others can come within the support of any fluid. The rest keep p = 0 and
        the rest density. (Most of a scene's wall particles are dry: the bucket's 966 at 625
        particles took a fifth of a step.)"""
        for b in range(nb):
            found = 0
            self.fluid_grid.for_each_neighbour(b, self.boundary.x[b], self._fluid_in_reach, found)
            self.boundary.wet[b] = found
            if not found:
                self.boundary.p[b], self.boundary.rho[b] = 0.0, self.c.rest_density[None]
        if nb > 0:
            self.boundary.wet_count[None] = 0
        ti.loop_config(serialize=True)  # in wall order, so runs are reproducible
        for b in range(nb):
            if self.boundary.wet[b]:
                self.boundary.wet_index[self.boundary.wet_count[None]] = b
                self.boundary.wet_count[None] += 1

    @ti.func
    def _fluid_in_reach(self, b, f, found: ti.template()):
        dx = self.boundary.x[b] - self.fluid.x[f]
        if dx.dot(dx) < self.neighbours.reach2:
            found = 1

    @ti.func
    def boundary_pressure(self, wet_count):
        """Adami et al. 2012, eq. 27: wall pressure extrapolated from the fluid, with the
        hydrostatic correction, p_b = sum_f (p_f + rho_f g (y_f - y_b)) W_bf / sum_f W_bf;
        the wall density follows from inverting eq. 8. Wet wall particles only."""
        for w in range(wet_count):
            b = self.boundary.wet_index[w]
            acc = ti.Vector([0.0, 0.0])
            self.fluid_grid.for_each_neighbour(b, self.boundary.x[b], self._extrapolate_pressure, acc)
            p = 0.0
            if acc[1] > 0.0:
                p = ti.max(acc[0] / acc[1], 0.0)
            self.boundary.p[b] = p
            self.boundary.rho[b] = self.c.rest_density[None] * (p / self.c.stiffness[None] + 1.0) ** (1.0 / 7.0)

    @ti.func
    def _extrapolate_pressure(self, b, f, acc: ti.template()):
        dx = self.boundary.x[b] - self.fluid.x[f]
        w = self.kernels.quartic(dx.dot(dx))
        acc += w * ti.Vector([self.fluid.p[f] - self.fluid.rho[f] * self.c.gravity[None] * dx[1], 1.0])

    # --- forces and integration -----------------------------------------------------
    @ti.func
    def force_pass(self, n, dt, model: ti.template(), gravity_on: ti.template()):
        """Accelerations (eqs. 1-2) and a symplectic Euler step into x_next, v_next."""
        for i in range(n):
            xi, vi = self.fluid.x[i], self.fluid.v[i]
            a = ti.Vector([0.0, 0.0])
            self.neighbours.for_each(i, ti.static(self._fluid_force(model)), a)
            if ti.static(self.has_boundary):
                self.boundary_grid.for_each_neighbour(i, xi, self._boundary_force, a)
            if ti.static(model in st.COLOUR_FIELD_MODELS):
                a += self.colour.acceleration(model, i, self.fluid.rho[i], self.c.sigma[None], self.c.normal_threshold[None])
            if ti.static(gravity_on):
                a[1] -= self.c.gravity[None]
            v_new = vi + dt * a
            x_new, v_new = self.guard.enforce(xi, xi + dt * v_new, v_new)
            self.fluid.x_next[i] = x_new
            self.fluid.v_next[i] = v_new
            self.fluid.id_next[i] = self.fluid.id[i]
            speed = v_new.norm()
            ti.atomic_max(self.stats.max_speed[None], speed)
            ti.atomic_max(self.stats.max_acceleration[None], a.norm())
            ti.atomic_max(self.stats.outgrown[None], ti.cast(self.neighbours.outgrown(i, x_new), ti.f32))
            if not (speed < 1e30):  # NaN compares false
                self.stats.non_finite[None] += 1.0

    def _fluid_force(self, model):
        """The fluid-fluid pair task, specialised for one surface-tension model."""
        kernels, c, fluid = self.kernels, self.c, self.fluid

        @ti.func
        def pair(i, j, a: ti.template()):
            # every kernel is 0 past the support (the skin's entries), with no branch
            dx = fluid.x[i] - fluid.x[j]
            r2 = dx.dot(dx)
            r = ti.sqrt(r2)
            rho_i, rho_j = fluid.rho[i], fluid.rho[j]
            # pressure: Monaghan's symmetric form of eq. 9's gradient (conserves momentum),
            # plus Monaghan's artificial viscosity on approaching pairs (B&T 2007, eq. 10)
            pressure = fluid.p[i] / rho_i**2 + fluid.p[j] / rho_j**2
            pressure += self._artificial_viscosity(dx, r2, fluid.v[i] - fluid.v[j], rho_i + rho_j)
            # the lattice gradient correction applies to the whole gradient term, Pi included
            along = -self.gradient_scale * self.mass * pressure * kernels.spiky_gradient_factor(r)
            if ti.static(model in (st.BECKER, st.BECKER_PAPER)):
                # cohesion, eq. 12: a_i = -k sum_j (x_i - x_j) W (equal masses)
                along -= c.cohesion[None] * st.cohesion_kernel(kernels, model, r2, r)
            # viscosity, eq. 10 as Mueller 2003: mu / rho_i sum m_j (v_j - v_i) / rho_j lap W
            drag = c.dynamic_viscosity[None] * self.mass / (rho_i * rho_j) * kernels.viscosity_laplacian(r)
            a += along * dx + drag * (fluid.v[j] - fluid.v[i])

        return pair

    @ti.func
    def _artificial_viscosity(self, dx, r2, dv, rho_sum):
        """Pi_ij = -nu (v_ij . x_ij) / (r^2 + 0.01 h^2), nu = 2 alpha h c / (rho_i + rho_j),
        for approaching pairs only: it damps the acoustic noise of the stiff Tait EOS."""
        approach = ti.min(dv.dot(dx), 0.0)  # receding pairs: 0, with no branch
        h = 0.5 * self.kernels.h
        nu = 2.0 * self.c.artificial_viscosity[None] / rho_sum
        return -nu * approach / (r2 + 0.01 * h * h)

    @ti.func
    def _boundary_force(self, i, j, a: ti.template()):
        """Wall particle j on fluid i: its extrapolated pressure in the symmetric form, and a
        no-slip viscous drag."""
        dx = self.fluid.x[i] - self.boundary.x[j]
        r2 = dx.dot(dx)
        if r2 < self.kernels.h2:
            r = ti.sqrt(r2)
            rho_i = self.fluid.rho[i]
            mb = self.boundary.mass[j]
            rho_b = self.boundary.rho[j]
            pressure = self.fluid.p[i] / rho_i**2 + self.boundary.p[j] / rho_b**2
            pressure += self._artificial_viscosity(dx, r2, self.fluid.v[i], rho_i + rho_b)
            a -= self.gradient_scale * mb * pressure * self.kernels.spiky_gradient(dx, r)
            a -= (self.c.dynamic_viscosity[None] * mb / (rho_i * rho_b) * self.kernels.viscosity_laplacian(r)
                  * self.fluid.v[i])
