"""`python main.py paper`: the paper's three experiments at its 625 particles, beside ours,
all with the paper's weakly compressible pressure solver.

Figure 2: the square drop with Becker's cohesion, as printed (eqs. 12-15: `becker_paper`)
and as we run it (`becker`). Figure 3: the same drop with Brackbill's force, as printed
(eq. 11: `brackbill_paper`) and as we run it (`brackbill`). Figure 4: water falling into
the bucket, at 625 particles with Becker and at the scene's defaults. Each experiment becomes a PNG
strip of frames, one row per setting, with its roundness over time printed.
"""

from pathlib import Path

import numpy as np

from ..config.errors import SimulationDiverged
from ..config.scene import Scene
from ..io import export
from ..io.recorder import FrameRecorder, advance_through, frame_times
from ..io.render import Renderer
from ..simulation import Simulation
from .metrics import roundness

EXPERIMENTS = (
    (
        "figure2_becker_drop",
        "drop",
        ({"surface_tension": "becker_paper"}, {"surface_tension": "becker"}),
    ),
    (
        "figure3_brackbill_drop",
        "drop",
        ({"surface_tension": "brackbill_paper"}, {"surface_tension": "brackbill"}),
    ),
    ("figure4_bucket", "bucket", ({"particles": 625, "surface_tension": "becker"}, {})),
)
FRAMES = 6


def run_setting(scene, overrides, width=180):
    """Frames at FRAMES evenly spaced times, the roundness at each, and how the run ended."""
    # the paper's method; no window, so no tilt keys (Scene.without_key_motions)
    still = Scene.load(scene).without_key_motions()
    sim = Simulation.from_scene(still, **{"pressure_solver": "wcsph", **overrides})
    w, h = sim.scene.render_size
    recorder = FrameRecorder(sim, Renderer(sim, (width, int(width * h / w))))
    shape, note = [], "held"

    def capture(_=None):
        recorder.capture()
        shape.append(roundness(sim.state()["x"]))

    capture()
    try:
        advance_through(sim, frame_times(0.0, sim.duration, FRAMES - 1), capture)
    except SimulationDiverged as err:
        note = f"diverged: {err}"
    frames = recorder.frames + [np.zeros_like(recorder.frames[0])] * (FRAMES - len(recorder.frames))
    return frames, shape, note, sim


def run(out_dir):
    """Write one strip per experiment into out_dir and print what each setting did."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for name, scene, settings in EXPERIMENTS:
        rows = []
        for overrides in settings:
            frames, shape, note, sim = run_setting(scene, overrides)
            rows.append(np.concatenate(frames, axis=1))
            label = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "defaults"
            shape_text = (
                "; roundness " + " ".join(f"{r:.2f}" for r in shape) if scene == "drop" else ""
            )
            print(
                f"{name} [{label}]: {sim.particle_count} particles, "
                f"model {sim.params['surface_tension']}, "
                f"{sim.steps} steps, {note}{shape_text}"
            )
        path = out_dir / f"{name}.png"
        export.write_frames(path, [np.concatenate(rows, axis=0)], fps=1)
        print(f"wrote {path}")
