"""What every registered method must do, as checks of the method's name: a tank at rest stays
at rest with the hydrostatic pressure, a free drop keeps its momentum, the walls hold the
water, and a method can be switched to live. tests/test_contract.py runs them over every
registered pressure solver and every surface-tension model the window offers (the paper's
variants break these laws on purpose: they reproduce the paper); tests/test_a_third_method.py
runs them on a throwaway solver and model registered in one line each."""

import numpy as np

from taichi_sph import Simulation, registry
from taichi_sph.config.scene import Scene
from taichi_sph.tools.metrics import hydrostatic_error

TANK = {
    "domain": {"size": [0.4, 0.3], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.4, 0.2]}],
    # gravity loaded over 0.25 s (Adami et al. 2012's tank): at once, WCSPH's uncompressed start
    # rings for seconds (24 % here over 0.5-1 s)
    "params": {"particles": 800, "surface_tension": "none", "sound_speed": 20.0,
               "gravity_ramp": 0.25},
}  # fmt: skip
FREE_DROP = {
    "domain": {"size": [0.1, 0.1], "walls": False},
    "fluid": [{"min": [0.04, 0.04], "max": [0.06, 0.06], "velocity": [0.1, -0.05]}],
}


def solvers():
    return registry.PRESSURE_SOLVERS.names()


def models():
    return registry.SURFACE_TENSION.live_names()


def inside_walls(sim, x):
    """Particles outside the domain or inside a solid."""
    w, h = sim.scene.domain
    out = ~np.all((x >= 0.0) & (x <= (w, h)), axis=1)
    for box in sim.scene.solids:
        out |= np.all((x > np.array(box.min)) & (x < np.array(box.max)), axis=1)
    return int(out.sum())


def check_tank_at_rest(solver):
    """A closed tank 20 spacings deep, after 0.5 s: its time-averaged pressure within 10 % RMS
    of rho0 g (H - y) (both solvers measure 3-4 %), every particle slower than 0.15 m/s, none
    stopped by the guard, the surface where it started."""
    sim = Simulation(
        Scene.from_dict({**TANK, "params": {**TANK["params"], "pressure_solver": solver}})
    )
    sim.advance(0.5)
    pressures = []
    for _ in range(10):
        sim.advance(0.05)
        pressures.append(sim.state()["p"])
    s = sim.state()
    error = hydrostatic_error(
        s["x"], np.mean(pressures, axis=0), 1000.0, 9.81, 0.2, 2 * sim.spacing
    )
    assert error < 0.1, error
    assert np.abs(s["v"]).max() < 0.15
    assert sim.guard_hits == 0 and inside_walls(sim, s["x"]) == 0
    assert abs(s["x"][:, 1].max() - 0.2) < 2 * sim.spacing


def check_free_drop_keeps_its_momentum(solver, model):
    """A drop with no walls and no gravity, moving: its total momentum after 0.03 s is what it
    started with, to 1e-4 of its largest component (forces in pairs, or with their net force
    taken off; measured 3e-8 with DFSPH and Becker)."""
    drop = Scene.load("drop")
    params = {**drop.params, "surface_tension": model, "pressure_solver": solver}
    sim = Simulation(Scene.from_dict({**FREE_DROP, "params": params}))
    before = sim.state()["v"].sum(axis=0)
    sim.advance(0.03)
    after = sim.state()["v"].sum(axis=0)
    assert sim.steps >= 10 and np.isfinite(after).all()
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-4 * np.abs(before).max())


def check_walls_hold(solver, scene="bucket", seconds=0.8):
    """The bucket's block falls in and splashes: after 0.8 s no particle is outside the
    domain or inside a solid, and the floor holds the water."""
    sim = Simulation.from_scene(scene, particles=700, pressure_solver=solver)
    sim.advance(seconds)
    x = sim.state()["x"]
    assert len(x) > 200 and inside_walls(sim, x) == 0
    floor = sim.scene.solids[0]
    on_floor = (x[:, 1] < floor.max[1] + 0.05) & (x[:, 0] > floor.min[0]) & (x[:, 0] < floor.max[0])
    assert on_floor.sum() > 50


def check_switch_to_solver_live(solver):
    """A dam break run by another solver, switched to this one and back: each takes over the
    particles where they are, steps with its own limit, and nothing blows up."""
    others = [name for name in solvers() if name != solver] or [solver]
    sim = Simulation.from_scene("dam_break", particles=600, pressure_solver=others[0])
    sim.advance(0.03)
    sim.set_param("pressure_solver", solver)
    sim.advance(0.03)
    limit = registry.PRESSURE_SOLVERS[solver].method.limit_name
    assert sim.status()["solver"] == solver and sim.binding_limit in (limit, "body force")
    sim.set_param("pressure_solver", others[0])
    sim.advance(0.01)
    s = sim.state()
    assert np.isfinite(s["v"]).all() and inside_walls(sim, s["x"]) == 0


def check_switch_to_model_live(model):
    """The square drop with another model, switched to this one mid-run: its coefficients are
    in force at once, and the drop stays finite and together."""
    others = [name for name in models() if name != model]
    sim = Simulation.from_scene("drop", surface_tension=others[0])
    sim.advance(0.02)
    sim.set_param("surface_tension", model)
    sim.advance(0.05)
    method = registry.SURFACE_TENSION[model].method
    if method is not None:
        assert any(name.startswith(method.__name__) for name in sim.coefficients())
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.ptp(s["x"], axis=0).max() < 0.04  # a 2 cm drop
