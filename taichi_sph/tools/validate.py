"""`python main.py validate`: each surface-tension model against what any surface tension must
do, at the paper's resolution (625 particles in the square drop) and at 4x that (2,500).

- Roundness: the paper's square drop, against time (it should end round, >= 0.95 by 1 s).
- Laplace: the pressure inside a round drop at rest, delta p = sigma / R in 2D (Young-Laplace
  with one principal curvature), for three radii and sigma from the slope over them, with the
  solver's pressure converged (an implicit solve's own tolerance leaves more pressure than
  sigma / R).
- Rayleigh: the mode-2 oscillation of a slightly elliptic drop, whose undamped angular
  frequency in 2D is omega^2 = n (n^2 - 1) sigma / (rho R^3) with n = 2 (Rayleigh 1879, the
  cylinder's form; Lamb, Hydrodynamics, sec. 274).
- Contact angle (models that wet the walls): a sessile drop on a floor, no gravity, against
  the angle asked for, from two starts: the paper's square set down on the floor, which must
  spread out for angles below about 125 degrees (an advancing contact line) and draw back
  above, and a film of the same area, which must draw back for angles above about 70 (a
  receding one) and spread below.

Each runs on the drop scene's physics (sigma, rho, viscosity, no gravity) with the scene's
default pressure solver unless one is named, and again with the time step 10 % shorter
(time_step_factor 0.9): the table gives each figure at the default step and its spread over
the two, and marks a figure whose spread exceeds its tolerance as noise, not a result. A
table is printed and written as CSV, Markdown and (where matplotlib is installed) a PNG.
"""

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import registry
from ..config.errors import ConfigError, SimulationDiverged
from ..config.scene import Scene
from ..io.recorder import advance_through, frame_times
from ..simulation import Simulation
from .metrics import contact_angle, roundness

MODELS = registry.SURFACE_TENSION.live_methods()  # every registered model the window offers
RESOLUTIONS = (625, 2500)  # particles in the paper's 0.02 m square drop
SQUARE_SIDE = 0.02  # m, the paper's drop
LAPLACE_RADII = (0.008, 0.012, 0.016)  # m: sigma from the slope over three
RAYLEIGH_RADIUS = SQUARE_SIDE / math.sqrt(math.pi)  # m, the square drop's own area
RAYLEIGH_STRAIN = 0.06  # the elliptic start: semi-axes R (1 + e) and R / (1 + e)
ROUND_SECONDS = 1.0
LAPLACE_SETTLE, LAPLACE_SECONDS = 0.15, 0.35  # average the pressure over [settle, seconds]
RAYLEIGH_PERIODS = 2.5  # how long the elliptic drop is watched, in Rayleigh periods
CONTACT_ANGLES = (30.0, 90.0, 150.0)  # degrees, asked of the models that wet the walls
SESSILE_DOMAIN = (0.1, 0.04)  # m, walled
SESSILE_SECONDS, SESSILE_AVERAGE = 1.5, 0.5  # the angle averaged over the last 0.5 s
# (width, height) m of the start on the floor: the square drop, and a film of its area
SESSILE_STARTS = {"square": (0.02, 0.02), "film": (0.04, 0.01)}
CONTACT_ANGLE_TOLERANCE = 5.0  # degrees
# A flat film (no gravity) across the drop scene's box: thick and long enough that its middle
# stays flat while its ends draw back, and the strip across that middle where its pairs'
# tension is summed (becker2007.py: `PairwiseCohesion.film_tension`)
FILM_SIZE = (0.06, 0.01)  # m
FILM_STRIP = 0.02  # m
FILM_SECONDS, FILM_AVERAGE = 0.1, 0.05  # the tension averaged over the last 0.05 s
# Each check runs at these time_step_factors: its figure is the first's, its spread the two's
TIME_STEP_FACTORS = (1.0, 0.9)
ROUNDNESS_TOLERANCE = 0.01  # the spread of a roundness that still reads as a result


@dataclass
class Check:
    """One measurement against the law it should obey."""

    test: str
    model: str
    particles: int  # of the run
    resolution: int  # the square drop's particle count whose spacing the run uses
    radius: float  # m (0 for the square drop)
    expected: float
    measured: float
    unit: str
    note: str = ""
    series: list = field(default_factory=list)  # (t, value) samples, for the plot
    solver: str = ""
    # over TIME_STEP_FACTORS: |difference| over the expected value (roundness: absolute)
    spread: float = float("nan")

    @property
    def error(self):
        return self.measured / self.expected - 1.0 if self.expected else float("nan")

    @property
    def tolerance(self):
        """The target the issue sets this figure (roundness: its spread's bound): Laplace and
        Rayleigh 10 % at the paper's resolution and 5 % finer, sigma from the slope 5 %."""
        if self.test == "roundness":
            return ROUNDNESS_TOLERANCE
        if self.test == "laplace slope":
            return 0.05
        if self.test == "contact angle":
            return CONTACT_ANGLE_TOLERANCE / self.expected
        return 0.10 if self.resolution <= RESOLUTIONS[0] else 0.05

    @property
    def noise(self):
        """True where the figure moved by more than its tolerance when the step did."""
        return math.isfinite(self.spread) and self.spread > self.tolerance


def drop_scene(fluid, duration):
    """The drop scene (its box, physics and no walls) with its water replaced by `fluid`
    ([[fluid]] tables) and its duration by `duration`."""
    drop = Scene.load("drop")
    return Scene.from_dict(
        {
            "name": "validate",
            "domain": {"size": list(drop.domain), "walls": False},
            "fluid": fluid,
            "params": {**drop.params, "duration": duration},
        }
    )


def spacing(resolution):
    """The lattice spacing (m) of the square drop at `resolution` particles."""
    return SQUARE_SIDE / math.sqrt(resolution)


def disc_simulation(model, resolution, radius, strain, duration, solver, arch, step=1.0, **params):
    """A drop of area pi R^2 on the lattice spacing of `resolution`, elliptic by `strain`, at
    time_step_factor `step`, with `params` set."""
    a, b = radius * (1.0 + strain), radius / (1.0 + strain)
    scene = drop_scene([{"centre": [0.05, 0.05], "radii": [a, b]}], duration)
    particles = max(16, round(math.pi * a * b / spacing(resolution) ** 2))
    return simulation(
        scene,
        solver,
        arch,
        particles=particles,
        surface_tension=model,
        time_step_factor=step,
        **params,
    )


def simulation(scene, solver, arch, **params):
    """A run of `scene` with `params`, on `solver` (None: the scene's own)."""
    return Simulation(scene.with_params(pressure_solver=solver, **params), arch=arch)


def watch(sim, seconds, samples, measure):
    """Advance `sim` through `samples` evenly spaced times, collecting (t, measure(state))."""
    series = []
    note = "held"
    try:
        advance_through(
            sim,
            frame_times(0.0, seconds, samples),
            lambda _: series.append((sim.time, measure(sim.state()))),
        )
    except SimulationDiverged as err:
        note = f"diverged at t = {err.time:.3f} s ({err.quantity})"
    return series, note


def roundness_check(model, resolution, solver=None, arch=None, seconds=ROUND_SECONDS, step=1.0):
    """The paper's square drop at `resolution` particles: roundness by `seconds`."""
    sim = simulation(
        Scene.load("drop"),
        solver,
        arch,
        particles=resolution,
        surface_tension=model,
        time_step_factor=step,
    )
    series, note = watch(sim, seconds, 20, lambda s: roundness(s["x"]))
    measured = series[-1][1] if note == "held" else float("nan")
    return Check(
        "roundness", model, sim.particle_count, resolution, 0.0, 1.0, measured, "", note, series
    )


def interior(state, radius, fraction=0.5):
    """Indices of the particles within `fraction` R of the drop's centroid."""
    d = state["x"] - state["x"].mean(axis=0)
    return np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) < fraction * radius)


def interior_pressure(sim, state):
    """The mechanical pressure inside the drop (Pa): the SPH pressure, plus the pressure the
    model itself holds in the bulk (a pairwise cohesion's virial: SurfaceTension.bulk_pressure)."""
    inner = interior(state, equivalent_radius(sim))
    p = float(state["p"][inner].mean())
    model = sim.method("surface_tension")
    return p if model is None else p + model.bulk_pressure(state["x"], inner)


def converged(solver):
    """The settings under which `solver`'s (None: the drop scene's) pressure is converged
    rather than its tolerance's (the solver's CONVERGED)."""
    name = solver or Scene.load("drop").params.get("pressure_solver")
    return registry.PRESSURE_SOLVERS[name or registry.PRESSURE_SOLVERS.default].method.CONVERGED


def laplace_check(model, resolution, radius, solver=None, arch=None, step=1.0):
    """A round drop of radius R at rest: its interior pressure against sigma / R, the
    solver's pressure converged (`converged`): a pressure a solve leaves at its tolerance is
    larger than sigma / R here and follows the step (pressure/dfsph.py: CONVERGED)."""
    sim = disc_simulation(
        model, resolution, radius, 0.0, LAPLACE_SECONDS, solver, arch, step, **converged(solver)
    )
    r = equivalent_radius(sim)
    series, note = watch(sim, LAPLACE_SECONDS, 35, lambda state: interior_pressure(sim, state))
    late = [p for t, p in series if t >= LAPLACE_SETTLE - 1e-9]
    measured = float(np.mean(late)) if note == "held" else float("nan")
    return Check(
        "laplace",
        model,
        sim.particle_count,
        resolution,
        r,
        sim.params["sigma"] / r,
        measured,
        "Pa",
        note,
        series,
    )


def laplace_slope(checks):
    """sigma from the Laplace checks at several radii, the least-squares slope of p against
    1/R (p = offset + sigma / R): free of any pressure the model holds in the bulk whatever
    the radius (a pairwise cohesion's, or the rest of its virial estimate)."""
    first = checks[0]
    curvature = np.array([1.0 / c.radius for c in checks])
    pressure = np.array([c.measured for c in checks])
    measured, offset = np.polyfit(curvature, pressure, 1) if len(checks) > 1 else (np.nan,) * 2
    return Check(
        "laplace slope",
        first.model,
        sum(c.particles for c in checks),
        first.resolution,
        0.0,
        first.expected * first.radius,
        float(measured),
        "N/m",
        f"bulk offset {offset:.3g} Pa",
        solver=first.solver,
    )


def equivalent_radius(sim):
    """The radius of the disc whose area the particles fill (each spacing^2)."""
    return sim.spacing * math.sqrt(sim.particle_count / math.pi)


def deformation(state):
    """(a - b) / (a + b) of the drop's x and y second moments' square roots (+ for wide)."""
    d = state["x"] - state["x"].mean(axis=0)
    ax, ay = np.sqrt((d**2).mean(axis=0))
    return float((ax - ay) / (ax + ay))


def rayleigh_omega(sigma, rho, radius, n=2):
    """omega^2 = n (n^2 - 1) sigma / (rho R^3): a 2D drop's capillary mode n (rad/s)."""
    return math.sqrt(n * (n * n - 1) * sigma / (rho * radius**3))


def damped_fit(t, y, omega_guess):
    """Fit y = exp(-g t) (A cos w t + B sin w t) + C; returns (w, g): the damped angular
    frequency and the decay rate. A grid over (w, g), each solved linearly in (A, B, C),
    then refined around the best node."""
    t, y = np.asarray(t), np.asarray(y)

    def residual(w, g):
        e = np.exp(-g * t)
        basis = np.stack([e * np.cos(w * t), e * np.sin(w * t), np.ones_like(t)], axis=1)
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return float(np.sum((basis @ coef - y) ** 2))

    ws = omega_guess * np.geomspace(0.25, 4.0, 240)
    gs = omega_guess * np.linspace(0.0, 1.0, 41)
    for _ in range(3):
        errors = np.array([[residual(w, g) for g in gs] for w in ws])
        i, j = np.unravel_index(np.argmin(errors), errors.shape)
        w, g = ws[i], gs[j]
        dw, dg = (ws[1] - ws[0]) if len(ws) > 1 else 0.0, (gs[1] - gs[0])
        ws = np.linspace(max(w - 2 * abs(dw), 1e-6), w + 2 * abs(dw), 21)
        gs = np.linspace(max(g - 2 * dg, 0.0), g + 2 * dg, 21)
    return float(w), float(g)


def viscous_decay(nu, radius, n=2):
    """2 n (n - 1) nu / R^2 (1/s): the amplitude decay rate of a 2D drop's capillary mode n
    by its viscosity, 4 nu / R^2 for n = 2. Lamb's dissipation method (Hydrodynamics, sec.
    355, which gives (n - 1)(2 n + 1) nu / R^2 for a sphere) on the 2D potential flow
    phi = r^n cos(n theta): the dissipation 2 mu int e_ij e_ij dA = 4 pi mu n^2 (n - 1)
    R^(2n-2) over the energy rho pi n R^(2n) (kinetic plus capillary, equal on average)
    halves into the amplitude's rate."""
    return 2.0 * n * (n - 1) * nu / radius**2


def rayleigh_check(model, resolution, solver=None, arch=None, step=1.0):
    """A slightly elliptic drop: the period of its mode-2 oscillation (undamped, from the fit's
    frequency and decay rate, omega0^2 = omega^2 + gamma^2) against Rayleigh's, and its decay
    against the viscous rate."""
    radius = RAYLEIGH_RADIUS
    sim = disc_simulation(model, resolution, radius, RAYLEIGH_STRAIN, 1.0, solver, arch, step)
    r = equivalent_radius(sim)
    omega_r = rayleigh_omega(sim.params["sigma"], sim.params["rest_density"], r)
    seconds = RAYLEIGH_PERIODS * 2 * math.pi / omega_r
    series, note = watch(sim, seconds, 100, deformation)
    expected = 2 * math.pi / omega_r
    measured = float("nan")
    if note == "held":
        t, y = zip(*series)
        w, g = damped_fit(t, y, omega_r)
        measured = 2 * math.pi / math.sqrt(w * w + g * g)
        viscous = viscous_decay(sim.params["viscosity"], r)
        note = f"decay {g:.2f} 1/s, {g / viscous:.2f} x the viscous {viscous:.2f}"
    return Check(
        "rayleigh", model, sim.particle_count, resolution, r, expected, measured, "s", note, series
    )


def sessile_scene(width, height):
    """A walled SESSILE_DOMAIN with the drop scene's physics (no gravity) and a block of water
    `width` x `height` on the middle of its floor."""
    drop = Scene.load("drop")
    left = 0.5 * (SESSILE_DOMAIN[0] - width)
    return Scene.from_dict(
        {
            "name": "sessile",
            "domain": {"size": list(SESSILE_DOMAIN), "walls": True},
            "fluid": [{"min": [left, 0.0], "max": [left + width, height]}],
            "params": {**drop.params, "duration": SESSILE_SECONDS},
        }
    )


def wets_walls(model):
    """Whether the registered surface-tension `model` has a contact angle (an adhesion)."""
    method = registry.SURFACE_TENSION[model].method
    return method is not None and method.adhesion


def contact_angle_check(model, resolution, angle, start, solver=None, arch=None, step=1.0):
    """A sessile drop asked to meet the floor at `angle` degrees, from the SESSILE_STARTS
    `start`, on the lattice spacing of `resolution`: its contact angle (metrics.contact_angle)
    averaged over the last SESSILE_AVERAGE s."""
    width, height = SESSILE_STARTS[start]
    particles = max(16, round(width * height / spacing(resolution) ** 2))
    sim = simulation(
        sessile_scene(width, height),
        solver,
        arch,
        particles=particles,
        surface_tension=model,
        contact_angle=angle,
        time_step_factor=step,
    )
    series, note = watch(sim, SESSILE_SECONDS, 30, lambda s: contact_angle(s["x"], sim.spacing))
    late = [a for t, a in series if t >= SESSILE_SECONDS - SESSILE_AVERAGE - 1e-9]
    measured = float(np.mean(late)) if note == "held" else float("nan")
    if note == "held":
        note = f"from the {start} ({1000 * width:.0f} x {1000 * height:.0f} mm on the floor)"
        if not math.isfinite(measured):
            note += "; the drop left the floor"
    return Check(
        "contact angle", model, sim.particle_count, resolution, 0.0, angle, measured, "deg",
        note, series,
    )  # fmt: skip


def carries_film_tension(model):
    """Whether the registered surface-tension `model` is a pairwise cohesion, whose pairs'
    tension across a flat film the mechanical route can sum (`film_tension`)."""
    method = registry.SURFACE_TENSION[model].method
    return method is not None and method.pairwise


def film_tension_check(model, resolution, solver=None, arch=None, step=1.0):
    """A flat film at rest: the line tension its cohesion's pairs carry across its middle (the
    Irving-Kirkwood stress, becker2007's `virial_tension`: no fit and no pressure field),
    averaged over the last FILM_AVERAGE s, against sigma."""
    (width, thickness), centre = FILM_SIZE, 0.05
    film = {"min": [centre - width / 2, centre - thickness / 2],
            "max": [centre + width / 2, centre + thickness / 2]}  # fmt: skip
    particles = round(width * thickness / spacing(resolution) ** 2)
    sim = simulation(
        drop_scene([film], FILM_SECONDS), solver, arch,
        particles=particles, surface_tension=model, time_step_factor=step,
    )  # fmt: skip
    cohesion = sim.method("surface_tension")
    strip = (centre - FILM_STRIP / 2, centre + FILM_STRIP / 2)
    series, note = watch(sim, FILM_SECONDS, 10, lambda s: cohesion.film_tension(s["x"], strip))
    late = [v for t, v in series if t >= FILM_SECONDS - FILM_AVERAGE - 1e-9]
    measured = float(np.mean(late)) if note == "held" else float("nan")
    return Check(
        "film tension", model, sim.particle_count, resolution, 0.0, sim.params["sigma"],
        measured, "N/m", note, series,
    )  # fmt: skip


def with_spread(first, others):
    """`first` with its spread over the same checks at the other steps, marked as noise in its
    note where the spread exceeds its tolerance."""
    values = [c.measured for c in (first, *others)]
    spread = max(values) - min(values)
    if first.test != "roundness":
        spread /= abs(first.expected)
    first.spread = spread
    if first.noise:
        first.note += f"; NOISE: moved {spread:.1%} with the step (tolerance {first.tolerance:.0%})"
    return first


def checks(models, resolutions, solver=None, arch=None):
    """Every check of every model at every resolution, each at TIME_STEP_FACTORS, in order, as
    they finish."""
    name = solver or registry.PRESSURE_SOLVERS.default
    for model in models:
        for resolution in resolutions:
            steps = TIME_STEP_FACTORS
            rounds = [roundness_check(model, resolution, solver, arch, step=f) for f in steps]
            yield _named(with_spread(rounds[0], rounds[1:]), name)
            # laplace[k][r]: the drop of the r-th radius at the k-th step
            laplace = [
                [laplace_check(model, resolution, r, solver, arch, f) for r in LAPLACE_RADII]
                for f in steps
            ]
            for r in range(len(LAPLACE_RADII)):
                yield _named(with_spread(laplace[0][r], [k[r] for k in laplace[1:]]), name)
            slopes = [laplace_slope(k) for k in laplace]
            yield _named(with_spread(slopes[0], slopes[1:]), name)
            rayleigh = [rayleigh_check(model, resolution, solver, arch, f) for f in steps]
            yield _named(with_spread(rayleigh[0], rayleigh[1:]), name)
            if carries_film_tension(model):
                films = [film_tension_check(model, resolution, solver, arch, f) for f in steps]
                yield _named(with_spread(films[0], films[1:]), name)
            if wets_walls(model):
                for angle in CONTACT_ANGLES:
                    for start in SESSILE_STARTS:
                        sessile = [
                            contact_angle_check(model, resolution, angle, start, solver, arch, f)
                            for f in steps
                        ]
                        yield _named(with_spread(sessile[0], sessile[1:]), name)


def _named(check, solver):
    check.solver = solver
    return check


COLUMNS = (
    "test",
    "model",
    "resolution",
    "particles",
    "radius_mm",
    "expected",
    "measured",
    "unit",
    "error_pct",
    "note",
    "spread_pct",
    "solver",
)


def row(check):
    return {
        "test": check.test,
        "model": check.model,
        "resolution": check.resolution,
        "particles": check.particles,
        "radius_mm": round(1000 * check.radius, 2),
        "expected": f"{check.expected:.4g}",
        "measured": f"{check.measured:.4g}",
        "unit": check.unit,
        "error_pct": "" if check.test == "roundness" else f"{100 * check.error:+.1f}",
        "note": check.note,
        "spread_pct": "" if not math.isfinite(check.spread) else _spread_text(check),
        "solver": check.solver,
    }


def _spread_text(check):
    """The spread over the two steps: percent of the expected value (roundness: absolute)."""
    if check.test == "roundness":
        return f"{check.spread:.3f}"
    return f"{100 * check.spread:.1f}"


def line(check):
    """One printed line per check."""
    what = {
        "roundness": f"square drop, roundness at {ROUND_SECONDS:g} s",
        "laplace": f"round drop R = {1000 * check.radius:.1f} mm, interior pressure vs sigma/R",
        "laplace slope": "sigma from the round drops' pressures (slope over 1/R)",
        "rayleigh": f"elliptic drop R = {1000 * check.radius:.1f} mm, mode-2 period vs Rayleigh",
        "contact angle": "sessile drop, contact angle vs the one asked",
        "film tension": "flat film, its cohesion's tension (virial) vs sigma",
    }[check.test]
    error = "" if check.test == "roundness" else f" ({100 * check.error:+.1f} %)"
    if check.test == "contact angle":
        error = f" ({check.measured - check.expected:+.1f} deg)"
    if math.isfinite(check.spread):
        unit = "" if check.test == "roundness" else " %"
        error += f" [spread {_spread_text(check)}{unit}]"
    return (
        f"{check.model:<10} {check.solver:<6} {check.resolution:>5} "
        f"({check.particles:>5} particles)  {what}: "
        f"{check.measured:.4g}{(' ' + check.unit) if check.unit else ''} "
        f"against {check.expected:.4g}{error}; "
        f"{check.note}"
    )


def run(quick, out_dir, solver=None, models=MODELS, arch=None, resolutions=None):
    """Run the checks (the paper's resolution only if `quick`, else `resolutions` or
    RESOLUTIONS) with `solver` (None: the scene's; "all": each registered one), print them,
    and write validate.csv, validate.md and (with matplotlib) validate.png into out_dir."""
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(f"cannot write into '{out_dir}': {err.strerror}") from None
    resolutions = RESOLUTIONS[:1] if quick else (resolutions or RESOLUTIONS)
    solvers = registry.PRESSURE_SOLVERS.names() if solver == "all" else (solver,)
    done = []
    for each in solvers:
        for check in checks(models, resolutions, each, arch):
            done.append(check)
            print(line(check), flush=True)
    with open(out_dir / "validate.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(row(c) for c in done)
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(str(row(c)[k]) for k in COLUMNS) + " |" for c in done]
    (out_dir / "validate.md").write_text("\n".join(lines) + "\n")
    plot(out_dir / "validate.png", done)
    return done


def plot(path, done):
    """Three panels: roundness against time, interior pressure against 1/R beside sigma/R,
    and the elliptic drop's deformation against time in Rayleigh periods."""
    try:
        import matplotlib
    except ImportError:
        print("matplotlib is not installed (pip install -e '.[bench]'): no validate.png")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    colours = {m: f"C{k}" for k, m in enumerate(MODELS)}
    styles = {r: s for r, s in zip(RESOLUTIONS, ("-", "--"))}
    for c in done:
        label = f"{c.model} {c.resolution}"
        colour, style = colours.get(c.model, "k"), styles.get(c.resolution, ":")
        if c.test == "roundness" and c.series:
            axes[0].plot(*zip(*c.series), style, color=colour, label=label)
        elif c.test == "laplace":
            marker = "o" if c.resolution == RESOLUTIONS[0] else "s"
            axes[1].plot(
                1.0 / c.radius,
                c.measured,
                marker,
                color=colour,
                label=f"{label} R={1000 * c.radius:.0f} mm",
            )
            axes[1].plot(1.0 / c.radius, c.expected, "k_", markersize=20)
        elif c.test == "rayleigh" and c.series:
            t, y = zip(*c.series)
            axes[2].plot(np.array(t) / c.expected, y, style, color=colour, label=label)
    axes[0].set(xlabel="t (s)", ylabel="roundness", title="square drop")
    axes[1].set(
        xlabel="1/R (1/m)", ylabel="interior pressure (Pa)", title="Laplace: black bars at sigma/R"
    )
    axes[2].set(
        xlabel="t / Rayleigh period", ylabel="(a - b) / (a + b)", title="mode-2 oscillation"
    )
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
