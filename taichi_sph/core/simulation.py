"""The public API: a scene, laid out as particles, advanced in time.

    sim = Simulation.from_scene("dam_break", particles=4000, surface_tension="none")
    sim.advance(0.1)
    s = sim.state()   # s["x"], s["v"], s["rho"], s["p"]

A run's methods (its pressure solver and forces) come from `taichi_sph/registry.py` by the
names in its parameters; everything they share is one `Context`, and `Stepper` runs the
steps on the device. Nothing outside `core/` reads the fields below: drawing gets `view()`,
the window gets commands (`pour`, `add_particles`, `set_param`).
"""

import math
import sys
from dataclasses import dataclass

import numpy as np

from .. import registry
from ..boundary.guard import WallGuard
from ..boundary.sampling import sample_boundaries, wall_band
from ..config import runtime
from ..config.errors import ConfigError, SimulationDiverged
from ..config.params import coerce, defaults, layout_params
from ..config.scene import Scene
from ..forces.base import ForceSet
from . import reference, timestep
from .context import Context
from .emitter import Nozzle
from .grid import NeighbourGrid
from .kernels import SmoothingKernels
from .lattices import fill, nominal_steps
from .neighbours import NeighbourList
from .particles import BoundaryParticles, FluidParticles
from .stepper import DENSITY_RATIO_LIMIT, Stepper

# A list holds this many times a lattice's neighbours within its reach, plus a few: room for
# water compressed to the divergence limit (1.5 rho0) and the clustering of a splash.
LIST_ROOM = 2.0
# Steps per launch at most, so that Ctrl-C and the window get their turn.
BATCH_STEPS = 2000
# The window's stream where a scene has no emitter: this fraction of the solver's speed scale.
JET_SPEED = 0.4


@dataclass(frozen=True)
class ParticleView:
    """What drawing reads, and must not write: the live fluid particles' fields as the last
    step left them (positions, velocities, densities, pressures), and the (low, high) scale
    of each colouring ("speed", "density", "pressure")."""

    count: int
    x: object
    v: object
    rho: object
    p: object
    scales: dict


class Simulation:
    """One run of one scene. Build with `from_scene`; `advance` moves simulated time."""

    def __init__(self, scene, arch=None):
        self.arch = runtime.init(arch)
        self.scene = scene
        self.params = {**defaults(), **scene.params}
        self.duration = self.params["duration"]
        self._calibrate()
        self.capacity = self.params["capacity"] or self._automatic_capacity(len(self._initial[0]))
        if self.capacity < len(self._initial[0]):
            raise ConfigError(f"capacity = {self.capacity} is below the scene's {len(self._initial[0])} starting particles")
        self._build()
        self.reset()

    @classmethod
    def from_scene(cls, scene="bucket", arch=None, quality="balanced", **overrides):
        """A simulation of a scene (a name in taichi_sph/scenes, a .toml path, or a Scene),
        with a speed-accuracy preset (fast, balanced, accurate) and then parameter overrides
        by the names of the parameter table (config/params.py)."""
        if not isinstance(scene, Scene):
            scene = Scene.load(scene)
        return cls(scene.with_quality(quality, overrides.get("pressure_solver")).with_params(**overrides), arch=arch)

    # --- set-up -----------------------------------------------------------------------
    def _calibrate(self):
        """Spacing from the particle count, the start lattice, and the particle mass and
        gradient scale from the lattice as laid out."""
        p, scene = self.params, self.scene
        area = scene.fluid_area(self.duration)
        if area <= 0:
            raise ConfigError(f"scene {scene.name} has no water by t = {self.duration:g} s (its emitter starts later)")
        self.spacing = math.sqrt(area / p["particles"])
        self.support_radius = p["support_factor"] * self.spacing
        self._initial, self.lattice_steps = self._fluid_lattice()
        # density by eq. 5 with the spiky kernel of eq. 9 (Context.density); mass calibrated
        # on the nominal lattice of the spacing. The start lattice is stretched to fit its
        # block, so WCSPH starts up to 4 % below rest density and settles; calibrated on the
        # stretched lattice instead, its tank's hydrostatic error rose from 0.04 to 0.16
        # (measured), so WCSPH keeps this. DFSPH calibrates its own volume on lattice_steps.
        packing = p["packing"]
        self.mass = p["rest_density"] / reference.lattice_sum(reference.spiky, self.spacing, self.support_radius, packing)
        self.gradient_scale = 1.0 / reference.gradient_normalisation(
            reference.spiky_gradient, self.spacing, self.support_radius, self.mass / p["rest_density"], packing)

    def _build(self):
        """Taichi fields, grids and the methods' passes for this layout."""
        scene = self.scene
        walls_x, walls_volume = sample_boundaries(scene.domain, scene.walls, scene.solids, self.spacing, self.support_radius)
        band = wall_band(self.spacing, self.support_radius) if scene.walls else 0.0
        w, h = scene.domain
        # the lists' skin suits the solver the scene is built with (a live switch keeps it)
        skin = registry.PRESSURE_SOLVERS[self.params["pressure_solver"]].method.LIST_SKIN * self.support_radius
        fluid = FluidParticles(self.capacity)
        boundary = BoundaryParticles(walls_x, walls_volume * self.mass / self.spacing**2)
        serial = runtime.on_cpu()
        fluid_grid = NeighbourGrid((0.0, 0.0), (w, h), self.support_radius + skin, self.capacity, serial)
        boundary_grid = NeighbourGrid((-band, -band), (w + 2 * band, h + 2 * band), self.support_radius, boundary.count,
                                      serial)
        boundary.sort_into(boundary_grid)
        reach = self.support_radius + skin
        slots = 8 * math.ceil((LIST_ROOM * math.pi * (reach / self.spacing) ** 2 + 8) / 8)  # a multiple of 8
        neighbours = NeighbourList(fluid.x, fluid_grid, fluid.capacity, reach, skin, slots)
        self._context = Context(self.spacing, self.support_radius, self.mass, self.gradient_scale,
                                self.params["rest_density"], fluid, boundary, SmoothingKernels(self.support_radius),
                                neighbours, fluid_grid, boundary_grid, WallGuard(scene.domain, scene.solids),
                                tuple(scene.domain), self.params["packing"], self.lattice_steps, serial,
                                {name: self.params[name] for name in layout_params()})
        self._steppers = {}  # pressure solver name -> its Stepper, built on first use
        self._always_on = tuple(method(self._context) for method in registry.ALWAYS_ON)
        self._surface_tension, self._force_sets = {}, {}

    def _fluid_lattice(self):
        """(positions, velocities) of the water blocks, and the lattice steps of the largest
        (None where the scene starts dry: its emitter pours on the nominal spacing)."""
        xs, vs, steps = [], [], None
        for box, velocity in self.scene.fluid:
            lo, hi = box.lattice_box(nominal_steps(self.spacing, self.params["packing"]))
            x, block_steps = fill(lo, hi, self.spacing, self.params["packing"])
            x = x[box.contains(x)]  # cut to the block's shape (an ellipse)
            if not xs or len(x) > max(len(b) for b in xs):
                steps = tuple(block_steps)
            xs.append(x)
            vs.append(np.tile(velocity, (len(x), 1)))
        if not xs:
            return (np.zeros((0, 2)), np.zeros((0, 2))), None
        return (np.concatenate(xs), np.concatenate(vs)), steps

    def _automatic_capacity(self, initial):
        emitted = 0
        if self.scene.emitter is not None:
            emitted = self.params["particles"] - initial
        return max(1, int(1.1 * (initial + max(0, emitted)) + 64))

    def reset(self):
        """Back to the scene's first frame, keeping the parameters in force."""
        self.time, self.steps = 0.0, 0
        fluid = self._context.fluid
        fluid.clear()
        fluid.append(*self._initial, self.params["rest_density"])
        self._context.guard.hits[None] = 0
        self.binding_limit, self.dt = None, 0.0
        self.max_density_ratio, self.density_error = 1.0, 0.0
        self.max_speed = float(np.max(np.linalg.norm(self._initial[1], axis=1), initial=0.0))
        self.max_acceleration = abs(self.params["gravity"])
        self._context.stats.restart(self.max_speed, self.max_acceleration)
        e = self.scene.emitter
        self._nozzle = Nozzle(e.position, e.velocity, e.width, self.spacing) if e is not None else None
        self._pouring = None  # None: the scene's emitter schedule; True or False: the user's choice
        self._poured_until = 0.0
        self._warned_fixed_step = False
        self._solver.activate()
        self._solver.start(self._initial[0], self.params)
        self._apply_coefficients()

    # --- methods and parameters -------------------------------------------------------
    @property
    def stepper(self):
        """The device-side machinery of the solver in force (core.stepper.Stepper): each
        solver has its own, with its own compiled kernels."""
        name = self.params["pressure_solver"]
        if name not in self._steppers:
            self._steppers[name] = Stepper(self._context, registry.PRESSURE_SOLVERS[name].build(self._context))
        return self._steppers[name]

    @property
    def _solver(self):
        return self.stepper.solver

    def _forces(self):
        """The ForceSet of the parameters in force (built once per combination, so switching
        back to a model reuses its compiled kernels)."""
        model, gravity_on = self.params["surface_tension"], self.params["gravity"] != 0.0
        key = (model, gravity_on)
        if key not in self._force_sets:
            if model not in self._surface_tension:
                self._surface_tension[model] = registry.SURFACE_TENSION[model].build(self._context)
            chosen = self._surface_tension[model]
            members = self._always_on + ((chosen,) if chosen is not None else ())
            self._force_sets[key] = ForceSet(self._context, members, gravity_on)
        return self._force_sets[key]

    def _apply_coefficients(self):
        p = self.params
        self._context.calibrate(p)
        self.stepper.clock.calibrate(p)
        self._solver.calibrate(p)
        self._forces().calibrate(p)

    def set_param(self, name, value):
        """Change one parameter live (the same names and checks as scene files and --set).

        Layout parameters (particles, capacity, packing, support_factor, rest_density)
        need a new Simulation; changing them here raises ConfigError."""
        value = coerce(name, value)
        if name in layout_params() and value != self.params[name]:
            raise ConfigError(f"{name} changes the particle layout: build a new Simulation to change it")
        switch = name == "pressure_solver" and value != self.params[name]
        self.params[name] = value
        if name == "duration":
            self.duration = value
        if switch:  # the new solver follows these particles from now on
            self._solver.activate()
            self._context.stats.invalidate_lists()
        self._apply_coefficients()

    def status(self):
        """The pressure solver at work and what its last step did: {"solver", "iterations",
        "divergence_iterations", "mean_iterations", "mean_divergence_iterations",
        "density_error"} (the average compression, a fraction: the solve's where it iterates,
        else the density pass's)."""
        out = {"solver": self.params["pressure_solver"], "iterations": 0, "divergence_iterations": 0,
               "mean_iterations": 0.0, "mean_divergence_iterations": 0.0, "density_error": self.density_error}
        return {**out, **self._solver.status()}

    def status_text(self, mean=False):
        """The status as words: 'dfsph: 3 iterations (divergence 1), density error 0.05 %', or
        with `mean`, the iterations on average per step."""
        s = self.status()
        text = s["solver"]
        if s["mean_iterations"] or s["iterations"]:
            count, div = ((f"{s['mean_iterations']:.1f}", f"{s['mean_divergence_iterations']:.1f}") if mean
                          else (str(s["iterations"]), str(s["divergence_iterations"])))
            text += f": {count} iterations{' a step' if mean else ''} (divergence {div}),"
        else:
            text += ":"
        return f"{text} density error {100.0 * s['density_error']:.2g} %"

    def coefficients(self):
        """The live coefficients as the device holds them (f32), by name: gravity and
        rest_density, and each active method's (for example 'TimeStepWCSPH.stiffness')."""
        out = self._context.physics.values()
        for method in (self._solver, *self._forces().forces):
            for name, value in method.c.values().items():
                out[f"{type(method).__name__}.{name}"] = value
        return out

    # --- time stepping ----------------------------------------------------------------
    def time_step_limits(self):
        """Dict of limit name -> seconds for the state after the last batch (the device takes the same)."""
        providers = self.stepper.limits(self._forces())
        return timestep.limits(providers, 0.5 * self.support_radius, self.max_speed, self.max_acceleration,
                               self.params["time_step_factor"])

    def step(self, count=1):
        """Take `count` adaptive time steps; returns the simulated seconds they covered."""
        return self._march(math.inf, count)

    def advance(self, seconds, max_steps=None):
        """Advance simulated time by `seconds`, the last steps stretched or split to land on
        it, or by fewer if `max_steps` run out first; returns the simulated seconds covered."""
        return self._march(seconds, math.inf if max_steps is None else max_steps)

    def _march(self, seconds, steps):
        """Batches of steps until `seconds` or `steps` run out; the nozzle pours in between,
        so a batch ends where its next row is due."""
        start, target, left = self.time, self.time + seconds, steps
        while left > 0 and target - self.time > 1e-9 * max(1.0, abs(self.time)):
            stop = target
            if self.is_pouring():
                due = self._nozzle.time_to_next_row()
                if due < 0.01 * self.dt:  # a sliver of a step away: poured with the row after it
                    due += self._nozzle.spacing / self._nozzle.speed
                stop = min(stop, self.time + due)
            taken = self._batch(int(min(left, BATCH_STEPS)), stop - self.time)
            left -= taken
            self._emit()
            if taken == 0:  # the rest is below a sliver of a step
                break
        return self.time - start

    def _batch(self, max_steps, seconds):
        """One batch on the device; returns the steps it took. Raises SimulationDiverged."""
        started, forces = self.time, self._forces()
        self.stepper.run(self._context.fluid.count, self._context.boundary.count, max_steps, min(seconds, 1e30), forces)
        clock = self.stepper.clock.read()
        taken = int(clock["steps"])
        if taken:
            self.time, self.steps = started + clock["elapsed"], self.steps + taken
            binding = int(clock["binding"])
            names = timestep.limit_names(self.stepper.limits(forces))
            self.dt, self.binding_limit = clock["dt"], "fixed" if binding == timestep.FIXED else names[binding]
            self._check(clock)
        return taken

    def _check(self, clock):
        stats = self._context.stats.read()
        self.max_speed, self.max_acceleration = stats["max_speed"], stats["max_acceleration"]
        self.max_density_ratio = stats["max_density_ratio"]
        self.density_error = stats["compression"] / max(self.particle_count, 1)
        fixed = self.params["time_step"]
        if fixed > clock["limit"] and fixed > 0 and not self._warned_fixed_step:
            print(f"warning: time_step {fixed:g} s exceeds the time-step limit {clock['limit']:.3g} s", file=sys.stderr)
            self._warned_fixed_step = True
        if stats["non_finite"] > 0 or not math.isfinite(self.max_speed):
            self._diverged("velocity", "a velocity became NaN or infinite")
        if stats["overflow"] > 0:
            self._diverged("neighbours", f"{int(stats['overflow'])} neighbours did not fit the lists "
                           f"({self._context.neighbours.max_neighbours} a particle): the water is compressed to "
                           f"{self.max_density_ratio:.2f} times the rest density")
        if self.max_density_ratio > DENSITY_RATIO_LIMIT:
            self._diverged("density", f"a particle is compressed to {self.max_density_ratio:.2f} times the rest density")
        broken = self._solver.check(stats, self.params)
        if broken is not None:
            self._diverged(*broken)

    def _diverged(self, quantity, what):
        fix = self._solver.REMEDIES[quantity]
        raise SimulationDiverged(f"simulation diverged at t = {self.time:.4f} s: {what} "
                                 f"(model {self.params['surface_tension']}); {fix}", quantity, self.time)

    # --- particles in and out ---------------------------------------------------------
    def add_particles(self, x, v=None):
        """Add fluid particles at positions x (k, 2) with velocities v; returns how many fitted."""
        x = np.asarray(x, np.float64).reshape(-1, 2)
        v = np.zeros_like(x) if v is None else np.broadcast_to(np.asarray(v, np.float64), x.shape)
        added = self._context.fluid.append(x, v, self.params["rest_density"])
        if added:
            self._context.stats.invalidate_lists()
        return added

    def free_points(self, points, clearance=0.99):
        """The points (k, 2) where new water may go: inside the domain, off every solid by half
        a spacing, and at least `clearance` spacings from every fluid particle (water placed
        inside water or a wall is compressed at once; that is how a stream poured into a
        splash blew up)."""
        points = np.asarray(points, np.float64).reshape(-1, 2)
        s, scene = self.spacing, self.scene
        w, h = scene.domain
        keep = np.all((points > 0.5 * s) & (points < np.array([w, h]) - 0.5 * s), axis=1)
        for box in scene.solids:
            keep &= ~np.all((points > np.array(box.min) - 0.5 * s) & (points < np.array(box.max) + 0.5 * s), axis=1)
        fluid = self._context.fluid
        x = fluid.x_next.to_numpy()[: fluid.count]
        if len(x) and keep.any():
            near = np.abs(x[None, :, :] - points[keep][:, None, :]).max(axis=2) < clearance * s  # a box first
            close = np.zeros(keep.sum(), bool)
            for k in np.flatnonzero(near.any(axis=1)):
                close[k] = (((x[near[k]] - points[keep][k]) ** 2).sum(axis=1) < (clearance * s) ** 2).any()
            keep[np.flatnonzero(keep)[close]] = False
        return points[keep]

    def pour(self, on):
        """Start (True) or stop (False) the stream: the scene's emitter where it has one, else
        a jet down from the top middle, at least 4 % of the domain wide."""
        if self._nozzle is None:
            w, h = self.scene.domain
            speed = JET_SPEED * self._solver.scales(self.params)["speed"][1]
            self._nozzle = Nozzle((0.5 * w, h - 2.0 * self.spacing), (0.0, -speed), max(4.0 * self.spacing, 0.04 * w),
                                  self.spacing)
        self._pouring = bool(on)

    def is_pouring(self):
        """Whether the nozzle pours now: the user's choice, else the scene's schedule."""
        if self._nozzle is None:
            return False
        if self._pouring is not None:
            return self._pouring
        e = self.scene.emitter
        return e is not None and e.start <= self.time < e.stop

    def _emit(self):
        """The rows the nozzle owes since it last poured."""
        if not self.is_pouring():
            self._poured_until = self.time
            return
        for row in self._nozzle.rows(self.time - self._poured_until):
            free = self.free_points(row)  # a row into water already there pours only its free points
            if self.add_particles(free, self._nozzle.velocity) < len(free):
                self._pouring = False  # capacity is full
                break
        self._poured_until = self.time

    # --- reading --------------------------------------------------------------------------
    @property
    def particle_count(self):
        return self._context.fluid.count

    def state(self):
        """NumPy arrays of the fluid particles in id order: x (N, 2) m, v (N, 2) m/s,
        rho (N,) kg/m^3, p (N,) Pa. rho and p are those of the last density pass."""
        return self._context.fluid.arrays()

    def view(self):
        """The live particles' fields and colour scales for drawing (see ParticleView)."""
        fluid = self._context.fluid
        return ParticleView(fluid.count, fluid.x_next, fluid.v_next, fluid.rho, fluid.p, self._solver.scales(self.params))

    @property
    def guard_hits(self):
        """How many times a particle had to be stopped at a wall face by the guard."""
        return int(self._context.guard.hits[None])
