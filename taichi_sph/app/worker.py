"""The window's simulation in a process of its own, so that the steps run on one core while
the window draws and presents on the other (a Taichi kernel holds the GIL, so threads could
not overlap them), and a first switch to a model or solver compiles there while the picture
goes on.

`RemoteSimulation` stands in for a `Simulation` in the window. The worker takes calls in
order. The controller's commands (`set_param`, `pour`, `add_particles`, `reset`) are sent
without waiting, checked here first, so a key never waits for a compile; `free_points` is
answered here from the last snapshot and the water added since. A frame's `advance(seconds)`
is pipelined: it takes the last frame's advance if that has finished and starts the next, so
the worker steps frame k while the window draws frame k - 1 (one frame behind). The worker
publishes the particles into shared memory after each call; `view()` uploads them into the
window's own fields when the worker is idle.
"""

import multiprocessing
import time
import traceback
from multiprocessing import shared_memory

import numpy as np
import taichi as ti

from .. import registry
from ..config import errors, runtime
from ..config.errors import ConfigError, NoRoom, SimulationDiverged, SPHError
from ..core.fields import Fields, Ledger
from ..simulation import ParticleView
from ..simulation.pouring import check_box_room, free_points
from ..simulation.simulation import pointer_state, sink_reach

# what an advance reports back, besides the particles (Simulation's own attributes)
FIELDS = ("x", "v", "rho", "p")  # the particles' arrays in the shared block, in its order
MIRRORED = ("time", "steps", "dt", "binding_limit", "particle_count", "max_speed", "drained")
# calls the worker takes without an answer: sent every frame while a button is held, an owed
# answer would hold back the window's upload of the particles (which waits for an idle worker)
UNANSWERED = ("set_pointer",)
STARTUP_SECONDS = 600.0  # the worker builds its Simulation (compiles) before it answers


class WorkerError(SPHError):
    """The simulation's process failed or ended: the message says why."""


def _arrays(memory, capacity):
    """x (capacity, 2), v (capacity, 2), rho, p (capacity,) f32 views of the shared block."""
    views, offset = {}, 0
    for name, shape in zip(FIELDS, ((capacity, 2), (capacity, 2), (capacity,), (capacity,))):
        size = int(np.prod(shape)) * 4
        views[name] = np.ndarray(shape, np.float32, buffer=memory.buf, offset=offset)
        offset += size
    return views


def _block_size(capacity):
    return max(1, capacity) * 6 * 4


def _serve(connection, scene, arch):
    """The worker's loop: build the Simulation, then answer calls until told to stop."""
    from ..simulation import Simulation

    memory = None
    try:
        try:
            sim = Simulation(scene, arch=arch)
        except SPHError as err:
            connection.send(("error", (type(err).__name__, str(err), None)))
            return
        capacity = max(1, sim.capacity)
        memory = shared_memory.SharedMemory(create=True, size=_block_size(capacity))
        arrays = _arrays(memory, capacity)
        _publish(sim, arrays)
        connection.send(("ready", _facts(sim, memory.name)))
        while True:
            name, args = connection.recv()
            if name == "stop":
                break
            if name in UNANSWERED:  # checked in the window already; nothing to publish
                getattr(sim, name)(*args)
                continue
            try:
                if name == "advance":
                    sim.advance(*args)
                    result = None
                else:
                    try:
                        result = getattr(sim, name)(*args)
                    except NoRoom as err:  # the water moved in since the window's check
                        result = str(err)
                _publish(sim, arrays)
                connection.send(("ok", (result, _mirror(sim))))
            except SimulationDiverged as err:
                _publish(sim, arrays)
                connection.send(("diverged", (str(err), err.quantity, err.time, _mirror(sim))))
            except SPHError as err:
                connection.send(("error", (type(err).__name__, str(err), _mirror(sim))))
    except (EOFError, KeyboardInterrupt):
        pass
    except Exception:  # noqa: BLE001 (the window says what went wrong, then ends)
        connection.send(("failed", traceback.format_exc()))
    finally:
        if memory is not None:
            memory.close()
            memory.unlink()


def _facts(sim, memory_name):
    """What the window needs once: the layout, the scene, the shared block's name."""
    return {"spacing": sim.spacing, "capacity": sim.capacity, "scene": sim.scene,
            "support_radius": sim.support_radius, "mass": sim.mass, "arch": sim.arch,
            "duration": sim.duration, "memory": memory_name, **_mirror(sim)}  # fmt: skip


def _mirror(sim):
    """The state the window shows, after each call."""
    out = {name: getattr(sim, name) for name in MIRRORED}
    out.update(params=dict(sim.params), status=sim.status(), pouring=sim.is_pouring(),
               wall_forces=sim.wall_forces(), bodies=sim.bodies(), shapes=sim.shapes(),
               spare_boxes=sim.spare_boxes(),
               tunable=sim.tunable_params(), scales=sim.view().scales)  # fmt: skip
    return out


def _publish(sim, arrays):
    """The live particles as drawing reads them (`Simulation.view`), in one pass (four
    to_numpy calls took 2.3 ms a frame at 1,500 particles, a tenth of the worker's time)."""
    view = sim.view()
    _copy_out(view.count, view.x, view.v, view.rho, view.p, *(arrays[k] for k in FIELDS))


@ti.kernel
def _copy_out(n: ti.i32, x: ti.template(), v: ti.template(), rho: ti.template(),
              p: ti.template(), x_out: ti.types.ndarray(), v_out: ti.types.ndarray(),
              rho_out: ti.types.ndarray(), p_out: ti.types.ndarray()):  # fmt: skip
    for i in range(n):
        for d in ti.static(range(2)):
            x_out[i, d], v_out[i, d] = x[i][d], v[i][d]
        rho_out[i], p_out[i] = rho[i], p[i]


@ti.kernel
def _copy_in(n: ti.i32, x_in: ti.types.ndarray(), v_in: ti.types.ndarray(),
             rho_in: ti.types.ndarray(), p_in: ti.types.ndarray(), x: ti.template(),
             v: ti.template(), rho: ti.template(), p: ti.template()):  # fmt: skip
    for i in range(n):
        x[i] = ti.Vector([x_in[i, 0], x_in[i, 1]])
        v[i] = ti.Vector([v_in[i, 0], v_in[i, 1]])
        rho[i], p[i] = rho_in[i], p_in[i]


class RemoteSimulation:
    """A Simulation of `scene` running in a worker process, seen through the calls the window
    makes. Close it (`close`, or a `with` block) to end the worker."""

    def __init__(self, scene, arch=None):
        runtime.init(arch)  # the window's own Taichi, for drawing
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: its own Taichi
        self._connection, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, scene, arch), daemon=True)
        self._process.start()
        child.close()
        kind, facts = self._receive(STARTUP_SECONDS)
        if kind != "ready":
            self._process.join(10.0)
            self._connection.close()
            self._raise(kind, facts)
        self.scene, self.spacing, self.capacity = (
            facts["scene"],
            facts["spacing"],
            facts["capacity"],
        )
        self.support_radius, self.mass = facts["support_radius"], facts["mass"]
        self.arch, self.duration = facts["arch"], facts["duration"]
        self._memory = shared_memory.SharedMemory(name=facts["memory"])
        self._arrays = _arrays(self._memory, max(1, self.capacity))
        size = max(1, self.capacity)
        self._trees = Ledger(self)  # the copies' fields go back to Taichi with this object
        with self._trees.building(), Fields() as fields:
            self._fields = {name: fields.vector(2, ti.f32, size) for name in ("x", "v")}
            self._fields.update({name: fields.scalar(ti.f32, size) for name in ("rho", "p")})
        self._replies = []  # what the worker owes, oldest first: "advance" or "command"
        self._added = []  # positions added since the last snapshot (the worker's next one has them)
        self.requested_at = -float("inf")  # perf_counter() up to which advances cover wall time
        self._boxes_owed = 0  # drop_box calls the worker has not answered yet
        self._sink = None  # set_sink's drain, as sent
        self._pointer = None  # set_pointer's hand, as sent
        self._apply(facts)
        self._upload()

    # --- the worker's answers ----------------------------------------------------------
    def _receive(self, timeout=None):
        if timeout is not None and not self._connection.poll(timeout):
            raise WorkerError(f"the simulation's process did not answer in {timeout:g} s")
        try:
            return self._connection.recv()
        except EOFError:
            raise WorkerError("the simulation's process ended") from None

    def _raise(self, kind, payload):
        if kind == "failed":
            raise WorkerError(f"the simulation's process failed:\n{payload}")
        if kind == "error":
            name, message, mirror = payload
            if mirror is not None:
                self._apply(mirror)
            raise getattr(errors, name, SPHError)(message)
        raise WorkerError(f"unexpected answer from the simulation's process: {kind}")

    def _settle(self, kind, payload):
        """Take an answer: the mirrored state, and the error it carries, if any."""
        if kind == "ok":
            result, mirror = payload
            self._apply(mirror)
            return result
        if kind == "diverged":
            message, quantity, time, mirror = payload
            self._apply(mirror)
            raise SimulationDiverged(message, quantity, time)
        return self._raise(kind, payload)

    def _apply(self, mirror):
        for name in MIRRORED:
            setattr(self, name, mirror[name])
        self.params, self._status, self._pouring = (
            mirror["params"],
            mirror["status"],
            mirror["pouring"],
        )
        self._tunable, self._scales = tuple(mirror["tunable"]), mirror["scales"]
        self._wall_forces = mirror["wall_forces"]
        self._bodies, self._shapes = mirror["bodies"], mirror["shapes"]
        self._spare_boxes = mirror["spare_boxes"]

    def _take(self, block):
        """Take the answers that have come (all that are owed, with `block`), oldest first,
        and the particles they left; returns (the last one's result, the simulated seconds
        the advances among them covered)."""
        result, advanced = None, 0.0
        try:
            while self._replies and (block or self._connection.poll()):
                kind, before = self._replies.pop(0), self.time
                result = self._settle(*self._receive())
                if kind == "advance":
                    advanced += self.time - before
                self._boxes_owed -= kind == "box"
        finally:
            if not self._replies:  # the shared block is the worker's latest, and it is idle
                self._upload()
                self._added = []
        return result, advanced

    def _post(self, name, *args, kind="command"):
        """Send a call without waiting: the worker takes calls in order (and answers them,
        but the UNANSWERED)."""
        self._connection.send((name, args))
        if name not in UNANSWERED:
            self._replies.append(kind)

    def _call(self, name, *args):
        """A call whose answer the caller needs: waits for everything owed before it."""
        self._post(name, *args)
        return self._take(block=True)[0]

    # --- time -----------------------------------------------------------------------------
    def advance(self, seconds, max_steps=None):
        """With `max_steps`, as Simulation.advance. Without (a window frame): take what the
        worker has finished and, where no advance is owed any more, start one of `seconds`;
        return the simulated seconds taken (0 while the worker is busy, compiling say)."""
        if max_steps is not None:
            self._post("advance", seconds, max_steps, kind="advance")
            return self._take(block=True)[1]
        advanced = self._take(block=False)[1]
        if "advance" not in self._replies:
            self._post("advance", seconds, kind="advance")
            # the wall time the advance covers runs from where the last one's ended, not from
            # now (the frame's upload since would be lost: 3 % of real time, measured), and
            # no debt beyond one advance is kept (after a compile, no fast-forward)
            now = time.perf_counter()
            self.requested_at = min(now, max(self.requested_at + seconds, now - seconds))
        return advanced

    @property
    def busy(self):
        """Whether the worker still owes the answer to an advance (none has come yet)."""
        return "advance" in self._replies and not self._connection.poll()

    def step(self, count=1):
        start = self.time
        self._call("step", count)
        return self.time - start

    # --- commands: sent without waiting, checked here first ----------------------------
    def set_param(self, name, value):
        """As Simulation.set_param; checked here, so that a bad value is refused at once."""
        value = registry.PARAMETERS.coerce(name, value)
        if name in registry.PARAMETERS.layout_names() and value != self.params[name]:
            raise ConfigError(
                f"{name} changes the particle layout: build a new Simulation to change it"
            )
        self.params = {**self.params, name: value}  # shown at once; the worker's comes after
        self._post("set_param", name, value)

    def pour(self, on):
        self._pouring = bool(on)
        self._post("pour", bool(on))

    def add_particles(self, x, v=None):
        """Adds as many as the capacity holds (counted here, with those still on their way)."""
        x = np.asarray(x, np.float64).reshape(-1, 2)
        owed = sum(len(a) for a in self._added)
        fitted = max(0, min(len(x), self.capacity - self.particle_count - owed))
        if fitted:
            self._added.append(x[:fitted])
            self._post("add_particles", x[:fitted], None if v is None else np.asarray(v))
        return fitted

    def free_points(self, points, clearance=0.99):
        """As Simulation.free_points, from the last snapshot and the particles added since."""
        x = np.concatenate([self._arrays["x"][: self.particle_count], *self._added])
        return free_points(points, x, self.scene, self.spacing, clearance, self._shapes)

    def reset(self):
        self._added, self._sink, self._pointer = [], None, None
        self._post("reset")

    def tilt(self, direction):
        self._post("tilt", int(direction))

    def set_sink(self, centre, radius=None):
        """As Simulation.set_sink, remembered here for drawing and sent without waiting."""
        if centre is None:
            self._sink = None
        else:
            reach = sink_reach(self.spacing, radius)
            self._sink = (np.asarray(centre, np.float64).reshape(2), reach)
        self._post("set_sink", None if centre is None else tuple(map(float, centre)), radius)

    def sink(self):
        return self._sink

    def set_pointer(self, centre, mode="pull", velocity=(0.0, 0.0), radius=None):
        """As Simulation.set_pointer, checked and remembered here and sent without waiting."""
        self._pointer = (
            None
            if centre is None
            else pointer_state(self.scene.domain, centre, mode, velocity, radius)
        )
        args = () if self._pointer is None else (mode, tuple(map(float, velocity)), radius)
        self._post("set_pointer", None if centre is None else tuple(map(float, centre)), *args)

    def pointer(self):
        return self._pointer

    def drop_box(self, centre):
        """As Simulation.drop_box, checked here from the last snapshot (its spare boxes less
        those dropped since, and the free points) and sent without waiting."""
        left, half = self._spare_boxes
        check_box_room(self.free_points, centre, half, self.spacing, left - self._boxes_owed)
        self._boxes_owed += 1
        self._post("drop_box", tuple(map(float, centre)), kind="box")

    def spare_boxes(self):
        left, half = self._spare_boxes
        return left - self._boxes_owed, half

    def coefficients(self):
        return self._call("coefficients")

    # --- reading ------------------------------------------------------------------------
    def is_pouring(self):
        return self._pouring

    def status(self):
        return dict(self._status)

    def wall_forces(self):
        """As Simulation.wall_forces, after the last advance taken."""
        return dict(self._wall_forces)

    def bodies(self):
        """As Simulation.bodies, after the last advance taken."""
        return [dict(b) for b in self._bodies]

    def shapes(self):
        """As Simulation.shapes, after the last advance taken."""
        return self._shapes.copy()

    def tunable_params(self):
        return self._tunable

    def _upload(self):
        """The worker's latest particles into this process's fields (for drawing)."""
        arrays, fields = (tuple(d[k] for k in FIELDS) for d in (self._arrays, self._fields))
        _copy_in(self.particle_count, *arrays, *fields)

    def view(self):
        f = self._fields
        return ParticleView(self.particle_count, f["x"], f["v"], f["rho"], f["p"], self._scales,
                            self._shapes)  # fmt: skip

    # --- the end ----------------------------------------------------------------------
    def close(self):
        """End the worker (after what it owes)."""
        if self._process is None:
            return
        try:
            if self._replies and self._process.is_alive():
                self._connection.poll(30.0)
            self._connection.send(("stop", ()))
        except (OSError, ValueError):
            pass
        self._process.join(10.0)
        if self._process.is_alive():
            self._process.terminate()
        self._memory.close()
        self._connection.close()
        self._process = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
