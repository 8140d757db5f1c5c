"""The window's keys, driven without a window: each key does what its help says and
prints exactly one line."""

import math

import imageio.v3 as iio
import pytest
from conftest import ROOT

from taichi_sph import registry
from taichi_sph.app.controls import KEYS, MODELS, Controller, help_rows, load_line

CAPACITY = 600
EMPTY_SPOTS = [(0.40, 0.50), (0.65, 0.50), (0.40, 0.85)]  # window fractions over dry floor


@pytest.fixture(scope="module")
def world(ti_cpu):
    from taichi_sph import Simulation
    from taichi_sph.io.render import Renderer

    # WCSPH: its small steps keep the tests' few steps inside a frame and its limits named
    sim = Simulation.from_scene(
        "dam_break", particles=300, capacity=CAPACITY, pressure_solver="wcsph", spare_boxes=1
    )
    return sim, Renderer(sim, (100, 60)), dict(sim.params)


@pytest.fixture
def controller(world, tmp_path, capsys):
    sim, renderer, params = world
    tunable = [name for name, spec in registry.PARAMETERS.items() if spec.tune is not None]
    for name in ("surface_tension", "pressure_solver", "time_step", *tunable):
        sim.set_param(name, params[name])
    sim.reset()
    renderer.colouring = "speed"
    capsys.readouterr()
    return Controller(sim, renderer, folder=tmp_path)


def lines(capsys):
    return capsys.readouterr().out.splitlines()


def test_every_key_prints_exactly_one_line(controller, capsys):
    for key in KEYS:
        controller.press(key, cursor=EMPTY_SPOTS[0])
        assert len(lines(capsys)) == 1, key


def test_unbound_key_does_nothing(controller, capsys):
    assert controller.press("Shift") is False and controller.press("z") is False
    assert lines(capsys) == []


def test_m_cycles_the_surface_tension_model_live(controller, capsys):
    sim = controller.sim
    start = MODELS.index(sim.params["surface_tension"])
    expected = [MODELS[(start + k) % len(MODELS)] for k in (1, 2, 3)]
    for model in expected:
        controller.press("m")
        assert sim.params["surface_tension"] == model
        controller.advance(2)
    assert lines(capsys) == [f"model: {m}" for m in expected]
    assert sim.steps == 6


def test_space_pauses_and_n_takes_one_step(controller, capsys):
    sim = controller.sim
    controller.press(" ")  # GGUI's name for the space bar
    assert controller.paused and controller.advance(5) == 0.0 and sim.steps == 0
    controller.press("n")
    assert sim.steps == 1 and controller.paused
    controller.press("space")
    assert not controller.paused and controller.advance(3) > 0 and sim.steps == 4
    out = lines(capsys)
    assert out[0] == "paused" and out[1].startswith("step: t = ") and out[2] == "resumed"


def test_r_resets_time_and_particles(controller, capsys):
    sim = controller.sim
    start = sim.particle_count
    controller.press("d", cursor=EMPTY_SPOTS[0])
    controller.advance(5)
    controller.press("r")
    assert sim.time == 0.0 and sim.steps == 0 and sim.particle_count == start
    assert lines(capsys)[-1] == "reset"


def test_d_drops_a_disc_at_the_mouse_and_a_click_does_not(controller, capsys):
    sim = controller.sim
    start = sim.particle_count
    controller.press("d", cursor=EMPTY_SPOTS[0])
    dropped = sim.particle_count - start
    assert dropped > 100
    x = sim.state()["x"][start:]
    centre = x.mean(axis=0)
    assert (
        abs(centre[0] - 0.40) < 0.01 and abs(centre[1] - 0.30) < 0.01
    )  # 100 px per metre, no offset
    assert lines(capsys) == [f"drop: {dropped} particles at (0.40, 0.30)"]
    assert controller.press("LMB", cursor=EMPTY_SPOTS[1]) is False  # the left button stirs
    assert sim.particle_count == start + dropped
    controller.press("d", cursor=EMPTY_SPOTS[1])
    assert sim.particle_count == start + 2 * dropped
    controller.press("d", cursor=EMPTY_SPOTS[1])  # the same place again: no room left there
    assert sim.particle_count == start + 2 * dropped
    assert lines(capsys)[-1] == "drop: no room at (0.65, 0.30)"


def test_b_drops_a_box_where_it_fits_and_r_takes_it_out(controller, capsys):
    sim = controller.sim
    assert sim.bodies() == [] and sim.spare_boxes()[0] == 1
    controller.press("b", cursor=(0.15, 0.5))  # over the water column: refused
    assert sim.bodies() == []
    assert lines(capsys) == [
        "box: no room for a box at (0.15, 0.30): it would overlap water or a solid"
    ]
    controller.press("b", cursor=EMPTY_SPOTS[1])
    assert lines(capsys) == ["box: dropped at (0.65, 0.30), 0 left (r resets)"]
    (body,) = sim.bodies()
    assert abs(body["x"] - (0.65, 0.30)).max() < 1e-6 and body["angle"] == 0.0
    assert "body 1" in sim.wall_forces()
    controller.advance(20)
    assert sim.bodies()[0]["v"][1] < -0.01  # it falls
    controller.press("b", cursor=EMPTY_SPOTS[2])
    assert lines(capsys)[-1].startswith("box: no box left to drop")
    controller.press("r")
    assert sim.bodies() == [] and sim.spare_boxes()[0] == 1 and "body 1" not in sim.wall_forces()


def test_x_puts_a_drain_at_the_mouse_that_takes_the_water_out(controller, capsys):
    """Over the dam break's column: the drain takes the water within its reach after each
    batch, drawn as a ring; x again takes it away and says how much it took; off the scene
    it says where to point."""
    sim, renderer = controller.sim, controller.renderer
    count = sim.particle_count
    controller.press("x", cursor=(0.15, 0.5))
    assert lines(capsys) == ["drain: on at (0.15, 0.30) m"]
    assert len(renderer.rings()) == 1 and sim.sink()[1] == pytest.approx(4 * sim.spacing)
    controller.advance(5)
    assert sim.drained > 0 and sim.particle_count == count - sim.drained
    controller.press("x")
    assert lines(capsys) == [f"drain: off ({sim.drained} particles taken out)"]
    assert sim.sink() is None and renderer.rings() == []
    controller.press("x", cursor=(1.2, 0.5))  # past the domain's right edge
    assert lines(capsys) == ["drain: point at the scene"] and sim.sink() is None


def test_drops_stop_at_the_capacity_and_say_so(controller, capsys):
    sim = controller.sim
    for spot in EMPTY_SPOTS + [(0.9, 0.85)]:
        controller.press("d", cursor=spot)
    assert sim.particle_count == CAPACITY
    out = lines(capsys)
    assert out[-2].startswith(f"capacity full: {CAPACITY} particles (") and out[-1].startswith(
        "capacity full"
    )
    assert "(full)" in controller.status_lines()[0]
    controller.advance(3)  # and the run goes on
    assert sim.steps == 3


def test_s_starts_and_stops_a_stream(controller, capsys):
    sim = controller.sim
    start = sim.particle_count
    controller.press("s")
    controller.advance(300)
    poured = sim.particle_count - start
    assert poured >= 8
    x = sim.state()["x"][start:]
    assert (abs(x[:, 0] - 0.5) < 0.05).all()  # a stream down the middle
    controller.press("s")
    controller.advance(150)
    assert sim.particle_count == start + poured
    assert lines(capsys) == ["spill: on", "spill: off"]


def test_p_selects_and_arrows_tune_the_parameter(controller, capsys):
    sim = controller.sim
    # the core parameters, then the solver's and the forces' own: WCSPH here
    assert sim.tunable_params() == (
        "sigma",
        "gravity",
        "time_step_factor",
        "sound_speed",
        "viscosity",
    )
    viscosity = sim.params["viscosity"]
    for _ in range(4):
        controller.press("p")
    assert controller.param == "viscosity"
    controller.press("Up")
    assert sim.params["viscosity"] == pytest.approx(1.25 * viscosity)
    controller.press("j")
    controller.press("j")
    assert sim.params["viscosity"] == pytest.approx(viscosity / 1.25)
    assert lines(capsys)[3:] == [
        "param: viscosity",
        f"viscosity: {1.25 * viscosity:g}",
        f"viscosity: {viscosity:g}",
        f"viscosity: {viscosity / 1.25:g}",
    ]
    for _ in range(2):
        controller.press("p")
    assert controller.param == "gravity"
    controller.press("k")
    assert sim.params["gravity"] == pytest.approx(10.81)
    assert sim.coefficients()["gravity"] == pytest.approx(10.81)  # applied to the running solver


def test_p_offers_akincis_contact_angle_and_the_arrows_set_its_adhesion(controller, capsys):
    """With Akinci's model on, its contact angle is tunable: 180 degrees is no adhesion, and
    each Down wets the walls more (15 degrees a press), the running model's beta following."""
    sim = controller.sim
    sim.set_param("surface_tension", "akinci")
    assert "contact_angle" in sim.tunable_params()
    controller.param = "contact_angle"
    adhesion = "SurfaceTension_Akinci2013.adhesion"
    assert sim.coefficients()[adhesion] == 0.0
    controller.press("Down")
    assert sim.params["contact_angle"] == pytest.approx(165.0)
    weak = sim.coefficients()[adhesion]
    for _ in range(5):
        controller.press("j")
    assert sim.params["contact_angle"] == pytest.approx(90.0)
    # Young-Dupre: beta in proportion to 1 + cos(theta)
    ratio = (1.0 + math.cos(math.radians(90.0))) / (1.0 + math.cos(math.radians(165.0)))
    assert sim.coefficients()[adhesion] == pytest.approx(ratio * weak, rel=1e-5)
    assert lines(capsys)[-1] == "contact_angle: 90"


def test_p_offers_the_parameters_of_the_solver_in_force(controller, capsys):
    sim = controller.sim
    controller.param = "sound_speed"  # WCSPH's
    controller.press("v")  # to DFSPH: its tolerance instead, and the selection moves on
    assert sim.tunable_params() == (
        "sigma", "gravity", "time_step_factor", "density_tolerance", "viscosity"
    )  # fmt: skip
    assert controller.param == "sigma"
    controller.param = "density_tolerance"
    controller.press("Up")
    assert sim.params["density_tolerance"] == pytest.approx(0.2)
    assert lines(capsys)[-1] == "density_tolerance: 0.2"


def test_out_of_range_value_is_refused_in_one_line(controller, capsys):
    sim = controller.sim
    sim.set_param("time_step_factor", 90.0)
    controller.param = "time_step_factor"
    controller.press("up")
    assert sim.params["time_step_factor"] == 90.0
    assert lines(capsys) == [
        "time_step_factor: unchanged, time_step_factor = 112.5 is out of range: "
        "it must be above 0.0 and at most 100.0"
    ]


def test_c_cycles_the_colouring(controller, capsys):
    for _ in range(3):
        controller.press("c")
    assert controller.renderer.colouring == "speed"
    assert lines(capsys) == ["colour: density", "colour: pressure", "colour: speed"]


def test_g_records_a_gif_and_f_saves_pngs(controller, capsys, tmp_path):
    controller.press("g")
    controller.advance(400)
    controller.press("g")
    controller.press("f")
    controller.press("f")
    out = lines(capsys)
    assert out[0] == "recording: on"
    gif = tmp_path / "recording_0001.gif"
    assert out[1] == f"saved: {gif} ({2 / 30:.2f} s at 30 fps)"  # frames at t = 0 and 1/30 s
    assert iio.imread(gif).shape[1:] == (60, 100, 3)
    assert out[2:] == [
        f"saved: {tmp_path / 'frame_0001.png'}",
        f"saved: {tmp_path / 'frame_0002.png'}",
    ]
    assert iio.imread(tmp_path / "frame_0002.png").shape == (60, 100, 3)


def test_quit_while_recording_saves_the_gif(controller, capsys, tmp_path):
    controller.press("g")
    controller.press("q")
    assert not controller.running
    assert (
        lines(capsys)[-1]
        == f"quit, saved: {tmp_path / 'recording_0001.gif'} ({1 / 30:.2f} s at 30 fps)"
    )


def test_h_toggles_help_and_escape_quits(controller, capsys):
    controller.press("h")
    assert controller.show_help
    controller.press("h")
    controller.press("Escape")
    assert not controller.show_help and not controller.running
    assert lines(capsys) == ["help: on", "help: off", "quit"]


def test_divergence_pauses_and_shows_the_message(controller, capsys):
    controller.sim.set_param("time_step", 0.02)  # far above the acoustic limit
    controller.advance(200)
    assert controller.paused and controller.diverged.startswith("simulation diverged")
    assert lines(capsys) == [f"paused: {controller.diverged}"]
    assert controller.status_lines()[6] == "diverged, paused"


def test_readme_shows_the_key_map():
    readme = (ROOT / "README.md").read_text()
    for labels, text in help_rows():
        assert f"| {' / '.join(f'`{k}`' for k in labels)} | {text} |" in readme


def test_status_shows_the_binding_time_step_limit(controller):
    controller.advance(3)
    assert controller.status_lines()[3].endswith("(acoustic limit)")
    controller.sim.set_param("time_step", 1e-6)
    controller.advance(1)
    assert controller.status_lines()[3] == "dt = 1.00e-06 s (fixed limit)"


def test_r_after_a_divergence_resumes(controller, capsys):
    controller.sim.set_param("time_step", 0.02)
    controller.advance(200)
    assert controller.paused
    controller.sim.set_param("time_step", 0.0)
    controller.press("r")
    assert not controller.paused and controller.diverged is None and controller.sim.time == 0.0


def test_the_panel_shows_the_load_on_the_walls_and_solids(controller):
    """The dam break's column stands on the floor: the panel's load line is its push."""
    controller.sim.advance(0.05)
    load = next(line for line in controller.status_lines() if line.startswith("load on walls"))
    weight = controller.sim.particle_count * controller.sim.mass * 9.81
    assert 0.1 * weight < float(load.split()[3]) < 3.0 * weight  # one step's: 0.3-2.3 x
    bucket = {"floor": (0.0, -10.0), "left wall": (0.0, 0.0), "solid 1": (1.0, -1360.4)}
    assert load_line(bucket) == "load on solids 1360 N/m, walls 10"


def test_a_shift_drag_turns_the_bucket_after_the_pointer(ti_cpu, tmp_path, capsys):
    """Pressed at a point up and right of the bucket and dragged 20 degrees clockwise about
    its pivots' midpoint, the bucket turns clockwise at its key rate and stops near -20
    degrees (it eases out over TILT_RAMP); let go, it stays."""
    import math

    import numpy as np

    from taichi_sph import Simulation
    from taichi_sph.io.render import Renderer

    sim = Simulation.from_scene("bucket", particles=200)
    renderer = Renderer(sim, (400, 300))
    controller = Controller(sim, renderer, folder=tmp_path)
    centre = np.array([0.8, 0.05])  # the bucket's pivots' midpoint

    def cursor(degrees):
        a = math.radians(degrees)
        return renderer.window_point(centre + 0.5 * np.array([math.cos(a), math.sin(a)]))

    controller.hold({"RMB", "Shift"}, cursor(60.0))
    for _ in range(40):
        controller.hold({"RMB", "Shift"}, cursor(40.0))
        sim.advance(0.05)
    angle = math.degrees(sim.shapes()[0][3])
    assert angle == pytest.approx(-20.0, abs=2.5)
    assert [line for line in lines(capsys) if line.startswith("tilt")] == [
        "tilt: right",
        "tilt: stopped",
    ]
    controller.hold(set(), cursor(40.0))
    sim.advance(0.3)
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(angle, abs=1.0)
    assert controller.drag is None


def test_a_held_left_button_stirs_the_right_pushes_and_letting_go_stops(controller, capsys):
    """The left button held over the scene pulls the water along with the pointer (its
    velocity over the simulated time between frames), the right pushes; the ring is drawn
    while a button is held; one line when the hand starts, changes or stops."""
    import numpy as np

    sim, renderer = controller.sim, controller.renderer
    controller.hold({"LMB"}, EMPTY_SPOTS[0])
    mode, centre, velocity, reach = sim.pointer()
    assert mode == "pull" and np.allclose(centre, (0.40, 0.30)) and not velocity.any()
    assert reach == pytest.approx(0.06 * min(sim.scene.domain))
    assert renderer.rings()[-1][1] == reach
    sim.advance(0.01)
    controller.hold({"LMB"}, EMPTY_SPOTS[1])  # 0.25 m to the right in the simulated 0.01 s
    mode, centre, velocity, _ = sim.pointer()
    assert np.allclose(centre, (0.65, 0.30)) and velocity == pytest.approx((0.25 / 0.01, 0.0))
    controller.hold({"RMB"}, EMPTY_SPOTS[1])
    assert sim.pointer()[0] == "push"
    controller.hold(set(), EMPTY_SPOTS[1])
    assert sim.pointer() is None and renderer.rings() == []
    assert lines(capsys) == [
        "mouse: stir at (0.40, 0.30) m",
        "mouse: push at (0.65, 0.30) m",
        "mouse: off",
    ]
    controller.hold({"LMB", "Shift"}, EMPTY_SPOTS[0])  # no [[motion]] here: Shift stirs too
    assert sim.pointer()[0] == "pull"
    controller.press("r")
    assert sim.pointer() is None and renderer.rings() == []


def test_w_switches_how_the_water_is_drawn(controller, capsys):
    from taichi_sph.io.render import STYLES

    renderer = controller.renderer
    first = renderer.style
    controller.press("w")
    assert renderer.style != first and renderer.style in STYLES
    assert lines(capsys) == [f"draw: {renderer.style}"]
    controller.press("w")
    assert renderer.style == first
