"""Command line: `python main.py` opens the window; `python main.py --headless --out bucket.gif`
and friends write files.

Every bad input ends in one line on standard error and exit status 2; a run that
diverges writes the frames it has, says so, and exits with status 3.
"""

import argparse
import math
import sys
import time
from pathlib import Path

from . import registry
from .app import ROOM
from .config.errors import ConfigError, SimulationDiverged, SPHError
from .config.params import QUALITIES
from .config.runtime import CHOICES
from .config.scene import available
from .io.render import STYLES


def epilog():
    """The other commands, the methods (from the registry) and every --set parameter."""
    lines = [
        "other commands:",
        "  python main.py bench [--quick]   the speed-accuracy matrix",
        "  python main.py paper             the paper's Figures 2-4 beside ours",
        "  python main.py validate [--quick] each surface tension against Laplace and Rayleigh",
        "  python main.py soak              a scripted user plays with the keys for 60 s",
        "",
    ]
    for methods in registry.CHOOSERS:
        lines.append(f"{methods.parameter} (default {methods.default}):")
        lines += [f"  {entry.name:<18} {entry.help}" for entry in methods.entries.values()]
        lines.append("")
    lines.append("parameters for --set (also the keys of a scene file's [params] table):")
    for name, spec in registry.PARAMETERS.items():
        lines.append(f"  {name:<18} {spec.help}" + (f" [{spec.unit}]" if spec.unit else ""))
    return "\n".join(lines)


def quality_help():
    """What each speed-accuracy preset changes, solver by solver (from their QUALITY)."""
    parts = []
    for quality in QUALITIES:
        changes = []
        for entry in registry.PRESSURE_SOLVERS.entries.values():
            preset = entry.method.QUALITY.get(quality, {})
            if preset:
                factors = ", ".join(f"{name} x{factor:g}" for name, factor in preset.items())
                changes.append(f"{entry.name} {factors}")
        parts.append(f"{quality}: {'; '.join(changes) or 'the scene as written'}")
    return ("speed-accuracy preset (default balanced); " + ". ".join(parts)).replace("%", "%%")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ConfigError(message)


def build_parser():
    parser = _Parser(
        prog="python main.py",
        description="2D SPH water in Taichi: buckets, drops, dam breaks.",
        epilog=epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--headless",
        action="store_true",
        help="no window: simulate the scene's duration and write --out",
    )
    parser.add_argument(
        "--out",
        metavar="FILE",
        help="output: .gif, .mp4 (needs imageio-ffmpeg), .png (the last frame) or .pvd (a "
        "ParaView time series: the water, solids and bodies of every frame)",
    )
    parser.add_argument(
        "--scene",
        default="bucket",
        metavar="NAME|FILE",
        help=f"a scene shipped in taichi_sph/scenes ({', '.join(available())}) or a .toml file",
    )
    parser.add_argument(
        "--model", choices=registry.SURFACE_TENSION.names(), help="surface-tension model"
    )
    parser.add_argument(
        "--solver",
        choices=registry.PRESSURE_SOLVERS.names(),
        help=f"pressure solver (default: the scene's, else {registry.PRESSURE_SOLVERS.default})",
    )
    parser.add_argument("--quality", choices=QUALITIES, default="balanced", help=quality_help())
    parser.add_argument(
        "--particles", type=int, metavar="N", help="fluid particles (sets the spacing)"
    )
    parser.add_argument(
        "--capacity",
        type=int,
        metavar="N",
        help=f"most fluid particles, room for spills and drops (default: automatic; "
        f"{ROOM}x the scene's particles in the window)",
    )
    parser.add_argument("--duration", type=float, metavar="S", help="simulated seconds")
    parser.add_argument("--fps", type=int, metavar="N", help="frames per simulated second")
    parser.add_argument("--size", metavar="WxH", help="frame size in pixels, for example 640x480")
    parser.add_argument(
        "--render",
        choices=STYLES,
        default=STYLES[0],
        help="how the water is drawn: surface (default: one body with a smooth free surface, "
        "loose particles as spray) or particles (a soft dot each); the window's w switches",
    )
    parser.add_argument(
        "--arch",
        choices=CHOICES,
        default="auto",
        help="Taichi backend; auto (default): CUDA, Metal or a hardware Vulkan where present, "
        "else cpu",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any parameter below (repeatable)",
    )
    parser.add_argument(
        "--dump", metavar="FILE.npz", help="write every frame's particle states to a .npz file"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def parse_size(text):
    width, sep, height = (text or "").lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        size = None
    if not sep or size is None or min(size) < 16 or max(size) > 4096:
        raise ConfigError(
            f"--size '{text}' must be WIDTHxHEIGHT in pixels, each 16 to 4096, like 640x480"
        )
    return size


def overrides_from(args):
    """The parameter overrides that the flags ask for, by PARAMS names."""
    out = dict(registry.PARAMETERS.parse_assignment(text) for text in args.set)
    for flag, name in (
        ("model", "surface_tension"),
        ("solver", "pressure_solver"),
        ("particles", "particles"),
        ("capacity", "capacity"),
        ("duration", "duration"),
        ("fps", "fps"),
    ):
        if getattr(args, flag) is not None:
            out[name] = getattr(args, flag)
    return out


def main(argv=None):
    try:
        return run(argv)
    except SPHError as err:
        print(f"error: {err}", file=sys.stderr)
        return 3 if isinstance(err, SimulationDiverged) else 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def run(argv):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["bench"]:
        return bench(argv[1:])
    if argv[:1] == ["paper"]:
        return paper(argv[1:])
    if argv[:1] == ["soak"]:
        return soak(argv[1:])
    if argv[:1] == ["validate"]:
        return validate(argv[1:])
    args = build_parser().parse_args(argv)
    from .io import export
    from .simulation import configured_scene

    scene = configured_scene(args.scene, args.quality, **overrides_from(args))
    if args.out:
        export.check_output_path(args.out, suffixes=export.OUT_SUFFIXES)
    if args.dump:
        export.check_output_path(args.dump, suffixes=(".npz",))
    if not args.headless:
        return window(scene, args)
    if not args.out and not args.dump:
        raise ConfigError("--headless needs --out FILE (.gif, .mp4, .png, .pvd) or --dump FILE.npz")
    return headless(scene, parse_size(args.size) if args.size else scene.render_size, args)


def bench(argv):
    """python main.py bench [--quick] [--out-dir DIR]: the speed-accuracy matrix (bench.py)."""
    parser = _Parser(prog="python main.py bench", description=bench_module_doc())
    parser.add_argument(
        "--quick", action="store_true", help="the small matrix (under two minutes on 2 cores)"
    )
    parser.add_argument(
        "--out-dir",
        default="bench",
        metavar="DIR",
        help="where bench.md, .csv and .png go (default bench/)",
    )
    parser.add_argument(
        "--peers",
        metavar="DIR",
        help="also time SPlisHSPlasH on its 2D dam break beside this project, with the scripts "
        "in DIR (../shared/peers: they install pysplishsplash on first use)",
    )
    args = parser.parse_args(argv)
    from .tools import bench as bench_module

    if args.peers is not None and not (Path(args.peers) / "run_splishsplash.sh").is_file():
        raise ConfigError(f"--peers {args.peers}: no run_splishsplash.sh there")
    bench_module.run(args.quick, args.out_dir, args.peers)
    return 0


def paper(argv):
    """python main.py paper [--out-dir DIR]: the paper's Figures 2-4 beside ours (paper.py)."""
    parser = _Parser(
        prog="python main.py paper", description="The paper's three experiments at 625 particles."
    )
    parser.add_argument(
        "--out-dir", default="paper", metavar="DIR", help="where the PNG strips go (default paper/)"
    )
    args = parser.parse_args(argv)
    from .tools import paper as paper_module

    paper_module.run(args.out_dir)
    return 0


def validate(argv):
    """python main.py validate [--quick] [--model M] [--solver S] [--out-dir DIR]
    (tools/validate.py)."""
    from .tools import validate as validate_module

    parser = _Parser(
        prog="python main.py validate", description=validate_module.__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"only the paper's resolution ({validate_module.RESOLUTIONS[0]})",
    )
    models = registry.SURFACE_TENSION.live_methods()
    parser.add_argument("--model", choices=[*models, "all"], default="all", help="default all")
    parser.add_argument(
        "--solver",
        choices=[*registry.PRESSURE_SOLVERS.names(), "all"],
        help=f"pressure solver, or all (default {registry.PRESSURE_SOLVERS.default})",
    )
    parser.add_argument(
        "--resolutions",
        type=_resolutions,
        metavar="N,N,...",
        help="particles in the square drop, each a resolution (default "
        + ",".join(str(r) for r in validate_module.RESOLUTIONS)
        + "; 10,000 takes minutes a check)",
    )
    parser.add_argument(
        "--out-dir",
        default="validate",
        metavar="DIR",
        help="where validate.csv, .md and .png go (default validate/)",
    )
    parser.add_argument("--arch", choices=CHOICES, default="auto")
    args = parser.parse_args(argv)
    models = models if args.model == "all" else (args.model,)
    validate_module.run(args.quick, args.out_dir, args.solver, models, args.arch, args.resolutions)
    return 0


def _solid_boxes(scene, sim):
    """(min, max) of the domain's walls (where it has them) and of the static solids."""
    from .boundary.sampling import domain_wall_boxes, wall_band

    walls = ()
    if scene.walls:
        walls = domain_wall_boxes(scene.domain, wall_band(sim.spacing, sim.support_radius))
    return (*walls, *((box.min, box.max) for box in scene.static_solids))


def _resolutions(text):
    """'625,2500,10000' -> (625, 2500, 10000): whole numbers of at least 16."""
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        values = ()
    if not values or min(values) < 16:
        raise argparse.ArgumentTypeError(
            f"'{text}' is not a list of particle counts of at least 16, such as 625,2500"
        )
    return values


def soak(argv):
    """python main.py soak [--solver S|all] [--seconds T] [--seed N]: the scripted user
    (tools/soak.py)."""
    from .tools import soak as soak_module

    parser = _Parser(prog="python main.py soak", description=soak_module.__doc__.split("\n\n")[0])
    parser.add_argument(
        "--solver", choices=[*registry.PRESSURE_SOLVERS.names(), "all"], default="all"
    )
    parser.add_argument(
        "--seconds", type=float, default=60.0, metavar="T", help="simulated seconds (default 60)"
    )
    parser.add_argument("--seed", type=int, default=1, help="where the drops land (default 1)")
    parser.add_argument("--scene", default="bucket", metavar="NAME|FILE")
    parser.add_argument(
        "--particles", type=int, metavar="N", help="fluid particles (default: the scene's)"
    )
    parser.add_argument("--arch", choices=CHOICES, default="auto")
    args = parser.parse_args(argv)
    if not 0 < args.seconds <= 1e4:
        raise ConfigError(f"--seconds {args.seconds:g} must be above 0 and at most 10000")
    from .config import runtime

    runtime.init(args.arch)
    solvers = registry.PRESSURE_SOLVERS.names() if args.solver == "all" else [args.solver]
    reports = [
        soak_module.run(solver, args.seconds, args.seed, args.scene, args.particles)
        for solver in solvers
    ]
    for report in reports:
        print(report.line(), flush=True)
    return 0 if all(r.ok for r in reports) else 3


def bench_module_doc():
    from .tools import bench as bench_module

    return bench_module.__doc__.split("\n\n")[0]


def start(scene, size, panel_width=0, arch=None, kind=None, style=STYLES[0]):
    """The Simulation (or `kind`, a class of the same calls) and its Renderer, announced in
    one line on standard error."""
    from .io.render import Renderer
    from .simulation import Simulation

    sim = (kind or Simulation)(scene, arch=arch)
    print(
        f"taichi_sph: scene {scene.name}, {sim.particle_count} particles "
        f"(capacity {sim.capacity}), solver {sim.params['pressure_solver']}, "
        f"model {sim.params['surface_tension']}, arch {sim.arch}",
        file=sys.stderr,
    )
    return sim, Renderer(sim, size, panel_width, style)


def window(scene, args):
    if args.out or args.dump:
        raise ConfigError(
            "--out and --dump need --headless; in the window, g records a GIF and f saves a PNG"
        )
    from .app import loop, window
    from .app.worker import RemoteSimulation

    window.check_display()
    size = parse_size(args.size) if args.size else loop.window_size(scene)
    if (
        scene.window_particles
        and args.particles is None
        and not any(s.startswith("particles=") for s in args.set)
    ):
        scene = scene.with_params(particles=scene.window_particles)
    sim, renderer = start(
        loop.with_room(scene),
        *loop.picture(size, scene),
        arch=args.arch,
        kind=RemoteSimulation,
        style=args.render,
    )
    with sim:  # the steps in a worker process, the drawing here (app/worker.py)
        return loop.run(sim, renderer, f"taichi_sph: {scene.name}", size=size)


def headless(scene, size, args):
    from .io import export
    from .io.recorder import FrameRecorder, advance_through

    started = time.perf_counter()
    scene = scene.without_key_motions()  # no window, no tilt keys
    sim, renderer = start(scene, size, arch=args.arch, style=args.render)
    fps = sim.params["fps"]
    frame_count = max(
        1, math.ceil(sim.duration * fps - 1e-9)
    )  # the last frame lands on the duration
    paraview = bool(args.out) and Path(args.out).suffix.lower() == export.PARAVIEW_SUFFIX
    frames_out = bool(args.out) and not paraview
    recorder = FrameRecorder(
        sim, renderer if frames_out else None, dump=bool(args.dump) or paraview
    )
    recorder.capture()
    error = None
    try:
        with _progress(args.quiet) as progress:
            task = progress.add_task(scene.name, total=frame_count)

            def frame(k):
                recorder.capture()
                progress.update(task, completed=k)

            advance_through(
                sim, [min(k / fps, sim.duration) for k in range(1, frame_count + 1)], frame
            )
    except (SimulationDiverged, KeyboardInterrupt) as err:
        error = err
    if frames_out:
        export.write_frames(args.out, recorder.frames, fps)
    if paraview:
        export.write_paraview(args.out, recorder.records, _solid_boxes(scene, sim))
    if args.dump:
        export.write_dump(args.dump, recorder.records)
    wall = time.perf_counter() - started
    print(
        f"{scene.name}: {sim.particle_count} particles, {sim.steps} steps, "
        f"{sim.time:.3f} s simulated, "
        f"{wall:.1f} s wall, {sim.steps / wall:.0f} steps/s, binding limit {sim.binding_limit}, "
        f"{sim.status_text(mean=True)}"
    )
    if error is not None:
        kept = f"{len(recorder)} frames kept, output truncated"
        if isinstance(error, KeyboardInterrupt):
            print(f"interrupted: {kept}", file=sys.stderr)
            return 130
        raise SimulationDiverged(f"{error}; {kept}", error.quantity, error.time)
    return 0


def _progress(quiet):
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} frames"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=quiet,
    )
