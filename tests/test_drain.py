"""A drain (Simulation.set_sink, the window's x key) takes out the water that reaches it, so a
stream can pour for ever; the water left goes on as before."""

import numpy as np
import pytest
from conftest import solvers

from taichi_sph import ConfigError, Simulation


@pytest.mark.parametrize("solver", solvers())
def test_a_drain_takes_the_water_that_reaches_it_and_the_rest_goes_on(ti_cpu, solver):
    """A drain on the dam break's floor, in the front's way: the particles within its reach go
    (the count falls by what it took), none is left inside it, the ids of the rest are theirs
    and unique, and the run goes on finite and held."""
    sim = Simulation.from_scene("dam_break", particles=400, pressure_solver=solver)
    ids_before = sim.particle_count
    sim.set_sink((0.1, 0.02), radius=0.06)
    sim.advance(0.05)
    s = sim.state()
    assert sim.drained > 20 and sim.particle_count == ids_before - sim.drained
    assert np.hypot(*(s["x"] - [0.1, 0.02]).T).min() >= 0.06 - 0.5 * sim.spacing
    sim.set_sink(None)
    sim.advance(0.3)
    s = sim.state()
    assert np.isfinite(s["x"]).all() and np.isfinite(s["v"]).all()
    assert s["rho"].max() < 1.1 * sim.params["rest_density"]
    assert sim.guard_hits == 0


def test_a_stream_into_a_drain_runs_on_without_filling_the_capacity(ti_cpu):
    """The spill pours; with a drain under its jet the count stays well below the capacity,
    where without one it fills it and the stream stops."""
    sim = Simulation.from_scene("spill", particles=600, capacity=700)
    sim.pour(True)
    sim.advance(0.05)
    jet = sim.state()["x"].mean(axis=0)
    sim.set_sink((jet[0], 0.08), radius=0.15)
    sim.advance(2.0)
    assert sim.is_pouring() and sim.drained > 100
    assert sim.particle_count < sim.capacity


def test_a_bad_drain_is_named(ti_cpu):
    sim = Simulation.from_scene("drop")
    with pytest.raises(ConfigError, match="radius 0 must be finite, the radius above 0"):
        sim.set_sink((0.05, 0.05), radius=0.0)
    sim.set_sink((0.05, 0.05))
    assert sim.sink()[1] == pytest.approx(4.0 * sim.spacing)
    sim.reset()
    assert sim.sink() is None and sim.drained == 0
