"""Surface tension, whole runs with the paper's WCSPH: the square drop rounds, the paper's
Brackbill stays finite or stops clearly, a round Brackbill drop has the Laplace pressure."""

import numpy as np
import pytest
from conftest import solvers

from taichi_sph import Simulation, SimulationDiverged
from taichi_sph.tools.metrics import roundness


@pytest.mark.parametrize("packing", ["square", "hexagonal", "jittered"])
def test_becker_drop_ends_round_from_every_start(ti_cpu, packing):
    """With the cohesion reaching 5 spacings (its own range, not the SPH support's 2), the
    drop is a fluid, not an elastic solid: round by 1 s from every start lattice (measured
    with DFSPH at 625 particles: 0.952 square, 0.953 hexagonal, 0.974 jittered; it froze at
    0.76 with the cohesion at 2 spacings)."""
    sim = Simulation.from_scene("drop", packing=packing, pressure_solver="dfsph", duration=1.0)
    sim.advance(sim.duration)
    assert roundness(sim.state()["x"]) >= 0.95


def test_becker_square_drop_rounds(ti_cpu):
    sim = Simulation.from_scene("drop", duration=0.5, pressure_solver="wcsph")
    start = roundness(sim.state()["x"])
    sim.advance(sim.duration)
    end = roundness(sim.state()["x"])
    assert start == pytest.approx(0.729, abs=0.01)
    # measured 0.96 at 0.5 s (0.76 with the cohesion at the SPH support: README)
    assert end > start + 0.02


def test_brackbill_square_drop_ends_round(ti_cpu):
    sim = Simulation.from_scene(
        "drop", surface_tension="brackbill", duration=0.4, pressure_solver="wcsph"
    )
    sim.advance(sim.duration)
    # measured 0.97 at 0.4 s (Brackbill's CSF with kappa = -div(n/|n|))
    assert roundness(sim.state()["x"]) > 0.9
    assert sim.max_speed < 0.05


def test_paper_brackbill_drop_stays_finite_or_stops_clearly(ti_cpu):
    sim = Simulation.from_scene(
        "drop", surface_tension="brackbill_paper", duration=0.3, pressure_solver="wcsph"
    )
    try:
        sim.advance(sim.duration)
    except SimulationDiverged as err:
        assert "brackbill" in str(err) and err.quantity in ("velocity", "speed")
        return
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.isfinite(s["v"]).all()


def test_brackbill_drop_has_the_laplace_pressure(ti_cpu):
    # 2D Young-Laplace: the pressure inside a round drop is sigma / R (physics.md)
    sigma = 0.3
    sim = Simulation.from_scene(
        "drop", surface_tension="brackbill", sigma=sigma, duration=1.0, pressure_solver="wcsph"
    )
    sim.advance(0.4)  # round by now (test above)
    inside = []
    for _ in range(10):
        sim.advance(0.02)
        s = sim.state()
        r = np.linalg.norm(s["x"] - np.median(s["x"], axis=0), axis=1)
        radius = np.sqrt(len(r) * sim.spacing**2 / np.pi)
        inside.append(s["p"][r < 0.5 * radius].mean())
    # measured 0.93 sigma / R (0.88 at water's sigma)
    assert np.mean(inside) == pytest.approx(sigma / radius, rel=0.2)


def _spread(sim):
    """(fraction of particles beyond 1.5 R of the centroid, centroid speed, angular velocity)."""
    s = sim.state()
    d = s["x"] - s["x"].mean(axis=0)
    radius = np.sqrt(sim.particle_count * sim.spacing**2 / np.pi)
    omega = np.sum(d[:, 0] * s["v"][:, 1] - d[:, 1] * s["v"][:, 0]) / np.sum(d**2)
    return (
        np.mean(np.hypot(d[:, 0], d[:, 1]) > 1.5 * radius),
        np.linalg.norm(s["v"].mean(axis=0)),
        omega,
    )


@pytest.mark.parametrize("model", ["brackbill", "becker", "akinci"])
@pytest.mark.parametrize("solver", solvers())
def test_a_drop_at_100_sigma_holds_together_or_stops_named(ti_cpu, model, solver):
    """Issue 11: at 100 x water's sigma the drop stays together or the run stops with a named
    cause, never scatters silently. Measured at 0.3 s and 0.5 s: DFSPH Brackbill and Becker
    hold (all particles within 1.5 R); WCSPH Brackbill holds but for 4 of 625 particles flung
    off at the first corner collapse (by 0.15 s, none after); WCSPH Becker stops
    (compression). Before the curvature average, the damping floor and the balance, WCSPH
    Brackbill sent 73 % beyond 1.5 R by 0.15 s, at 4 m/s. A held drop keeps its momentum
    and does not spin: Brackbill's net force and torque are taken off (a closed surface's
    sigma kappa n integrates to zero); without that the DFSPH drop drifted at 0.2 m/s and
    spun up to 15 rad/s in 1.4 s (measured with it: < 1e-6 m/s, < 0.02 rad/s)."""
    sim = Simulation.from_scene("drop", surface_tension=model, sigma=7.28, pressure_solver=solver)
    try:
        sim.advance(0.3)
    except SimulationDiverged as err:
        assert err.quantity in ("density", "velocity", "speed", "iterations", "neighbours")
        assert f"model {model}" in str(err)
        return
    out, drift, omega = _spread(sim)
    assert out <= 0.01
    if out == 0.0:  # no particle flung off to the domain's edge, where the guard stops it
        assert drift < 1e-3 and abs(omega) < 0.5


def test_brackbill_damping_floor_is_only_where_the_surface_lacks_it(ti_cpu):
    """surface_ohnesorge = 0.1: the surface pairs get nu = 0.1 sqrt(sigma dx / rho0) minus the
    viscosity in force, never less than 0."""
    sim = Simulation.from_scene("drop", surface_tension="brackbill")
    assert (
        sim.coefficients()["SurfaceTension_Brackbill1992.surface_viscosity"] == 0.0
    )  # water's sigma: enough
    sim.set_param("sigma", 7.28)
    needed = 0.1 * np.sqrt(7.28 * sim.spacing / 1000.0)
    assert sim.coefficients()["SurfaceTension_Brackbill1992.surface_viscosity"] == pytest.approx(
        (needed - sim.params["viscosity"]) * 1000.0, rel=1e-5
    )
    sim.set_param("surface_ohnesorge", 0.0)
    assert sim.coefficients()["SurfaceTension_Brackbill1992.surface_viscosity"] == 0.0


@pytest.mark.parametrize("packing", ["square", "hexagonal", "jittered"])
def test_akinci_drop_ends_round_and_keeps_its_momentum_and_spin(ti_cpu, packing):
    """Akinci 2013 at its default reach (4 spacings): the square drop ends round by 1 s from
    every start (measured with DFSPH at 625 particles: 0.977 square, 0.963 hexagonal, 0.976
    jittered; at the SPH support, 2 spacings, as SPlisHSPlasH, it froze at 0.87). Its pairs
    are antisymmetric, so the net force is 0 (the mean velocity under 1e-7 m/s); its curvature
    term's torque is taken off (without that the drop spun at 5 rad/s at 100 x sigma; with it
    0.004-0.007 rad/s is left after 1 s, and -0.017 to +0.013 from `warm_start=0.75`). The
    spin left moves with the solve's path: stop 36 measured -0.0103 to +0.0041 rad/s over the
    three starts at the step and 0.9 of it with Chebyshev's 0.8, -0.0102 to +0.0127 with 0.9
    (its default), so the bound is 0.02: a torque left in would spin it 250 times faster."""
    sim = Simulation.from_scene(
        "drop", surface_tension="akinci", packing=packing, pressure_solver="dfsph"
    )
    sim.advance(1.0)
    s = sim.state()
    assert roundness(s["x"]) >= 0.95
    assert np.abs(s["v"].mean(axis=0)).max() < 1e-7
    out, drift, omega = _spread(sim)
    assert out == 0.0 and abs(omega) < 0.02


def test_the_adhesion_work_is_the_kirkwood_buff_sum_of_a_wall_and_a_fluid():
    """W per unit beta between a fluid half-lattice and a wall half-lattice in contact, summed
    pair by pair (phi = -m Psi int_r^h A ds), converges on `adhesion_work_factor`'s integral:
    11 % apart at h = 2 spacings (the lattice's share), 2.2 % at 4, under 1.5 % at 8."""
    from taichi_sph.core.reference import akinci_adhesion
    from taichi_sph.forces.surface_tension.akinci2013 import adhesion_work_factor

    h, mass, spacing = 2.0e-3, 1.3e-3, 0.25e-3
    s = np.linspace(0.0, h, 40001)
    a = akinci_adhesion(s, h)
    outward = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(s))])
    reach, rows = int(h / spacing) + 2, int(h / spacing) + 1
    columns = range(-reach, reach + 1)
    wall = np.array([(k * spacing, -(row + 0.5) * spacing) for k in columns for row in range(rows)])
    column = np.array([(0.0, (row + 0.5) * spacing) for row in range(rows)])
    r = np.hypot(*(column[:, None, :] - wall[None, :, :]).reshape(-1, 2).T)
    phi = -mass * mass * np.interp(r, s, outward[-1] - outward)  # per unit beta
    work = -phi.sum() / spacing  # per unit length of the wall: one column a spacing
    assert work == pytest.approx(adhesion_work_factor(mass, spacing, h), rel=0.015)


@pytest.mark.parametrize("model", ["becker", "akinci"])
def test_a_films_cohesion_carries_the_kirkwood_buff_tension_of_its_coefficient(ti_cpu, model):
    """The mechanical route against the sum that calibrates the cohesion: the pairs of a flat
    film at rest (no gravity) carry through its middle the line tension that the Kirkwood-Buff
    sum of the coefficient gives, n m k int r^4 W dr / (3 spacing^2) with the particles' own
    mass (measured: Becker +5 %, Akinci +0 to +2 %, both solvers, at two steps; with the spiky
    sums' lighter kernel mass the sum would read 27 % low)."""
    from taichi_sph.forces.surface_tension.becker2007 import cohesion_line_tension_factor
    from taichi_sph.tools.validate import drop_scene

    film = drop_scene([{"min": [0.01, 0.04], "max": [0.09, 0.056]}], 1.0)
    sim = Simulation(
        film.with_params(pressure_solver="wcsph", surface_tension=model, particles=1280),
        arch="cpu",
    )
    cohesion = sim.method("surface_tension")
    factor = cohesion_line_tension_factor(
        cohesion.pair_weight, sim.spacing, cohesion.kernels.support
    )
    kirkwood_buff = sim.mass / sim.spacing**2 * float(cohesion.c.cohesion[None]) * factor
    sim.advance(0.05)
    measured = []
    for _ in range(5):
        sim.advance(0.01)
        measured.append(cohesion.film_tension(sim.state()["x"], (0.04, 0.06)))
    assert np.mean(measured) == pytest.approx(kirkwood_buff, rel=0.08)
