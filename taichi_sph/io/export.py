"""Output files: GIF, MP4 (with imageio-ffmpeg) and PNG frames, .npz particle dumps, and
ParaView time series (.pvd, with a folder of .vtu files written by meshio).

Every file is written under a temporary name beside its target and renamed when
complete, so an interrupted run never leaves a half-written file in place of a result.
"""

import importlib.util
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..config.errors import ConfigError

ANIMATION_SUFFIXES = (".gif", ".mp4", ".png")
PARAVIEW_SUFFIX = ".pvd"
OUT_SUFFIXES = (*ANIMATION_SUFFIXES, PARAVIEW_SUFFIX)
DISC_SIDES = 32  # a disc's polygon in the ParaView output
# A GIF's frames share one palette, drawn from this many frames spread over the run: 6 times
# as fast to write as a palette a frame (imageio's), a 40 % smaller file, the pixels within
# 0.12 of 255 on average, and no colour that flickers from frame to frame.
PALETTE_SAMPLES = 8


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
    if suffix == PARAVIEW_SUFFIX and path.with_suffix("").exists():
        if not path.with_suffix("").is_dir():
            raise ConfigError(
                f"output '{path}': its frames go into '{path.with_suffix('')}', which is a file"
            )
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
        _atomic(path, lambda tmp: _write_gif(tmp, frames, fps))
    else:
        _atomic(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), fps=fps, codec="libx264"))


def _write_gif(path, frames, fps):
    """The frames as a looping GIF, each frame mapped (without dithering) onto one 256-colour
    palette that Pillow's median cut draws from PALETTE_SAMPLES of them."""
    from PIL import Image

    step = max(1, len(frames) // PALETTE_SAMPLES)
    sample = Image.fromarray(np.concatenate(frames[::step], axis=0))
    palette = sample.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
    ]
    duration = 1000.0 / fps  # GIF stores 10 ms steps
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=duration, loop=0)  # fmt: skip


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


def write_paraview(path, records, static_solids):
    """A ParaView time series: `path` (run.pvd) lists, for each record's time, the water
    (run/run_00000.vtu: the particles as vertices with velocity in m/s, density in kg/m^3 and
    pressure in Pa) and, where the scene has any, the solids and rigid bodies
    (run/run_solids_00000.vtu: boxes as quads and discs as polygons, `body` 1 for a rigid body)
    of that frame, at z = 0: `static_solids` as (min, max) boxes in m in every frame, the
    records' `shapes` (Simulation.shapes rows) where they are then. The frames are written
    into a temporary folder that replaces run/ when complete, then the .pvd, so an interrupted
    run leaves the last complete series."""
    import meshio

    path = Path(path)
    folder = path.with_suffix("")
    stem = path.stem
    staging = Path(tempfile.mkdtemp(prefix=f".{stem}.", dir=path.parent))
    try:
        entries = []
        for k, record in enumerate(records):
            water = f"{stem}_{k:05d}.vtu"
            _water_mesh(meshio, record).write(staging / water, file_format="vtu")
            entries.append((record["time"], 0, water))
            solids = _solids_mesh(meshio, static_solids, record.get("shapes", np.zeros((0, 7))))
            if solids is not None:
                name = f"{stem}_solids_{k:05d}.vtu"
                solids.write(staging / name, file_format="vtu")
                entries.append((record["time"], 1, name))
        _replace_folder(staging, folder)
        _atomic(path, lambda tmp: Path(tmp).write_text(_pvd(entries, folder.name)))
    finally:
        if staging.exists():
            shutil.rmtree(staging)


def _water_mesh(meshio, record):
    x, n = np.asarray(record["x"], np.float64), len(record["rho"])
    flat = np.zeros((n, 1))
    return meshio.Mesh(
        np.hstack([x, flat]),
        [("vertex", np.arange(n).reshape(-1, 1))],
        point_data={
            "velocity": np.hstack([np.asarray(record["v"], np.float64), flat]),
            "density": np.asarray(record["rho"], np.float64),
            "pressure": np.asarray(record["p"], np.float64),
        },
    )


def _solids_mesh(meshio, static_solids, shapes):
    """The static boxes and the moving solids' and bodies' shapes (Simulation.shapes rows), or
    None where there are none."""
    quads = [(_box(lo, hi), 0.0) for lo, hi in static_solids]
    discs = []
    for kind, cx, cy, angle, hx, hy, body in np.asarray(shapes).reshape(-1, 7):
        if kind == 0:
            quads.append((_turned_box((cx, cy), angle, (hx, hy)), body))
        else:
            discs.append((_disc((cx, cy), hx), body))
    blocks = [b for b in (quads, discs) if b]
    if not blocks:
        return None
    points, cells, bodies = [], [], []
    for block in blocks:
        corners = len(block[0][0])
        first = sum(len(p) for p in points)
        ids = first + np.arange(len(block) * corners).reshape(len(block), corners)
        points += [corners_xy for corners_xy, _ in block]
        cells.append(("quad" if corners == 4 else "polygon", ids))
        bodies.append(np.array([body for _, body in block], np.float64))
    xy = np.concatenate(points)
    return meshio.Mesh(np.hstack([xy, np.zeros((len(xy), 1))]), cells, cell_data={"body": bodies})


def _box(lo, hi):
    return np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]], float)


def _turned_box(centre, angle, half):
    c, s = np.cos(angle), np.sin(angle)
    local = _box((-half[0], -half[1]), half)
    return np.asarray(centre) + local @ np.array([[c, s], [-s, c]])


def _disc(centre, radius):
    t = np.linspace(0.0, 2.0 * np.pi, DISC_SIDES, endpoint=False)
    return np.asarray(centre) + radius * np.stack([np.cos(t), np.sin(t)], axis=1)


def _replace_folder(staging, folder):
    """Move the complete `staging` folder onto `folder`, the old one (if any) removed after."""
    old = None
    if folder.exists():
        old = folder.with_name(f".{folder.name}.old")
        if old.exists():
            shutil.rmtree(old)
        folder.rename(old)
    staging.rename(folder)
    if old is not None:
        shutil.rmtree(old)


def _pvd(entries, folder):
    """The .pvd collection: one DataSet per (time, part, file), the files under `folder`."""
    rows = "\n".join(
        f'    <DataSet timestep="{t:.9g}" part="{part}" file="{folder}/{name}"/>'
        for t, part, name in entries
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n"
    )
