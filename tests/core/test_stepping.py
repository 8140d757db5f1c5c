"""Steps taken on the device: the neighbour lists, the time step, and the two ways a batch
runs (serially in one launch, or one parallel launch a step) agree with their references."""

import numpy as np
import pytest
from conftest import serial_and_parallel_states, solvers

from taichi_sph import Simulation
from taichi_sph.config.scene import Scene
from taichi_sph.core import timestep

TANK = {
    "domain": {"size": [0.3, 0.3], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.3, 0.15]}],
    "params": {
        "particles": 400,
        "surface_tension": "becker",
        "sound_speed": 20.0,
        "viscosity": 1e-3,
        "pressure_solver": "wcsph",
    },
}


def tank(**params):
    return Simulation(Scene.from_dict({**TANK, "params": {**TANK["params"], **params}}))


def test_lists_hold_every_particle_within_reach(ti_cpu):
    sim = tank()
    sim.advance(0.05)
    ctx = sim.stepper.context
    ctx.stats.invalidate_lists()
    sim.step()  # rebuilt from the sorted positions in fluid.x, which the step leaves as they were
    n, lists = sim.particle_count, ctx.neighbours
    x = ctx.fluid.x.to_numpy()[:n]
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    within = d2 < np.float32(lists.reach2)
    count, index = lists.count.to_numpy()[:n], lists.index.to_numpy()[:n]
    assert count.mean() > 10  # the lists reach a skin past the ~13 particles of the support
    for i in range(n):
        assert sorted(index[i, : count[i]]) == list(np.flatnonzero(within[i]))


@pytest.mark.parametrize("solver", solvers())
def test_lists_are_rebuilt_before_anyone_outruns_the_skin(ti_cpu, solver):
    """After a water column has collapsed for 0.3 s (hundreds to thousands of steps, many
    rebuilds; DFSPH's lists have no skin and are rebuilt every step), every pair within the
    support is still on the lists the last step used."""
    column = {
        **TANK,
        "fluid": [{"min": [0.0, 0.0], "max": [0.1, 0.25]}],
        "params": {**TANK["params"], "pressure_solver": solver},
    }
    sim = Simulation(Scene.from_dict(column))
    sim.advance(0.3)
    ctx = sim.stepper.context
    n, lists = sim.particle_count, ctx.neighbours
    x = ctx.fluid.x.to_numpy()[:n]  # the positions the last step's passes used
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    count, index = lists.count.to_numpy()[:n], lists.index.to_numpy()[:n]
    for i in range(n):
        assert set(np.flatnonzero(d2[i] < np.float32(ctx.kernels.support2))) <= set(
            index[i, : count[i]]
        )


@pytest.mark.parametrize(
    "params, binding, warm_up",
    [
        ({}, "acoustic", 0.01),
        ({"viscosity": 1.0}, "viscous", 0.01),
        # DFSPH: a WCSPH tank of this sigma (14,000 x water's, sound speed 3 m/s) throws a
        # particle past its sound speed within 1-2 ms whatever the capillary fraction
        # (within 21 steps at 1, in the first at Brackbill's 2): not this test's subject
        (
            {"sigma": 1000.0, "surface_tension": "brackbill", "pressure_solver": "dfsph"},
            "capillary",
            0.0,
        ),
        ({"time_step_factor": 0.5}, "acoustic", 0.01),
    ],
)
def test_device_time_step_matches_the_python_limits(ti_cpu, params, binding, warm_up):
    sim = tank(**params)
    sim.advance(warm_up)
    expected, name = timestep.choose(sim.time_step_limits())  # from the last batch's statistics
    sim.step()
    assert name == binding == sim.binding_limit
    assert sim.dt == pytest.approx(expected, rel=1e-5)


def test_a_fixed_time_step_is_taken_as_given(ti_cpu):
    sim = tank(time_step=1e-5)
    sim.step(3)
    assert sim.binding_limit == "fixed" and sim.dt == pytest.approx(1e-5, rel=1e-6)
    assert sim.time == pytest.approx(3e-5, rel=1e-6)


def test_advance_lands_on_its_target_without_slivers(ti_cpu):
    sim = tank()
    sim.advance(0.0123)
    assert sim.time == pytest.approx(0.0123, abs=1e-9)
    limit = min(sim.time_step_limits().values())
    assert sim.dt > 0.4 * limit  # the last step was stretched or split, never a sliver


def test_steps_in_one_batch_equal_steps_one_by_one(ti_cpu):
    batched, single = tank(), tank()
    batched.step(50)
    for _ in range(50):
        single.step()
    a, b = batched.state(), single.state()
    assert batched.steps == single.steps == 50
    for key in ("x", "v", "rho", "p"):
        assert np.array_equal(a[key], b[key])


def test_serial_and_parallel_batches_agree(ti_cpu, monkeypatch):
    """The serial launch (small scenes) and the parallel launches (large ones) run the same
    passes over the same lists in the same order: they differ only by the compiler's
    rounding (fused multiply-adds), a few ulps of each quantity after 100 steps."""
    a, b, sim = serial_and_parallel_states(monkeypatch, tank, 100)
    # relative to each quantity's largest value; p = B ((rho/rho0)^7 - 1) turns one ulp of rho
    # into 2e-5 of p, and v takes the differences of large pressure forces
    for key, tolerance in (("x", 1e-6), ("rho", 1e-6), ("v", 1e-4), ("p", 1e-4)):
        assert np.abs(a[key] - b[key]).max() <= tolerance * np.abs(a[key]).max()
