"""The public API: a scene, laid out as particles, advanced in time.

    sim = Simulation.from_scene("dam_break", particles=4000, surface_tension="none")
    sim.advance(0.1)
    s = sim.state()   # s["x"], s["v"], s["rho"], s["p"]

Set-up runs one way, scene -> particles -> passes: `layout.py` lays the scene's water out,
`assembly.py` builds the fields and the methods named by the parameters (from
`taichi_sph/registry.py`), and core's `Stepper` runs the steps on the device. Nothing outside
this package reads the fields below: drawing gets `view()`, the window gets commands (`pour`,
`add_particles`, `set_param`).
"""

import math
import sys
from dataclasses import dataclass, replace

import numpy as np

from .. import registry
from ..boundary.loads import WallLoads
from ..boundary.sampling import solid_names
from ..config import runtime
from ..config.errors import ConfigError, SimulationDiverged
from ..config.params import CORE
from ..config.scene import Scene
from ..core import timestep
from ..core.fields import Ledger
from .assembly import Methods, build_context
from .layout import Layout
from .pouring import JET_SPEED, Pouring, check_box_room, free_points

# Steps per launch at most, so that Ctrl-C and the window get their turn.
BATCH_STEPS = 2000
SINK_RADIUS = 4.0  # spacings: a drain's reach (set_sink)
# of the domain's shorter side: the mouse's reach (set_pointer), the same size on every screen
POINTER_REACH = 0.06
POINTER_MODES = ("pull", "push")


def sink_reach(spacing, radius=None):
    """A drain's reach in m: `radius`, or SINK_RADIUS spacings where it is None."""
    return SINK_RADIUS * spacing if radius is None else float(radius)


def pointer_state(domain, centre, mode, velocity=(0.0, 0.0), radius=None):
    """(mode, centre (2,) m, velocity (2,) m/s, reach m) of the mouse's hand, checked: the
    reach is `radius`, or POINTER_REACH of the domain's shorter side."""
    if mode not in POINTER_MODES:
        raise ConfigError(f"pointer: mode {mode!r} must be one of {', '.join(POINTER_MODES)}")
    reach = POINTER_REACH * min(domain) if radius is None else float(radius)
    centre = np.asarray(centre, np.float64).reshape(2)
    velocity = np.asarray(velocity, np.float64).reshape(2)
    if not (math.isfinite(reach) and reach > 0.0 and np.isfinite([*centre, *velocity]).all()):
        raise ConfigError(f"pointer: centre {tuple(centre)}, velocity {tuple(velocity)} and "
                          f"radius {reach:g} must be finite, the radius above 0")  # fmt: skip
    return mode, centre, velocity, reach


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
    shapes: np.ndarray = None  # the moving solids and bodies (Simulation.shapes); None: none


def configured_scene(scene="bucket", quality="balanced", **overrides):
    """A scene (a name in taichi_sph/scenes, a .toml path, or a Scene) with its [params]
    checked, the speed-accuracy preset `quality` (fast, balanced, accurate) of its pressure
    solver applied to them, then the overrides (checked; None values are ignored) on top."""
    if not isinstance(scene, Scene):
        scene = Scene.load(scene)
    table = registry.PARAMETERS
    params = table.checked(scene.params, where=f"parameter in {scene.source} [params]")
    given = table.checked({name: value for name, value in overrides.items() if value is not None})
    base = {**table.defaults(), **params}
    solver = given.get("pressure_solver", base["pressure_solver"])
    preset = table.checked(table.quality(quality, {**base, "pressure_solver": solver}))
    return replace(scene, params={**params, **preset, **given})


class Simulation:
    """One run of one scene. Build with `from_scene`; `advance` moves simulated time."""

    def __init__(self, scene, arch=None):
        self.arch = runtime.init(arch)
        self.scene = scene
        table = registry.PARAMETERS
        given = table.checked(scene.params, where=f"parameter in {scene.source} [params]")
        self.params = {**table.defaults(), **given}
        self.duration = self.params["duration"]
        self.layout = Layout.of(scene, self.params)
        # every field of the run, those of methods built later too, goes back to Taichi with it
        self._trees = Ledger(self)
        with self._trees.building():
            self._context = build_context(scene, self.params, self.layout)
            self._methods = Methods(self._context, self._trees)
            names = solid_names(scene, self.params["spare_boxes"])
            self._loads = WallLoads(self._context, names)
            self.reset()

    @classmethod
    def from_scene(cls, scene="bucket", arch=None, quality="balanced", **overrides):
        """A simulation of a scene (a name in taichi_sph/scenes, a .toml path, or a Scene),
        with a speed-accuracy preset (fast, balanced, accurate) and then parameter overrides
        by the names of the parameter table (docs/parameters.md)."""
        return cls(configured_scene(scene, quality, **overrides), arch=arch)

    # --- the layout ---------------------------------------------------------------------
    @property
    def spacing(self):
        """m: the water's area per particle is spacing^2."""
        return self.layout.spacing

    @property
    def support_radius(self):
        """m: the support of the SPH kernels."""
        return self.layout.support_radius

    @property
    def mass(self):
        """kg per particle (per m of depth): rho0 times its share of the water's area."""
        return self.layout.mass

    @property
    def capacity(self):
        """The most fluid particles this run holds."""
        return self.layout.capacity

    def reset(self):
        """Back to the scene's first frame, keeping the parameters in force."""
        self.time, self.steps = 0.0, 0
        fluid, start = self._context.fluid, self.layout
        fluid.clear()
        fluid.append(start.start_x, start.start_v, self.params["rest_density"])
        self._context.guard.hits[None] = 0
        if self._context.has_moving:
            self._context.moving.reset()
        self._shapes = None  # shapes(), kept until the solids move
        self.binding_limit, self.dt = None, 0.0
        self.max_density_ratio, self.density_error = 1.0, 0.0
        self.max_speed = float(np.max(np.linalg.norm(start.start_v, axis=1), initial=0.0))
        self.max_acceleration = abs(self.params["gravity"])
        self._context.stats.restart(self.max_speed, self.max_acceleration)
        self._pouring = Pouring(self.scene, self.spacing)
        self._sink, self.drained = None, 0  # set_sink's drain, and the particles it took
        self._pointer = None  # set_pointer's (mode, centre, velocity, reach)
        self._methods.pointer.aim(None)
        self._warned_fixed_step = False
        self._solver.activate()
        self._solver.start(start.start_x, self.params)
        self._apply_coefficients()

    # --- methods and parameters -------------------------------------------------------
    @property
    def stepper(self):
        """The device-side machinery of the solver in force (core.stepper.Stepper): each
        solver has its own, with its own compiled kernels."""
        return self._methods.stepper(self.params)

    @property
    def _solver(self):
        return self.stepper.solver

    def method(self, kind):
        """The method in force of a kind ("pressure_solver" or "surface_tension"), as built
        for this run (None where the surface-tension model is "none")."""
        if kind == "pressure_solver":
            return self._solver
        if kind == "surface_tension":
            return self._methods.surface_tension(self.params)
        raise ConfigError(f"unknown kind of method '{kind}': pressure_solver or surface_tension")

    def _apply_coefficients(self):
        p = self.params
        self._context.calibrate(p)
        self.stepper.clock.calibrate(p)
        self._solver.calibrate(p)
        self._methods.forces(p).calibrate(p)

    def set_param(self, name, value):
        """Change one parameter live (the same names and checks as scene files and --set).

        Layout parameters (`ParameterTable.layout_names`: particles, capacity, packing,
        support_factor, rest_density, cohesion_range) need a new Simulation; changing them
        here raises ConfigError."""
        value = registry.PARAMETERS.coerce(name, value)
        if name in registry.PARAMETERS.layout_names() and value != self.params[name]:
            raise ConfigError(
                f"{name} changes the particle layout: build a new Simulation to change it"
            )
        switch = name == "pressure_solver" and value != self.params[name]
        self.params[name] = value
        if name == "duration":
            self.duration = value
        if switch:  # the new solver follows these particles from now on
            self._solver.activate()
            self._context.stats.invalidate_lists()
        self._apply_coefficients()

    def tunable_params(self):
        """The parameters the window tunes live now, in the table's order: the core ones and
        those of the methods in force that declare how a key press changes them."""
        owned = {name for method in self._methods.in_force(self.params) for name in method.PARAMS}
        return tuple(
            name
            for name, spec in registry.PARAMETERS.items()
            if spec.tune is not None and (name in CORE or name in owned)
        )

    def status(self):
        """The pressure solver at work and what its last step did: {"solver", "iterations",
        "divergence_iterations", "mean_iterations", "mean_divergence_iterations",
        "density_error"} (the average compression reached, a fraction: the solve's where it
        iterates, else the density pass's)."""
        out = {
            "solver": self.params["pressure_solver"],
            "iterations": 0,
            "divergence_iterations": 0,
            "mean_iterations": 0.0,
            "mean_divergence_iterations": 0.0,
            "density_error": self.density_error,
        }
        return {**out, **self._solver.status()}

    def status_text(self, mean=False):
        """The status as words: 'dfsph: 3 iterations (divergence 1), density error 0.05 %', or
        with `mean`, the iterations on average per step."""
        s = self.status()
        text = s["solver"]
        if s["mean_iterations"] or s["iterations"]:
            if mean:
                count, div = f"{s['mean_iterations']:.1f}", f"{s['mean_divergence_iterations']:.1f}"
            else:
                count, div = str(s["iterations"]), str(s["divergence_iterations"])
            text += f": {count} iterations{' a step' if mean else ''} (divergence {div}),"
        else:
            text += ":"
        return f"{text} density error {100.0 * s['density_error']:.2g} %"

    def coefficients(self):
        """The live coefficients as the device holds them (f32), by name: gravity and
        rest_density, and each active method's (for example 'TimeStepWCSPH.stiffness')."""
        out = self._context.physics.values()
        for method in self._methods.in_force(self.params):
            for name, value in method.c.values().items():
                out[f"{type(method).__name__}.{name}"] = value
        return out

    # --- time stepping ----------------------------------------------------------------
    def time_step_limits(self):
        """Dict of limit name -> seconds for the state after the last batch (the device takes
        the same)."""
        providers = self.stepper.limits(self._methods.forces(self.params))
        return timestep.limits(
            providers,
            0.5 * self.support_radius,
            self.max_speed,
            self.max_acceleration,
            self.params["time_step_factor"],
        )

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
                stop = min(stop, self.time + self._pouring.next_row_due(self.time, self.dt))
            taken = self._batch(int(min(left, BATCH_STEPS)), stop - self.time)
            left -= taken
            self._emit()
            self._drain()
            if taken == 0:  # the rest is below a sliver of a step
                break
        return self.time - start

    def _batch(self, max_steps, seconds):
        """One batch on the device; returns the steps it took. Raises SimulationDiverged."""
        started, forces = self.time, self._methods.forces(self.params)
        fluid, boundary = self._context.fluid, self._context.boundary
        seconds = min(seconds, 1e30)
        self.stepper.run(fluid.count, boundary.count, max_steps, seconds, self.time, forces)
        self._shapes = None
        clock = self.stepper.clock.read()
        taken = int(clock["steps"])
        if taken:
            self.time, self.steps = started + clock["elapsed"], self.steps + taken
            binding = int(clock["binding"])
            names = timestep.limit_names(self.stepper.limits(forces))
            self.dt = clock["dt"]
            self.binding_limit = "fixed" if binding == timestep.FIXED else names[binding]
            self._check(clock)
        return taken

    def _check(self, clock):
        stats = self._context.stats.read()
        self.max_speed, self.max_acceleration = stats["max_speed"], stats["max_acceleration"]
        self.max_density_ratio = stats["max_density_ratio"]
        self.density_error = stats["compression"] / max(self.particle_count, 1)
        fixed = self.params["time_step"]
        if fixed > clock["limit"] and fixed > 0 and not self._warned_fixed_step:
            print(
                f"warning: time_step {fixed:g} s exceeds the time-step limit "
                f"{clock['limit']:.3g} s",
                file=sys.stderr,
            )
            self._warned_fixed_step = True
        broken = self.stepper.broken_rule(stats, self.params, clock["limit"])
        if broken is not None:
            quantity, what = broken
            if quantity == "density":
                what += f" {self._densest_place()}"
            fix = self._solver.REMEDIES[quantity]
            raise SimulationDiverged(
                f"simulation diverged at t = {self.time:.4f} s: {what} "
                f"(model {self.params['surface_tension']}); {fix}",
                quantity,
                self.time,
            )

    def _densest_place(self):
        """Where the densest particle of the last density pass was, as words for a divergence
        message: 'at (0.412, 0.118) m, 14 particles within a support'."""
        densest = self._context.fluid.densest(self.support_radius)
        if densest is None:
            return ""
        (x, y), near = densest
        return f"at ({x:.3f}, {y:.3f}) m, {near} particles within a support"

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
        inside water or a wall is compressed at once)."""
        fluid = self._context.fluid
        x = fluid.x_next.to_numpy()[: fluid.count]
        return free_points(points, x, self.scene, self.spacing, clearance, self.shapes())

    def pour(self, on):
        """Start (True) or stop (False) the stream: the scene's emitter where it has one, else
        a jet down from the top middle, at least 4 % of the domain wide."""
        self._pouring.start_jet(JET_SPEED * self._solver.scales(self.params)["speed"][1])
        self._pouring.choice = bool(on)

    def is_pouring(self):
        """Whether the nozzle pours now: the user's choice, else the scene's schedule."""
        return self._pouring.is_on(self.time)

    def _emit(self):
        """The rows the nozzle owes since it last poured; a full capacity stops the stream."""
        for row in self._pouring.rows(self.time):
            free = self.free_points(row)
            if self.add_particles(free, self._pouring.nozzle.velocity) < len(free):
                self._pouring.choice = False  # capacity is full
                break

    def set_sink(self, centre, radius=None):
        """A drain at `centre` (m): after each batch of steps the water within `radius` (m;
        SINK_RADIUS spacings by default) of it is taken out, so the count falls and the
        capacity frees up for the stream; None takes it away (so does `reset`)."""
        if centre is None:
            self._sink = None
            return
        reach = sink_reach(self.spacing, radius)
        centre = np.asarray(centre, np.float64).reshape(2)
        if not (math.isfinite(reach) and reach > 0.0 and np.isfinite(centre).all()):
            raise ConfigError(f"sink: centre {tuple(centre)} and radius {reach:g} must be finite, "
                              "the radius above 0")  # fmt: skip
        self._sink = (centre, reach)

    def sink(self):
        """(centre (2,) m, radius m) of the drain, or None."""
        return self._sink

    def set_pointer(self, centre, mode="pull", velocity=(0.0, 0.0), radius=None):
        """The mouse's hand (forces/pointer.py): from the next step on, the water within
        `radius` (m; POINTER_REACH of the domain's shorter side by default) of `centre` (m) is
        pulled along with the pointer moving at `velocity` (m/s) and towards it ("pull"), or
        pushed away from it ("push"), with a bounded force; None takes it away (so does
        `reset`)."""
        if centre is None:
            self._pointer = None
            self._methods.pointer.aim(None)
            return
        self._pointer = pointer_state(self.scene.domain, centre, mode, velocity, radius)
        self._methods.pointer.aim(*self._pointer)

    def pointer(self):
        """(mode, centre (2,) m, velocity (2,) m/s, radius m) of the mouse's hand, or None."""
        return self._pointer

    def _drain(self):
        """The sink takes out the water within its reach; returns how many went."""
        if self._sink is None:
            return 0
        fluid = self._context.fluid
        centre, reach = self._sink
        x = fluid.x_next.to_numpy()[: fluid.count]
        gone = fluid.remove(np.hypot(*(x - centre).T) >= reach)
        if gone:
            self._context.stats.invalidate_lists()  # the indices moved
            self.drained += gone
        return gone

    # --- reading --------------------------------------------------------------------------
    @property
    def particle_count(self):
        return self._context.fluid.count

    def wall_forces(self):
        """The water's force on each solid now, {name: (Fx, Fy)} in N per m of depth, in scene
        order: "floor", "left wall", "right wall", "ceiling" where the domain is walled, then
        "solid 1", "solid 2"... as the scene lists them (boundary/loads.py), then "body 1"...:
        pressure and friction, from the last step's pressures (a body's as its last step
        summed it, boundary/moving.py)."""
        forces = self._methods.forces(self.params)
        out = self._loads.forces(self._context.fluid.count, self.dt, self._solver, forces)
        if self._context.has_moving:  # a body's: what it took in its last step, before it moved
            out.update(self._context.moving.loads())
            dropped = self.params["spare_boxes"] - self._context.moving.spares_left()
            out = {name: out[name] for name in solid_names(self.scene, dropped)}
        return out

    def bodies(self):
        """The rigid bodies now, in scene order: a dict each with "x" (its centre of mass, m,
        shape (2,)), "angle" (rad, anticlockwise from the scene's), "v" (m/s, shape (2,)) and
        "omega" (rad/s)."""
        return self._context.moving.bodies() if self._context.has_moving else []

    def shapes(self):
        """The moving solids and bodies where they are now, (k, 7) rows of (kind: 0 a box, 1 a
        disc; centre x, y in m; angle in rad; half width, half height in m (a disc: radius
        twice); 1 for a body, 0 for a moving solid), for drawing and placing water."""
        if not self._context.has_moving:
            return np.zeros((0, 7))
        if self._shapes is None:  # read from the device once a batch: the emitter asks a row
            self._shapes = self._context.moving.shapes()
        return self._shapes.copy()

    def drop_box(self, centre):
        """Drop one of the run's spare boxes (`spare_boxes`, sampling.py's SPARE_BOX spacings
        of SPARE_DENSITY) with its centre at `centre` (m), level and at rest; from then on it is
        the next body of `bodies()`. NoRoom (config/errors.py), a line that says why, where none
        is left or it would overlap water, a solid or a body."""
        moving = self._context.moving if self._context.has_moving else None
        half = None if moving is None else moving.spare_half()
        left = 0 if moving is None else moving.spares_left()
        check_box_room(self.free_points, centre, half, self.spacing, left)
        moving.drop_box(centre)
        self._shapes = None

    def spare_boxes(self):
        """(how many spare boxes drop_box can still drop, a box's half extents in m or None)."""
        if not self._context.has_moving:
            return 0, None
        return self._context.moving.spares_left(), self._context.moving.spare_half()

    def tilt(self, direction):
        """The tilt keys: the scene's [[motion]] groups turn at their key_rate, anticlockwise
        for direction 1, clockwise for -1, and stop for 0 (within their limits)."""
        if self._context.has_moving:
            self._context.moving.set_tilt(direction)

    def state(self):
        """NumPy arrays of the fluid particles in id order: x (N, 2) m, v (N, 2) m/s,
        rho (N,) kg/m^3, p (N,) Pa. rho and p are those of the last density pass."""
        return self._context.fluid.arrays()

    def view(self):
        """The live particles' fields and colour scales for drawing (see ParticleView)."""
        fluid = self._context.fluid
        scales = self._solver.scales(self.params)
        return ParticleView(
            fluid.count, fluid.x_next, fluid.v_next, fluid.rho, fluid.p, scales, self.shapes()
        )

    @property
    def guard_hits(self):
        """How many times a particle had to be stopped at a wall face by the guard."""
        return int(self._context.guard.hits[None])
