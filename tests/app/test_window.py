"""The real window, under Xvfb: keys reach the app, the water is drawn, quitting ends it
with status 0; the ti.GUI fallback where Vulkan is hidden; one clear message where
there is no display."""

import ctypes.util
import os
import queue
import re
import shutil
import subprocess
import sys
import threading
import time

import imageio.v3 as iio
import numpy as np
import pytest
from conftest import ROOT

TOOLS = ("Xvfb", "xdotool", "import")
needs_x = pytest.mark.skipif(
    any(shutil.which(tool) is None for tool in TOOLS),
    reason="window tests need Xvfb, xdotool and ImageMagick's import "
    "(apt-get install xvfb xdotool imagemagick)",
)
NO_VULKAN = {
    "VK_ICD_FILENAMES": "/nonexistent",
    "VK_DRIVER_FILES": "/nonexistent",
}  # older and newer loaders


def environment(**changes):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return {**env, "TI_SKIP_VERSION_CHECK": "ON", **changes}


@pytest.fixture(scope="module")
def display():
    """A fresh Xvfb server; its display name."""
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "1600x900x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as pipe:
        number = pipe.readline().strip()  # the whole line: Xvfb dies if the pipe closes first
    if not number:
        server.wait(timeout=10)
        pytest.fail(f"Xvfb did not start (status {server.returncode})")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


class App:
    """`python main.py ARGS` in a subprocess, its stdout lines gathered by a thread."""

    def __init__(self, args, env, cwd):
        self.stderr = open(cwd / "stderr.txt", "w+")
        self.process = subprocess.Popen(
            [sys.executable, str(ROOT / "main.py"), *args],
            cwd=cwd,
            env=env,
            text=True,
            stdout=subprocess.PIPE,
            stderr=self.stderr,
        )
        self.lines, self.seen = queue.Queue(), []
        threading.Thread(
            target=lambda: [self.lines.put(line.rstrip("\n")) for line in self.process.stdout],
            daemon=True,
        ).start()
        self.env, self.window, self.errors = env, None, ""

    def wait_for(self, prefix, timeout=40):
        """The first stdout line from now on that starts with `prefix`."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                continue
            self.seen.append(line)
            if line.startswith(prefix):
                return line
        self.stop()
        pytest.fail(
            f"no line starting {prefix!r} in {timeout} s; stdout: {self.seen}; "
            f"stderr: {self.errors}"
        )

    def xdotool(self, *args):
        return subprocess.run(
            ["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=20
        )

    def press(self, key):
        if self.window is None:
            found = self.xdotool("search", "--sync", "--name", "taichi_sph: drop").stdout.split()
            assert found, "the window did not appear"
            self.window = found[0]
        self.xdotool("windowfocus", "--sync", self.window)
        self.xdotool("key", key)

    def screenshot(self, path):
        subprocess.run(
            ["import", "-window", "root", str(path)], env=self.env, check=True, timeout=20
        )
        return iio.imread(path)[..., :3].astype(int)

    def stop(self):
        """Kill the app if it still runs; keep its stderr in `errors`."""
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)
        if not self.stderr.closed:
            self.stderr.seek(0)
            self.errors = self.stderr.read()
            self.stderr.close()


def water_pixels(image):
    """Pixels in the renderer's water blues (deep (13, 56, 153) to cyan (51, 166, 242)),
    bluer than anything in imgui's dark theme."""
    r, b = image[..., 0], image[..., 2]
    return int(np.count_nonzero((b >= 140) & (b - r >= 90)))


@needs_x
@pytest.mark.parametrize(
    "kind, hide, flags, capacity, key, reply, quit_key",
    [
        ("GGUI", {}, [], 3 * 625, "m", "model: brackbill", "Escape"),
        ("ti.GUI", NO_VULKAN, ["--capacity", "700"], 700, "c", "colour: density", "q"),
    ],
)
def test_window_draws_water_takes_keys_and_quits(
    display, tmp_path, kind, hide, flags, capacity, key, reply, quit_key
):
    app = App(["--scene", "drop", *flags], environment(DISPLAY=display, **hide), tmp_path)
    try:
        opened = app.wait_for("window: ")
        # 540 high: the drop's square and the panel strip, widened to the least width, 960
        assert opened.startswith(f"window: {kind} 960x540")
        if hide:
            assert "GGUI unavailable: Vulkan must be available for GGUI" in opened
        end = time.monotonic() + 30
        while water_pixels(app.screenshot(tmp_path / "screen.png")) < 500:
            assert time.monotonic() < end, "no water on the screen"
            time.sleep(0.5)
        # the stats lines start with the worker's first steps, not the window
        assert re.fullmatch(
            r"first steps after \d+\.\d s \(compiling\)", app.wait_for("first steps")
        )
        app.press(key)
        app.wait_for(reply)
        app.press(quit_key)
        app.wait_for("quit")
        assert " 625 particles; ms a frame: " in app.wait_for("stats (whole run")
        assert app.process.wait(timeout=30) == 0
    finally:
        app.stop()
    assert f"625 particles (capacity {capacity})" in app.errors and "Traceback" not in app.errors


def run_main(*args, **env):
    return subprocess.run(
        [sys.executable, str(ROOT / "main.py"), *args],
        env=environment(**env),
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_no_display_says_to_use_headless():
    result = run_main("--scene", "drop")
    assert result.returncode == 2
    assert (
        "error: no display (DISPLAY and WAYLAND_DISPLAY are unset): run with --headless"
        in result.stderr
    )
    assert "Traceback" not in result.stderr


@pytest.mark.skipif(
    ctypes.util.find_library("X11") is None, reason="the display check needs libX11"
)
def test_unreachable_display_is_one_clear_message():
    result = run_main("--scene", "drop", DISPLAY=":987")
    assert result.returncode == 2
    assert "error: cannot open display ':987'" in result.stderr and "Traceback" not in result.stderr


def test_out_without_headless_is_refused(tmp_path):
    result = run_main("--out", str(tmp_path / "x.gif"), DISPLAY=":987")
    assert result.returncode == 2
    assert "error: --out and --dump need --headless" in result.stderr
