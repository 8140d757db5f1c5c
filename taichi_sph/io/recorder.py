"""The frame loop, written once: advance a simulation to each frame time in turn and capture
what the caller wants there. The command line (GIF, dump), the paper's figures and the bench
all run through it."""

import time


def frame_times(start, duration, count):
    """`count` times evenly spaced after `start`, the last exactly at start + duration."""
    return [start + duration * k / count for k in range(1, count + 1)]


def advance_through(sim, times, on_frame):
    """Advance `sim` to each time in `times` in turn and call on_frame(k) on reaching the
    k-th (k from 1). Returns the wall seconds the advancing took (on_frame's time excluded).

    A SimulationDiverged or KeyboardInterrupt propagates; what on_frame captured before it
    is the caller's to keep."""
    wall = 0.0
    for k, t in enumerate(times, start=1):
        started = time.perf_counter()
        sim.advance(t - sim.time)
        wall += time.perf_counter() - started
        on_frame(k)
    return wall


class FrameRecorder:
    """Frames (through a renderer) and particle states (for a dump), captured on demand."""

    def __init__(self, sim, renderer=None, dump=False):
        self.sim, self.renderer, self.dump = sim, renderer, dump
        self.frames, self.records = [], []

    def capture(self, *_):
        if self.renderer is not None:
            self.frames.append(self.renderer.frame())
        if self.dump:
            sim = self.sim
            status = sim.status()
            self.records.append(
                {
                    "time": sim.time,
                    "binding_limit": sim.binding_limit or "",
                    "solver": status["solver"],
                    "iterations": status["iterations"],
                    "density_error": status["density_error"],
                    "wall_forces": sim.wall_forces(),
                    "bodies": sim.bodies(),
                    "shapes": sim.shapes(),
                    **sim.state(),
                }
            )

    def __len__(self):
        return max(len(self.frames), len(self.records))
