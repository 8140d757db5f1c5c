"""Window adapters: what the app loop needs of a window (`Window`), GGUI (`ti.ui.Window`)
where Vulkan works, the legacy `ti.GUI` where it does not, and a scripted `FakeWindow` so
that the loop runs in tests without a display."""

import ctypes
import ctypes.util
import os
from typing import Protocol

import numpy as np
import taichi as ti

from ..config.errors import ConfigError


class Window(Protocol):
    """A window the app loop can drive."""

    kind: str

    @property
    def running(self) -> bool: ...

    def keys(self) -> list:
        """Key names pressed since the last call (GGUI / ti.GUI names)."""

    def cursor(self) -> tuple:
        """The mouse position as fractions of the window, origin at the bottom left."""

    def held(self, keys) -> set:
        """Those of `keys` held down now."""

    def show(self, image, lines, help_lines) -> None:
        """Show the image with the status lines (and the key help, if any)."""


def check_display():
    """Raise ConfigError unless there is a display to open a window on: GGUI without one
    ends the process before Python can catch anything."""
    if os.environ.get("WAYLAND_DISPLAY"):
        return
    name = os.environ.get("DISPLAY")
    if not name:
        raise ConfigError(
            "no display (DISPLAY and WAYLAND_DISPLAY are unset): "
            "run with --headless --out FILE.gif, or start an X server"
        )
    library = ctypes.util.find_library("X11")
    if library is None:
        return
    x11 = ctypes.CDLL(library)
    x11.XOpenDisplay.argtypes, x11.XOpenDisplay.restype = [ctypes.c_char_p], ctypes.c_void_p
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(name.encode())
    if not handle:
        raise ConfigError(
            f"cannot open display '{name}': run with --headless --out FILE.gif, or check DISPLAY"
        )
    x11.XCloseDisplay(handle)


class GGUIWindow:
    """A `ti.ui.Window` (needs Vulkan, even on ti.cpu); the text goes in imgui panels in the
    strip `panel_width` pixels wide at the left, where the picture has no water."""

    kind = "GGUI"

    def __init__(self, title, size, panel_width):
        self.window = ti.ui.Window(title, size, vsync=False)
        self.canvas, self.gui = self.window.get_canvas(), self.window.get_gui()
        self.panel_width = panel_width

    @property
    def running(self):
        return self.window.running

    def keys(self):
        return [e.key for e in self.window.get_events(ti.ui.PRESS)]

    def cursor(self):
        return tuple(self.window.get_cursor_pos())

    def held(self, keys):
        return {key for key in keys if self.window.is_pressed(key)}

    CHAR, LINE, MARGIN = 7.0, 17.0, 40.0  # imgui's font and panel chrome, pixels

    def show(self, image, lines, help_lines):
        self.canvas.set_image(image)
        bottom = self._panel("taichi_sph", 0.01, lines)
        if help_lines:
            self._panel("keys", bottom + 0.01, help_lines)
        self.window.show()

    def _panel(self, name, top, lines):
        """An imgui panel in the strip, `top` down the window, sized to its lines; returns its
        bottom."""
        width, height = self.window.get_window_shape()
        w = min(
            self.panel_width / width - 0.02,
            (self.CHAR * max(map(len, lines)) + self.MARGIN) / width,
        )
        h = min(0.98 - top, (self.LINE * len(lines) + self.MARGIN) / height)
        with self.gui.sub_window(name, 0.01, top, w, h) as panel:
            for line in lines:
                panel.text(line)
        return top + h


class LegacyWindow:
    """The legacy `ti.GUI` (plain X11, no Vulkan); the text is drawn over the image."""

    kind = "ti.GUI"
    FONT = 14  # pixels

    def __init__(self, title, size, panel_width):
        self.gui = ti.GUI(title, size)
        self.line_height = 1.15 * self.FONT / size[1]

    @property
    def running(self):
        return self.gui.running

    def keys(self):
        return [e.key for e in self.gui.get_events(ti.GUI.PRESS)]

    def cursor(self):
        return tuple(self.gui.get_cursor_pos())

    def held(self, keys):
        return {key for key in keys if self.gui.is_pressed(key)}

    def show(self, image, lines, help_lines):
        picture = image.to_numpy()
        if picture.shape[:2] != tuple(self.gui.res):  # ti.GUI wants its own size: scale up
            w, h = self.gui.res
            picture = picture[(np.arange(w) * picture.shape[0]) // w][
                :, (np.arange(h) * picture.shape[1]) // h
            ]
        self.gui.set_image(picture)
        for k, line in enumerate(lines + ([""] + help_lines if help_lines else [])):
            self.gui.text(
                line, (0.01, 0.99 - k * self.line_height), font_size=self.FONT, color=0xFFFFFF
            )
        self.gui.show()


class FakeWindow:
    """A window with no screen: it plays a script of key presses, one frame's worth each
    (`script` maps a frame number to [(key, cursor), ...]), and of keys held down (`holds`
    maps a frame number to the keys held from then on), keeps what it was shown, and closes
    after `frames` frames."""

    kind = "fake"

    def __init__(self, frames, script=None, holds=None):
        self.frames, self.script = frames, dict(script or {})
        self.holds = dict(holds or {})
        self.frame, self.shown, self._cursor = 0, [], (0.5, 0.5)

    @property
    def running(self):
        return self.frame < self.frames

    def keys(self):
        presses = self.script.get(self.frame, [])
        if presses:
            self._cursor = presses[-1][1] or self._cursor
        return [key for key, _ in presses]

    def cursor(self):
        return self._cursor

    def held(self, keys):
        changes = [frame for frame in self.holds if frame <= self.frame]
        return set(self.holds[max(changes)]) & set(keys) if changes else set()

    def show(self, image, lines, help_lines):
        self.shown.append((list(lines), list(help_lines)))
        self.frame += 1


def open_window(title, size, panel_width):
    """A GGUI window, or a ti.GUI one where GGUI cannot start; prints one line saying which.
    Its text goes in the strip `panel_width` pixels wide at the left."""
    try:
        window, note = GGUIWindow(title, size, panel_width), ""
    except RuntimeError as err:  # "Vulkan must be available for GGUI"
        window, note = LegacyWindow(title, size, panel_width), f" (GGUI unavailable: {err})"
    print(f"window: {window.kind} {size[0]}x{size[1]}{note}", flush=True)
    return window
