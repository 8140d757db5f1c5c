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
    assert report.leaked == 0 and report.diverged is None


def test_the_leak_check_sees_a_particle_in_a_wall(ti_cpu):
    from taichi_sph import Simulation

    sim = Simulation.from_scene("bucket", particles=300)
    assert soak.leaked(sim) == 0
    floor = sim.scene.solids[0]
    sim.add_particles([[0.5 * (floor.min[0] + floor.max[0]), 0.5 * (floor.min[1] + floor.max[1])]])
    assert soak.leaked(sim) == 1
