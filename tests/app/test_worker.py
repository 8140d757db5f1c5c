"""The window's simulation in a worker process: the same steps as in-process, bit for bit;
commands and their errors arrive in order; a frame's advance is pipelined; the worker ends
with its window."""

import time

import numpy as np
import pytest

from taichi_sph import ConfigError, Simulation, SimulationDiverged
from taichi_sph.app.worker import RemoteSimulation
from taichi_sph.simulation import configured_scene

SCENE = configured_scene("dam_break", particles=300, capacity=600, pressure_solver="wcsph")


@pytest.fixture(scope="module")
def remote(ti_cpu):
    with RemoteSimulation(SCENE, arch="cpu") as sim:
        yield sim


def settle(remote):
    while remote.busy:
        time.sleep(0.005)


def test_the_worker_takes_the_same_steps_as_a_simulation_here(remote):
    local = Simulation(SCENE, arch="cpu")
    remote.reset()
    remote.coefficients()
    for _ in range(4):
        local.advance(1 / 30)
        settle(remote)
        remote.advance(1 / 30)  # a frame's: pipelined, collected by the next call
    remote.coefficients()  # any call waits for the advance in flight
    assert remote.steps == local.steps and remote.time == pytest.approx(local.time)
    n = local.particle_count
    view, here = remote.view(), local.view()
    assert np.array_equal(view.x.to_numpy()[:n], here.x.to_numpy()[:n])
    assert np.array_equal(view.p.to_numpy()[:n], here.p.to_numpy()[:n])


def test_a_frame_advance_returns_at_once_and_is_collected_later(remote):
    remote.reset()
    remote.coefficients()  # the reset done
    assert remote.advance(1 / 30) == 0.0  # started, nothing collected yet
    settle(remote)
    assert remote.advance(1 / 30) == pytest.approx(1 / 30)  # the first, collected
    remote.coefficients()
    assert remote.time == pytest.approx(2 / 30)


def test_commands_reach_the_worker_and_bad_ones_are_refused_at_once(remote):
    remote.reset()
    remote.set_param("viscosity", 2e-3)
    assert remote.params["viscosity"] == 2e-3
    assert remote.coefficients()["Viscosity_Mueller2003.kinematic_viscosity"] == pytest.approx(2e-3)
    with pytest.raises(ConfigError, match="viscosity = -1.0 is out of range"):
        remote.set_param("viscosity", -1.0)
    before = remote.particle_count
    assert remote.add_particles([[0.05, 0.35], [0.06, 0.35]]) == 2  # counted here, sent
    assert len(remote.free_points([[0.05, 0.35], [0.5, 0.35]])) == 1  # the first is taken now
    remote.coefficients()  # a call answered: everything sent before it is done
    assert remote.particle_count == before + 2
    assert len(remote.free_points([[0.05, 0.35], [0.5, 0.35]])) == 1  # and in the snapshot
    remote.set_param("viscosity", 1e-3)


def test_a_drain_reaches_the_worker_and_its_count_comes_back(remote):
    """set_sink is remembered here at once (drawn from it) and taken out there after each
    batch; the count and the drained total come back with the next snapshot."""
    remote.reset()
    remote.coefficients()
    count = remote.particle_count
    remote.set_sink((0.1, 0.1), radius=0.08)  # in the dam break's column
    assert remote.sink()[1] == 0.08
    remote.advance(1 / 30)
    remote.coefficients()
    assert remote.drained > 0 and remote.particle_count == count - remote.drained
    remote.reset()
    assert remote.sink() is None


def test_a_held_push_reaches_the_water_and_the_window_keeps_getting_pictures(remote):
    """set_pointer, sent every frame while a button is held, is checked and remembered here
    and taken there without an answer: an owed answer each frame held back every upload of
    the particles, and the window's picture froze while a button was held (0 new pictures
    in 0.3 s; now most frames)."""
    remote.reset()
    remote.coefficients()
    centre = np.array([0.1, 0.1])  # in the dam break's column
    with pytest.raises(ConfigError, match="mode 'grab'"):
        remote.set_pointer(centre, "grab")
    last, frames, pictures = remote.view().x.to_numpy(), 0, 0
    while remote.time < 0.3 and frames < 2000:
        remote.set_pointer(centre, "push")
        remote.advance(1 / 60)  # a frame's, uploaded whenever the worker is idle
        x = remote.view().x.to_numpy()
        frames, pictures, last = frames + 1, pictures + (not np.array_equal(x, last)), x
        time.sleep(0.002)
    assert remote.pointer()[0] == "push" and remote.time >= 0.3
    assert pictures >= 10, (pictures, frames)
    remote.set_pointer(None)
    assert remote.pointer() is None


def test_a_divergence_in_the_worker_reaches_the_window(remote):
    remote.reset()
    remote.set_param("time_step", 0.02)  # far above the acoustic limit
    with pytest.raises(SimulationDiverged, match="simulation diverged"):
        for _ in range(50):
            settle(remote)
            remote.advance(1 / 30)
    remote.set_param("time_step", 0.0)
    remote.reset()
    remote.coefficients()
    assert remote.time == 0.0


def test_a_bad_scene_is_one_error_and_no_worker_left(ti_cpu):
    bad = configured_scene("dam_break", particles=300, capacity=10)
    with pytest.raises(ConfigError, match="capacity = 10 is below"):
        RemoteSimulation(bad, arch="cpu")


def test_closing_ends_the_worker(ti_cpu):
    sim = RemoteSimulation(SCENE, arch="cpu")
    process = sim._process
    sim.advance(1 / 30)
    sim.close()
    assert not process.is_alive()


def test_the_window_keeps_drawing_while_the_worker_compiles(ti_cpu):
    """A first switch to a model compiles its kernels in the worker (seconds): the loop goes
    on drawing meanwhile (saying why the water waits), and the water moves on after it."""
    from taichi_sph.app.loop import run
    from taichi_sph.app.window import FakeWindow
    from taichi_sph.io.render import Renderer

    scene = configured_scene("drop", particles=200, surface_tension="none")
    gaps, notices = [], []

    class Timed(FakeWindow):
        def show(self, image, lines, help_lines):
            gaps.append(time.perf_counter())
            notices.append(lines[0])
            super().show(image, lines, help_lines)

    with RemoteSimulation(scene, arch="cpu") as sim:
        sim.step()
        window = Timed(frames=200, script={5: [("m", None)]})  # none -> becker: a new compile
        assert run(sim, Renderer(sim, (80, 80)), "test", window=window) == 0
        assert sim.params["surface_tension"] == "becker" and sim.steps > 1
    longest = max(b - a for a, b in zip(gaps, gaps[1:]))
    assert longest < 0.5, longest  # no frame waited for the compile
    waited = [k for k, line in enumerate(notices) if line.startswith("waiting for the simulation")]
    assert not waited or waited[0] > 5  # said only after the switch, while the worker compiled
