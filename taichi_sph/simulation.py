"""The public API: a scene, laid out as particles, advanced in time.

    sim = Simulation.from_scene("dam_break", particles=4000, surface_tension="none")
    sim.advance(0.1)
    s = sim.state()   # s["x"], s["v"], s["rho"], s["p"]
"""

import math
import sys

import numpy as np

from . import reference, runtime, surface_tension as st, timestep
from .boundaries import WallGuard, hexagonal_lattice, lattice, sample_boundaries, wall_band
from .emitter import Nozzle
from .errors import ConfigError, SimulationDiverged
from .grid import NeighbourGrid
from .kernels import SmoothingKernels
from .params import DEFAULTS, coerce
from .particles import BoundaryParticles, FluidParticles
from .scene import Scene
from .solver import DENSITY_RATIO_LIMIT, WCSPHSolver
from .timestep import LIMITS

# Parameters that change the particle layout: they take effect at the next reset().
LAYOUT_PARAMS = ("particles", "capacity", "packing", "support_factor", "rest_density")
# Neighbour lists reach this fraction of the support radius further (measured, README).
SKIN_FACTOR = 0.25
# Steps per launch at most, so that Ctrl-C and the window get their turn.
BATCH_STEPS = 2000


class Simulation:
    """One run of one scene. Build with `from_scene`; `advance` moves simulated time."""

    def __init__(self, scene, arch=None):
        self.arch = runtime.init(arch)
        self.scene = scene
        self.params = {**DEFAULTS, **scene.params}
        self.duration = self.params["duration"]
        self._calibrate()
        self._initial = self._fluid_lattice()
        self.capacity = self.params["capacity"] or self._automatic_capacity(len(self._initial[0]))
        if self.capacity < len(self._initial[0]):
            raise ConfigError(f"capacity = {self.capacity} is below the scene's {len(self._initial[0])} starting particles")
        self._build_fields()
        self.reset()

    def _calibrate(self):
        """Spacing from the particle count; particle mass and gradient scale from the lattice."""
        p, scene = self.params, self.scene
        area = scene.fluid_area(self.duration)
        if area <= 0:
            raise ConfigError(f"scene {scene.name} has no water by t = {self.duration:g} s (its emitter starts later)")
        self.spacing = math.sqrt(area / p["particles"])
        self.support_radius = p["support_factor"] * self.spacing
        # density by eq. 5 with the spiky kernel of eq. 9 (see solver.py); mass calibrated so
        # that a lattice at rest starts at the rest density
        packing = p["packing"]
        self.mass = p["rest_density"] / reference.lattice_sum(reference.spiky, self.spacing, self.support_radius, packing)
        self.gradient_scale = 1.0 / reference.gradient_normalisation(
            reference.spiky_gradient, self.spacing, self.support_radius, self.mass / p["rest_density"], packing)

    def _build_fields(self):
        """Taichi fields, grids and passes for this layout."""
        scene = self.scene
        walls_x, walls_volume = sample_boundaries(scene.domain, scene.walls, scene.solids, self.spacing, self.support_radius)
        band = wall_band(self.spacing, self.support_radius) if scene.walls else 0.0
        w, h = scene.domain
        skin = SKIN_FACTOR * self.support_radius
        self.kernels = SmoothingKernels(self.support_radius)
        self.fluid = FluidParticles(self.capacity)
        self.boundary = BoundaryParticles(walls_x, walls_volume * self.mass / self.spacing**2)
        fluid_grid = NeighbourGrid((0.0, 0.0), (w, h), self.support_radius + skin, self.capacity)
        boundary_grid = NeighbourGrid((-band, -band), (w + 2 * band, h + 2 * band), self.support_radius, self.boundary.count)
        self.boundary.sort_into(boundary_grid)
        self.guard = WallGuard(scene.domain, scene.solids)
        self.solver = WCSPHSolver(self.fluid, self.boundary, fluid_grid, boundary_grid, self.kernels, self.guard,
                                  self.mass, self.gradient_scale, skin)

    @classmethod
    def from_scene(cls, scene="bucket", arch=None, quality="balanced", **overrides):
        """A simulation of a scene (a name in assets/scenes, a .toml path, or a Scene), with
        a speed-accuracy preset (fast, balanced, accurate) and then parameter overrides by
        the names in params.PARAMS."""
        if not isinstance(scene, Scene):
            scene = Scene.load(scene)
        return cls(scene.with_quality(quality).with_params(**overrides), arch=arch)

    # --- set-up -----------------------------------------------------------------------
    def _fluid_lattice(self):
        xs, vs = [], []
        for box, velocity in self.scene.fluid:
            if self.params["packing"] == "hexagonal":
                x = hexagonal_lattice(box.min, box.max, self.spacing)
            else:
                x, _ = lattice(box.min, box.max, self.spacing)
            xs.append(x)
            vs.append(np.tile(velocity, (len(x), 1)))
        if not xs:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.concatenate(xs), np.concatenate(vs)

    def _automatic_capacity(self, initial):
        emitted = 0
        if self.scene.emitter is not None:
            emitted = self.params["particles"] - initial
        return max(1, int(1.1 * (initial + max(0, emitted)) + 64))

    def reset(self):
        """Back to the scene's first frame, keeping the parameters in force."""
        self.time, self.steps = 0.0, 0
        self.fluid.clear()
        self.fluid.append(*self._initial, self.params["rest_density"])
        self.guard.hits[None] = 0
        self.binding_limit, self.dt = None, 0.0
        self.max_density_ratio = 1.0
        self.max_speed = float(np.max(np.linalg.norm(self._initial[1], axis=1), initial=0.0))
        self.max_acceleration = abs(self.params["gravity"])
        self.solver.stats.restart(self.max_speed, self.max_acceleration)
        e = self.scene.emitter
        self.nozzle = Nozzle(e.position, e.velocity, e.width, self.spacing) if e is not None else None
        self.pouring = None  # None: the scene's emitter schedule; True or False: the user's choice
        self._poured_until = 0.0
        self._warned_fixed_step = False
        self._apply_coefficients()

    def _apply_coefficients(self):
        p, c = self.params, self.solver.c
        self.model = st.MODEL_IDS[p["surface_tension"]]
        c.rest_density[None] = p["rest_density"]
        c.stiffness[None] = p["rest_density"] * p["sound_speed"] ** 2 / 7.0  # eq. 8: B = rho0 c^2 / 7
        c.dynamic_viscosity[None] = p["viscosity"] * p["rest_density"]
        c.cohesion[None] = st.cohesion_coefficient(self.model, p["sigma"], self.mass / self.spacing**2, self.spacing,
                                                   self.support_radius)
        c.sigma[None] = p["sigma"]
        c.normal_threshold[None] = p["normal_threshold"] / self.support_radius
        c.gravity[None] = p["gravity"]
        c.artificial_viscosity[None] = p["alpha"] * 0.5 * self.support_radius * p["sound_speed"]  # alpha h c
        c.sound_speed[None] = p["sound_speed"]
        c.kinematic_viscosity[None] = p["viscosity"]
        c.time_step_factor[None] = p["time_step_factor"]
        c.fixed_time_step[None] = p["time_step"]

    def set_param(self, name, value):
        """Change one parameter live (the same names and checks as scene files and --set).

        Layout parameters (particles, capacity, support_factor, rest_density) need a new
        Simulation; changing them here raises ConfigError."""
        value = coerce(name, value)
        if name in LAYOUT_PARAMS and value != self.params[name]:
            raise ConfigError(f"{name} changes the particle layout: build a new Simulation to change it")
        self.params[name] = value
        if name == "duration":
            self.duration = value
        self._apply_coefficients()

    # --- time stepping ----------------------------------------------------------------
    def time_step_limits(self):
        """Dict of limit name -> seconds for the current state (the device takes the same)."""
        p = self.params
        return timestep.limits(0.5 * self.support_radius, p["sound_speed"], self.max_speed, p["viscosity"],
                               self.max_acceleration, p["rest_density"], p["sigma"], self.model != st.NONE,
                               p["time_step_factor"])

    def step(self, count=1):
        """Take `count` adaptive time steps; returns the simulated seconds they covered."""
        return self._march(math.inf, count)

    def advance(self, seconds):
        """Advance simulated time by `seconds`, the last steps stretched or split to land on it."""
        return self._march(seconds, math.inf)

    def _march(self, seconds, steps):
        """Batches of steps until `seconds` or `steps` run out; the nozzle pours in between,
        so a batch ends where its next row is due."""
        start, target, left = self.time, self.time + seconds, steps
        while left > 0 and target - self.time > 1e-9 * max(1.0, abs(self.time)):
            stop = target
            if self.is_pouring():
                due = self.nozzle.time_to_next_row()
                if due < 0.01 * self.dt:  # a sliver of a step away: poured with the row after it
                    due += self.nozzle.spacing / self.nozzle.speed
                stop = min(stop, self.time + due)
            taken = self._batch(int(min(left, BATCH_STEPS)), stop - self.time)
            left -= taken
            self._emit()
            if taken == 0:  # the rest is below a sliver of a step
                break
        return self.time - start

    def _batch(self, max_steps, seconds):
        """One batch on the device; returns the steps it took. Raises SimulationDiverged."""
        started = self.time
        self.solver.run(self.fluid.count, self.boundary.count, max_steps, min(seconds, 1e30), self.model,
                        self.params["gravity"] != 0.0)
        clock = self.solver.clock.read()
        taken = int(clock["steps"])
        if taken:
            self.time, self.steps = started + clock["elapsed"], self.steps + taken
            self.dt, self.binding_limit = clock["dt"], LIMITS[int(clock["binding"])]
            self._check(clock)
        return taken

    def _check(self, clock):
        stats = self.solver.stats.read()
        self.max_speed, self.max_acceleration = stats["max_speed"], stats["max_acceleration"]
        self.max_density_ratio = stats["max_density_ratio"]
        fixed = self.params["time_step"]
        if fixed > clock["limit"] and fixed > 0 and not self._warned_fixed_step:
            print(f"warning: time_step {fixed:g} s exceeds the time-step limit {clock['limit']:.3g} s", file=sys.stderr)
            self._warned_fixed_step = True
        if stats["non_finite"] > 0 or not math.isfinite(self.max_speed):
            self._diverged("velocity", "a velocity became NaN or infinite",
                           "lower time_step_factor or raise sound_speed")
        if self.max_density_ratio > DENSITY_RATIO_LIMIT or stats["overflow"] > 0:
            self._diverged("density", f"a particle is compressed to {self.max_density_ratio:.2f} times the rest density",
                           "raise sound_speed or lower time_step_factor")
        if self.max_speed > self.params["sound_speed"]:
            self._diverged("speed", f"a particle moves at {self.max_speed:.3g} m/s, faster than sound_speed "
                           f"{self.params['sound_speed']:g} m/s", "raise sound_speed or lower time_step_factor")

    def _diverged(self, quantity, what, fix):
        raise SimulationDiverged(f"simulation diverged at t = {self.time:.4f} s: {what} "
                                 f"(model {self.params['surface_tension']}); {fix}", quantity, self.time)

    # --- particles in and out ---------------------------------------------------------
    def add_particles(self, x, v=None):
        """Add fluid particles at positions x (k, 2) with velocities v; returns how many fitted."""
        x = np.asarray(x, np.float64).reshape(-1, 2)
        v = np.zeros_like(x) if v is None else np.broadcast_to(np.asarray(v, np.float64), x.shape)
        added = self.fluid.append(x, v, self.params["rest_density"])
        if added:
            self.solver.stats.invalidate_lists()
        return added

    def is_pouring(self):
        """Whether the nozzle pours now: the user's choice, else the scene's schedule."""
        if self.nozzle is None:
            return False
        if self.pouring is not None:
            return self.pouring
        e = self.scene.emitter
        return e is not None and e.start <= self.time < e.stop

    def _emit(self):
        """The rows the nozzle owes since it last poured."""
        if not self.is_pouring():
            self._poured_until = self.time
            return
        for row in self.nozzle.rows(self.time - self._poured_until):
            if self.add_particles(row, self.nozzle.velocity) < len(row):
                self.pouring = False  # capacity is full
                break
        self._poured_until = self.time

    @property
    def particle_count(self):
        return self.fluid.count

    def state(self):
        """NumPy arrays of the fluid particles in id order: x (N, 2) m, v (N, 2) m/s,
        rho (N,) kg/m^3, p (N,) Pa. rho and p are those of the last density pass."""
        return self.fluid.arrays()

    @property
    def guard_hits(self):
        """How many times a particle had to be stopped at a wall face by the guard."""
        return int(self.guard.hits[None])
