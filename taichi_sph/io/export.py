"""Output files: GIF, MP4 (with imageio-ffmpeg) and PNG frames, and .npz particle dumps.

Every file is written under a temporary name beside its target and renamed when
complete, so an interrupted run never leaves a half-written file in place of a result.
"""

import importlib.util
import os
import tempfile
from pathlib import Path

import numpy as np

from ..config.errors import ConfigError

ANIMATION_SUFFIXES = (".gif", ".mp4", ".png")


def check_output_path(path, suffixes=ANIMATION_SUFFIXES):
    """Raise ConfigError unless `path` has a supported suffix and a writable folder."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in suffixes:
        raise ConfigError(
            f"output '{path}': unsupported extension '{suffix or '(none)'}'; "
            f"use {', '.join(suffixes)}"
        )
    if suffix == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise ConfigError(
            f"output '{path}': .mp4 needs imageio-ffmpeg (pip install imageio-ffmpeg); "
            ".gif works without it"
        )
    folder = path.parent
    if path.is_dir():
        raise ConfigError(f"output '{path}' is a folder")
    if not folder.is_dir():
        raise ConfigError(f"output '{path}': folder '{folder}' does not exist")
    if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise ConfigError(f"output '{path}' is not writable")
    return path


def _atomic(path, write):
    """Call write(temporary_path), then rename the temporary file onto `path`."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_frames(path, frames, fps):
    """Write frames ((H, W, 3) uint8 arrays) as a GIF or MP4, or the last one as a PNG."""
    import imageio.v3 as iio

    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        _atomic(path, lambda tmp: iio.imwrite(tmp, frames[-1]))
    elif suffix == ".gif":
        duration = 1000.0 / fps  # GIF stores 10 ms steps
        _atomic(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), duration=duration, loop=0))
    else:
        _atomic(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), fps=fps, codec="libx264"))


def write_dump(path, records):
    """Particle states per frame into one .npz: time (F,), count (F,), binding_limit, solver,
    iterations, density_error (F,) (the solver's last step), x, v (F, N, 2), rho, p (F, N),
    padded with NaN where a frame has fewer than N particles, and the water's force on each
    solid, wall_forces (F, S, 2) in N/m, the solids named in order by solids (S,); the rigid
    bodies, in scene order, body_x (F, B, 2) m (centre of mass), body_angle (F, B) rad, body_v
    (F, B, 2) m/s, body_omega (F, B) rad/s; and the moving solids' and bodies' shapes, shapes
    (F, K, 7) as Simulation.shapes gives them."""
    frames = len(records)
    most = max((len(r["rho"]) for r in records), default=0)
    out = {
        "time": np.array([r["time"] for r in records]),
        "count": np.array([len(r["rho"]) for r in records]),
    }
    for key in ("binding_limit", "solver", "iterations", "density_error"):
        out[key] = np.array([r[key] for r in records])
    solids = list(records[0]["wall_forces"]) if records else []
    out["solids"] = np.array(solids, dtype=str)
    out["wall_forces"] = np.array(
        [[r["wall_forces"][name] for name in solids] for r in records]
    ).reshape(frames, len(solids), 2)
    bodies = [r.get("bodies", []) for r in records]
    count = len(bodies[0]) if bodies else 0
    for key, shape in (("x", (2,)), ("angle", ()), ("v", (2,)), ("omega", ())):
        out[f"body_{key}"] = np.array(
            [[b[key] for b in frame] for frame in bodies], np.float64
        ).reshape(frames, count, *shape)
    shapes = [r.get("shapes", np.zeros((0, 7))) for r in records]
    out["shapes"] = (
        np.array(shapes, np.float64).reshape(frames, -1, 7) if frames else np.zeros((0, 0, 7))
    )
    for key, shape in (("x", (2,)), ("v", (2,)), ("rho", ()), ("p", ())):
        arr = np.full((frames, most, *shape), np.nan)
        for k, r in enumerate(records):
            arr[k, : len(r[key])] = r[key]
        out[key] = arr
    _atomic(path, lambda tmp: np.savez_compressed(tmp, **out))
