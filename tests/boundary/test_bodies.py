"""Moving walls and rigid bodies (boundary/moving.py): Archimedes in both solvers, momentum
kept between a body and the water, a bucket that tips and pours, no water through a moving
wall, and the scene's checks."""

import math
from dataclasses import replace

import numpy as np
import pytest

from taichi_sph.config.errors import ConfigError
from taichi_sph.config.scene import Scene
from taichi_sph.simulation import Simulation

DEPTH, WIDTH = 0.2, 1.2  # m: the Archimedes tank, at 1 cm spacing
HEIGHT = 0.1  # m: every box's
BOXES = ((0.1, 500.0), (0.5, 800.0), (0.9, 1500.0))  # left edge, density


def tank_with_boxes(solver):
    """Three 0.2 m x 0.1 m boxes in a 0.2 m deep tank, each started where its density puts
    it (the sinking one at the floating draft of water's own density, as if just let go)."""
    bodies = []
    for left, density in BOXES:
        draft = min(density / 1000.0, 1.0) * HEIGHT
        bottom = DEPTH - draft
        bodies.append({"min": [left, bottom], "max": [left + 0.2, bottom + HEIGHT],
                       "density": density})  # fmt: skip
    return Scene.from_dict(
        {
            "name": "archimedes",
            "domain": {"size": [WIDTH, 0.4], "walls": True},
            "fluid": [{"min": [0.0, 0.0], "max": [WIDTH, DEPTH]}],
            "body": bodies,
            "params": {
                "particles": int(WIDTH * DEPTH / 1e-4),
                "surface_tension": "none",
                "pressure_solver": solver,
                "duration": 2.0,
            },  # fmt: skip
        }
    )


def free_surface(sim):
    """The water's surface away from the boxes, in the gaps between them: the median over
    columns a spacing wide of the top particle's centre, plus half a spacing (a median, so a
    drop thrown up by the sinking box does not count)."""
    x = sim.state()["x"]
    tops = []
    for lo, hi in ((0.33, 0.47), (0.73, 0.87)):
        for left in np.arange(lo, hi, sim.spacing):
            column = x[(x[:, 0] >= left) & (x[:, 0] < left + sim.spacing), 1]
            if len(column):
                tops.append(column.max())
    return np.median(tops) + 0.5 * sim.spacing


# (solver, its parameters): DFSPH as it comes, with the lagged wall push (the float scene's), WCSPH.
# DFSPH with the whole mirror in the solve rocks the heavy box on its film (docs/bodies.md): with
# the square wall band it diverged at 1.41 s on one machine's rounding (stop 36, docs/limits.md);
# with the band continuing the water's lattice it holds at the step and 0.9 of it (20-22 mm,
# 0.024-0.040 m/s)
ARCHIMEDES = {"dfsph": ("dfsph", {}),
              "dfsph, lagged walls": ("dfsph", {"wall_pressure_lag": 0.2}),
              "wcsph": ("wcsph", {})}  # fmt: skip


@pytest.mark.parametrize("case", list(ARCHIMEDES))
def test_boxes_float_at_the_draft_archimedes_gives_and_a_heavy_one_sinks(case):
    solver, params = ARCHIMEDES[case]
    sim = Simulation(tank_with_boxes(solver).with_params(**params))
    sim.advance(1.0)
    drafts, angles, sunk = [], [], []
    for _ in range(10):  # averaged over the second second: the boxes heave a little
        sim.advance(0.1)
        surface = free_surface(sim)
        bodies = sim.bodies()
        drafts.append([surface - (b["x"][1] - 0.5 * HEIGHT) for b in bodies[:2]])
        angles.append([abs(math.degrees(b["angle"])) for b in bodies[:2]])
        sunk.append((bodies[2]["x"][1] - 0.5 * HEIGHT, np.linalg.norm(bodies[2]["v"])))
    drafts = np.mean(drafts, axis=0)
    for (_, density), draft in zip(BOXES[:2], drafts):
        expected = density / 1000.0 * HEIGHT
        assert abs(draft - expected) < 0.05 * HEIGHT, (density, draft, expected)
    assert np.max(angles) < 3.0  # flat: a box twice as wide as high is stable
    # the heavy one on the floor: under WCSPH, and under DFSPH with the lagged wall push, its
    # bottom a spacing above it (the contacts keep a film of water one particle thick under a
    # body: boundary/moving.py) and at rest (measured 11.4 mm, 0.01 m/s; 13 mm, 0.011 m/s);
    # under DFSPH with the whole mirror in the solve it rocks on that film (docs/bodies.md),
    # within a few spacings of the floor (25 mm, 0.035 m/s)
    bottom, speed = np.mean(sunk, axis=0)
    if case == "dfsph":
        assert bottom < 4.0 * sim.spacing and speed < 0.25, (bottom, speed)
    else:
        assert bottom < 1.5 * sim.spacing and speed < 0.02, (bottom, speed)


def blob_with_a_pushed_box(solver):
    return Scene.from_dict(
        {
            "name": "push",
            "domain": {"size": [1.0, 1.0], "walls": True},
            "fluid": [{"centre": [0.5, 0.5], "radii": [0.2, 0.2]}],
            "body": [
                {"min": [0.4, 0.47], "max": [0.6, 0.53], "density": 1000.0, "velocity": [0.3, 0.1]}
            ],  # fmt: skip
            "params": {
                "particles": 1200,
                "surface_tension": "none",
                "gravity": 0.0,
                "pressure_solver": solver,
                "duration": 1.0,
            },  # fmt: skip
        }
    )


# Measured: DFSPH 2.7e-8; WCSPH 6.0e-9 with its velocity update's rounding carried (1.8e-8 at
# half the step), 1.4e-6 before (5.2e-6 at half the step: f32 velocities rounding the same
# small increments each step; pressure/wcsph.py)
MOMENTUM_KEPT = {"dfsph": 1e-6, "wcsph": 1e-6}


@pytest.mark.parametrize("solver", ["dfsph", "wcsph"])
def test_a_pushed_body_and_the_water_keep_their_momentum(solver):
    scene = blob_with_a_pushed_box(solver)
    sim = Simulation(scene)
    mass = scene.bodies[0].mass

    def momenta():
        body = mass * sim.bodies()[0]["v"]
        return body, sim.mass * sim.state()["v"].sum(axis=0)

    body0, water0 = momenta()
    assert np.allclose(water0, 0.0)
    sim.advance(1.0)
    body, water = momenta()
    total0 = np.linalg.norm(body0 + water0)
    assert np.linalg.norm(body + water - body0 - water0) < MOMENTUM_KEPT[solver] * total0
    # the body slowed and the water took what it lost, in the push's direction
    assert np.linalg.norm(body) < 0.8 * np.linalg.norm(body0)
    assert water[0] > 0.2 * body0[0] and water[1] > 0.0


def inside_shapes(sim, depth=1e-4):
    """The fluid particles more than `depth` inside a moving solid or a body."""
    x = sim.state()["x"]
    count = 0
    for kind, cx, cy, angle, hx, hy, _ in sim.shapes():
        r = x - (cx, cy)
        if kind == 1:
            count += int((np.hypot(r[:, 0], r[:, 1]) < hx - depth).sum())
            continue
        c, s = math.cos(angle), math.sin(angle)
        q = np.stack([c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1]], 1)
        count += int(((np.abs(q[:, 0]) < hx - depth) & (np.abs(q[:, 1]) < hy - depth)).sum())
    return count


def in_bucket(sim):
    """The fluid particles inside the tipping bucket's rim (the floor's frame)."""
    x = sim.state()["x"]
    _, cx, cy, angle, hx, hy, _ = sim.shapes()[0]
    c, s = math.cos(angle), math.sin(angle)
    r = x - (cx, cy)
    q = np.stack([c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1]], 1)
    return int(((np.abs(q[:, 0]) < hx) & (q[:, 1] > hy) & (q[:, 1] < hy + 0.31)).sum())


@pytest.mark.parametrize("solver", ["dfsph", "wcsph"])
def test_the_tip_scene_pours_the_bucket_out_and_no_water_goes_through_it(solver):
    sim = Simulation.from_scene("tip", particles=600, pressure_solver=solver)
    start = in_bucket(sim)
    assert start == sim.particle_count
    for _ in range(6):
        sim.advance(0.5)
        assert inside_shapes(sim) == 0
    assert in_bucket(sim) <= 0.2 * start
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(-135.0, abs=0.01)


def test_tipping_at_ten_times_the_key_rate_lets_no_water_through_the_bucket():
    scene = Scene.load("tip")
    motion = scene.motions[0]
    fast = replace(motion, keys=(), key_rate=10 * motion.key_rate)
    sim = Simulation(replace(scene, motions=(fast,)).with_params(particles=600))
    sim.tilt(-1)  # the keys, held: clockwise at 300 degrees/s
    for _ in range(8):
        sim.advance(0.1)
        assert inside_shapes(sim) == 0
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(-135.0, abs=0.01)  # at its limit
    sim.tilt(1)
    sim.advance(0.2)
    assert inside_shapes(sim) == 0
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(-115.0, abs=1.0)  # ramping up


def test_the_bucket_tilts_only_while_a_key_is_held_and_stops_at_its_limit():
    sim = Simulation.from_scene("bucket", particles=300)
    sim.tilt(-1)
    sim.advance(0.5)  # 30 degrees/s, clockwise, reached over the first 0.3 s
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(-10.5, abs=0.25)
    sim.tilt(0)
    sim.advance(0.4)  # and lost over 0.3 s once let go: 0.5 s of the full rate in all
    angle = math.degrees(sim.shapes()[0][3])
    assert angle == pytest.approx(-15.0, abs=0.25)
    sim.advance(0.2)
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(angle, abs=1e-4)
    sim.tilt(-1)
    sim.advance(1.5)
    assert math.degrees(sim.shapes()[0][3]) == pytest.approx(-50.0, abs=1e-3)
    # it turned about its right floor corner, which stays where it was
    floor = sim.shapes()[0]
    c, s = math.cos(floor[3]), math.sin(floor[3])
    corner = floor[1:3] + (c * floor[4] - s * -floor[5], s * floor[4] + c * -floor[5])
    assert np.allclose(corner, (1.30, 0.05), atol=1e-5)
    assert inside_shapes(sim) == 0


def test_bodies_report_their_state_in_scene_order():
    sim = Simulation.from_scene("float", particles=500)
    bodies = sim.bodies()
    assert len(bodies) == 3
    assert set(bodies[0]) == {"x", "angle", "v", "omega"}
    assert np.allclose(bodies[0]["x"], (0.55, 0.50)) and np.allclose(bodies[2]["x"], (1.10, 0.55))
    assert bodies[0]["x"].shape == (2,) and bodies[0]["v"].shape == (2,)
    sim.advance(0.1)
    bodies = sim.bodies()
    assert all(b["v"][1] == pytest.approx(-0.98, abs=0.02) for b in bodies)  # falling freely
    assert list(sim.wall_forces())[-3:] == ["body 1", "body 2", "body 3"]
    rows = sim.shapes()
    assert rows.shape == (3, 7) and rows[:, 6].tolist() == [1, 1, 1]  # its bucket stays put
    assert rows[2, 0] == 1 and rows[2, 4] == pytest.approx(0.05)  # the disc, its radius


def test_water_is_not_created_inside_a_body():
    scene = Scene.from_dict(
        {
            "name": "displaced",
            "domain": {"size": [1.0, 1.0]},
            "fluid": [{"min": [0.0, 0.0], "max": [1.0, 0.5]}],
            "body": [{"centre": [0.5, 0.3], "radius": 0.1, "density": 700.0}],
            "params": {"particles": 2000},
        }
    )
    sim = Simulation(scene)
    x = sim.state()["x"]
    assert (np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.3) > 0.1 + 0.4 * sim.spacing).all()
    # the particles keep their mass: what a particle of the laid-out water weighs
    assert sim.mass == pytest.approx(1000.0 * sim.spacing**2, rel=0.02)


BAD_BODIES = [
    ({"min": [0.2, 0.0], "max": [0.4, 0.1], "density": 500.0}, "overlaps solid 1"),
    ({"min": [0.6, 0.6], "max": [0.8, 0.7], "density": -1.0}, "must be positive"),
    ({"centre": [0.5, 0.5], "radius": 0.1, "density": 0.0}, "must be positive"),
    ({"min": [0.9, 0.6], "max": [1.1, 0.7], "density": 500.0}, "not inside the domain"),
    ({"centre": [0.5, 0.5], "density": 500.0}, "needs min and max"),
]


@pytest.mark.parametrize("body, words", BAD_BODIES)
def test_a_bad_body_is_one_clear_error(body, words):
    scene = {
        "domain": {"size": [1.0, 1.0]},
        "fluid": [{"min": [0.0, 0.2], "max": [1.0, 0.4]}],
        "solid": [{"min": [0.0, 0.0], "max": [1.0, 0.05]}],
        "body": [body],
    }
    with pytest.raises(ConfigError, match=words):
        Scene.from_dict(scene)


def test_bodies_that_overlap_each_other_are_refused():
    scene = {
        "domain": {"size": [1.0, 1.0]},
        "fluid": [{"min": [0.0, 0.0], "max": [1.0, 0.4]}],
        "body": [
            {"min": [0.2, 0.5], "max": [0.4, 0.6], "density": 500.0},
            {"centre": [0.45, 0.55], "radius": 0.1, "density": 500.0},
        ],
    }
    with pytest.raises(ConfigError, match="body 2 overlaps body 1"):
        Scene.from_dict(scene)


def test_a_motion_that_would_carry_a_solid_out_of_the_domain_is_refused():
    scene = {
        "domain": {"size": [1.0, 1.0]},
        "fluid": [{"min": [0.3, 0.2], "max": [0.7, 0.4]}],
        "solid": [{"min": [0.2, 0.1], "max": [0.8, 0.2]}],
        "motion": [{"solids": [1], "pivot": [0.2, 0.1], "keys": [[0, 0, 0, 0], [1, -90, 0, 0]]}],
    }
    with pytest.raises(ConfigError, match="carries a solid out of the domain"):
        Scene.from_dict(scene)
    scene["motion"][0]["keys"] = [[0, 0, 0, 0], [1, 90, 0, 0]]  # up, not through the floor
    scene["motion"][0]["limits"] = [0, 90]
    assert Scene.from_dict(scene).motions[0].limits == (0.0, math.pi / 2)
    scene["motion"][0]["solids"] = [2]
    with pytest.raises(ConfigError, match="solids by number, 1 to 1"):
        Scene.from_dict(scene)


def test_a_dropped_box_floats_at_its_draft_and_a_drop_into_water_is_refused():
    """A spare box (Simulation.drop_box, the window's b) dropped onto still water floats level
    at the draft its density gives less half a spacing, within a quarter of one: the water
    keeps half a spacing off its faces (-8 % of its 6-spacing height measured at two time
    steps in both solvers: docs/bodies.md#dropping-a-box; -0.55 to -0.66 spacings with and
    without Taichi's advanced optimisations, which round differently)."""
    from taichi_sph.boundary.sampling import SPARE_DENSITY
    from taichi_sph.config.errors import NoRoom

    width, depth = 0.6, 0.15
    sim = Simulation(
        Scene.from_dict(
            {
                "name": "drop a box",
                "domain": {"size": [width, 0.4], "walls": True},
                "fluid": [{"min": [0.0, 0.0], "max": [width, depth]}],
                "params": {
                    "particles": int(width * depth / 1e-4),
                    "surface_tension": "none",
                    "spare_boxes": 1,
                },
            }  # fmt: skip
        )
    )
    sim.advance(0.2)
    left, half = sim.spare_boxes()
    assert left == 1 and sim.bodies() == [] and "body 1" not in sim.wall_forces()
    with pytest.raises(NoRoom, match="no room for a box at"):
        sim.drop_box((0.3, depth - half[1]))  # into the water
    sim.drop_box((0.3, depth + half[1] + 1.5 * sim.spacing))
    with pytest.raises(NoRoom, match="no box left"):
        sim.drop_box((0.3, 0.35))
    sim.advance(1.0)
    drafts, angles = [], []
    for _ in range(5):
        sim.advance(0.1)
        x, (body,) = sim.state()["x"], sim.bodies()
        far = x[np.abs(x[:, 0] - 0.3) > 0.15]
        columns = np.arange(0.02, 0.13, sim.spacing)
        tops = [far[(far[:, 0] >= c) & (far[:, 0] < c + sim.spacing), 1].max() for c in columns]
        surface = np.median(tops) + 0.5 * sim.spacing
        drafts.append(surface - (body["x"][1] - half[1]))
        angles.append(abs(math.degrees(body["angle"])))
        inside = (np.abs(x - body["x"]) < np.array(half) - 0.5 * sim.spacing).all(axis=1)
        assert not inside.any()
    expected = SPARE_DENSITY / 1000.0 * 2.0 * half[1]
    high = (np.mean(drafts) - expected) / sim.spacing
    assert abs(high + 0.5) < 0.25, (np.mean(drafts), expected)
    assert max(angles) < 3.0
    assert "body 1" in sim.wall_forces()
