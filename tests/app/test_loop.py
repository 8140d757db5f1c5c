"""The window's loop, driven through a FakeWindow: keys reach the running simulation, the
status lines show the result, the pacer fits steps into the frame, and quitting ends it."""

import pytest

from taichi_sph.app.loop import Pacer, run
from taichi_sph.app.window import FakeWindow


@pytest.fixture
def world(ti_cpu):
    from taichi_sph import Simulation
    from taichi_sph.io.render import Renderer

    sim = Simulation.from_scene("dam_break", particles=300, capacity=600)
    return sim, Renderer(sim, (100, 60))


def test_a_key_changes_the_model_in_the_running_loop(world, capsys):
    sim, renderer = world
    window = FakeWindow(frames=6, script={2: [("m", None)]})
    assert run(sim, renderer, "test", window=window) == 0
    assert sim.params["surface_tension"] == "becker"  # the dam break's "none" -> the cycle's first
    before, after = window.shown[1][0], window.shown[3][0]
    assert any("model none" in line for line in before) and any(
        "model becker" in line for line in after
    )
    assert sim.steps > 0 and "model: becker" in capsys.readouterr().out.splitlines()


def test_q_quits_and_h_shows_the_help(world, capsys):
    sim, renderer = world
    window = FakeWindow(frames=100, script={1: [("h", None)], 3: [("q", None)]})
    assert run(sim, renderer, "test", window=window) == 0
    assert len(window.shown) == 4  # the frame that took the q is still drawn, then the loop ends
    assert window.shown[0][1] == [] and any("quit" in line for line in window.shown[2][1])
    out = capsys.readouterr().out.splitlines()
    said = [
        line for line in out if not line.startswith("stats: ")
    ]  # the loop's periodic line, when frames are slow
    assert said[:2] == ["help: on", "quit"] and out[-1].startswith("stats (whole run")


def test_d_drops_water_where_the_mouse_is_and_a_held_button_stirs(world, capsys):
    """In the running loop: d at the mouse drops a disc; then the left button held from
    frame 2 sets the hand at the pointer, and letting go at frame 4 takes it away."""
    sim, renderer = world
    start = sim.particle_count
    window = FakeWindow(frames=6, script={1: [("d", (0.6, 0.6))]}, holds={2: ["LMB"], 4: []})
    run(sim, renderer, "test", window=window)
    assert sim.particle_count > start + 50
    out = capsys.readouterr().out
    assert "mouse: stir at (" in out and "mouse: off" in out and sim.pointer() is None


def test_the_pacer_fits_steps_into_the_frame_budget_and_says_how_real_time_it_is():
    pacer = Pacer()
    for _ in range(30):  # a step costs 1 ms and drawing 5 ms: about (30 - 5) / 1 steps fit
        steps = pacer.steps
        pacer.frame_done(
            steps, 1e-3 * steps, 1e-3 * steps + 5e-3, 1e-3 * steps + 5e-3
        )  # keeping up
    assert 20 <= pacer.steps <= 26
    assert pacer.seconds() == pytest.approx(pacer.frame_seconds)  # a frame covers its own wall time
    assert pacer.line().endswith("fps, real time; h: help")
    for _ in range(30):  # now the steps cover half the frame's time: half real time
        pacer.frame_done(pacer.steps, 0.02, 0.03, 0.015)
    assert "0.5 x real time" in pacer.line()
    assert "paused" in pacer.line(paused=True) and "real time" not in pacer.line(paused=True)


def test_holding_a_bracket_tips_the_bucket_in_the_running_loop(ti_cpu, capsys):
    import math

    from taichi_sph import Simulation
    from taichi_sph.io.render import Renderer

    sim = Simulation.from_scene("bucket", particles=200)
    renderer = Renderer(sim, (100, 60))
    before = renderer.draw().to_numpy().copy()
    window = FakeWindow(frames=12, holds={2: ["]"], 8: []})
    assert run(sim, renderer, "test", window=window) == 0
    angle = math.degrees(sim.shapes()[0][3])
    assert -50.0 <= angle < -0.1  # clockwise while held, within the scene's limits
    said = [line for line in capsys.readouterr().out.splitlines() if line.startswith("tilt")]
    assert said == ["tilt: right", "tilt: stopped"]
    sim.advance(0.4)  # let go: it slows to a stop over 0.3 s, then stays
    angle = math.degrees(sim.shapes()[0][3])
    sim.advance(0.1)
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(angle, abs=1e-4)
    # the tipped bucket is drawn where it now is
    assert (renderer.draw().to_numpy() != before).any()
