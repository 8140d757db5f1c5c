"""The window's key bindings: a Controller that turns key names into actions on a
Simulation and its Renderer. No window is behind it, so tests drive it directly.

Every action prints exactly one line to standard output (and shows it on screen).
"""

import math
import textwrap
from pathlib import Path

import numpy as np

from .. import registry
from ..boundary.moving import TILT_RAMP
from ..boundary.sampling import DOMAIN_WALLS
from ..config.errors import ConfigError, NoRoom, SimulationDiverged
from ..io import export
from ..io.render import COLOURINGS, STYLES

MODELS = registry.SURFACE_TENSION.live_names()  # the order `m` cycles through
SOLVERS = registry.PRESSURE_SOLVERS.live_names()  # the order `v` cycles through
# The parameters `p` selects are those the run's methods declare tunable (`Param.tune`):
# Simulation.tunable_params().
# (Controller method, its keys (GGUI / ti.GUI names, lower case, " " as "space"), help)
KEY_MAP = (
    ("cycle_model", ("m",), "surface tension: " + " / ".join(MODELS)),
    ("cycle_solver", ("v",), "pressure solver: " + " / ".join(SOLVERS)),
    ("toggle_stream", ("s",), "start / stop a stream from above"),
    ("drop", ("d",), "drop water at the mouse"),
    ("drop_box", ("b",), "drop a box at the mouse (it floats)"),
    ("toggle_sink", ("x",), "put a drain at the mouse / take it away"),
    ("toggle_pause", ("space",), "pause / resume"),
    ("step_once", ("n",), "one time step (pauses)"),
    ("reset", ("r",), "reset the scene"),
    ("next_param", ("p",), "select the next parameter to tune"),
    ("raise_param", ("up", "k"), "raise the selected parameter"),
    ("lower_param", ("down", "j"), "lower the selected parameter"),
    ("cycle_colouring", ("c",), "colour by " + " / ".join(COLOURINGS)),
    ("cycle_style", ("w",), "draw the water as " + " / ".join(STYLES)),
    ("toggle_recording", ("g",), "start / stop recording a GIF"),
    ("save_frame", ("f",), "save the frame as a PNG"),
    ("toggle_help", ("h",), "show / hide this help"),
    ("quit", ("escape", "q"), "quit"),
)
KEYS = {key: action for action, keys, _ in KEY_MAP for key in keys}
# keys that act while held: the tilt of the scene's [[motion]] solids (a bucket)
TILT_KEYS = {"[": 1, "]": -1}  # anticlockwise (tips it left), clockwise (right)
# the mouse buttons held over the scene: the left pulls the water along (stirs), the right
# pushes it away (forces/pointer.py); with Shift either turns the bucket after the pointer
# (GGUI's and ti.GUI's names)
POINTER_BUTTONS = {"LMB": "pull", "RMB": "push"}
TURN_MODIFIER = "Shift"
DRAG_DEADBAND = math.radians(2.0)  # a still bucket this close to the pointer's angle stays
HELD_KEYS = (*TILT_KEYS, *POINTER_BUTTONS, TURN_MODIFIER)
HELD_HELP = (
    ("left drag", "stir: the water under the mouse follows it (the ring is its reach)"),
    ("right drag", "push the water away from the mouse"),
    ("[ / ]", "hold: tip the bucket left / right (scenes with a [[motion]])"),
    ("Shift + drag", "turn the bucket after the mouse (scenes with a [[motion]])"),
)
KEY_LABELS = {"up": "Up", "down": "Down", "escape": "Escape"}

DROP_RADIUS = 6.0  # spacings: about 110 particles
RECORDING_LIMIT = 300  # frames; a longer recording stops and is saved
LINE_WIDTH = 40  # characters of a status line: the panel strip's least width


def key_name(key):
    """The KEYS name of a GGUI / ti.GUI key: lower case, ' ' as 'space'."""
    return "space" if key == " " else key.lower()


def help_rows():
    """(key labels, help) per action, in KEY_MAP order, for example
    (['Up', 'k'], 'raise the selected parameter')."""
    rows = [([KEY_LABELS.get(key, key) for key in keys], text) for _, keys, text in KEY_MAP]
    return rows + [([keys], text) for keys, text in HELD_HELP]


class Controller:
    """Key actions and the time stepping of one Simulation shown by one Renderer.

    `press(key, cursor)` runs the key's action; `advance(steps)` steps the simulation
    unless paused, pours the stream and records GIF frames. `cursor` is the mouse
    position as fractions of the window, origin at the bottom left."""

    def __init__(self, sim, renderer, folder="."):
        self.sim, self.renderer, self.folder = sim, renderer, Path(folder)
        self.running, self.paused, self.show_help = True, False, False
        self._param = None
        self.recording, self.next_capture = None, 0.0
        self.diverged = None
        self.cursor = (0.5, 0.5)
        self.message = ""
        self.tilting = 0
        # a Shift drag: (pointer angle, bucket angle) where it began, (bucket angle, simulated
        # time) of the last frame
        self.drag = None
        # a button held over the water: (mode, point m, simulated time) of the last frame
        self.hand = None

    def say(self, line):
        """Print one line now and keep it for the screen."""
        self.message = line
        print(line, flush=True)

    def press(self, key, cursor=None):
        """Run the action bound to `key`; returns False (and does nothing) for an unbound key."""
        if cursor is not None:
            self.cursor = cursor
        action = KEYS.get(key_name(key))
        if action is None:
            return False
        getattr(self, action)()
        return True

    def hold(self, keys, cursor=None):
        """The keys and buttons held down now: a button over the scene pulls or pushes the
        water there (`_hand`); with Shift it turns the scene's moving solids after the
        pointer (`_follow`), as [ or ] tips them while held. One line when a hand or a tilt
        starts or stops."""
        if cursor is not None:
            self.cursor = cursor
        keys = set(keys)
        buttons = [POINTER_BUTTONS[b] for b in POINTER_BUTTONS if b in keys]
        turning = bool(buttons) and TURN_MODIFIER in keys and bool(self.sim.scene.motions)
        self._hand(None if turning or not buttons else buttons[0])
        if self.sim.scene.motions:
            self._tilt(keys, turning)

    def _hand(self, mode):
        """Pull ("pull") or push ("push") the water within reach of the pointer, moving with
        the pointer's velocity over the simulated time since the last frame (so the water
        keeps up with the pointer on screen whatever the real-time factor), or stop (None).
        The ring of its reach is drawn while it acts."""
        point = self.renderer.domain_point(self.cursor) if mode is not None else None
        if point is None:
            if self.hand is not None:
                self.hand = None
                self.sim.set_pointer(None)
                self.say("mouse: off")
            return
        point, now = np.asarray(point, np.float64), self.sim.time
        velocity = np.zeros(2)
        if self.hand is not None and self.hand[0] == mode and now > self.hand[2]:
            velocity = (point - self.hand[1]) / (now - self.hand[2])
        if self.hand is None or self.hand[0] != mode:
            self.say(f"mouse: {'stir' if mode == 'pull' else 'push'} at "
                     f"({point[0]:.2f}, {point[1]:.2f}) m")  # fmt: skip
        self.hand = (mode, point, now)
        self.sim.set_pointer(point, mode, velocity)

    def _tilt(self, keys, turning):
        """[ or ] held tips the moving solids; a Shift drag turns them after the pointer."""
        if turning:
            direction = self._follow()
        else:
            self.drag = None
            direction = int(np.sign(sum(TILT_KEYS[k] for k in keys if k in TILT_KEYS)))
        if direction == self.tilting:
            return
        self.tilting = direction
        self.sim.tilt(direction)
        self.say({1: "tilt: left", -1: "tilt: right", 0: "tilt: stopped"}[direction])

    def _follow(self):
        """The tilt direction that brings the first [[motion]] group's angle to where the
        drag puts it: its angle when the button went down plus the pointer's turn since then
        about the group's pivots' midpoint (within the motion's limits). The keys' turn
        ramps down over TILT_RAMP, so it stops where the group would come to rest, turning
        as it is now, on the pointer's angle, and starts again only where that rest is
        DRAG_DEADBAND off it; 0 off the scene."""
        point = self.renderer.domain_point(self.cursor)
        motion = self.sim.scene.motions[0]
        angle, now = self._group_angle(), self.sim.time
        if point is None:
            return 0
        centre = np.mean([motion.pivot, motion.pivot_clockwise or motion.pivot], axis=0)
        pointer = math.atan2(point[1] - centre[1], point[0] - centre[0])
        if self.drag is None:
            self.drag = (pointer, angle, angle, now)
            return 0
        start_pointer, start_angle, last_angle, last_time = self.drag
        self.drag = (start_pointer, start_angle, angle, now)
        turning = (angle - last_angle) / (now - last_time) if now > last_time else 0.0
        rest = angle + turning * abs(turning) * TILT_RAMP / (2.0 * motion.key_rate)
        turn = math.remainder(pointer - start_pointer, 2.0 * math.pi)
        error = min(max(start_angle + turn, motion.limits[0]), motion.limits[1]) - rest
        if self.tilting != 0:
            return self.tilting if error * self.tilting > 0.0 else 0
        return int(np.sign(error)) if abs(error) > DRAG_DEADBAND else 0

    def _group_angle(self):
        """The first moving solid's angle now (its group's: the scene's solids start level)."""
        solids = [row for row in self.sim.shapes() if row[6] < 0.5]
        return float(solids[0][3]) if solids else 0.0

    def toggle_sink(self):
        """A drain at the mouse that takes out the water reaching it (Simulation.set_sink),
        or, where there is one, none."""
        if self.sim.sink() is not None:
            self.sim.set_sink(None)
            self.say(f"drain: off ({self.sim.drained} particles taken out)")
            return
        point = self.renderer.domain_point(self.cursor)
        if point is None:
            self.say("drain: point at the scene")
            return
        self.sim.set_sink(point)
        self.say(f"drain: on at ({point[0]:.2f}, {point[1]:.2f}) m")

    # --- time -------------------------------------------------------------------------
    def advance(self, steps):
        """Take `steps` time steps unless paused; returns the simulated seconds taken."""
        return 0.0 if self.paused else self._run(math.inf, steps)

    def advance_time(self, seconds, max_steps):
        """Advance `seconds` of simulated time in at most `max_steps` steps unless paused;
        returns (simulated seconds, steps) taken."""
        if self.paused:
            return 0.0, 0
        steps = self.sim.steps
        return self._run(seconds, max_steps), self.sim.steps - steps

    def _run(self, seconds, steps):
        start, pouring = self.sim.time, self.sim.is_pouring()
        try:
            self.sim.advance(seconds, steps)
        except SimulationDiverged as err:
            self.paused, self.diverged = True, str(err)
            self.say(f"paused: {err}")
        if pouring and not self.sim.is_pouring() and self.sim.particle_count >= self.sim.capacity:
            self.say(f"capacity full: {self.sim.capacity} particles (stream stopped)")
        if self.recording is not None and self.sim.time >= self.next_capture:
            self._capture()
        return self.sim.time - start

    # --- actions ----------------------------------------------------------------------
    def cycle_model(self):
        self.say(f"model: {self._cycle('surface_tension', MODELS)}")

    def cycle_solver(self):
        self.say(f"solver: {self._cycle('pressure_solver', SOLVERS)}")

    def _cycle(self, name, choices):
        """Set parameter `name` to the choice after its current one; returns it."""
        current = self.sim.params[name]
        choice = (
            choices[(choices.index(current) + 1) % len(choices)]
            if current in choices
            else choices[0]
        )
        self.sim.set_param(name, choice)
        return choice

    def toggle_stream(self):
        self.sim.pour(not self.sim.is_pouring())
        self.say(f"spill: {'on' if self.sim.is_pouring() else 'off'}")

    def drop(self):
        point = self.renderer.domain_point(self.cursor)
        if point is None:
            self.say("drop: the pointer is not over the water's box")
            return
        x, y = point
        disc = self._free_disc((x, y))
        where = f"({x:.2f}, {y:.2f})"
        if len(disc) == 0:
            self.say(f"drop: no room at {where}")
            return
        fitted = self.sim.add_particles(disc)
        if fitted < len(disc):
            self.say(
                f"capacity full: {self.sim.capacity} particles "
                f"({fitted} of {len(disc)} dropped at {where})"
            )
        else:
            self.say(f"drop: {fitted} particles at {where}")

    def drop_box(self):
        point = self.renderer.domain_point(self.cursor)
        if point is None:
            self.say("box: the pointer is not over the water's box")
            return
        try:
            self.sim.drop_box(point)
        except NoRoom as err:
            self.say(f"box: {err}")
            return
        left = self.sim.spare_boxes()[0]
        self.say(f"box: dropped at ({point[0]:.2f}, {point[1]:.2f}), {left} left (r resets)")

    def toggle_pause(self):
        self.paused = not self.paused
        self.say("paused" if self.paused else "resumed")

    def step_once(self):
        self.paused = True
        self._run(math.inf, 1)
        if self.diverged is None:
            self.say(f"step: t = {self.sim.time:.5f} s (paused)")

    def reset(self):
        self.sim.reset()
        self.hand = None
        self.paused, self.diverged = False, None
        self.next_capture = 0.0
        self.say("reset")

    @property
    def param(self):
        """The parameter the arrow keys tune: the one selected, while the run's methods still
        declare it tunable, else the first that they do."""
        names = self.sim.tunable_params()
        if self._param not in names:
            self._param = names[0]
        return self._param

    @param.setter
    def param(self, name):
        self._param = name

    def next_param(self):
        names = self.sim.tunable_params()
        self.param = names[(names.index(self.param) + 1) % len(names)]
        self.say(f"param: {self.param}")

    def raise_param(self):
        self._tune(+1)

    def lower_param(self):
        self._tune(-1)

    def _tune(self, direction):
        name = self.param
        value = self.sim.params[name]
        how, amount = registry.PARAMETERS[name].tune
        if how == "plus":
            new = value + direction * amount
        elif value == 0.0:
            new = registry.PARAMETERS[name].default if direction > 0 else 0.0
        else:
            new = value * amount**direction
        try:
            self.sim.set_param(name, float(f"{new:.4g}"))
        except ConfigError as err:
            self.say(f"{name}: unchanged, {err}")
            return
        self.say(f"{name}: {self.sim.params[name]:g}")

    def cycle_colouring(self):
        r = self.renderer
        r.colouring = COLOURINGS[(COLOURINGS.index(r.colouring) + 1) % len(COLOURINGS)]
        self.say(f"colour: {r.colouring}")

    def cycle_style(self):
        r = self.renderer
        r.style = STYLES[(STYLES.index(r.style) + 1) % len(STYLES)]
        self.say(f"draw: {r.style}")

    def toggle_recording(self):
        if self.recording is None:
            self.recording, self.next_capture = [], self.sim.time
            self._capture()
            self.say("recording: on")
        else:
            self.say(self._save_recording())

    def save_frame(self):
        path = self._free_path("frame", ".png")
        self.say(self._write(path, [self.renderer.frame()]))

    def toggle_help(self):
        self.show_help = not self.show_help
        self.say(f"help: {'on' if self.show_help else 'off'}")

    def quit(self):
        self.running = False
        self.say("quit" if self.recording is None else f"quit, {self._save_recording()}")

    # --- helpers ----------------------------------------------------------------------
    def _free_disc(self, centre):
        """Lattice points of a disc at `centre` where water may go (Simulation.free_points)."""
        k = np.arange(-math.floor(DROP_RADIUS), math.floor(DROP_RADIUS) + 1)
        grid = np.stack(np.meshgrid(k, k), axis=-1).reshape(-1, 2)
        return self.sim.free_points(
            np.asarray(centre) + self.sim.spacing * grid[(grid**2).sum(axis=1) <= DROP_RADIUS**2]
        )

    def _capture(self):
        """One frame per 1/fps simulated seconds passed (repeated where a window frame
        spans several), so the GIF plays in simulated time."""
        frame = self.renderer.frame()
        while self.next_capture <= self.sim.time and len(self.recording) < RECORDING_LIMIT:
            self.recording.append(frame)
            self.next_capture += 1.0 / self.sim.params["fps"]
        if len(self.recording) >= RECORDING_LIMIT:
            self.say(self._save_recording())

    def _save_recording(self):
        frames, self.recording = self.recording, None
        fps = self.sim.params["fps"]
        return (
            self._write(self._free_path("recording", ".gif"), frames)
            + f" ({len(frames) / fps:.2f} s at {fps} fps)"
        )

    def _write(self, path, frames):
        try:
            export.write_frames(path, frames, self.sim.params["fps"])
        except OSError as err:
            return f"not saved: {path}: {err.strerror or err}"
        return f"saved: {path}"

    def _free_path(self, stem, suffix):
        """folder/stem_0001.suffix, the first number not taken."""
        number = 1
        while (self.folder / f"{stem}_{number:04d}{suffix}").exists():
            number += 1
        return self.folder / f"{stem}_{number:04d}{suffix}"

    def status_lines(self):
        """The simulation's state for the screen, a few short lines."""
        sim = self.sim
        full = " (full)" if sim.particle_count >= sim.capacity else ""
        state = ["diverged, paused" if self.diverged else "paused" if self.paused else "running"]
        if sim.is_pouring():
            state.append("spill")
        if self.recording is not None:
            state.append("recording")
        status = sim.status()
        solve = (
            f"{status['iterations']} + {status['divergence_iterations']} iterations, "
            if status["iterations"]
            else ""
        )
        return [
            f"t = {sim.time:.3f} s, {sim.particle_count} / {sim.capacity} particles{full}",
            f"solver {status['solver']}, model {sim.params['surface_tension']}",
            f"{solve}density error {100.0 * status['density_error']:.2g} %",
            f"dt = {sim.dt:.2e} s ({sim.binding_limit or 'no'} limit)",
            load_line(sim.wall_forces()),
            f"{self.param} = {sim.params[self.param]:g}",
            ", ".join(state),
            f"colour: {self.renderer.legend()}",
            *textwrap.wrap(self.message, LINE_WIDTH),
        ]


def load_line(forces):
    """The water's downward push on the scene's solids (a bucket's load) and on the domain's
    walls, in N per m of depth (Simulation.wall_forces)."""
    walls = -sum(f[1] for name, f in forces.items() if name in DOMAIN_WALLS)
    solids = [f[1] for name, f in forces.items() if name not in DOMAIN_WALLS]
    if solids:
        return f"load on solids {-sum(solids):.0f} N/m, walls {walls:.0f}"
    return f"load on walls {walls:.0f} N/m"
