"""Divergence-free SPH (Bender & Koschier 2015, "Divergence-free smoothed particle
hydrodynamics"; 2017, "Divergence-free SPH for incompressible and viscous fluids"), in the
form of SPlisHSPlasH's TimeStepDFSPH: two implicit pressure solves per step, so the step is
bound by the flow speed (CFL: 0.4 spacing / v_max, as SPlisHSPlasH's 2D dam break), not by a
sound speed: 2-9 ms at rest and about 1 ms in a splash at a 7 mm spacing, against WCSPH's
30-40 us.

Per step (B&K 2017, Algorithm 1): densities and the DFSPH factor (`densities`); a
divergence solve that makes the velocity field divergence-free (D rho / Dt = 0); the
non-pressure forces (the ForceSet's terms, as for any solver) predict v*; a constant-density
solve corrects v* until the predicted density is rho0 within `density_tolerance` on average;
positions move with the corrected velocity. Each solve is a Jacobi iteration on the unknown
p~_i = rho0 p_i / rho_i^2 (SPlisHSPlasH's "pressure_rho2"), warm-started from the last step.
The densities pass also stores each pair's kernel gradient and the summed wall gradient
(boundary/akinci2012.py), so that the iterations only load and add (3.4 times faster on the
bucket). Its neighbour lists have no skin: at the CFL step the fastest particle outruns any
useful skin every step anyway (16 against 20 ms a step at 22,000 particles).

Departures from SPlisHSPlasH, each measured on a 0.2 m tank at rest at a 1 cm spacing:
- Kernel: the 2D cubic spline for the density and the pressure gradient, as SPlisHSPlasH,
  not WCSPH's spiky kernel: at h = 2 spacings the cubic's lattice sums are within 0.3 % of 1
  and its gradient normalisation within 2 % (the spiky kernel's are 1.27 and 0.70); with the
  spiky kernel the tank settled 6 % low with a pressure slope of 1.4 rho0 g. The rest volume
  V = 1 / sum W and the gradient correction are calibrated on the start lattice as laid out
  (stretched to fit its block: calibrated on the nominal lattice, as WCSPH's mass is, the
  water started 2.6 % below rest density and fell); the non-pressure forces keep the shared
  layout's kernels.
- Jacobi: relaxed (omega 0.7 at a support of 2 spacings, scaled by (2 spacings / h)^2) with
  the pressure clamped at 0 (IISPH's form, Ihmsen et al. 2014, and the form commented out in
  SPlisHSPlasH), so an iteration can lower a pressure; 0.5 took 25 % more iterations, 0.9
  diverged; with the residual clamped instead pure Jacobi diverged in the first step.
- Warm start: half of the last step's p~ itself where the fluid is compressed or at rest to
  within the tolerance, not p~ dt^2 over the new dt^2: the hydrostatic p~ does not depend on
  dt, which changes every step (rescaling it jolted the pressure each time the CFL step
  changed). A full warm start rings: measured above about 0.75.
- Hydrostatic start: the first step warm-starts from p~ = g d at depth d (`start`).
- Chebyshev acceleration of the density solve's sweeps (CHEBYSHEV_RHO; docs/dfsph.md has
  the figures): 35-40 % fewer iterations at rest and in the dam break, the tanks as still.
- A wave limit on the step, dt <= 0.5 spacing / sqrt(max p~) (max p~ = g H at rest): the
  pressure forces' dependence on the positions is explicit in time; at the body-force step
  (dt sqrt(g / spacing) = 0.25) the tank diverged even with fully converged solves. 0.8 held
  while the walls' band left the first column by a side wall 13 % light (a soft layer); with
  the band continuing the water's lattice (boundary/sampling.py) the tanks 32 and 40 spacings
  deep rang at 0.8 (2.6 and 6.5 m/s) and sit still at 0.5 (0.02 and 0.01 m/s; docs/walls.md).
- A solve that ends above ten tolerances and above 1 % average compression stops the run
  (`SimulationDiverged`, quantity "solve"): an unfinished solve at a tight tolerance is no
  blow-up, a percent of compression is.

Walls: the frozen-fluid band of boundary/sampling.py, as Akinci et al. 2012 boundary
particles with mirrored pressure (boundary/akinci2012.py). Departure from WCSPH's Adami walls:
here the pressure is the solve's unknown and the wall enters the solve's matrix.

Measured (tests/pressure/test_dfsph.py, `python main.py bench`): the tank's time-averaged
hydrostatic pressure error 0.032 rho0 g H and its interior density error 0.10 %; a free
drop's momentum kept to 3e-8; the dam break's front within 0.9 % of WCSPH's without
artificial viscosity.

Known limit: alternate rows of the start lattice can slide past each other without changing
any density to first order, so no solve of this kind sees that motion; at rest the pressure
keeps a noise of about 3 % (a kernel-smoothed pressure would be 1.4-2 %), the time-averaged
hydrostatic error is about 4 %, like WCSPH's, and the tank needs about 29 iterations a step
to hold 0.1 %.
"""

import math

import numpy as np
import taichi as ti

from ..boundary.akinci2012 import BoundaryModel_Akinci2012
from ..config.param import Param
from ..core import reference
from ..core.coefficients import Coefficients
from ..core.fields import Fields
from ..core.host import Writes, load
from ..core.stepper import Block, Iteration
from ..core.timestep import NO_LIMIT
from .base import PressureSolver

NEIGHBOUR_MINIMUM = (
    7  # 2D: particles with fewer (fluid and wall) neighbours skip the divergence solve
)
FACTOR_EPSILON = (
    1e-5  # below this the DFSPH factor's denominator is taken as 0 (an isolated particle)
)
# Of the Jacobi update at a support of 2 spacings (IISPH uses 0.5; measured: 0.7 takes 25 % fewer
# iterations, 0.9 diverges). A wider support has more neighbours and a weaker diagonal: it scales
# with (2 spacings / h)^2 (measured at 3 spacings: 0.5 diverged, 0.3 held).
RELAXATION = 0.7
# Of the last step's solution, both solves (docs/dfsph.md): with the lagged wall push 0.75 holds
# the tanks still at 1 cm and 6.3 mm (0.02 m/s) in 40 % fewer iterations than 0.5, but the free
# drops' validate figures moved 2-20 % with the step against 0-5 %; 0.85 halves them at 1 cm
# but jitters at 6.3 mm (0.09-0.11 m/s); with the whole mirror in the solve 0.75 rang (1.6 m/s)
WARM_START = 0.5
# The spectral radius the Chebyshev acceleration of the density solve assumes (Golub & Varga
# 1961; Wang 2015 for projective dynamics). Measured at rest: 0.8 took 35-40 % fewer
# iterations with the tanks as still; 0.9, with the square wall band, moved the 6.3 mm tank at
# 0.048 m/s; with the band continuing the water's lattice 0.9 takes 25-28 % fewer than 0.8, the
# tanks at 0.014-0.028 m/s; 0.95 a further 25 % but a free Akinci drop's spin 1.4e-2 and the
# tanks' instantaneous pressure error 2.2 % against 1.2 (docs/dfsph.md)
CHEBYSHEV_RHO = 0.9
WARM_CLAMP_V = 0.5  # m^2/s: SPlisHSPlasH's bound on the stored divergence warm start
WAVE_CFL = 0.5  # dt <= WAVE_CFL spacing / sqrt(max p~) (the module's docstring)
# A solve that ends above this many tolerances, and above FAILED_ERROR, stops the run: an unfinished
# solve at a tight tolerance is no blow-up, a percent of compression is.
FAILED_FACTOR = 10.0
FAILED_ERROR = 0.01
TARGET_ITERATIONS = 0.0  # off by default: measured, docs/dfsph.md
# The symmetric form with the hydrostatic mirror (boundary/akinci2012.py has the figures);
# SPlisHSPlasH's 1 puts the floor rows' pressure 21 % high
WALL_PRESSURE_FACTOR = 2.0
# 0: the whole mirrored wall pressure in the solve; > 0: its part beyond the variational one
# follows each particle's p~ smoothed over this many seconds (boundary/akinci2012.py). With the
# whole mirror in the solve a tank 32 or 40 spacings deep never comes to rest (0.5-0.75 and
# 1.5-2.3 m/s) and 0.2 holds it still, but as the default (stop 33, measured) it let a particle
# reach a wall in a 400-particle dam break (tests/test_drain.py) and moved Akinci's film from
# its calibrated 90 degrees to 83 (tests/tools/test_validate.py): the push beyond the
# variational share lags the pressure's rise at an impact. Opt-in (docs/dfsph.md#known-limit).
WALL_PRESSURE_LAG = 0.0


@ti.data_oriented
class IterationLimit:
    """The step that holds the density solve near `target_iterations` a step. At rest the
    iterations grow as dt^2 (the warm start's deficit is a fraction of the hydrostatic
    pressure, and its residual scales with dt^2) while a step's fixed cost (the lists, the
    densities, the forces) does not, so a simulated second costs least near the step whose
    iterations equal that fixed cost. After each step the limit becomes that step's dt times
    sqrt(target / iterations), within 0.9 and 1.1 of it: where the CFL step binds, the solve
    takes fewer iterations and the limit stays above it."""

    limit_name = "iterations"

    def __init__(self):
        self.c = Coefficients("dt", "target", "time_step_factor")

    def calibrate(self, params):
        target = params["target_iterations"]
        restart = {"dt": 0.0} if target == 0 else {}
        self.c.set(target=target, time_step_factor=params["time_step_factor"], **restart)

    def reset(self):
        self.c.set(dt=0.0)

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """The controller's step (no limit before the first step, or with the target off),
        unscaled by time_step_factor, which the clock applies to every limit."""
        dt = NO_LIMIT
        if self.c.dt[None] > 0.0:
            dt = self.c.dt[None] / self.c.time_step_factor[None]
        return dt

    @ti.func
    def update(self, dt, iterations):
        """After a step of dt that took `iterations` density iterations."""
        if self.c.target[None] > 0.0:
            ratio = ti.sqrt(self.c.target[None] / ti.max(iterations, 1.0))
            self.c.dt[None] = dt * ti.math.clamp(ratio, 0.9, 1.1)


@ti.data_oriented
class TimeStepDFSPH(PressureSolver):
    PARAMS = {
        "density_tolerance": Param(
            float,
            0.1,
            0.0,
            10.0,
            "%",
            "DFSPH: the density solve iterates until the average compression is below this",
            low_open=True,
            tune=("times", 2.0),
        ),
        "divergence_tolerance": Param(
            float,
            0.1,
            0.0,
            100.0,
            "%",
            "DFSPH: the divergence solve's tolerance, average density change per step "
            "(0 = no divergence solve)",
        ),
        "max_iterations": Param(
            int, 100, 1, 10000, "", "DFSPH: most iterations of each solve in one step"
        ),
        "cfl_number": Param(
            float,
            0.4,
            0.0,
            10.0,
            "",
            "DFSPH: time step at most cfl_number x spacing / max speed",
            low_open=True,
        ),
        "wall_pressure_factor": Param(
            float,
            WALL_PRESSURE_FACTOR,
            1.0,
            2.0,
            "",
            "DFSPH: the walls push with (f p~_i + (f - 1) g (y_i - y_b)) V_b grad W (2: the "
            "symmetric form with the mirrored hydrostatic pressure, the pressure right "
            "up to the walls; 1: SPlisHSPlasH's, the floor rows 21 % high; docs/walls.md)",
        ),
        "wall_pressure_lag": Param(
            float,
            WALL_PRESSURE_LAG,
            0.0,
            10.0,
            "s",
            "DFSPH: 0 puts the walls' whole mirrored pressure in the solve; > 0 its part beyond "
            "factor 1 follows each particle's p~ smoothed over this time (deep water at rest; "
            "docs/walls.md)",
        ),
        "warm_start": Param(
            float,
            WARM_START,
            0.0,
            1.0,
            "",
            "DFSPH: each solve starts from this share of the last step's solution (0.75 with "
            "wall_pressure_lag 0.2: 40 % fewer iterations at rest, noisier drops; docs/dfsph.md)",
        ),
        "target_iterations": Param(
            float,
            TARGET_ITERATIONS,
            0.0,
            100.0,
            "",
            "DFSPH: the step holds the density solve near this many iterations a step, where a "
            "simulated second costs least (0 = off: the CFL step alone)",
        ),
    }
    QUALITY = {
        "fast": {
            "density_tolerance": 5.0,
            "divergence_tolerance": 0.0,
        },  # 0.5 %, no divergence solve
        "accurate": {
            "density_tolerance": 0.1,
            "max_iterations": 10.0,
        },  # 0.01 %, up to 1,000 iterations
    }
    BENCH_SETTINGS = ({"density_tolerance": 0.1, "max_iterations": 10.0},)
    # deep water at rest with the lag, then with the stronger warm start it lets hold, then with
    # the step held near 5 iterations (the pressure-solve issue's targets at rest: docs/dfsph.md)
    REST_OPTIONS = (
        {"wall_pressure_lag": 0.2},
        {"wall_pressure_lag": 0.2, "warm_start": 0.75},
        {"wall_pressure_lag": 0.2, "target_iterations": 5.0},
    )
    # A drop at rest holds a Laplace pressure sigma / R of 4.5-9 Pa (validate's drops), but a
    # solve that stops at the 0.1 % average compression leaves a pressure of order
    # rho0 (tolerance) (L / dt)^2 for an error of wavelength L (3-60 Pa there), which follows
    # the step: the drops' interior pressure moved by 4-774 % when the step moved by 10 %. At
    # 1e-4 % they repeat within 0.1-2 % and agree with WCSPH's (docs/surface-tension.md)
    CONVERGED = {"density_tolerance": 1e-4, "divergence_tolerance": 1e-4, "max_iterations": 10000}
    limit_name = "CFL"
    # None: at the CFL step the fastest particle moves 0.4 spacing, more than half any useful skin,
    # so the lists are rebuilt every step anyway; without a skin they hold only the pairs
    # within the support (measured: 16 against 20 ms a step at 22,000 particles)
    LIST_SKIN = 0.0
    REMEDIES = {
        "velocity": "lower time_step_factor or cfl_number",
        "density": "lower time_step_factor or cfl_number, or raise max_iterations",
        "solve": "raise max_iterations or lower time_step_factor",
        "neighbours": "lower time_step_factor or cfl_number (or support_factor)",
    }

    def __init__(self, context):
        super().__init__(context)
        size = max(1, context.fluid.capacity)
        spacing, h = context.spacing, context.support_radius
        packing, steps = context.packing, context.lattice_steps
        # the pairs within the support, at most about 2.5 times the lattice's number
        lattice_pairs = math.pi * (h / spacing) ** 2
        self.max_pairs = min(context.neighbours.max_neighbours, int(math.ceil(2.5 * lattice_pairs)))
        with Fields() as fields:
            scalar = lambda dtype=ti.f32: fields.scalar(dtype, size)  # noqa: E731
            vector = lambda: fields.vector(2, ti.f32, size)  # noqa: E731
            self.factor, self.neighbour_count = scalar(), scalar(ti.i32)
            self.source, self.p_rho2 = scalar(), scalar()
            self.pair_count = scalar(ti.i32)
            # each particle's pairs within the support: j, and V grad W_ij
            self.pair = fields.scalar(ti.i32, (size, self.max_pairs))
            self.pair_gradient = fields.vector(2, ti.f32, (size, self.max_pairs))
            self.accel, self.v_star, self.a_forces = vector(), vector(), vector()
            self.residual = fields.scalar(ti.f32)  # sum of the compression left over a pass
            self.chebyshev = fields.scalar(ti.f32)
            self.p_previous = scalar()
            self.error = fields.scalar(ti.f32)  # the last iteration's average error, as a fraction
        self.walls = BoundaryModel_Akinci2012(context)
        self.warm, self.warm_next = context.fluid.carry()  # the last step's p~
        self.warm_v, self.warm_v_next = context.fluid.carry()  # the last step's p~v dt
        self.c = Coefficients(
            "density_tolerance", "divergence_tolerance", "cfl_number", "warm_start"
        )
        self.iteration_limit = IterationLimit()
        self.more_limits = (self.iteration_limit,)
        self.peak = Coefficients(
            "p_rho2", "p_rho2_next"
        )  # the largest p~ of the last step (the wave limit's)
        self.report = Coefficients(
            "density_error_reached",
            "density_iterations",
            "divergence_iterations",
            "total_density_iterations",
            "total_divergence_iterations",
            "total_steps",
            "failed",
        )
        self.divergence = Iteration(
            self._divergence_iteration, self._divergence_converged, min_iterations=1
        )
        self.density = Iteration(self._density_iteration, self._density_converged, min_iterations=2)
        self.relaxation = RELAXATION * min(1.0, (2.0 * spacing / h) ** 2)
        # m^2 a particle, at rest
        self.volume = 1.0 / reference.lattice_sum(reference.cubic, spacing, h, packing, steps)
        normalisation = reference.gradient_normalisation(
            reference.cubic_gradient, spacing, h, self.volume, packing, steps
        )
        self.gradient_correction = 1.0 / normalisation  # the cubic spline's, on the lattice

    def calibrate(self, params):
        self.iteration_limit.calibrate(params)
        self.walls.calibrate(params)
        divergence_on = params["divergence_tolerance"] > 0
        with Writes() as w:
            for name in ("density_tolerance", "divergence_tolerance", "cfl_number", "warm_start"):
                w[getattr(self.c, name)] = params[name]
            w[self.density.limit] = params["max_iterations"]
            w[self.divergence.limit] = params["max_iterations"] if divergence_on else 0

    def activate(self):
        """No warm start from particles this solver has not followed; counters from zero."""
        self.context.fluid.zero_carried()
        self.iteration_limit.reset()
        self.peak.zero()
        self.report.zero()

    def start(self, x, params):
        """Warm-start the first step from the hydrostatic pressure, p~ = g d for a particle a
        depth d below the water's surface above it: without it the first steps cannot hold a
        tall column up (a Jacobi iteration carries pressure about one ring), it falls,
        compresses at the floor and throws its top off (measured: a 1.5 m column shot
        particles up at 20-30 m/s within 0.05 s)."""
        g, spacing = abs(params["gravity"]), self.context.spacing
        if g == 0.0 or len(x) == 0:
            return
        column = np.floor(x[:, 0] / spacing).astype(np.int64)
        column -= column.min()
        top = np.full(column.max() + 3, -np.inf)
        # the surface over a particle: the highest water within a column either side
        for shift in (-1, 0, 1):
            np.maximum.at(top, column + 1 + shift, x[:, 1])
        highest = np.maximum(np.maximum(top[column], top[column + 1]), top[column + 2])
        surface = highest + 0.5 * spacing
        warm = np.zeros(self.context.fluid.capacity, np.float32)
        warm[: len(x)] = g * (surface - x[:, 1])
        load((self.warm_next, warm), (self.walls.lagged_next, warm))
        self.peak.set(p_rho2=float(warm.max()))

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """CFL: dt <= cfl_number spacing / v_max (SPlisHSPlasH: 0.4 cflFactor 2r / v_max), and
        the wave limit dt <= 0.5 spacing / sqrt(max p~) of the last step (the module's
        docstring)."""
        # the spacing inline, a compile-time constant: held in a local it is an f32 variable,
        # which rounds the step differently (measured: the bucket's states drifted)
        dt = NO_LIMIT
        if max_speed > 0.0:
            dt = self.c.cfl_number[None] * self.context.spacing / max_speed
        if self.peak.p_rho2[None] > 0.0:
            dt = ti.min(dt, WAVE_CFL * self.context.spacing / ti.sqrt(self.peak.p_rho2[None]))
        return dt

    def stages(self, forces):
        return (self.divergence, Block(self._predict(forces)), self.density, Block(self._integrate))

    # --- densities, the factor and the pairs -------------------------------------------------
    @ti.func
    def densities(self, n, dt):
        """rho_i = rho0 (sum_j V W_ij + sum_b V_b W_ib) (eq. 5 with Akinci's wall volumes) and the
        DFSPH factor, one over the solve's diagonal (B&K 2017 eq. 11 with the walls' symmetric
        pair: BoundaryModel_Akinci2012.diagonal), with the pressure
        gradient's lattice correction, which the solve's pressure forces carry. Stores the
        pairs within the support with their V grad W, and the summed wall gradient."""
        ctx = self.context
        for i in range(n):
            acc = ti.Vector([0.0, 0.0])  # sum V W, sum |V grad W|^2
            self.pair_count[i] = 0
            ctx.neighbours.for_each(i, self._store_pair, acc)
            walls = self.walls.sums(i)  # sum V_b W, sum V_b grad W (2), wall neighbours
            gradient = ti.Vector([walls[1], walls[2]])
            for m in range(self.pair_count[i]):
                gradient += self.pair_gradient[i, m]
            ratio = acc[0] + walls[0]
            ctx.fluid.rho[i] = ctx.physics.rest_density[None] * ratio
            denominator = self.walls.diagonal(i, gradient, acc[1])
            self.factor[i] = ti.select(
                denominator > FACTOR_EPSILON, 1.0 / (self.gradient_correction * denominator), 0.0
            )
            self.neighbour_count[i] = self.pair_count[i] + ti.cast(walls[3], ti.i32)
            ti.atomic_max(ctx.stats.max_density_ratio[None], ratio)
            ctx.stats.compression[None] += ti.max(ratio - 1.0, 0.0)
            if (
                self.divergence.limit[None] > 0
            ):  # its source, from the pairs just stored: no pass of its own
                self._divergence_source(i, dt)

    @ti.func
    def _store_pair(self, i, j, acc: ti.template()):
        ctx = self.context
        x_ij = ctx.fluid.x[i] - ctx.fluid.x[j]
        r2 = x_ij.dot(x_ij)
        r = ti.sqrt(r2)
        acc[0] += self.volume * ctx.kernels.cubic(r)  # 0 past the support; i itself included
        if r2 < ctx.kernels.support2 and i != j:
            g = self.volume * ctx.kernels.cubic_gradient_factor(r) * x_ij
            acc[1] += g.dot(g)
            m = self.pair_count[i]
            if m < self.max_pairs:
                self.pair[i, m] = j
                self.pair_gradient[i, m] = g
                self.pair_count[i] = m + 1
            else:
                ctx.stats.overflow[None] += 1.0

    # --- the stages ---------------------------------------------------------------------------
    @ti.func
    def _divergence_source(self, i, dt):
        """d_i = (1/rho0) D rho_i / Dt = sum_j V (v_i - v_j) . grad W_ij (+ the walls'), and
        the warm start of the divergence solve where the fluid is being compressed."""
        d = self._density_rate(i, self.context.fluid.v, True)
        self.source[i] = d
        compressing = d > 0.0 and self.neighbour_count[i] >= NEIGHBOUR_MINIMUM
        self.p_rho2[i] = ti.select(
            compressing, self.c.warm_start[None] * ti.min(self.warm_v[i], WARM_CLAMP_V) / dt, 0.0
        )

    def _predict(self, forces):
        """The block between the solves: the divergence solve's correction, then the
        non-pressure forces (the ForceSet's terms) predict v*, then its density rho*."""
        ctx = self.context

        @ti.func
        def block(n, dt, forces_: ti.template()):
            for i in range(ti.select(self.divergence.limit[None] > 0, n, 0)):
                ctx.fluid.v[i] += dt * self._pressure_acceleration(i, False)
                self.warm_v_next[i] = self.p_rho2[i] * dt
            for i in range(n):
                a = ti.Vector([0.0, 0.0])
                ctx.neighbours.for_each(i, ti.static(self._force_pair(forces)), a)
                if ti.static(ctx.has_boundary):
                    ctx.boundary_grid.for_each_neighbour(
                        i, ctx.fluid.x[i], ti.static(self._force_wall(forces)), a
                    )
                a += forces.particle(i)
                self.a_forces[i] = a
                self.v_star[i] = ctx.fluid.v[i] + dt * a
            for i in range(n):
                rho_star = ctx.fluid.rho[i] / ctx.physics.rest_density[
                    None
                ] + dt * self._density_rate(i, self.v_star, True)
                self.source[i] = rho_star
                # compressed, or at rest to within the tolerance: a lattice at rest density has
                # rho* = 1 to rounding, and half of it would lose its hydrostatic pressure
                at_rest = rho_star > 1.0 - 0.01 * self.c.density_tolerance[None]
                self.p_rho2[i] = ti.select(at_rest, self.c.warm_start[None] * self.warm[i], 0.0)
                self.p_previous[i] = self.p_rho2[i]  # Chebyshev's x^(k-1) of the first iteration
            self.chebyshev[None] = 1.0

        return block

    @ti.func
    def _integrate(self, n, dt, forces: ti.template()):
        """v = v* + dt a_p; x += dt v; the physical pressure p = p~ rho^2 / rho0 for output."""
        ctx = self.context
        self.peak.p_rho2_next[None] = 0.0
        for i in range(n):
            v = self.v_star[i] + dt * self._pressure_acceleration(i, True)
            ti.atomic_max(self.peak.p_rho2_next[None], self.p_rho2[i])
            rho = ctx.fluid.rho[i]
            ctx.fluid.p[i] = self.p_rho2[i] * rho * rho / ctx.physics.rest_density[None]
            self.warm_next[i] = self.p_rho2[i]
            self.walls.follow(i, self.p_rho2[i], dt)
            ctx.move(i, ctx.fluid.x[i] + dt * v, v, self.a_forces[i])
        if n > 0:
            self.peak.p_rho2[None] = self.peak.p_rho2_next[None]
            self._record()
            self.iteration_limit.update(dt, ti.cast(self.density.count[None], ti.f32))

    @ti.func
    def _record(self):
        r = self.report
        r.density_error_reached[None] = self.error[None]
        r.density_iterations[None] = ti.cast(self.density.count[None], ti.f32)
        r.divergence_iterations[None] = ti.cast(self.divergence.count[None], ti.f32)
        r.total_density_iterations[None] += ti.cast(self.density.count[None], ti.f32)
        r.total_divergence_iterations[None] += ti.cast(self.divergence.count[None], ti.f32)
        r.total_steps[None] += 1.0
        failed = ti.max(FAILED_FACTOR * 0.01 * self.c.density_tolerance[None], FAILED_ERROR)
        if self.error[None] > failed:
            r.failed[None] = 1.0

    # --- the Jacobi iterations ----------------------------------------------------------------
    @ti.func
    def _divergence_iteration(self, n, dt, forces: ti.template()):
        self._jacobi(n, dt, True)

    @ti.func
    def _density_iteration(self, n, dt, forces: ti.template()):
        self._jacobi(n, dt, False)

    @ti.func
    def _divergence_converged(self):
        return self.error[None] <= 0.01 * self.c.divergence_tolerance[None]

    @ti.func
    def _density_converged(self):
        return self.error[None] <= 0.01 * self.c.density_tolerance[None]

    @ti.func
    def _jacobi(self, n, dt, divergence: ti.template()):
        """One relaxed Jacobi iteration (SPlisHSPlasH's pressureSolveIteration /
        divergenceSolveIteration, in IISPH's clamped form): the pressure accelerations of the
        current p~, the density change they make, A p~ = sum_j V (a_i - a_j) . grad W_ij, the
        residual r_i = s_i - dt^k A p~_i, and p~_i = max(p~_i - omega r_i factor_i / dt^k, 0).
        The error is the average compression left, max(-r_i, 0): a density fraction (per step,
        for the divergence)."""
        for i in range(n):
            self.accel[i] = self._pressure_acceleration(i, not divergence)
        self.residual[None] = 0.0
        for i in range(n):
            change = self._density_rate(i, self.accel, False)
            p_old = self.p_rho2[i]
            r = 0.0
            if ti.static(divergence):
                enough = self.neighbour_count[i] >= NEIGHBOUR_MINIMUM
                r = ti.select(enough, -self.source[i] - dt * change, 0.0)
                self.p_rho2[i] = ti.max(
                    self.p_rho2[i] - self.relaxation * r * self.factor[i] / dt, 0.0
                )
            else:
                r = 1.0 - self.source[i] - dt * dt * change
                y = ti.max(self.p_rho2[i] - self.relaxation * r * self.factor[i] / (dt * dt), 0.0)
                # Chebyshev's step: x^(k+1) = omega_k (y - x^(k-1)) + x^(k-1), clamped at 0
                omega = self.chebyshev[None]
                previous = self.p_previous[i]
                self.p_previous[i] = p_old
                self.p_rho2[i] = ti.max(omega * (y - previous) + previous, 0.0)
            self.residual[None] += ti.max(-r, 0.0)
        if n > 0:
            if ti.static(divergence):
                self.error[None] = self.residual[None] / n * dt
            else:
                self.error[None] = self.residual[None] / n
                self._next_chebyshev_weight()

    @ti.func
    def _next_chebyshev_weight(self):
        """omega_2 = 2 / (2 - rho^2), omega_(k+1) = 4 / (4 - rho^2 omega_k) (omega_1 = 1: set
        with the warm start), for the iteration after the one now done."""
        k = self.density.count[None] + 1  # the iteration now done (count is raised after it)
        rho2 = CHEBYSHEV_RHO * CHEBYSHEV_RHO
        second = 2.0 / (2.0 - rho2)
        self.chebyshev[None] = ti.select(k == 1, second, 4.0 / (4.0 - rho2 * self.chebyshev[None]))

    @ti.func
    def _pressure_acceleration(self, i, fixed: ti.template()):
        """a_i = -sum_j V (p~_i + p~_j) grad W_ij (Monaghan's symmetric form, m_j (p_i /
        rho_i^2 + p_j / rho_j^2)) plus the walls' mirrored pressure
        (BoundaryModel_Akinci2012.pressure_acceleration, its terms fixed for the step with
        `fixed`), lattice-corrected."""
        p_i = self.p_rho2[i]
        a = self.walls.pressure_acceleration(i, p_i, fixed)
        for m in range(self.pair_count[i]):
            a -= (p_i + self.p_rho2[self.pair[i, m]]) * self.pair_gradient[i, m]
        return self.gradient_correction * a

    @ti.func
    def _density_rate(self, i, u: ti.template(), velocity: ti.template()):
        """sum_j V (u_i - u_j) . grad W_ij + sum_b V_b (u_i - u_b) . grad W_ib: the rate of
        change of rho_i / rho0 under the field u, the walls moving with their velocity where u
        is a `velocity` (else the solve's accelerations, which the walls do not share)."""
        u_i = u[i]
        rate = self.walls.density_rate(i, u_i, velocity)
        for m in range(self.pair_count[i]):
            rate += (u_i - u[self.pair[i, m]]).dot(self.pair_gradient[i, m])
        return rate

    # --- the non-pressure forces, as the ForceSet gives them ------------------------------------
    def _force_pair(self, forces):
        ctx = self.context

        @ti.func
        def pair(i, j, a: ti.template()):
            x_ij = ctx.fluid.x[i] - ctx.fluid.x[j]
            r2 = x_ij.dot(x_ij)
            a += forces.pair(i, j, x_ij, r2, ti.sqrt(r2))

        return pair

    def _force_wall(self, forces):
        @ti.func
        def pair(i, b, a: ti.template()):
            a += self._non_pressure_wall(i, b, forces)

        return pair

    @ti.func
    def _non_pressure_wall(self, i, b, forces: ti.template()):
        """The active forces' wall terms of wall particle b on fluid i (0 past the support)."""
        ctx = self.context
        a = ti.Vector([0.0, 0.0])
        x_ib = ctx.fluid.x[i] - ctx.boundary.x[b]
        r2 = x_ib.dot(x_ib)
        if r2 < ctx.kernels.support2:
            a = forces.wall_pair(i, b, x_ib, r2, ti.sqrt(r2), ctx.physics.rest_density[None])
        return a

    @ti.func
    def wall_acceleration(self, i, b, dt, forces: ti.template()):
        """Wall particle b on fluid i (0 past the support) over the last step, of `dt`: its
        share of the walls' pressure term under both solves' p~ (the divergence solve's is its
        impulse p~ dt, kept for the warm start, over dt), lattice-corrected, and the active
        forces' wall terms (for boundary/loads.py)."""
        walls = self.walls
        a = walls.pair_pressure_acceleration(i, b, self.p_rho2[i], True)
        if self.divergence.limit[None] > 0 and dt > 0.0:
            a += walls.pair_pressure_acceleration(i, b, self.warm_v_next[i] / dt, False)
        return self.gradient_correction * a + self._non_pressure_wall(i, b, forces)

    # --- reports -------------------------------------------------------------------------------
    @ti.func
    def diverged(self):
        return self.report.failed[None] > 0.0

    def check(self, stats, params):
        if self.report.failed[None] > 0.0:
            error = 100.0 * float(self.report.density_error_reached[None])
            iterations = int(self.report.density_iterations[None])
            return "solve", (
                f"the density solve did not converge: {error:.2g} % average compression after "
                f"{iterations} iterations (density_tolerance {params['density_tolerance']:g} %, "
                f"max_iterations {params['max_iterations']})"
            )
        return None

    def status(self):
        r = self.report.values()
        steps = max(r["total_steps"], 1.0)
        return {
            "iterations": int(r["density_iterations"]),
            "divergence_iterations": int(r["divergence_iterations"]),
            "density_error": r["density_error_reached"],
            "mean_iterations": r["total_density_iterations"] / steps,
            "mean_divergence_iterations": r["total_divergence_iterations"] / steps,
        }

    def scales(self, params):
        speed = self.typical_speed(params)
        rho0 = params["rest_density"]
        pressure = (0.0, 0.5 * rho0 * speed * speed)
        return {**super().scales(params), "speed": (0.0, speed), "pressure": pressure}

    def typical_speed(self, params):
        """sqrt(2 g H) of the domain's height, or without gravity the capillary speed at the
        particle scale, sqrt(sigma / (rho0 spacing))."""
        g, h = abs(params["gravity"]), self.context.domain[1]
        if g > 0.0:
            return (2.0 * g * h) ** 0.5
        return max(params["sigma"] / (params["rest_density"] * self.context.spacing), 1e-6) ** 0.5
