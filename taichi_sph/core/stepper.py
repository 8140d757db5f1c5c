"""Batches of time steps on the device, whatever the pressure solver.

A step is `_start_step` (the clock's dt, the list upkeep, the solver's densities, the forces'
passes), the solver's stages, and `_end_step` (the clock, the divergence rules); `_run_serial`
runs a batch of them in one launch, `_segment` and `_iterate` launch them from Python.

A step chooses its dt (timestep.Clock, from the last step's statistics), bins and reorders
the fluid when its neighbour lists have gone stale (grid.py, neighbours.py), computes the
densities and the active forces' passes, runs the pressure solver's stages (pressure/base.py)
and finally checks the run has not blown up.

A solver's step is a sequence of stages: `Block`s of passes, and `Iteration`s that repeat a
body on the device until it converges. Since dt is chosen on the device, a batch of steps
needs no Python in between: small scenes run a whole batch in one serial launch, iterations
as device loops (a parallel loop costs more to start than 600 particles cost to update);
large ones launch the passes of a step as few kernels as its iterations allow, with every
loop parallel, and read an iteration's convergence flag between launches. Each parallel loop
costs 25-45 us to start on a 2-core CPU, more than 600 particles cost to update. The two paths
agree to a few ulps (tests/core/test_stepping.py). Serial batches run only on the CPU: a GPU
runs a serialized loop in one thread, and Mesa's lavapipe lets one shader invocation run at
most 65,535 loop iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS), then silently leaves every
loop: a serial batch's force pass stopped after particle 423 of 625 there. Newton's third law
(each pair once, added to both) was tried on the long-reach cohesions in the serial batch
(stop 32: a half stencil of the grid's cells, the far particle's term a plain load and store):
whole runs A/B, medians: Becker's bucket 0.98 times the time (0.96-1.03), Akinci's drop 0.91
and bucket 0.92: the pair terms cost little next to the far particle's extra load and store,
so it was left out.

Choices that a run fixes (the active forces, gravity on or off, walls present) are
compile-time switches, so what a run does not use is not compiled; values a user may change
live sit in 0-D fields.
"""

import math
from dataclasses import dataclass

import taichi as ti

from .fields import Fields
from .timestep import STEPS, BodyForceLimit, Clock

# Past this the run has blown up, whatever the solver (weakly compressible means a few percent).
DENSITY_RATIO_LIMIT = 1.5
# A step limit below this is a blown-up speed, not a fine step: WCSPH's acoustic step at
# 1,000 m/s and a 0.1 mm spacing is 4e-8 s. Every value can stay finite while the step falls
# to nothing (stop 41: a CFL step of 1.35e-13 s, a particle at about 2e10 m/s).
SMALLEST_STEP = 1e-9
# Up to this capacity a batch of steps runs serially in one launch on the CPU (the measured
# crossover of the two paths on 2 cores).
SERIAL_CAPACITY = 8000
# Iterations per launch on the parallel path, between reads of the convergence flag.
ITERATIONS_PER_LAUNCH = 2
# Steps launched between reads of the clock on the parallel path: a step launched after the
# batch is over does nothing, which costs little on a GPU (where a read is a round trip) and
# about 25 us a loop on the CPU (where a read is cheap).
STEPS_PER_READ = {True: 1, False: 8}


@dataclass(frozen=True)
class Block:
    """A stage of passes: `run(live, dt, forces)`, a ti.func whose loops range over `live`."""

    run: object


@ti.data_oriented
class Iteration:
    """A stage that runs `body(live, dt, forces)` (a ti.func: one iteration of a solve)
    until `converged()` (a ti.func) holds after at least `min_iterations`, or `limit[None]`
    iterations have run. `count[None]` says how many the last solve took."""

    def __init__(self, body, converged, min_iterations=1):
        self.body, self.converged, self.min_iterations = body, converged, int(min_iterations)
        with Fields() as fields:
            self.done = fields.scalar(ti.i32)
            self.count = fields.scalar(ti.i32)
            self.limit = fields.scalar(ti.i32)

    @ti.func
    def start(self, live):
        self.count[None] = 0
        self.done[None] = ti.select(live > 0 and self.limit[None] > 0, 0, 1)

    @ti.func
    def iterate(self, live, dt, forces: ti.template()):
        """One iteration, or none once the solve is done (its loops then range over 0 items)."""
        active = self.done[None] == 0
        self.body(ti.select(active, live, 0), dt, forces)
        if active:
            self.count[None] += 1
            if (self.count[None] >= self.min_iterations and self.converged()) or self.count[
                None
            ] >= self.limit[None]:
                self.done[None] = 1

    @ti.func
    def run_serially(self, live, dt, forces: ti.template()):
        while self.done[None] == 0:
            self.iterate(live, dt, forces)


@ti.data_oriented
class Stepper:
    """Steps `context`'s particles with `solver` (a pressure.base.PressureSolver)."""

    def __init__(self, context, solver):
        self.context, self.solver = context, solver
        # a GPU runs a serialized loop in one thread (and lavapipe cuts it short): CPU only
        self.serial = context.serial and context.fluid.capacity <= SERIAL_CAPACITY
        self.clock = Clock(0.5 * context.support_radius)
        self.body_force = BodyForceLimit()
        with Fields() as fields:
            self.step_dt = fields.scalar(ti.f32)  # this step's dt, 0 once the batch is over
        self._plans = {}

    def limits(self, forces):
        """The time-step limits of a step with `forces`, in the clock's binding order."""
        moving = (self.context.moving,) if self.context.has_moving else ()
        return (self.solver, *self.solver.more_limits, self.body_force, *moving, *forces.limits)

    def broken_rule(self, stats, params, limit):
        """(quantity, what happened) where a batch's statistics and its last step `limit` (s)
        show a blown-up run, else None: a NaN or infinite velocity, or one so fast that the
        step limit fell below SMALLEST_STEP, a neighbour list overflow, a density above
        DENSITY_RATIO_LIMIT times rho0, or the solver's own rule."""
        if stats["non_finite"] > 0 or not math.isfinite(stats["max_speed"]):
            return "velocity", "a velocity became NaN or infinite"
        if limit < SMALLEST_STEP:
            return "velocity", (
                f"the time step's limit fell to {limit:.3g} s, the fastest particle at "
                f"{stats['max_speed']:.3g} m/s"
            )
        if stats["overflow"] > 0:
            return "neighbours", (
                f"{int(stats['overflow'])} neighbours did not fit the lists "
                f"({self.context.neighbours.max_neighbours} a particle): the water is compressed "
                f"to {stats['max_density_ratio']:.2f} times the rest density"
            )
        if stats["max_density_ratio"] > DENSITY_RATIO_LIMIT:
            ratio = stats["max_density_ratio"]
            return "density", f"a particle is compressed to {ratio:.2f} times the rest density"
        return self.solver.check(stats, params)

    def plan(self, forces):
        """The solver's stages for `forces`, split into segments at each Iteration: on the
        parallel path a segment is one launch, an Iteration a launch per few iterations."""
        if forces not in self._plans:
            segments, current = [], []
            for stage in self.solver.stages(forces):
                if isinstance(stage, Iteration):
                    segments.append((tuple(current), stage, True))
                    current = []
                else:
                    current.append(stage)
            segments.append((tuple(current), None, False))
            self._plans[forces] = tuple(segments)
        return self._plans[forces]

    def run(self, n, nb, max_steps, seconds, start, forces):
        """Up to max_steps steps from the run's time `start`, ending after `seconds` (or early
        if the run diverges)."""
        if self.serial:
            self._run_serial(n, nb, max_steps, seconds, start, forces)
            return
        self._begin(max_steps, seconds, start)
        plan, last = self.plan(forces), len(self.plan(forces)) - 1
        taken = 0
        while True:  # until the launches take no step: the batch is over
            for _ in range(STEPS_PER_READ[self.context.serial]):
                for k, (_, iteration, iterates) in enumerate(plan):
                    self._segment(n, nb, forces, k, k == 0, k == last)
                    while iterates and not iteration.done[None]:
                        self._iterate(n, forces, k)
            steps = int(self.clock.state[STEPS])
            if steps == taken:
                return
            taken = steps

    @ti.kernel
    def _begin(self, max_steps: ti.i32, seconds: ti.f32, start: ti.f32):
        self.clock.begin(max_steps, seconds, start)

    @ti.kernel
    def _run_serial(
        self,
        n: ti.i32,
        nb: ti.i32,
        max_steps: ti.i32,
        seconds: ti.f32,
        start: ti.f32,
        forces: ti.template(),
    ):
        """A batch in one launch: the steps' loops nest in this loop, so they run serially."""
        self.clock.begin(max_steps, seconds, start)
        ti.loop_config(serialize=True)
        for _ in range(max_steps):
            live = self._start_step(n, nb, forces)
            dt = self.step_dt[None]
            for blocks, iteration, iterates in ti.static(self.plan(forces)):
                self._blocks(blocks, iteration, iterates, live, dt, forces)
                if ti.static(iterates):
                    iteration.run_serially(live, dt, forces)
            self._move_walls(live, dt, forces)
            self._end_step()

    @ti.kernel
    def _segment(
        self,
        n: ti.i32,
        nb: ti.i32,
        forces: ti.template(),
        k: ti.template(),
        first: ti.template(),
        last: ti.template(),
    ):
        """The k-th segment of a step, every loop parallel; the first starts the step, the last
        ends it."""
        live = 0
        if ti.static(first):
            live = self._start_step(n, nb, forces)
        else:
            live = ti.select(self.step_dt[None] > 0.0, n, 0)
        for blocks, iteration, iterates in ti.static(
            self.plan(forces)[k : k + 1]
        ):  # the k-th, unrolled
            self._blocks(blocks, iteration, iterates, live, self.step_dt[None], forces)
        if ti.static(last):
            self._move_walls(live, self.step_dt[None], forces)
            self._end_step()

    @ti.kernel
    def _iterate(self, n: ti.i32, forces: ti.template(), k: ti.template()):
        """A few iterations of the k-th segment's Iteration (none once it is done)."""
        dt = self.step_dt[None]
        for _blocks, iteration, _iterates in ti.static(
            self.plan(forces)[k : k + 1]
        ):  # the k-th, unrolled
            for _ in ti.static(range(ITERATIONS_PER_LAUNCH)):
                iteration.iterate(ti.select(dt > 0.0, n, 0), dt, forces)

    @ti.func
    def _blocks(
        self,
        blocks: ti.template(),
        iteration: ti.template(),
        iterates: ti.template(),
        live,
        dt,
        forces: ti.template(),
    ):
        for block in ti.static(blocks):
            block.run(live, dt, forces)
        if ti.static(iterates):
            iteration.start(live)

    @ti.func
    def _start_step(self, n, nb, forces: ti.template()):
        """dt, the list upkeep, the densities and the forces' passes; returns the particles
        this step moves (0 once the batch is over: every loop then runs over 0 items)."""
        ctx, stats = self.context, self.context.stats
        dt = self.clock.next_step(
            ti.static(self.limits(forces)), stats.max_speed[None], stats.max_acceleration[None]
        )
        self.step_dt[None] = dt
        live = ti.select(dt > 0.0, n, 0)
        if dt > 0.0:
            ctx.ramp_gravity(self.clock.time() + 0.5 * dt)
        rebuild = ti.select(stats.outgrown[None] > 0.0, live, 0)
        if dt > 0.0:
            stats.clear()
        ctx.fluid_grid.place(ctx.fluid.x_next, rebuild)  # bin the moved particles by cell
        ctx.fluid.scatter(ctx.fluid_grid.destination, live, rebuild > 0)  # in cell order if binned
        if ti.static(ctx.has_moving):
            ctx.moving.mark(live)  # which fluid particles a moving wall may reach this step
        ctx.neighbours.build(rebuild, stats.overflow)
        self.solver.lists_rebuilt(ti.select(rebuild > 0, nb, 0))
        forces.lists_rebuilt(rebuild)
        self.solver.densities(live, dt)
        forces.prepare(live)
        return live

    @ti.func
    def _move_walls(self, live, dt, forces: ti.template()):
        """The moving walls and bodies after the fluid's step (boundary/moving.py)."""
        if ti.static(self.context.has_moving):
            self.context.moving.after_step(live, dt, self.clock.time(), self.solver, forces)

    @ti.func
    def _end_step(self):
        dt = self.step_dt[None]
        if dt > 0.0:
            self.clock.finish_step(dt, self._diverged())

    @ti.func
    def _diverged(self):
        """1 where this step's statistics show a blown-up run (Simulation says which way)."""
        s = self.context.stats
        return (
            s.non_finite[None] > 0.0
            or s.max_density_ratio[None] > DENSITY_RATIO_LIMIT
            or s.overflow[None] > 0.0
            or self.solver.diverged()
        )
