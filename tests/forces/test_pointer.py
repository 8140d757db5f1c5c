"""The mouse's hand (forces/pointer.py): its acceleration against a NumPy twin of the
formula, the pull gathering water, the push opening a hole that closes when let go, a drag
that cannot blow a run up, bad input refused; both solvers."""

import numpy as np
import pytest
from conftest import solvers

from taichi_sph.config.errors import ConfigError
from taichi_sph.forces import pointer as hand


def twin(x, v, mode, centre, velocity, reach):
    """NumPy twin of PointerForce.particle (the module's docstring)."""
    d = x - centre
    r = np.hypot(*d.T)[:, None]
    inside = (r < reach) & (r > 1e-9 * reach)
    w = np.where(inside, 1.0 - r / reach, 0.0)
    most_speed = reach / hand.CROSSING_TIME
    most = most_speed / hand.PULL_TIME
    outward = d / np.maximum(r, 1e-12)
    if mode == "push":
        return w * hand.GAIN * most * outward
    speed = np.hypot(*velocity)
    u = velocity * min(1.0, most_speed / speed) if speed > 0 else velocity
    a = w * (-most * outward + (u - v) / hand.PULL_TIME)
    size = np.hypot(*a.T)[:, None]
    return np.where(size > hand.GAIN * most, a * hand.GAIN * most / np.maximum(size, 1e-12), a)


@pytest.fixture(scope="module")
def drop(ti_cpu):
    from taichi_sph import Simulation

    # no other non-pressure force: the solver's predicted acceleration is the hand's alone
    return Simulation.from_scene(
        "drop", pressure_solver="dfsph", surface_tension="none", viscosity=0.0
    )


@pytest.mark.parametrize("mode", ["pull", "push"])
def test_the_hand_is_its_formula(drop, mode):
    """One step from rest with the pointer on the drop's edge, moving fast enough that the
    pull's speed bound binds: the acceleration each particle got is the twin's at its
    position then (in the solver's order, `view`, less the step's move dt v: the solvers step
    positions with the new velocity) and the start's velocity 0."""
    drop.reset()
    centre, velocity = np.array([0.06, 0.05]), np.array([3.0, -1.0])
    drop.set_pointer(centre, mode, velocity)
    reach = drop.pointer()[3]
    drop.step(1)
    view = drop.view()
    v = view.v.to_numpy()[: view.count].astype(np.float64)
    x = view.x.to_numpy()[: view.count].astype(np.float64) - drop.dt * v
    got = drop.method("pressure_solver").a_forces.to_numpy()[: view.count]
    expected = twin(x, np.zeros_like(x), mode, centre, velocity, reach)
    inside = np.hypot(*(x - centre).T) < reach
    rim = np.abs(np.hypot(*(x - centre).T) - reach) < 1e-4 * reach  # on the edge either way
    assert inside.sum() > 50 and np.abs(got[~inside & ~rim]).max() == 0.0
    assert got == pytest.approx(expected, abs=2e-3 * np.abs(expected).max())
    most = reach / hand.CROSSING_TIME / hand.PULL_TIME
    assert np.hypot(*got.T).max() <= hand.GAIN * most * 1.0001


def test_bad_pointers_are_refused_with_one_message(drop):
    with pytest.raises(ConfigError, match="mode 'grab' must be one of pull, push"):
        drop.set_pointer((0.05, 0.05), "grab")
    with pytest.raises(ConfigError, match="must be finite"):
        drop.set_pointer((np.nan, 0.05))
    with pytest.raises(ConfigError, match="the radius above 0"):
        drop.set_pointer((0.05, 0.05), radius=-1.0)
    drop.set_pointer(None)
    assert drop.pointer() is None


@pytest.fixture(scope="module", params=solvers())
def bucket(request, ti_cpu):
    """The bucket settled (2.5 s at 1,000 particles: 1.3 cm apart, the hand's reach 5.5 of
    them), and its state to go back to."""
    from taichi_sph import Simulation

    sim = Simulation.from_scene("bucket", pressure_solver=request.param, particles=1000)
    sim.advance(2.5)
    return sim, sim.state()


def _surface_point(x, depth):
    """A point `depth` m below the water's surface at the bucket's middle (negative: above)."""
    middle = np.median(x[:, 0])
    column = x[np.abs(x[:, 0] - middle) < 0.05]
    return np.array([middle, column[:, 1].max() - depth])


def test_a_push_opens_a_hole_that_closes_when_let_go(bucket):
    sim, _ = bucket
    x = sim.state()["x"]
    centre = _surface_point(x, 0.03)
    sim.set_pointer(centre, "push")
    reach = sim.pointer()[3]

    def under():
        return int((np.hypot(*(sim.state()["x"] - centre).T) < 0.4 * reach).sum())

    before = under()
    sim.advance(0.3)
    opened = under()
    sim.set_pointer(None)
    sim.advance(1.5)
    closed = under()
    assert before > 10 and opened <= 0.1 * before and closed >= 0.5 * before, (
        before,
        opened,
        closed,
    )


def test_a_pull_above_the_water_lifts_it_and_no_drag_runs_away(bucket):
    """The pointer 3 cm (2.3 spacings) above the surface draws water up to it; moving at an
    absurd 1,000 m/s, the water it drags stays below twice the pull's bound."""
    sim, _ = bucket
    x = sim.state()["x"]
    centre = _surface_point(x, -0.03)
    sim.set_pointer(centre, "pull")
    reach = sim.pointer()[3]
    before = int((np.hypot(*(x - centre).T) < reach).sum())
    sim.advance(0.4)
    after = int((np.hypot(*(sim.state()["x"] - centre).T) < reach).sum())
    assert after >= 1.4 * before, (before, after)
    sim.set_pointer(centre, "pull", velocity=(1000.0, 0.0))
    fastest = 0.0
    for _ in range(10):
        sim.advance(0.05)
        fastest = max(fastest, sim.max_speed)
    sim.set_pointer(None)
    assert fastest < 2.0 * reach / hand.CROSSING_TIME, fastest
