"""Whole-simulation physics: a tank at rest, momentum, the square drop, walls that hold."""

import numpy as np
import pytest

from taichi_sph import Simulation, SimulationDiverged
from taichi_sph.metrics import hydrostatic_error, roundness
from taichi_sph.scene import Scene


def tank(**params):
    base = {"particles": 800, "surface_tension": "none", "sound_speed": 20.0, "viscosity": 1e-3}
    return Scene.from_dict({"domain": {"size": [0.4, 0.3], "walls": True},
                            "fluid": [{"min": [0.0, 0.0], "max": [0.4, 0.2]}], "params": {**base, **params}})


def test_tank_at_rest_stays_at_rest_with_hydrostatic_pressure(ti_cpu):
    sim = Simulation(tank())
    sim.advance(0.5)
    pressures = []
    for _ in range(10):
        sim.advance(0.05)
        pressures.append(sim.state()["p"])
    s = sim.state()
    mean_p = np.mean(pressures, axis=0)
    # measured: 0.04 (time-averaged RMS of p - rho0 g (H - y) over rho0 g H, see README)
    assert hydrostatic_error(s["x"], mean_p, 1000.0, 9.81, 0.2, 2 * sim.spacing) < 0.1
    assert np.abs(s["v"]).max() < 0.15
    assert sim.guard_hits == 0
    assert s["x"][:, 1].max() == pytest.approx(0.2, abs=2 * sim.spacing)


def free_drop(model, velocity=(0.1, -0.05)):
    scene = Scene.load("drop")
    scene = Scene.from_dict({"domain": {"size": [0.1, 0.1], "walls": False},
                             "fluid": [{"min": [0.04, 0.04], "max": [0.06, 0.06], "velocity": list(velocity)}],
                             "params": {**scene.params, "surface_tension": model}})
    return Simulation(scene)


@pytest.mark.parametrize("model", ["none", "becker"])
def test_free_drop_keeps_its_momentum(ti_cpu, model):
    sim = free_drop(model)
    before = sim._initial[1].sum(axis=0)
    sim.advance(0.05)
    after = sim.state()["v"].sum(axis=0)
    assert sim.steps > 100
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-4 * np.abs(before).max())


def test_becker_square_drop_rounds(ti_cpu):
    sim = Simulation.from_scene("drop", duration=0.5)
    start = roundness(sim._initial[0])
    sim.advance(sim.duration)
    end = roundness(sim.state()["x"])
    assert start == pytest.approx(0.729, abs=0.01)
    # measured 0.76 at 0.5 s (README: the 625-particle drop rounds its corners, then freezes)
    assert end > start + 0.02


def test_brackbill_square_drop_ends_round(ti_cpu):
    sim = Simulation.from_scene("drop", surface_tension="brackbill", duration=0.4)
    sim.advance(sim.duration)
    # measured 0.97 at 0.4 s (Brackbill's CSF with kappa = -div(n/|n|))
    assert roundness(sim.state()["x"]) > 0.9
    assert sim.max_speed < 0.05


def test_paper_brackbill_drop_stays_finite_or_stops_clearly(ti_cpu):
    sim = Simulation.from_scene("drop", surface_tension="brackbill_paper", duration=0.3)
    try:
        sim.advance(sim.duration)
    except SimulationDiverged as err:
        assert "brackbill" in str(err) and err.quantity in ("velocity", "speed")
        return
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.isfinite(s["v"]).all()


@pytest.mark.parametrize("scene", ["bucket", "spill"])
def test_water_stays_in_domain_and_out_of_walls(ti_cpu, scene):
    sim = Simulation.from_scene(scene, particles=700)
    sim.advance(1.2)
    s = sim.state()
    x = s["x"]
    w, h = sim.scene.domain
    assert len(x) > 200
    assert np.all((x >= 0) & (x <= (w, h)))
    for box in sim.scene.solids:
        inside = np.all((x > box.min) & (x < box.max), axis=1)
        assert not inside.any()
    # the water reached the bucket floor and is held by it
    floor = sim.scene.solids[0]
    assert np.sum((x[:, 1] < floor.max[1] + 0.05) & (x[:, 0] > floor.min[0]) & (x[:, 0] < floor.max[0])) > 50


def test_brackbill_drop_has_the_laplace_pressure(ti_cpu):
    # 2D Young-Laplace: the pressure inside a round drop is sigma / R (physics.md)
    sigma = 0.3
    sim = Simulation.from_scene("drop", surface_tension="brackbill", sigma=sigma, duration=1.0)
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
