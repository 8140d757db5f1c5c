"""Weakly compressible SPH (Becker & Teschner 2007; Monaghan 1994): the paper's method.

Pressure follows the density through the stiff Tait equation (eq. 8), so the step is bound by
the sound speed (the acoustic limit). Per step: the density pass (eq. 5) with the Tait
pressure, the wall pressure (Adami et al. 2012, boundary/adami2012.py), and one force pass that
sums the symmetric pressure force (eq. 9's gradient in Monaghan's form), Monaghan's artificial
viscosity and the active non-pressure forces in a single pair loop, then integrates
(symplectic Euler). Neighbour lists reach a quarter of the support further, so they last from
a few steps (the bucket's splash, 8 m/s) to hundreds (a drop at rest).

Departures from the paper, each measured:
- Density with the spiky kernel: eq. 5 summed with eq. 6's kernel while the pressure force
  uses eq. 9's spiky gradient is not variationally consistent, and with the stiff Tait
  equation it pumps energy in: a 0.2 m tank at rest reached 9 m/s within 0.1 s at c = 20 m/s,
  and faster the higher c (24 m/s at 60 m/s); a smaller time step made it no better. Summed
  with the spiky kernel itself the same tank stays below 0.1 m/s. The mass in the sums
  (`sum_mass`) is calibrated so that the start lattice as laid out is at rest density, and
  the pressure gradient is rescaled by the lattice gradient normalisation (0.70 for the spiky
  kernel at h = 2 dx: `gradient_correction`). Calibrated on the nominal lattice (the shared
  `kernel_mass`), a block stretched to fit its box started off rest density by its stretch
  (the 6.3 mm tank +0.22 %: at c = 30 m/s a Tait pressure of a whole hydrostatic head) and
  rang for seconds (docs/walls.md).
- Symmetric pressure force (Monaghan): sum m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W instead
  of eq. 9's one-sided gradient, so momentum is conserved. Pressure is clamped at 0:
  free-surface particles lack neighbours, and negative pressure there clumps them (tensile
  instability).
- Monaghan's artificial viscosity alpha h c on approaching pairs (Becker & Teschner 2007),
  which damps the acoustic noise of the stiff equation of state.
- The velocity update v + dt a is summed with its rounding carried to the next step
  (compensated summation, Kahan 1965), in f64 on a CPU: the pair forces cancel, but each
  f32 velocity rounds its small increments (a step of 85 us: dt a within a few ulps of v) the
  same way step after step, and a pushed blob with a body lost 1.4e-6 of its momentum in 1 s
  (5.2e-6 at half the step, 1.9e-5 at a quarter); carried, 1.8e-8 (tests/boundary/test_bodies.py).

Known limits: while a block falls freely (the first 0.3 s of `bucket` with Becker) faint
X-shaped voids open along its diagonals: the cohesion's compression wave reflects as tension
at the centre, and the clamp at 0 leaves the bulk no tension to resist it. A pressure floor of
-1 % or -5 % of B let the surface clump in stripes; a Shepard-normalised density stopped
measuring compression at all: both dropped. The tank at rest is right to 4 % RMS of rho0 g H
from the hexagonal start lattice, but 21-24 % from a square one, whose particles rearrange
under load.
"""

import taichi as ti

from ..boundary.adami2012 import BoundaryPressure_Adami2012
from ..config.param import Param
from ..core import reference
from ..core.coefficients import Coefficients
from ..core.stepper import Block
from .base import PressureSolver

TAIT_GAMMA = 7.0  # eq. 8


@ti.data_oriented
class TimeStepWCSPH(PressureSolver):
    PARAMS = {
        "sound_speed": Param(
            float,
            30.0,
            0.0,
            1e5,
            "m/s",
            "WCSPH: numerical speed of sound (Tait stiffness B = rho0 c^2 / 7)",
            low_open=True,
            tune=("times", 1.25),
        ),
        "alpha": Param(
            float,
            0.05,
            0.0,
            10.0,
            "",
            "WCSPH: Monaghan artificial viscosity on approaching pairs (0 = off)",
        ),
    }
    # measured with the bench: fast halves the steps, tank and drop errors unchanged;
    # accurate takes the energy drift over 1 s from 0.8 % to 0.05 % at twice the steps
    QUALITY = {"fast": {"time_step_factor": 2.0}, "accurate": {"sound_speed": 2.0}}
    # what the bench sweeps (factors on the scene's values): what trades its speed for accuracy
    BENCH_SETTINGS = (
        {"time_step_factor": 1.5},
        {"time_step_factor": 2.0},
        {"sound_speed": 0.5},
        {"sound_speed": 2.0},
    )
    limit_name = "acoustic"
    LIST_SKIN = 0.25  # a list lasts tens of steps at the acoustic step
    REMEDIES = {
        "velocity": "lower time_step_factor or raise sound_speed",
        "density": "raise sound_speed or lower time_step_factor",
        "speed": "raise sound_speed or lower time_step_factor",
        "neighbours": "raise sound_speed or lower time_step_factor (or support_factor)",
    }

    def __init__(self, context):
        super().__init__(context)
        self.c = Coefficients("stiffness", "sound_speed", "artificial_viscosity")
        self.walls = BoundaryPressure_Adami2012(context)
        spacing, h = context.spacing, context.support_radius
        packing, steps = context.packing, context.lattice_steps
        # eq. 5's m_j: rho0 over the spiky sum on the start lattice as laid out (the module's
        # docstring), as DFSPH calibrates its volume; the walls' masses (given on the nominal
        # lattice, `kernel_mass`) scaled alike
        self.sum_mass = reference.kernel_mass(spacing, h, context.rest_density, packing, steps)
        self.wall_mass_scale = self.sum_mass / context.kernel_mass
        volume = self.sum_mass / context.rest_density
        normalisation = reference.gradient_normalisation(
            reference.spiky_gradient, spacing, h, volume, packing, steps
        )
        self.gradient_correction = 1.0 / normalisation  # the spiky kernel's, on the lattice
        # what rounding v + dt a to f32 left of each velocity component (the module's
        # docstring), where the device has f64
        self.compensated = context.serial
        if self.compensated:
            self.rounding = tuple(context.fluid.carry() for _ in range(2))

    def activate(self):
        """No rounding carried from steps this solver did not take."""
        self.context.fluid.zero_carried()

    def calibrate(self, params):
        c = params["sound_speed"]
        self.c.set(
            stiffness=params["rest_density"] * c**2 / TAIT_GAMMA,  # eq. 8: B = rho0 c^2 / 7
            sound_speed=c,
            artificial_viscosity=params["alpha"] * 0.5 * self.context.support_radius * c,
        )

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """Acoustic CFL: dt <= 0.25 h / (c + v_max), h the smoothing length."""
        return 0.25 * smoothing_length / (self.c.sound_speed[None] + max_speed)

    # --- the stepper's calls ---------------------------------------------------------------
    @ti.func
    def lists_rebuilt(self, nb):
        if ti.static(self.context.has_boundary):
            self.walls.find_wet(nb)

    @ti.func
    def wall_wet(self, b):
        """Adami's pass of this step found fluid within a support of b (`walls.wet_now`)."""
        return self.walls.wet_now[b]

    @ti.func
    def densities(self, n, dt):
        """rho_i (eq. 5) and the Tait pressure (eq. 8); then the wall pressure."""
        ctx = self.context
        for i in range(n):
            rho = self._density(i)
            ctx.fluid.rho[i] = rho
            ratio = rho / ctx.physics.rest_density[None]
            ctx.fluid.p[i] = self.equation_of_state(ratio)
            ti.atomic_max(ctx.stats.max_density_ratio[None], ratio)
            ctx.stats.compression[None] += ti.max(ratio - 1.0, 0.0)
        if ti.static(ctx.has_boundary):
            self.walls.extrapolate(n, self.density_of_pressure)

    @ti.func
    def equation_of_state(self, ratio):
        """Tait, eq. 8: p = B ((rho / rho0)^7 - 1), B = rho0 c^2 / 7, clamped at 0 (the
        module's docstring)."""
        return ti.max(self.c.stiffness[None] * (ratio**7 - 1.0), 0.0)

    @ti.func
    def density_of_pressure(self, p):
        """Eq. 8 inverted: rho = rho0 (p / B + 1)^(1/7), for the walls' extrapolated pressure."""
        rho0 = self.context.physics.rest_density[None]
        return rho0 * (p / self.c.stiffness[None] + 1.0) ** (1.0 / 7.0)

    @ti.func
    def _density(self, i):
        """rho_i = sum_j m_j W_ij over fluid and wall neighbours (eq. 5), W the spiky kernel
        of eq. 9 (a departure: the module's docstring)."""
        ctx = self.context
        rho = 0.0
        ctx.neighbours.for_each(i, self._fluid_density, rho)
        if ti.static(ctx.has_boundary):
            ctx.boundary_grid.for_each_neighbour(i, ctx.fluid.x[i], self._wall_density, rho)
        return rho

    @ti.func
    def _fluid_density(self, i, j, rho: ti.template()):
        ctx = self.context
        x_ij = ctx.fluid.x[i] - ctx.fluid.x[j]
        # 0 for the skin's entries
        rho += self.sum_mass * ctx.kernels.spiky(ti.sqrt(x_ij.dot(x_ij)))

    @ti.func
    def _wall_density(self, i, b, rho: ti.template()):
        ctx = self.context
        x_ib = ctx.fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < ctx.kernels.support2:  # a 3 x 3 cell scan: most are out of reach, predictably
            rho += self.wall_mass_scale * ctx.boundary.mass[b] * ctx.kernels.spiky(ti.sqrt(r2))

    def stages(self, forces):
        return (Block(self.force_pass),)

    @ti.func
    def force_pass(self, n, dt, forces: ti.template()):
        """Accelerations (eqs. 1-2) and a symplectic Euler step."""
        ctx = self.context
        for i in range(n):
            xi, vi = ctx.fluid.x[i], ctx.fluid.v[i]
            a = ti.Vector([0.0, 0.0])
            ctx.neighbours.for_each(i, ti.static(self._fluid_pair(forces)), a)
            if ti.static(ctx.has_boundary):
                ctx.boundary_grid.for_each_neighbour(i, xi, ti.static(self._wall_pair(forces)), a)
            a += forces.particle(i)
            v_new = self._kick(i, vi, dt * a)
            ctx.move(i, xi + dt * v_new, v_new, a)

    @ti.func
    def _kick(self, i, v, dv):
        """v + dv rounded to f32, with the rounding the last step left added and this one's
        kept for the next (compensated summation: the module's docstring)."""
        v_new = v + dv
        if ti.static(self.compensated):
            for k in ti.static(range(2)):
                carried, kept = ti.static(self.rounding[k])
                exact = ti.cast(v[k], ti.f64) + ti.cast(dv[k], ti.f64) + carried[i]
                v_new[k] = ti.cast(exact, ti.f32)
                kept[i] = ti.cast(exact - ti.cast(v_new[k], ti.f64), ti.f32)
        return v_new

    @ti.func
    def diverged(self):
        s = self.context.stats
        return not s.max_speed[None] <= self.c.sound_speed[None]

    def check(self, stats, params):
        if stats["max_speed"] > params["sound_speed"]:
            return "speed", (
                f"a particle moves at {stats['max_speed']:.3g} m/s, faster than sound_speed "
                f"{params['sound_speed']:g} m/s"
            )
        return None

    def scales(self, params):
        c, rho0 = params["sound_speed"], params["rest_density"]
        # the design Mach number is 0.1; 1 % compression gives p ~ 0.01 rho0 c^2
        pressure = (0.0, 0.01 * rho0 * c**2)
        return {**super().scales(params), "speed": (0.0, 0.1 * c), "pressure": pressure}

    # --- pair terms ------------------------------------------------------------------------
    def _fluid_pair(self, forces):
        """The fluid-fluid pair task of the force pass, with the active forces' pair terms."""
        ctx = self.context
        fluid, kernels = ctx.fluid, ctx.kernels

        @ti.func
        def pair(i, j, a: ti.template()):
            # every kernel is 0 past the support (the skin's entries), with no branch
            x_ij = fluid.x[i] - fluid.x[j]
            r2 = x_ij.dot(x_ij)
            r = ti.sqrt(r2)
            rho_i, rho_j = fluid.rho[i], fluid.rho[j]
            # pressure: Monaghan's symmetric form of eq. 9's gradient (conserves momentum),
            # plus Monaghan's artificial viscosity on approaching pairs (B&T 2007, eq. 10)
            pressure = fluid.p[i] / rho_i**2 + fluid.p[j] / rho_j**2
            pressure += self._artificial_viscosity(x_ij, r2, fluid.v[i] - fluid.v[j], rho_i + rho_j)
            # the lattice gradient correction applies to the whole gradient term, Pi included
            gradient = kernels.spiky_gradient_factor(r)
            along = -self.gradient_correction * self.sum_mass * pressure * gradient
            a += along * x_ij + forces.pair(i, j, x_ij, r2, r)

        return pair

    def _wall_pair(self, forces):
        """The force pass's wall task: `wall_acceleration`."""

        @ti.func
        def pair(i, b, a: ti.template()):
            a += self.wall_acceleration(i, b, 0.0, forces)

        return pair

    @ti.func
    def wall_acceleration(self, i, b, dt, forces: ti.template()):
        """Wall particle b on fluid i (0 past the support): its extrapolated pressure in the
        symmetric form, with the artificial viscosity, and the active forces' wall terms (the
        same in every step of any dt)."""
        ctx = self.context
        fluid, kernels, walls = ctx.fluid, ctx.kernels, self.walls
        a = ti.Vector([0.0, 0.0])
        x_ib = fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < kernels.support2:  # a 3 x 3 cell scan: most are out of reach, predictably
            r = ti.sqrt(r2)
            rho_i, rho_b = fluid.rho[i], walls.rho[b]
            pressure = fluid.p[i] / rho_i**2 + walls.p[b] / rho_b**2
            v_ib = fluid.v[i] - ctx.boundary.v[b]  # a moving wall's velocity (0 at rest)
            pressure += self._artificial_viscosity(x_ib, r2, v_ib, rho_i + rho_b)
            gradient = kernels.spiky_gradient(x_ib, r)
            mass = self.wall_mass_scale * ctx.boundary.mass[b]
            a -= self.gradient_correction * mass * pressure * gradient
            a += forces.wall_pair(i, b, x_ib, r2, r, rho_b)
        return a

    @ti.func
    def _artificial_viscosity(self, x_ij, r2, v_ij, rho_sum):
        """Pi_ij = -nu (v_ij . x_ij) / (r^2 + 0.01 h^2), nu = 2 alpha h c / (rho_i + rho_j), h the
        smoothing length, for approaching pairs only: it damps the acoustic noise of the stiff
        Tait EOS."""
        approach = ti.min(v_ij.dot(x_ij), 0.0)  # receding pairs: 0, with no branch
        h = 0.5 * self.context.kernels.support
        nu = 2.0 * self.c.artificial_viscosity[None] / rho_sum
        return -nu * approach / (r2 + 0.01 * h * h)
