"""The scripted user (python main.py soak): stream on, a model switch every simulated second,
drops every half second at seeded random places, parameters raised and lowered, with either
solver, neither diverges nor leaks. CI runs 1.5 s of it for each solver; the command runs 60."""

import pytest
from conftest import solvers

from taichi_sph.tools import soak


@pytest.mark.parametrize("solver", solvers())
def test_a_scripted_user_cannot_blow_it_up(ti_cpu, solver):
    seconds = 1.5  # a model switch, three drops, a box and a tune; the command runs 60 s
    report = soak.run(solver, seconds=seconds, seed=3, particles=700)
    assert report.ok, report.line()
    assert report.seconds == pytest.approx(seconds, abs=0.04)
    assert report.drops >= int(2 * seconds) - 1 and report.switches >= int(seconds)
    assert report.particles + report.drained > 900  # the stream and the drops added water
    assert report.boxes == 1  # dropped from above at 1 s
    assert report.drained > 0  # the drain put at 0.75 s
    assert report.leaked == 0 and report.failure is None


def test_the_leak_check_sees_a_particle_in_a_wall(ti_cpu):
    from taichi_sph import Simulation

    sim = Simulation.from_scene("bucket", particles=300)
    assert soak.leaked(sim) == 0
    floor = sim.scene.solids[0]
    sim.add_particles([[0.5 * (floor.min[0] + floor.max[0]), 0.5 * (floor.min[1] + floor.max[1])]])
    assert soak.leaked(sim) == 1


def test_a_run_that_stops_moving_on_fails_the_soak(ti_cpu, monkeypatch):
    """A step that falls to nothing (stop 41's first contact core gathered a pair's speed until
    the CFL step was 1e-13 s) keeps every value finite: the soak must say so, not "held"."""
    from taichi_sph import Simulation

    real = Simulation.advance

    def crawl(self, seconds, max_steps=None):
        return real(self, seconds if self.time < 0.2 else 1e-6 * seconds, max_steps)

    monkeypatch.setattr(Simulation, "advance", crawl)
    report = soak.run("dfsph", seconds=0.5, seed=3, particles=300)
    assert not report.ok and "stalled at t = 0.2" in report.line(), report.line()
