"""`python main.py bench [--quick]`: what each setting costs and what it gets right, for
every registered pressure solver (taichi_sph/registry.py).

Cost rows time the bucket scene (Becker) at particle counts from the paper's 625 up; the
`bucket run` rows run it at 625 from the start through the splash (the real-time factor);
accuracy rows run scenes whose right answer is known: a closed tank at rest (density
error, hydrostatic pressure error, energy drift), the square drop (roundness and the time
it takes to settle) and the dam break (the front against a reference solver's at the same
resolution), each solver as the scene is written and with each of its `BENCH_SETTINGS`
(what trades its speed for accuracy: factors on the scene's values), at two resolutions and
with each surface-tension model. The full matrix adds a million-particle scale row. The
table is printed, and written as Markdown, CSV and (where matplotlib is installed) an
error-against-cost PNG.
"""

import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import registry
from ..config.scene import Scene
from ..io.recorder import advance_through, frame_times
from ..simulation import Simulation, configured_scene
from .metrics import density_error, front_position, hydrostatic_error, roundness

TANK = {
    "domain": {"size": [0.4, 0.3], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.4, 0.2]}],
    # the gravity loaded over 0.25 s (Adami et al. 2012's tank): at once, WCSPH's start, at rest
    # density and uncompressed, rings for seconds (docs/walls.md)
    "params": {"particles": 800, "surface_tension": "none", "sound_speed": 20.0,
               "viscosity": 1e-3, "gravity_ramp": 0.25},
}  # fmt: skip
# Tanks at rest, (label, width, depth, particles): 20 and 40 spacings deep at 1 cm, and 32 at
# 6.3 mm (full matrix only); averaged over REST_WINDOW after REST_SETTLE seconds.
REST_TANKS = (("20 deep", 0.4, 0.2, 800), ("40 deep", 0.2, 0.4, 800))
REST_TANK_FINE = ("32 deep", 0.4, 0.2, 2000)
REST_SETTLE, REST_WINDOW = 1.0, 0.5
COLUMNS = (
    "case",
    "particles",
    "solver",
    "model",
    "setting",
    "steps",
    "iterations",
    "iterations_per_sim_s",
    "max_speed",
    "wall_per_sim_s",
    "particle_steps_per_s",
    "startup_s",
    "bytes_per_particle",
    "density_err_mean",
    "density_err_max",
    "hydrostatic_err",
    "energy_drift",
    "roundness",
    "settle_s",
    "front_err",
)
# The dam break's fronts are compared with this solver's: WCSPH without the artificial
# viscosity that only its stiff equation of state needs.
DAM_BREAK_REFERENCE = ("wcsph", {"alpha": 0.0})


def solvers():
    """The registered pressure solvers' names, in registry order."""
    return registry.PRESSURE_SOLVERS.names()


def settings(solver):
    """The scene as written ({}), then each of the solver's BENCH_SETTINGS."""
    return ({}, *registry.PRESSURE_SOLVERS[solver].method.BENCH_SETTINGS)


def label(setting):
    """'time_step_factor x1.5' for a setting, '' for the scene as written."""
    return ", ".join(f"{name} x{factor:g}" for name, factor in setting.items())


def simulation(scene, setting=None, **overrides):
    """A Simulation of `scene` with `overrides`, then the setting's factors applied to the
    values in force."""
    configured = configured_scene(scene, **overrides)
    if setting:
        in_force = {**registry.PARAMETERS.defaults(), **configured.params}
        configured = configured_scene(
            configured, **{k: in_force[k] * f for k, f in setting.items()}
        )
    return Simulation(configured)


def cost_row(particles, solver):
    """Bucket with Becker: start-up (warm kernel cache) and the cost of the steps of about a
    million particle-steps (at least 50) during the fall."""
    steps = max(50, min(2000, 1_000_000 // particles))
    started = time.perf_counter()
    sim = Simulation.from_scene(
        "bucket", particles=particles, surface_tension="becker", pressure_solver=solver
    )
    sim.step()
    startup = time.perf_counter() - started
    sim.advance(0.01)  # past the first, cheap steps while the block falls
    t0, k0, s0 = time.perf_counter(), sim.steps, sim.time
    sim.step(steps)
    wall = time.perf_counter() - t0
    return {
        **_run_columns("bucket cost", sim, wall, sim.steps - k0, sim.time - s0),
        "startup_s": startup,
    }


def rest_row(solver, label, width, depth, particles, options=None):
    """A tank at rest, with `options` ({parameter: value}) set: the density solve's iterations
    a step and per simulated second, averaged over REST_WINDOW after REST_SETTLE seconds, the
    fastest particle in that window, and the hydrostatic RMS of the window's mean pressure
    (every particle deeper than 3 spacings, relative to rho0 g H)."""
    options = options or {}
    params = {**TANK["params"], "particles": particles, "pressure_solver": solver, **options}
    tank = Scene.from_dict(
        {
            "domain": {"size": [width, depth + 0.1], "walls": True},
            "fluid": [{"min": [0.0, 0.0], "max": [width, depth]}],
            "params": params,
        }
    )
    sim = Simulation(tank)
    sim.advance(REST_SETTLE)
    before, steps_before = _total_iterations(sim), sim.steps
    pressures, fastest = [], 0.0

    def sample():
        nonlocal fastest
        s = sim.state()
        pressures.append(s["p"])
        fastest = max(fastest, float(np.abs(s["v"]).max()))

    wall, steps = timed_advance(sim, REST_WINDOW, sample, 25)
    x = sim.state()["x"]
    deep = x[:, 1] < depth - 3 * sim.spacing
    expected = 1000.0 * 9.81 * (depth - x[deep, 1])
    error = np.sqrt(np.mean((np.mean(pressures, axis=0)[deep] - expected) ** 2))
    iterations = _total_iterations(sim) - before
    row = _run_columns(f"at rest {label}", sim, wall, steps, REST_WINDOW)
    per_step = iterations / max(1, sim.steps - steps_before)
    row["setting"] = ", ".join(f"{name}={value:g}" for name, value in options.items())
    return {**row, "iterations": per_step or None, "max_speed": fastest,
            "iterations_per_sim_s": iterations / REST_WINDOW or None,
            "hydrostatic_err": error / (1000.0 * 9.81 * depth)}  # fmt: skip


def rest_rows(solver, *tank):
    """`rest_row` of the tank as written, then with each of the solver's REST_OPTIONS."""
    yield rest_row(solver, *tank)
    for options in registry.PRESSURE_SOLVERS[solver].method.REST_OPTIONS:
        yield rest_row(solver, *tank, options)


def splash_row(solver, particles=1500, start=0.3, seconds=0.5):
    """The bucket's impact at the window's resolution: the solve's iterations a step and the
    cost from `start` (the block meets the floor) for `seconds`."""
    sim = Simulation.from_scene("bucket", particles=particles, pressure_solver=solver)
    sim.advance(start)
    before, steps_before = _total_iterations(sim), sim.steps
    t0 = time.perf_counter()
    sim.advance(seconds)
    wall = time.perf_counter() - t0
    steps = sim.steps - steps_before
    iterations = _total_iterations(sim) - before
    return {**_run_columns("splash", sim, wall, steps, seconds),
            "iterations": iterations / max(1, steps) or None,
            "iterations_per_sim_s": iterations / seconds or None}  # fmt: skip


def _total_iterations(sim):
    """The density solve's iterations since the solver took over (0 for an explicit one)."""
    return sim.status()["mean_iterations"] * sim.steps


def splishsplash_rows(peers, seconds=1.0, threads=2):
    """SPlisHSPlasH 2.19's DFSPH on its own 2D dam break (22,201 particles) and this project's
    default solver on the same geometry (`peers`/dam_break_splishsplash.toml), one after the
    other: simulated seconds per wall second over `seconds`, and the largest density reached.
    Needs the comparison scripts of ../shared/peers (they install pysplishsplash into a cache
    venv on first use); returns no rows where they are missing or fail."""
    script, scene = Path(peers) / "run_splishsplash.sh", Path(peers) / "dam_break_splishsplash.toml"
    if not script.is_file() or not scene.is_file():
        return []
    args = ["bash", str(script), "0.005", str(threads), str(seconds), "4"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=3600)
    found = [line for line in out.stdout.splitlines() if line.startswith("BENCH ")]
    if not found:
        return []
    figures = dict(item.split("=") for item in found[-1].split()[1:])
    timed = seconds * int(figures["timed_steps"]) / int(figures["steps_total"])
    theirs_wall = float(figures["wall"])
    steps = int(figures["timed_steps"])
    theirs = {"case": "splishsplash dam break", "particles": 22201, "solver": "SPlisHSPlasH 2.19",
              "model": "none", "setting": "DFSPH, its tolerances", "steps": steps,
              "wall_per_sim_s": theirs_wall / timed,
              "particle_steps_per_s": 22201 * steps / theirs_wall}  # fmt: skip
    sim = Simulation.from_scene(str(scene))
    sim.advance(1e-4)  # compiled before the clock starts
    steps_before, t0, densest = sim.steps, time.perf_counter(), 0.0
    while sim.time < seconds - 1e-9:
        sim.advance(min(1.0 / 30.0, seconds - sim.time))
        densest = max(densest, float(sim.state()["rho"].max()) / sim.params["rest_density"])
    wall = time.perf_counter() - t0
    ours = _run_columns("splishsplash dam break", sim, wall, sim.steps - steps_before, sim.time)
    ours["setting"] = f"{theirs_wall / timed / (wall / sim.time):.2f} x SPlisHSPlasH's speed"
    ours["density_err_max"] = densest - 1.0
    return [theirs, ours]


def scale_row(solver, steps=10):
    """The wide dam break at a million particles: the cost of a step and the memory a particle
    takes (the growth of the process's resident memory over the build, per particle: the first
    row's, since the process keeps its peak)."""
    before = _resident_bytes()
    started = time.perf_counter()
    sim = Simulation.from_scene("dam_break_wide", pressure_solver=solver)
    sim.step()
    startup = time.perf_counter() - started
    per_particle = (_resident_bytes() - before) / sim.particle_count
    t0, k0, s0 = time.perf_counter(), sim.steps, sim.time
    sim.step(steps)
    wall = time.perf_counter() - t0
    return {
        **_run_columns("scale", sim, wall, sim.steps - k0, sim.time - s0),
        "startup_s": startup,
        "bytes_per_particle": per_particle,
    }


def _resident_bytes():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def real_time_row(seconds, solver):
    """The paper's Figure 4 at its 625 particles, Becker on, from the start: the fall, the
    splash and the settling, as a user runs it."""
    sim = Simulation.from_scene(
        "bucket", particles=625, surface_tension="becker", pressure_solver=solver
    )
    sim.step()  # compiled before the clock starts
    t0, k0, s0 = time.perf_counter(), sim.steps, sim.time
    sim.advance(seconds)
    wall = time.perf_counter() - t0
    return _run_columns("bucket run", sim, wall, sim.steps - k0, sim.time - s0)


def timed_advance(sim, seconds, sample, samples=10):
    """Advance in `samples` slices, calling sample() after each (its time is not counted);
    returns (wall seconds, steps)."""
    steps = sim.steps
    wall = advance_through(sim, frame_times(sim.time, seconds, samples), lambda _: sample())
    return wall, sim.steps - steps


def tank_row(solver, setting=None, particles=800, seconds=1.0):
    """Closed tank at rest: density and hydrostatic errors (averaged over the second half) and
    energy drift, from 0.05 s after its gravity's ramp."""
    tank = Scene.from_dict({**TANK, "params": {**TANK["params"], "particles": particles}})
    sim = simulation(tank, setting, pressure_solver=solver)
    energies, pressures = [], []

    def sample():
        s = sim.state()
        energies.append(
            0.5 * sim.mass * np.sum(s["v"] ** 2) + sim.mass * 9.81 * np.sum(s["x"][:, 1])
        )
        pressures.append(s["p"])

    sim.advance(TANK["params"]["gravity_ramp"] + 0.05)
    wall, steps = timed_advance(sim, seconds, sample)
    s = sim.state()
    mean_p = np.mean(pressures[len(pressures) // 2 :], axis=0)
    err_mean, err_max = density_error(s["rho"], 1000.0)
    return {
        **_run_columns("tank", sim, wall, steps, seconds, setting),
        "density_err_mean": err_mean,
        "density_err_max": err_max,
        "hydrostatic_err": hydrostatic_error(s["x"], mean_p, 1000.0, 9.81, 0.2, 2 * sim.spacing),
        "energy_drift": (max(energies) - min(energies)) / np.mean(energies),
    }


def drop_row(model, solver, setting=None, seconds=0.5):
    """Square drop: roundness at the end and when it settled (last change above 0.01)."""
    sim = simulation("drop", setting, surface_tension=model, pressure_solver=solver)
    sim.step()  # compiled before the clock starts
    history = []
    wall, steps = timed_advance(
        sim, seconds, lambda: history.append((sim.time, roundness(sim.state()["x"])))
    )
    final = history[-1][1]
    unsettled = [t for t, r in history if abs(r - final) > 0.01]
    return {
        **_run_columns("drop", sim, wall, steps, seconds, setting),
        "roundness": final,
        "settle_s": max(unsettled, default=0.0),
    }


def dam_break_rows(particles, seconds=0.3, samples=6):
    """The dam break's surge front x(t) until it meets the far wall: the reference solver
    (DAM_BREAK_REFERENCE), then every solver as the scene is written, at one resolution;
    front_err is the largest |x - x_ref| / x_ref over the samples."""
    reference, extra = DAM_BREAK_REFERENCE
    cases = [("dam break reference", {"pressure_solver": reference, **extra})]
    cases += [("dam break", {"pressure_solver": solver}) for solver in solvers()]
    fronts, rows = [], []
    for case, overrides in cases:
        sim = Simulation.from_scene("dam_break", particles=particles, **overrides)
        sim.step()  # compiled before the clock starts
        front = []

        def sample(sim=sim, front=front):
            front.append(front_position(sim.state()["x"]))

        wall, steps = timed_advance(sim, seconds, sample, samples)
        fronts.append(np.array(front))
        rows.append(_run_columns(case, sim, wall, steps, seconds))
    for row, front in zip(rows, fronts):
        row["front_err"] = float(np.max(np.abs(front - fronts[0]) / fronts[0]))
    return rows


def _run_columns(case, sim, wall, steps, seconds, setting=None):
    status = sim.status()
    return {
        "case": case,
        "particles": sim.particle_count,
        "solver": status["solver"],
        "model": sim.params["surface_tension"],
        "setting": label(setting or {}),
        "steps": steps,
        "iterations": status["mean_iterations"] or None,
        "wall_per_sim_s": wall / seconds,
        "particle_steps_per_s": sim.particle_count * steps / wall,
    }


def cold_start_seconds():
    """Seconds from a fresh process to the first bucket step with an empty kernel cache. The
    process starts in the folder that holds this package (`python -c` puts its working
    folder first on the path), so a second checkout times its own code, not the caller's."""
    package_root = Path(__file__).resolve().parents[2]
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": cache, "TI_SKIP_VERSION_CHECK": "ON"}
        code = (
            "import time; t = time.perf_counter(); from taichi_sph import Simulation; "
            "s = Simulation.from_scene('bucket', particles=625); s.step(); "
            "print(time.perf_counter() - t)"
        )
        out = subprocess.run([sys.executable, "-c", code], env=env, cwd=package_root,
                             capture_output=True, text=True, check=True)  # fmt: skip
        return float(out.stdout.strip().splitlines()[-1])


def matrix(quick, peers=None):
    """The rows, solver by solver where a case compares them; with `peers` (a folder of
    ../shared/peers' scripts), the SPlisHSPlasH rows."""
    sizes = (625, 1500, 22000) if quick else (625, 1500, 10000, 22000, 100000)
    models = registry.SURFACE_TENSION.live_names()
    for solver in solvers():
        yield from (cost_row(n, solver) for n in sizes)
    for solver in solvers():
        yield real_time_row(1.0 if quick else 4.0, solver)
    for solver in solvers():
        for tank in REST_TANKS:
            yield from rest_rows(solver, *tank)
        if not quick:
            yield rest_row(solver, *REST_TANK_FINE)
        yield splash_row(solver)
    for solver in solvers():
        yield from (tank_row(solver, setting) for setting in settings(solver))
        if not quick:
            yield from (tank_row(solver, setting, particles=3200) for setting in settings(solver))
    for solver in solvers():
        yield from (drop_row(model, solver) for model in models)
        if not quick:
            yield from (drop_row("becker", solver, setting) for setting in settings(solver)[1:])
    yield from dam_break_rows(1500 if quick else 3000)
    if not quick:
        yield from (scale_row(solver) for solver in solvers())
    if peers is not None:
        yield from splishsplash_rows(peers)


def run(quick, out_dir, peers=None):
    """Run the matrix, print it, and write bench.md, bench.csv and bench.png into out_dir."""
    from rich.console import Console
    from rich.table import Table

    console = Console(width=220)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cold = cold_start_seconds()
    rows = []
    for row in matrix(quick, peers):
        rows.append(row)
        console.print(
            f"  {row['case']:<12} {row['particles']:>7} particles  {row['solver']:<6} "
            f"{row['model']:<10} "
            f"{row['particle_steps_per_s'] / 1e6:6.2f} M particle-steps/s, "
            f"{row['wall_per_sim_s']:.3g} wall s per simulated s",
            highlight=False,
        )
    table = Table(
        title=f"taichi_sph bench ({'quick' if quick else 'full'}); cold start {cold:.1f} s"
    )
    for column in COLUMNS:
        table.add_column(column, justify="right")
    for row in rows:
        table.add_row(*(_fmt(row.get(c)) for c in COLUMNS))
    console.print(table)
    _write_csv(out_dir / "bench.csv", rows)
    _write_markdown(out_dir / "bench.md", rows, cold)
    _plot(out_dir / "bench.png", rows, console)
    return rows


def _label(row):
    """A point's label in the plot: the solver, the model, what was varied and the size."""
    setting = f" {row['setting']}" if row["setting"] else ""
    return f"{row['solver']} {row['model']}{setting} n {row['particles']}"


def _fmt(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def _write_csv(path, rows):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def _write_markdown(path, rows, cold):
    lines = [
        f"Cold start (empty kernel cache, bucket, first step): {cold:.1f} s",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    lines += ["| " + " | ".join(_fmt(r.get(c)) for c in COLUMNS) + " |" for r in rows]
    Path(path).write_text("\n".join(lines) + "\n")


def _plot(path, rows, console):
    try:
        import matplotlib
    except ImportError:
        console.print(
            "matplotlib is not installed (pip install -e '.[bench]'): no bench.png", markup=False
        )
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    style = {
        solver: (marker, f"C{k}") for k, (solver, marker) in enumerate(zip(solvers(), "osD^v<>"))
    }
    panels = (
        (axes[0], "tank", "hydrostatic_err", "tank: hydrostatic pressure error"),
        (axes[1], "drop", "roundness", "square drop: final roundness"),
        (axes[2], "dam break", "front_err", "dam break: front against the reference's"),
    )
    for ax, case, metric, title in panels:
        for r in (r for r in rows if r["case"].startswith(case)):
            marker, colour = style.get(r["solver"], ("x", "k"))
            ax.scatter(r["wall_per_sim_s"], r[metric], marker=marker, color=colour)
            ax.annotate(_label(r), (r["wall_per_sim_s"], r[metric]), fontsize=7)
        ax.set_xlabel("wall seconds per simulated second")
        ax.set_ylabel(title)
        ax.set_xscale("log")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
