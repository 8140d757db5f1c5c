"""The surface view (io/render.py): its level against a lattice sum, the drawn body's area
against the water's, no holes inside a block of water, spray drawn as dots, a bad style
refused."""

import math

import numpy as np
import pytest

from taichi_sph.config.errors import ConfigError
from taichi_sph.io import render


def test_the_level_is_the_field_half_a_spacing_outside_a_lattice_of_water():
    """Summed over a hexagonal lattice of unit area per particle filling y <= 0, the weight
    (1 - d^2 / R^2)^2, averaged along a row, is BULK_FIELD deep inside, half of it at the
    water area's edge half a row above the top row's centres, and SURFACE_LEVEL of it half a
    spacing further out (within 2, 2 and 6 %)."""
    reach = render.SURFACE_REACH
    pitch = math.sqrt(2.0 / math.sqrt(3.0))  # a hexagonal lattice of unit area a point
    row = pitch * math.sqrt(3.0) / 2.0
    i, j = np.meshgrid(np.arange(-40, 41), np.arange(-40, 1))
    points = np.stack([(i + 0.5 * (j % 2)) * pitch, j * row], axis=-1).reshape(-1, 2)

    def field(y):
        xs = np.linspace(0.0, pitch, 16, endpoint=False)
        d2 = ((points[None] - np.stack([xs, np.full_like(xs, y)], -1)[:, None]) ** 2).sum(-1)
        return float(np.mean(np.sum(np.where(d2 < reach**2, (1 - d2 / reach**2) ** 2, 0), 1)))

    deep = field(-20.0)
    assert deep == pytest.approx(render.BULK_FIELD, rel=0.02)
    assert field(0.5 * row) / deep == pytest.approx(0.5, rel=0.02)
    # the continuum's level against the lattice's rows: 0.245 here
    assert field(0.5 * row + 0.5) / deep == pytest.approx(render.SURFACE_LEVEL, rel=0.06)


@pytest.fixture(scope="module")
def block(ti_cpu):
    from taichi_sph import Simulation

    # the paper's square drop at rest: 25 x 25 particles in 2 x 2 cm, no gravity
    return Simulation.from_scene("drop", surface_tension="none")


def _water(frame, background):
    """Pixels of the frame that are not the background's colour."""
    return np.abs(frame.astype(int) - background).sum(-1) > 30


def test_the_body_covers_the_block_without_holes_half_a_spacing_out(block):
    """The 25 x 25 block drawn as a body: its area that of a 26 x 26 square (the outline half
    a spacing outside the water's own area, its corners rounded) and no hole inside."""
    r = render.Renderer(block, (300, 300), style="surface")
    frame = r.frame()[::-1].transpose(1, 0, 2)  # (x, y) pixels, origin bottom left
    background = (255 * np.array(render.BACKGROUND) * 1.6 + 0.5).astype(int)
    water = _water(frame, background)
    area = water.sum() / r.scale**2
    assert area == pytest.approx((25 + 1) ** 2 * block.spacing**2, rel=0.03)
    x0, y0 = ((np.array([0.0405, 0.0405])) * r.scale + r.offset.to_numpy()).astype(int)
    x1, y1 = ((np.array([0.0595, 0.0595])) * r.scale + r.offset.to_numpy()).astype(int)
    assert water[x0:x1, y0:y1].all()  # no background inside the block


def test_a_lone_particle_is_drawn_as_spray(block):
    block.reset()
    block.add_particles(np.array([[0.02, 0.08]]))
    r = render.Renderer(block, (300, 300), style="surface")
    frame = r.frame()[::-1].transpose(1, 0, 2)
    px, py = (np.array([0.02, 0.08]) * r.scale + r.offset.to_numpy()).astype(int)
    background = (255 * np.array(render.BACKGROUND) * 1.6 + 0.5).astype(int)
    assert _water(frame, background)[px - 1 : px + 2, py - 1 : py + 2].all()
    block.reset()


def test_a_style_that_is_not_one_is_refused(block):
    with pytest.raises(ConfigError, match="'dots' is not a style: surface or particles"):
        render.Renderer(block, (100, 100), style="dots")
