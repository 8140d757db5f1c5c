"""The water's force on the solids (Simulation.wall_forces) and the pressure next to the walls,
in a tank at rest: 0.4 m x 0.2 m of water at 6.3 mm (1,989 particles), each solver's walls."""

import numpy as np
import pytest

from taichi_sph import Simulation
from taichi_sph.config.scene import Scene
from taichi_sph.tools.metrics import pressure_by_region

WIDTH, DEPTH, RHO0, G = 0.4, 0.2, 1000.0, 9.81


def tank(solver, **params):
    scene = Scene.from_dict({
        "domain": {"size": [WIDTH, DEPTH + 0.1], "walls": True},
        "fluid": [{"min": [0.0, 0.0], "max": [WIDTH, DEPTH]}],
        "params": {"particles": 2000, "surface_tension": "none", "viscosity": 1e-3,
                   "pressure_solver": solver, **params},
    })  # fmt: skip
    return Simulation(scene, arch="cpu")


# (solver, parameters, the most RMS of the time-averaged pressure error and of the
# instantaneous, the most |mean error| of the floor rows, the worst particle's), over this
# test's 0.3 s; the bounds hold the figures measured at 0.9, 1 and 1.1 of the step (stop 36: the
# walls' band continuing the water's start lattice; before it DFSPH read 2.7-2.8 %, 2.8 %,
# -0.8 % and -26 %, WCSPH 2.5 %, 12.3 %, +0.3 % and -19 %: the 0.5 s figures in docs/walls.md)
CASES = {
    # 0.41-0.53 %, 0.7-1.2 %, 0.2-0.4 %, 2.0-5.2 %
    "dfsph": ("dfsph", {}, 0.015, 0.025, 0.02, 0.08),
    # SPlisHSPlasH's wall term: 17 %, 18 %, +23 %, 174 % (docs/walls.md), so no pressure limits
    "dfsph, factor-1 walls": ("dfsph", {"wall_pressure_factor": 1.0}, None, None, None, None),
    # 0.70 %, 0.70 %, 0.28-0.29 %, 1.8 %, the gravity ramped over 0.5 s (Adami et al. 2012's
    # hydrostatic tank; stop 37): all at once, the tank rings from its start for seconds
    # (0.52 %, 17.7 %: docs/walls.md)
    "wcsph": ("wcsph", {"gravity_ramp": 0.5}, 0.01, 0.03, 0.01, 0.05),
}


@pytest.fixture(scope="module", params=list(CASES))
def settled(request):
    """After 1 s of settling, 0.3 s of it: the mean pressure, the mean per-step pressure error
    (instantaneous) and the wall forces averaged over its steps."""
    solver, params, *_ = CASES[request.param]
    sim = tank(solver, **params)
    sim.advance(1.0)
    stride = 1 if solver == "dfsph" else 20
    pressures, instantaneous, forces = [], [], []
    start = sim.time
    for frame in range(15):
        while sim.time < start + (frame + 1) * 0.02 - 1e-9:
            sim.step(stride)
            forces.append(sim.wall_forces())
        s = sim.state()
        pressures.append(s["p"])
        errors = pressure_by_region(s["x"], s["p"], RHO0, G, DEPTH, WIDTH, sim.spacing)
        instantaneous.append(errors["rms"])
    mean = {name: np.mean([f[name] for f in forces], axis=0) for name in forces[0]}
    errors = pressure_by_region(
        s["x"], np.mean(pressures, axis=0), RHO0, G, DEPTH, WIDTH, sim.spacing
    )
    return CASES[request.param], sim, mean, errors, float(np.mean(instantaneous))


def test_the_floor_carries_the_weight_of_the_water(settled):
    """Vertical force on the floor = rho0 g times the water's area, within 1 % (docs/walls.md):
    the particles weigh what the water does, and the walls together carry all of it.
    SPlisHSPlasH's factor-1 walls let the side walls pull the water down (9.5 N/m each with
    the band that continues the water's lattice, stop 36): its floor carries 2.4 % more."""
    (_, params, *_), sim, forces, _, _ = settled
    weight = RHO0 * G * WIDTH * DEPTH
    assert sim.particle_count * sim.mass == pytest.approx(RHO0 * WIDTH * DEPTH, rel=1e-6)
    floor_share = 0.03 if params.get("wall_pressure_factor") == 1.0 else 0.01
    assert -forces["floor"][1] == pytest.approx(weight, rel=floor_share)
    assert -sum(f[1] for f in forces.values()) == pytest.approx(weight, rel=0.01)
    assert abs(forces["floor"][0]) < 0.01 * weight and forces["ceiling"] == pytest.approx((0, 0))


def test_each_side_wall_takes_the_hydrostatic_push(settled):
    """Horizontal force on each side wall = rho0 g H^2 / 2, within 2 %, outwards."""
    _, _, forces, _, _ = settled
    push = RHO0 * G * DEPTH**2 / 2
    assert -forces["left wall"][0] == pytest.approx(push, rel=0.02)
    assert forces["right wall"][0] == pytest.approx(push, rel=0.02)


def test_the_pressure_is_hydrostatic_up_to_the_walls(settled):
    """Time-averaged pressure against rho0 g (H - y) over every particle deeper than 3
    spacings, walls and corners included, and the floor rows' mean error (CASES has the
    measured figures)."""
    (*_, most_rms, most_instantaneous, most_floor, most_worst), _, _, errors, instantaneous = (
        settled
    )
    if most_rms is None:
        pytest.skip("factor-1 walls: the floor rows' pressure is 23 % high (docs/walls.md)")
    assert errors["rms"] < most_rms and instantaneous < most_instantaneous
    assert abs(errors["floor_mean"]) < most_floor and abs(errors["worst"]) < most_worst
    assert errors["sides_rms"] < 0.02  # 0.3-1.1 % (12 % allowed before)


def test_the_forces_are_named_in_scene_order():
    bucket = Simulation.from_scene("bucket", arch="cpu", particles=400)
    names = ["floor", "left wall", "right wall", "ceiling", "solid 1", "solid 2", "solid 3"]
    assert list(bucket.wall_forces()) == names
    bucket.advance(0.02)  # the block is falling: nothing touches a wall yet
    assert all(f == (0.0, 0.0) for f in bucket.wall_forces().values())


@pytest.mark.parametrize("solver", ["wcsph", "dfsph"])
def test_gravity_ramp_loads_the_water_smoothly(solver):
    """gravity_ramp = T: g (1 + sin((t / T - 1/2) pi)) / 2 at the last step's middle, then g
    itself; under WCSPH the floor carries that share of the weight as it goes (quasi-static:
    within 0.9 % of the whole weight at every 0.05 s, measured; DFSPH's per-step floor load
    scatters by 12 %)."""
    ramp = 0.5
    sim = tank(solver, gravity_ramp=ramp)
    weight = RHO0 * G * WIDTH * DEPTH
    for t in (0.25, 0.35):
        sim.advance(t - sim.time)
        middle = sim.time - 0.5 * sim.dt
        share = 0.5 * (1.0 + np.sin((middle / ramp - 0.5) * np.pi))
        assert sim.coefficients()["gravity"] == pytest.approx(G * share, rel=1e-4)
        if solver == "wcsph":
            assert -sim.wall_forces()["floor"][1] == pytest.approx(share * weight, rel=0.03)
    sim.advance(ramp - sim.time + 0.01)
    assert sim.coefficients()["gravity"] == pytest.approx(G, rel=1e-6)
