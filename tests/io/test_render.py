"""The picture says what its colours mean: a colour bar, its range and its unit."""

import numpy as np
import pytest

from taichi_sph import Simulation
from taichi_sph.io import render
from taichi_sph.io.render import Renderer


@pytest.fixture(scope="module")
def sim(ti_cpu):
    sim = Simulation.from_scene("dam_break", particles=300, pressure_solver="dfsph")
    sim.advance(0.1)
    return sim


def test_the_colour_bar_runs_from_the_low_end_to_the_high_end(sim):
    r = Renderer(sim, (640, 400))
    frame = r.frame()
    x0, y0, x1, y1 = r._legend_box()
    column = frame[::-1, (x0 + x1) // 2].astype(float)  # bottom row first
    low, high = column[y0 + 1], column[y1 - 2]
    assert np.allclose(low / 255, [0.05, 0.22, 0.60], atol=0.03)  # deep blue
    assert np.allclose(high / 255, [0.92, 0.97, 1.00], atol=0.03)  # foam white
    labels = frame[::-1][y1 - 20 : y1 + 20, x0 - 60 : x0 - 2]  # the labels left of its top
    assert labels.max() > 200  # light text on the dark strip
    speed_top = sim.view().scales["speed"][1]
    assert r.legend() == f"speed 0 to {speed_top:.4g} m/s"
    r.colouring = "pressure"
    r.draw()
    assert r.legend().startswith("pressure 0 to ") and r.legend().endswith(" Pa")


def test_the_water_keeps_clear_of_the_bar(sim):
    """The scene is fitted left of the legend's strip, so no water is drawn under the bar."""
    r = Renderer(sim, (640, 400))
    w, _ = sim.scene.domain
    assert r.offset[0] + w * r.scale <= 640 - render.LEGEND_STRIP + 1e-3


def test_a_small_picture_has_no_legend(sim):
    r = Renderer(sim, (160, 96))
    assert not r.has_legend and r.frame().shape == (96, 160, 3)
