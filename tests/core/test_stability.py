"""Stability at the extremes: every case stays finite and inside its domain, or stops with
SimulationDiverged and a message that names the quantity. Never a silent NaN."""

import re

import numpy as np
import pytest
from conftest import solvers

from taichi_sph import Simulation, SimulationDiverged, registry
from taichi_sph.config.scene import Scene
from taichi_sph.forces.surface_tension.base import SurfaceTension

DROP = {
    "domain": {"size": [0.1, 0.1], "walls": False},
    "fluid": [{"min": [0.04, 0.04], "max": [0.06, 0.06]}],
}
DROP_PARAMS = {
    "particles": 196,
    "gravity": 0.0,
    "sound_speed": 10.0,
    "viscosity": 1e-4,
    "sigma": 0.0728,
}
TANK = {
    "domain": {"size": [0.3, 0.3], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.3, 0.15]}],
}
TANK_PARAMS = {
    "particles": 400,
    "surface_tension": "none",
    "sound_speed": 20.0,
    "viscosity": 1e-3,
    "pressure_solver": "wcsph",
}


def run(geometry, base, seconds, **params):
    """Advance; return (sim, error or None). Checks the never-silent contract either way."""
    sim = Simulation(Scene.from_dict({**geometry, "params": {**base, **params}}))
    try:
        sim.advance(seconds)
    except SimulationDiverged as err:
        assert err.quantity in (
            "velocity",
            "speed",
            "density",
            "solve",
            "neighbours",
        ) and "t = " in str(err)
        assert "raise" in str(err) or "lower" in str(err)  # names the parameter to change
        return sim, err
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.isfinite(s["v"]).all() and np.isfinite(s["rho"]).all()
    w, h = sim.scene.domain
    assert np.all((s["x"] >= 0) & (s["x"] <= (w, h)))
    return sim, None


@pytest.mark.parametrize("solver", solvers())
@pytest.mark.parametrize("model", ["becker", "brackbill"])
@pytest.mark.parametrize("scale", [0.0, 1.0, 30.0, 1000.0])
def test_surface_tension_from_zero_to_a_thousand_times(ti_cpu, model, scale, solver):
    sim, err = run(
        DROP, DROP_PARAMS, 0.02, surface_tension=model, sigma=0.0728 * scale, pressure_solver=solver
    )
    if err is None:
        assert sim.max_speed < 10.0  # finite, and slower than sound
    if scale == 1000.0 and err is None:  # the capillary limit takes over the time step
        limits = sim.time_step_limits()  # (with WCSPH it meets the acoustic one there)
        # at the base's factor; a model with a longer one of its own (Brackbill's 1 against
        # 0.5) leaves WCSPH's acoustic limit binding
        own = registry.SURFACE_TENSION[model].method.CAPILLARY / SurfaceTension.CAPILLARY
        # within 30 %: WCSPH's acoustic limit here depends on the fastest particle at 0.02 s,
        # which moves with a machine's rounding (1.21 on stop 36's, below 1.2 before)
        assert limits["capillary"] <= 1.3 * own * min(limits.values())


@pytest.mark.parametrize("solver", solvers())
@pytest.mark.parametrize("scale", [0.0, 1.0, 1000.0])
def test_viscosity_from_zero_to_a_thousand_times(ti_cpu, scale, solver):
    sim, err = run(DROP, DROP_PARAMS, 0.01, viscosity=1e-4 * scale, pressure_solver=solver)
    assert err is None
    if scale == 1000.0:
        assert sim.binding_limit == "viscous"


@pytest.mark.parametrize("factor", [0.05, 1.0, 20.0])
def test_sound_speed_from_a_twentieth_to_twenty_times(ti_cpu, factor):
    sim, err = run(TANK, TANK_PARAMS, 0.05, sound_speed=20.0 * factor)
    if factor >= 1.0:
        assert err is None and sim.max_density_ratio < 1.05
    # at c = 1 m/s the 0.15 m tank needs a 40 % compression to hold itself up: it either
    # holds within the weakly compressible bound or stops naming the density
    elif err is not None:
        assert err.quantity in ("density", "speed")


@pytest.mark.parametrize("factor", [1.0, 2.0, 8.0, 40.0])
def test_time_step_factor_up_to_and_past_its_limit(ti_cpu, factor):
    sim, err = run(TANK, TANK_PARAMS, 0.1, time_step_factor=factor)
    if factor <= 2.0:
        assert err is None and sim.max_speed < 1.0
    if factor >= 40.0:
        assert err is not None  # far past the acoustic limit the run must stop, loudly


def test_fixed_time_step_above_the_limit_warns_once(ti_cpu, capsys):
    sim, err = run(TANK, TANK_PARAMS, 0.01, time_step=1e-3)
    warnings = capsys.readouterr().err.count("warning: time_step")
    assert warnings == 1 and (err is not None or sim.binding_limit == "fixed")


@pytest.mark.parametrize("solver", solvers())
@pytest.mark.parametrize("particles", [1, 2, 50])
def test_tiny_particle_counts(ti_cpu, particles, solver):
    sim, err = run(DROP, DROP_PARAMS, 0.01, particles=particles, pressure_solver=solver)
    assert err is None
    assert sim.particle_count >= particles // 2 and sim.particle_count <= 2 * particles


def test_adding_particles_up_to_capacity_and_past_it(ti_cpu):
    sim = Simulation(Scene.from_dict({**TANK, "params": {**TANK_PARAMS, "capacity": 450}}))
    start = sim.particle_count
    row = np.arange(0.5, 28) * sim.spacing
    added = sim.add_particles(
        np.column_stack([np.tile(row, 4), np.repeat(0.2 + np.arange(4) * sim.spacing, len(row))])
    )
    assert added == 450 - start and sim.particle_count == 450
    assert sim.add_particles([[0.1, 0.2]]) == 0
    sim.advance(0.02)
    assert np.isfinite(sim.state()["x"]).all()


def test_particles_on_the_walls(ti_cpu):
    sim = Simulation(Scene.from_dict({**TANK, "params": TANK_PARAMS}))
    sim.add_particles([[0.0, 0.2], [0.3, 0.2], [0.15, 0.3], [0.3, 0.3]])
    sim.advance(0.05)
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.all((s["x"] >= 0) & (s["x"] <= 0.3))


def test_overlapping_particles_stop_clearly_or_separate(ti_cpu):
    sim = Simulation(Scene.from_dict({**TANK, "params": TANK_PARAMS}))
    sim.add_particles(
        [[0.1, 0.1], [0.1, 0.1], [0.1001, 0.1]]
    )  # inside the water, on top of each other
    try:
        sim.advance(0.05)
    except SimulationDiverged as err:
        assert err.quantity == "density" and "times the rest density" in str(err)
        return
    assert np.isfinite(sim.state()["x"]).all()


@pytest.mark.parametrize("solver", solvers())
@pytest.mark.parametrize("model", ["becker", "brackbill", "akinci"])
def test_two_particles_at_one_place_in_the_air(ti_cpu, model, solver):
    """Spray under DFSPH can carry two particles onto one place (a lone pair's density is
    below rho0, so no pressure parts them: the soak met one at 14.5 s and switched to Akinci
    at 15 s, whose C(r) / r was 0 / 0 there and its torque balance spread the NaN to every
    particle). Each model takes such a pair beside a drop without a non-finite value."""
    params = {**DROP_PARAMS, "surface_tension": model, "pressure_solver": solver}
    sim = Simulation(Scene.from_dict({**DROP, "params": params}))
    assert sim.add_particles([[0.02, 0.08], [0.02, 0.08]]) == 2
    sim.advance(0.005)
    s = sim.state()
    assert np.isfinite(s["v"]).all() and np.isfinite(s["x"]).all()


def test_a_step_that_falls_to_nothing_stops_the_run(ti_cpu):
    """Every value finite while the step falls below a nanosecond (stop 41's soak stalled so,
    its CFL step at 1.35e-13 s with a particle at about 2e10 m/s): the run stops, named, and
    does not crawl. Here the CFL number itself takes it there (0.4 -> 1e-12)."""
    params = {**TANK_PARAMS, "pressure_solver": "dfsph", "cfl_number": 1e-12}
    sim = Simulation(Scene.from_dict({**TANK, "params": params}))
    with pytest.raises(SimulationDiverged) as caught:
        sim.advance(0.01, max_steps=2000)  # without the rule: 2,000 steps of 1e-12 s, no error
    err = caught.value
    assert err.quantity == "velocity" and "the time step's limit fell to" in str(err), str(err)
    assert sim.time < 0.005  # the first step, from rest, has no CFL bound; the next stops it


@pytest.mark.parametrize("solver", solvers())
def test_a_density_divergence_says_where(ti_cpu, solver):
    """Twelve particles piled within 0.1 mm of one point: the run stops on the density, and
    the message gives the pile's place and that it is a pile (its 11 others within a support,
    not the water's 20-odd), where the densest particle was measured, not where the step threw
    it (WCSPH's first step takes it to a corner)."""
    sim = Simulation(
        Scene.from_dict({**TANK, "params": {**TANK_PARAMS, "pressure_solver": solver}})
    )
    pile = np.array([0.22, 0.2]) + 1e-4 * np.random.default_rng(0).standard_normal((12, 2))
    assert sim.add_particles(pile) == 12
    with pytest.raises(SimulationDiverged) as caught:
        sim.advance(0.05)
    err = caught.value
    found = re.search(
        r"times the rest density at \(([\d.]+), ([\d.]+)\) m, (\d+) particles", str(err)
    )
    assert err.quantity == "density" and found, str(err)
    x, y, near = float(found[1]), float(found[2]), int(found[3])
    assert abs(x - 0.22) < 1e-3 and abs(y - 0.2) < 1e-3 and near == 11


def test_fast_jet_does_not_tunnel_through_a_wall(ti_cpu):
    scene = {
        "domain": {"size": [0.4, 0.2], "walls": True},
        "fluid": [{"min": [0.05, 0.05], "max": [0.12, 0.12], "velocity": [8.0, 0.0]}],
        "solid": [{"min": [0.3, 0.0], "max": [0.32, 0.2]}],
    }
    sim, err = run(
        scene, {**TANK_PARAMS, "particles": 300, "sound_speed": 80.0, "gravity": 0.0}, 0.06
    )
    assert err is None
    assert np.all(sim.state()["x"][:, 0] < 0.3)


def test_closed_tank_energy_stays_bounded(ti_cpu):
    sim = Simulation(Scene.from_dict({**TANK, "params": TANK_PARAMS}))
    energies = []
    for _ in range(10):
        sim.advance(0.1)
        s = sim.state()
        kinetic = 0.5 * sim.mass * np.sum(s["v"] ** 2)
        potential = sim.mass * 9.81 * np.sum(s["x"][:, 1])
        energies.append(kinetic + potential)
    energies = np.array(energies)
    assert energies.max() - energies.min() < 0.01 * energies.mean()  # no energy pumped in
    assert 0.5 * sim.mass * np.sum(sim.state()["v"] ** 2) < 1e-3 * energies.mean()


def test_same_inputs_give_the_same_result(ti_cpu):
    results = []
    for _ in range(2):
        sim = Simulation(Scene.from_dict({**DROP, "params": DROP_PARAMS}))
        sim.advance(0.01)
        results.append(sim.state())
    for key in ("x", "v", "rho", "p"):
        assert np.array_equal(results[0][key], results[1][key])
