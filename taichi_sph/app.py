"""The interactive window: `python main.py` without --headless.

GGUI (`ti.ui.Window`) where Vulkan works, the legacy `ti.GUI` where it does not. Both
show `Renderer.image`, the same image the headless frames come from; keys go to a
`controls.Controller`. Stdout gets one line per action and a stats line every few seconds.
"""

import ctypes
import ctypes.util
import os
import time

import taichi as ti

from .controls import Controller, help_rows
from .errors import ConfigError
from .params import DEFAULTS

TARGET_FPS = 30
STATS_INTERVAL = 5.0  # wall seconds between stats lines
ROOM = 3  # with capacity 0 (automatic), the window holds this many times the scene's particles


def check_display():
    """Raise ConfigError unless there is a display to open a window on: GGUI without one
    ends the process before Python can catch anything."""
    if os.environ.get("WAYLAND_DISPLAY"):
        return
    name = os.environ.get("DISPLAY")
    if not name:
        raise ConfigError("no display (DISPLAY and WAYLAND_DISPLAY are unset): "
                          "run with --headless --out FILE.gif, or start an X server")
    library = ctypes.util.find_library("X11")
    if library is None:
        return
    x11 = ctypes.CDLL(library)
    x11.XOpenDisplay.argtypes, x11.XOpenDisplay.restype = [ctypes.c_char_p], ctypes.c_void_p
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(name.encode())
    if not handle:
        raise ConfigError(f"cannot open display '{name}': run with --headless --out FILE.gif, or check DISPLAY")
    x11.XCloseDisplay(handle)


def with_room(scene):
    """The scene with capacity for spills and drops where it asks for an automatic one."""
    params = {**DEFAULTS, **scene.params}
    if params["capacity"]:
        return scene
    return scene.with_params(capacity=ROOM * params["particles"])


class GGUIWindow:
    """A `ti.ui.Window` (needs Vulkan, even on ti.cpu); the text goes in imgui panels."""

    kind = "GGUI"

    def __init__(self, title, size):
        self.window = ti.ui.Window(title, size, vsync=False)
        self.canvas, self.gui = self.window.get_canvas(), self.window.get_gui()

    @property
    def running(self):
        return self.window.running

    def keys(self):
        return [e.key for e in self.window.get_events(ti.ui.PRESS)]

    def cursor(self):
        return tuple(self.window.get_cursor_pos())

    CHAR, LINE, MARGIN = 7.0, 17.0, 30.0  # imgui's font and panel chrome, pixels

    def show(self, image, lines, help_lines):
        self.canvas.set_image(image)
        bottom = self._panel("taichi_sph", 0.01, lines)
        if help_lines:
            self._panel("keys", bottom + 0.01, help_lines)
        self.window.show()

    def _panel(self, name, top, lines):
        """An imgui panel at the left, `top` down the window, sized to its lines; returns its bottom."""
        width, height = self.window.get_window_shape()
        w = min(0.98, (self.CHAR * max(map(len, lines)) + self.MARGIN) / width)
        h = min(0.98 - top, (self.LINE * len(lines) + self.MARGIN) / height)
        with self.gui.sub_window(name, 0.01, top, w, h) as panel:
            for line in lines:
                panel.text(line)
        return top + h


class LegacyWindow:
    """The legacy `ti.GUI` (plain X11, no Vulkan); the text is drawn over the image."""

    kind = "ti.GUI"
    FONT = 14  # pixels

    def __init__(self, title, size):
        self.gui = ti.GUI(title, size)
        self.line_height = 1.15 * self.FONT / size[1]

    @property
    def running(self):
        return self.gui.running

    def keys(self):
        return [e.key for e in self.gui.get_events(ti.GUI.PRESS)]

    def cursor(self):
        return tuple(self.gui.get_cursor_pos())

    def show(self, image, lines, help_lines):
        self.gui.set_image(image)
        for k, line in enumerate(lines + ([""] + help_lines if help_lines else [])):
            self.gui.text(line, (0.01, 0.99 - k * self.line_height), font_size=self.FONT, color=0xFFFFFF)
        self.gui.show()


def open_window(title, size):
    """A GGUI window, or a ti.GUI one where GGUI cannot start; prints one line saying which."""
    try:
        window, note = GGUIWindow(title, size), ""
    except RuntimeError as err:  # "Vulkan must be available for GGUI"
        window, note = LegacyWindow(title, size), f" (GGUI unavailable: {err})"
    print(f"window: {window.kind} {size[0]}x{size[1]}{note}", flush=True)
    return window


class Pacer:
    """How many steps one frame takes: as many as fit in 1/TARGET_FPS seconds beside the
    drawing, from running averages of what a step and the rest of a frame cost."""

    SMOOTHING = 0.2

    def __init__(self):
        self.budget = 0.9 / TARGET_FPS
        self.steps, self.step_cost, self.other_cost = 1, None, 0.0
        self.frame_seconds, self.sim_per_frame = self.budget, 0.0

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

    def line(self):
        """Frame rate, simulated seconds per wall second and steps per frame, smoothed."""
        return (f"{1.0 / self.frame_seconds:.0f} fps, {self.sim_per_frame / self.frame_seconds:.2g} sim s/wall s, "
                f"{self.steps} steps/frame, h: help")


class Span:
    """Frames, steps and simulated seconds counted from its start, for the stats lines."""

    def __init__(self):
        self.start = time.perf_counter()
        self.frames, self.steps, self.sim_seconds = 0, 0, 0.0

    def add(self, steps, sim_seconds):
        self.frames += 1
        self.steps += steps
        self.sim_seconds += sim_seconds

    def wall(self):
        return time.perf_counter() - self.start

    def line(self, particles):
        wall = max(self.wall(), 1e-9)
        return (f"{self.frames / wall:.1f} fps, {self.sim_seconds / wall:.3g} sim s / wall s, "
                f"{self.steps / max(1, self.frames):.1f} steps/frame, {particles} particles")


def run(sim, renderer, title):
    """Show `sim` in a window until quit; returns the exit status (0, or 130 on Ctrl-C)."""
    size = (renderer.width, renderer.height)
    window = open_window(title, size)
    controller = Controller(sim, renderer)
    pacer, interval, whole = Pacer(), Span(), Span()
    help_lines = [f"{' / '.join(keys)}: {text}" for keys, text in help_rows()]
    status = 0
    try:
        while controller.running and window.running:
            started = time.perf_counter()
            for key in window.keys():
                controller.press(key, window.cursor())
            steps = 0 if controller.paused else pacer.steps
            stepping = time.perf_counter()
            simulated = controller.advance(steps)
            stepped = time.perf_counter()
            renderer.draw()
            window.show(renderer.image, [pacer.line(), *controller.status_lines()],
                        help_lines if controller.show_help else [])
            pacer.frame_done(steps, stepped - stepping, time.perf_counter() - started, simulated)
            for span in (interval, whole):
                span.add(steps, simulated)
            if interval.wall() >= STATS_INTERVAL:
                print(f"stats: {interval.line(sim.particle_count)}", flush=True)
                interval = Span()
    except KeyboardInterrupt:
        status = 130
    if controller.running:  # closed by the window manager or Ctrl-C
        controller.quit()
    print(f"stats (whole run, {whole.wall():.1f} s): {whole.line(sim.particle_count)}", flush=True)
    return status
