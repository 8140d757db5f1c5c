"""`python main.py soak`: a scripted user plays with the window's keys for a long run, and
the run must neither diverge nor leak.

Through the window's own `Controller` (no screen): the stream on from the start, a
surface-tension model switch every simulated second, a drop every half second at a seeded
random place over the water's box, every three seconds a parameter raised, then lowered
again, the next one each time, and in a scene with a [[motion]] (the bucket) every four
seconds the bucket tipped right for a second and, half a second later, back for a second
with the held ] and [, every five seconds from the first a box dropped with b from above
the water (one of the window's three spare boxes, where it fits), every six seconds from
0.75 s a drain put with x on a particle picked at random, for a second and a half, and every
seven seconds from 3 s the mouse: a left drag that stirs for two seconds in circles about a
particle picked at random (`Stir`), then a right drag that pushes at another for half a second.
After every frame no particle may be outside the domain or inside a wall, a moving one
included; a SimulationDiverged (the window would pause on it) fails the run.
"""

import io
import math
import time
from contextlib import nullcontext, redirect_stdout
from dataclasses import dataclass

import numpy as np

from .. import registry
from ..app import WINDOW_SPARE_BOXES
from ..app.controls import Controller
from ..io.render import Renderer
from ..simulation import Simulation
from ..simulation.pouring import shape_distance

FRAME = 1.0 / 30.0  # simulated seconds a frame covers, as the window's at real time
STIR_RADIUS = 0.08  # of the domain's shorter side: the circle a stirring drag goes round
STIR_TURNS = 1.0  # a second
# Places a box drop tries, as a user would, where water thrown up (a drop, the stream's splash)
# is in the way of the first (Simulation.drop_box's NoRoom: a box never lands on water)
BOX_TRIES = 5


class Stir:
    """A left drag (LMB held) going round a circle of STIR_RADIUS about `centre` (m) at
    STIR_TURNS a second from simulated time `start`, as a hand stirring would."""

    def __init__(self, controller, centre, start):
        self.controller, self.centre, self.start = controller, np.asarray(centre), start
        self.radius = STIR_RADIUS * min(controller.sim.scene.domain)

    def point(self, now):
        """Where the pointer is at simulated time `now` (m, inside the domain)."""
        a = 2.0 * math.pi * STIR_TURNS * (now - self.start)
        point = self.centre + self.radius * np.array([math.cos(a), math.sin(a)])
        return np.clip(point, 0.0, self.controller.sim.scene.domain)

    def direction(self, now):
        """The unit vector the pointer moves along at `now` (the circle's tangent)."""
        a = 2.0 * math.pi * STIR_TURNS * (now - self.start)
        return np.array([-math.sin(a), math.cos(a)])

    def cursor(self, now):
        """The pointer at `now` as window fractions."""
        return self.controller.renderer.window_point(self.point(now))


@dataclass
class StirReport:
    seconds: float  # simulated, held
    diverged: str | None
    leaked: int  # the most particles outside the domain or in a wall after any frame
    # m/s: the water within the hand's reach, its velocity along the pointer's motion, the
    # mean over the frames where there was any (the pointer moves at 2 pi STIR_RADIUS x the
    # domain's shorter side x STIR_TURNS)
    following: float


def stir(controller, seconds, centre=None):
    """Hold a stirring drag (`Stir`, about the water's centre by default) for `seconds` of
    simulated time, frame by frame as the window would, then let go; a StirReport."""
    sim = controller.sim
    centre = sim.state()["x"].mean(axis=0) if centre is None else centre
    hand, start = Stir(controller, centre, sim.time), sim.time
    worst, along = 0, []
    while sim.time < start + seconds - 1e-9 and not controller.diverged:
        controller.hold({"LMB"}, hand.cursor(sim.time))
        controller.advance_time(FRAME, 100_000)
        worst = max(worst, leaked(sim))
        state, pointer = sim.state(), sim.pointer()
        near = np.hypot(*(state["x"] - hand.point(sim.time)).T) < (pointer or (0, 0, 0, 0))[3]
        if near.any():
            along.append(float(np.mean(state["v"][near] @ hand.direction(sim.time))))
    controller.hold(set())
    return StirReport(sim.time - start, controller.diverged, worst, float(np.mean(along or [0])))


@dataclass
class SoakReport:
    solver: str
    seconds: float
    steps: int
    particles: int
    drops: int
    switches: int
    tunes: int
    tilts: int
    boxes: int
    stirs: int
    drained: int
    leaked: int
    failure: str | None  # how the run diverged or stalled, None if it did neither
    wall: float

    @property
    def ok(self):
        return self.failure is None and self.leaked == 0

    def line(self):
        verdict = (
            "held" if self.ok else f"FAILED: {self.failure or f'{self.leaked} particles leaked'}"
        )
        return (
            f"soak {self.solver}: {self.seconds:.1f} s simulated in {self.wall:.1f} s wall, "
            f"{self.steps} steps, "
            f"{self.particles} particles, {self.drops} drops, {self.switches} model switches, "
            f"{self.tunes} parameter changes, {self.tilts} tilts, {self.boxes} boxes dropped, "
            f"{self.stirs} stirs, {self.drained} particles drained: "
            f"{verdict}"
        )


def leaked(sim):
    """Particles outside the domain or inside a wall (more than a thousandth of a spacing in)."""
    x = sim.state()["x"]
    w, h = sim.scene.domain
    out = ~np.all((x >= 0.0) & (x <= (w, h)), axis=1)
    margin = 1e-3 * sim.spacing
    for box in sim.scene.static_solids:
        out |= np.all((x > np.array(box.min) + margin) & (x < np.array(box.max) - margin), axis=1)
    for row in sim.shapes():
        out |= shape_distance(x, row) < -margin
    return int(out.sum())


def run(solver=None, seconds=60.0, seed=1, scene="bucket", particles=None, quiet=True):
    """The scripted user on `scene` with `solver` (None: the default); returns a SoakReport."""
    solver = solver or registry.PRESSURE_SOLVERS.default
    overrides = {"pressure_solver": solver}
    if particles is not None:
        overrides["particles"] = particles
    sim = Simulation.from_scene(scene, **overrides)
    sim = Simulation.from_scene(
        scene, capacity=3 * sim.particle_count + 64, spare_boxes=WINDOW_SPARE_BOXES, **overrides
    )  # the window's room and boxes
    renderer = Renderer(sim, (160, 120))
    controller = Controller(sim, renderer)
    rng = np.random.default_rng(seed)
    counts = {"drops": 0, "switches": 0, "tunes": 0, "tilts": 0, "boxes": 0, "stirs": 0}
    failure, worst_leak, started = None, 0, time.perf_counter()
    hand = {"stir": None, "push": None}
    with (
        redirect_stdout(io.StringIO()) if quiet else nullcontext()
    ):  # the controller's one line an action
        controller.press("s")
        frames = int(math.ceil(seconds / FRAME))
        for _ in range(frames):
            before = sim.time
            controller.advance_time(FRAME, 100_000)
            if controller.diverged:
                failure = controller.diverged
                break
            if sim.time - before < 0.5 * FRAME:  # finite, but no longer moving on
                failure = (
                    f"the run stalled at t = {sim.time:.4f} s: its step fell to {sim.dt:.3g} s "
                    f"({sim.binding_limit} limit)"
                )
                break
            _act(controller, rng, before, sim.time, counts, hand)
            worst_leak = max(worst_leak, leaked(sim))
    return SoakReport(
        solver,
        sim.time,
        sim.steps,
        sim.particle_count,
        counts["drops"],
        counts["switches"],
        counts["tunes"],
        counts["tilts"],
        counts["boxes"],
        counts["stirs"],
        sim.drained,
        worst_leak,
        failure,
        time.perf_counter() - started,
    )


def _random_particle(controller, rng):
    """Where a particle picked at random is now (m)."""
    x = controller.sim.state()["x"]
    return x[rng.integers(len(x))]


def _act(controller, rng, before, now, counts, hand):
    """The keys due between simulated times `before` and `now`; `hand` holds the mouse's
    drag in progress ({"stir": a Stir or None, "push": window fractions or None})."""

    def due(period, phase=0.0):
        return math.floor((now - phase) / period) > math.floor((before - phase) / period)

    if due(1.0):
        controller.press("m")
        counts["switches"] += 1
    if due(0.5, 0.25):
        controller.press("d", cursor=tuple(rng.uniform(0.05, 0.95, size=2)))
        counts["drops"] += 1
    if due(3.0, 1.0):
        controller.press("p")
        controller.press("up")
        counts["tunes"] += 1
    if due(3.0, 2.5):
        controller.press("down")
        counts["tunes"] += 1
    if due(5.0, 1.0):  # a box where it fits (the window keeps three), from above left
        bodies = len(controller.sim.bodies())
        for _ in range(BOX_TRIES):  # off the jet
            controller.press("b", cursor=(rng.uniform(0.1, 0.4), rng.uniform(0.6, 0.9)))
            if len(controller.sim.bodies()) > bodies:
                break
        counts["boxes"] += len(controller.sim.bodies()) - bodies
    if due(6.0, 0.75) or due(6.0, 2.25):  # a drain on at a random particle, off 1.5 s later
        point = _random_particle(controller, rng)
        controller.press("x", cursor=controller.renderer.window_point(point))
    held, cursor = set(), None
    if controller.sim.scene.motions:  # tip right for a second, then back, every 4 s
        phase = now % 4.0
        held = {"]"} if phase < 1.0 else ({"["} if 1.5 <= phase < 2.5 else set())
        if due(4.0):
            counts["tilts"] += 1
    if due(7.0, 3.0):  # stir for 2 s about a random particle, then push at another
        counts["stirs"] += 1
        hand["stir"] = Stir(controller, _random_particle(controller, rng), now)
    if due(7.0, 5.0):
        hand["stir"] = None
        hand["push"] = controller.renderer.window_point(_random_particle(controller, rng))
    if due(7.0, 5.5):
        hand["push"] = None
    if hand["stir"] is not None:
        held, cursor = held | {"LMB"}, hand["stir"].cursor(now)
    elif hand["push"] is not None:
        held, cursor = held | {"RMB"}, hand["push"]
    controller.hold(held, cursor)
