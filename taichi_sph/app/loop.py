"""The interactive window's loop: `python main.py` without --headless.

Each frame takes the keys (to a `controls.Controller`), as many steps as fit in the frame
budget (`Pacer`), draws `Renderer.image` (the same image the headless frames come from)
and shows it with the status lines. Stdout gets one line per action and a stats line every
few seconds.
"""

import os
import time

from .. import registry
from . import ROOM, WINDOW_SPARE_BOXES
from .controls import HELD_KEYS, Controller, help_rows
from .window import open_window
from .worker import RemoteSimulation

TARGET_FPS = 30
STATS_INTERVAL = 5.0  # wall seconds between stats lines
HEIGHT = 540  # pixels: the window's default height; its width follows the scene's aspect
PANEL_WIDTH = 300  # pixels at the left, at least, for the status and the key help
LEAST_WIDTH = 960  # pixels: a narrower scene's window gives the rest to the panel strip
# Presenting a frame costs in proportion to the window's pixels on a software Vulkan: measured
# on lavapipe under Xvfb with the other core busy (as the worker keeps it), 28-31 ms at
# 1360 x 720 and 17.5 ms at 960 x 540, whatever the picture's size or format. The picture is
# drawn at this fraction of the window's resolution and scaled up (a full-size one cost 10 ms
# to draw against 2.5 ms; the text stays at full resolution).
PICTURE_SCALE = 0.5
MOST_FPS = float(os.environ.get("TAICHI_SPH_FPS", 40))
BUSY_NOTICE = 0.5  # s: a worker busy this long (a first compile) is said on screen


def window_size(scene):
    """The window's default size: HEIGHT high, the scene at its aspect, and the panel strip
    (wider where that makes the window LEAST_WIDTH wide)."""
    w, h = scene.domain
    water = int(round(HEIGHT * w / h))
    return max(LEAST_WIDTH, PANEL_WIDTH + water), HEIGHT


def panel_width(window, scene):
    """The panel strip's width in a window of `window` (width, height) pixels: what the
    scene at its aspect leaves, at least PANEL_WIDTH."""
    w, h = scene.domain
    return max(PANEL_WIDTH, window[0] - int(round(window[1] * w / h)))


def picture(window, scene):
    """(size, panel width) of the picture for a window of `window` (width, height) pixels."""
    size = (max(16, int(window[0] * PICTURE_SCALE)), max(16, int(window[1] * PICTURE_SCALE)))
    return size, int(panel_width(window, scene) * PICTURE_SCALE)


def with_room(scene):
    """The scene with capacity for spills and drops where it asks for an automatic one, and
    WINDOW_SPARE_BOXES boxes for the b key where it asks for none."""
    params = {**registry.PARAMETERS.defaults(), **scene.params}
    room = {} if params["capacity"] else {"capacity": ROOM * params["particles"]}
    if "spare_boxes" not in scene.params:
        room["spare_boxes"] = WINDOW_SPARE_BOXES
    return scene.with_params(**room)


class Pacer:
    """What one frame simulates: as much simulated time as the frame takes on the wall clock
    (real time), in at most the steps that fit in 1/TARGET_FPS seconds beside the drawing,
    from running averages of what a step and the rest of a frame cost. A machine too slow
    for real time runs slower, and `line` says by how much."""

    SMOOTHING = 0.2
    LONGEST_FRAME = 3.0 / TARGET_FPS  # simulated seconds a frame covers at most

    def __init__(self):
        self.budget = 0.9 / TARGET_FPS
        self.steps, self.step_cost, self.other_cost = 1, None, 0.0
        self.frame_seconds, self.sim_per_frame = self.budget, 0.0

    def seconds(self):
        """The simulated time the next frame should cover: the frame's own wall time."""
        return min(self.frame_seconds, self.LONGEST_FRAME)

    def _average(self, old, new):
        return new if old is None else old + self.SMOOTHING * (new - old)

    def frame_done(self, steps_taken, step_seconds, frame_seconds, sim_seconds):
        if steps_taken:
            self.step_cost = self._average(self.step_cost, step_seconds / steps_taken)
        self.other_cost = self._average(self.other_cost, frame_seconds - step_seconds)
        self.frame_seconds = self._average(self.frame_seconds, frame_seconds)
        self.sim_per_frame = self._average(self.sim_per_frame, sim_seconds)
        if self.step_cost:
            fit = int((self.budget - self.other_cost) / self.step_cost)
            self.steps = max(1, min(fit, 2 * self.steps + 1))

    def line(self, paused=False):
        """Frame rate and the real-time factor (simulated seconds per wall second), smoothed;
        a paused run says so instead of a factor."""
        fps = f"{1.0 / self.frame_seconds:.0f} fps"
        if paused:
            return f"{fps}, paused; h: help"
        rate = self.sim_per_frame / self.frame_seconds
        pace = "real time" if rate >= 0.995 else f"{rate:.2g} x real time"
        return f"{fps}, {pace}; h: help"


class Span:
    """Frames, steps and simulated seconds counted from its start, and where a frame's wall
    time went (PARTS: keys and commands, the steps or collecting them, drawing, presenting),
    for the stats lines."""

    PARTS = ("keys", "steps", "draw", "show")

    def __init__(self):
        self.start = time.perf_counter()
        self.frames, self.steps, self.sim_seconds = 0, 0, 0.0
        self.parts = dict.fromkeys(self.PARTS, 0.0)

    def add(self, steps, sim_seconds, parts):
        self.frames += 1
        self.steps += steps
        self.sim_seconds += sim_seconds
        for name, seconds in parts.items():
            self.parts[name] += seconds

    def wall(self):
        return time.perf_counter() - self.start

    def line(self, particles):
        wall = max(self.wall(), 1e-9)
        frames = max(1, self.frames)
        split = ", ".join(f"{name} {1e3 * self.parts[name] / frames:.1f}" for name in self.PARTS)
        return (
            f"{self.frames / wall:.1f} fps, {self.sim_seconds / wall:.3g} sim s / wall s, "
            f"{self.steps / frames:.1f} steps/frame, {particles} particles; ms a frame: {split}"
        )


def run(sim, renderer, title, window=None, size=None):
    """Show `sim` in a window (a new one of `size` pixels, by default the renderer's, or the
    given `window.Window`) until quit; returns the exit status (0, or 130 on Ctrl-C)."""
    size = size or (renderer.width, renderer.height)
    window = window or open_window(
        title, size, int(renderer.panel_width * size[0] / renderer.width)
    )
    controller = Controller(sim, renderer)
    pacer, interval, whole = Pacer(), Span(), Span()
    # a worker steps while this process draws: each frame starts an advance of the wall time
    # since the last one began, and draws what the worker last finished
    pipelined = isinstance(sim, RemoteSimulation)
    waiting = pipelined  # for the worker's first advance (its compile): no stats lines till then
    help_lines = [f"{' / '.join(keys)}: {text}" for keys, text in help_rows()]
    status = 0
    try:
        while controller.running and window.running:
            started = time.perf_counter()
            for key in window.keys():
                controller.press(key, window.cursor())
            controller.hold(window.held(HELD_KEYS), window.cursor())
            stepping = time.perf_counter()
            if pipelined:
                seconds = min(stepping - sim.requested_at, Pacer.LONGEST_FRAME)
                simulated, steps = controller.advance_time(seconds, None)
            else:
                simulated, steps = controller.advance_time(pacer.seconds(), pacer.steps)
            stepped = time.perf_counter()
            renderer.draw()
            drawn = time.perf_counter()
            top = pacer.line(controller.paused)
            if pipelined and sim.busy and stepped - sim.requested_at > BUSY_NOTICE:
                top = f"waiting for the simulation ({stepped - sim.requested_at:.0f} s: compiling?)"
            window.show(
                renderer.image,
                [top, *controller.status_lines()],
                help_lines if controller.show_help else [],
            )
            if pipelined:  # no faster than MOST_FPS: the rest of the core is the worker's
                time.sleep(max(0.0, started + 1.0 / MOST_FPS - time.perf_counter()))
            shown = time.perf_counter()
            pacer.frame_done(steps, stepped - stepping, shown - started, simulated)
            parts = {"keys": stepping - started, "steps": stepped - stepping,
                     "draw": drawn - stepped, "show": shown - drawn}  # fmt: skip
            for span in (interval, whole):
                span.add(steps, simulated, parts)
            if waiting and simulated > 0.0:
                print(f"first steps after {whole.wall():.1f} s (compiling)", flush=True)
                waiting, interval = False, Span()
            if not waiting and interval.wall() >= STATS_INTERVAL:
                print(f"stats: {interval.line(sim.particle_count)}", flush=True)
                interval = Span()
    except KeyboardInterrupt:
        status = 130
    if controller.running:  # closed by the window manager or Ctrl-C
        controller.quit()
    print(f"stats (whole run, {whole.wall():.1f} s): {whole.line(sim.particle_count)}", flush=True)
    return status
