"""Scene files: an elliptic [[fluid]] block (centre, radii) fills a disc or an ellipse on the
nominal lattice spacing, and its mistakes are named."""

import math

import numpy as np
import pytest

from taichi_sph import Simulation
from taichi_sph.config.errors import ConfigError
from taichi_sph.config.scene import Scene

DISC = {
    "domain": {"size": [0.1, 0.1], "walls": False},
    "fluid": [{"centre": [0.05, 0.05], "radii": [0.012, 0.008]}],
    "params": {"particles": 600, "surface_tension": "none", "gravity": 0.0, "packing": "square"},
}


def test_an_ellipse_is_filled_on_the_nominal_spacing_and_cut_to_its_outline(ti_cpu):
    sim = Simulation(Scene.from_dict(DISC))
    x = sim.state()["x"]
    d = (x - 0.05) / np.array([0.012, 0.008])
    assert (np.hypot(d[:, 0], d[:, 1]) < 1.0).all()  # nothing outside the outline
    assert abs(len(x) - 600) < 0.05 * 600  # the count asked for, to the lattice's rounding
    columns = np.unique(np.round(x[:, 0] / sim.spacing, 3))
    assert np.diff(columns) == pytest.approx(
        np.ones(len(columns) - 1), abs=1e-3
    )  # not stretched to its box
    centroid = x.mean(axis=0)
    assert centroid == pytest.approx([0.05, 0.05], abs=0.1 * sim.spacing)  # centred on the lattice
    a, b = np.sqrt(((x - centroid) ** 2).mean(axis=0) * 4)  # semi-axes of a uniform ellipse
    assert a / b == pytest.approx(1.5, rel=0.05)


def test_an_ellipse_area_sets_the_spacing():
    scene = Scene.from_dict(DISC)
    assert scene.fluid_area(1.0) == pytest.approx(math.pi * 0.012 * 0.008)


@pytest.mark.parametrize(
    "block, message",
    [
        ({"centre": [0.05, 0.05]}, "needs both 'centre' and 'radii'"),
        ({"min": [0.0, 0.0], "max": [0.1, 0.1], "radii": [0.01, 0.01]}, "gives both a rectangle"),
        ({"min": [0.01, 0.01]}, "needs 'min' and 'max' (a rectangle) or 'centre' and 'radii'"),
        ({"centre": [0.05, 0.05], "radii": [0.0, 0.01]}, "radii = [0.0, 0.01] must be positive"),
        ({"centre": [0.095, 0.05], "radii": [0.01, 0.01]}, "is not inside the domain"),
    ],
)
def test_a_bad_fluid_block_is_named(block, message):
    with pytest.raises(ConfigError, match=None) as err:
        Scene.from_dict({**DISC, "fluid": [block]})
    assert message in str(err.value)


def test_an_ellipse_that_meets_a_solid_is_refused_and_one_beside_it_is_not():
    solid = [{"min": [0.0, 0.0], "max": [0.1, 0.02]}]
    with pytest.raises(ConfigError, match="overlaps the solid"):
        Scene.from_dict(
            {**DISC, "solid": solid, "fluid": [{"centre": [0.05, 0.03], "radii": [0.02, 0.015]}]}
        )
    # the bounding box meets the solid's corner region, the ellipse itself does not
    Scene.from_dict(
        {
            **DISC,
            "solid": [{"min": [0.0, 0.0], "max": [0.032, 0.032]}],
            "fluid": [{"centre": [0.05, 0.05], "radii": [0.02, 0.02]}],
        }
    )


def test_a_run_without_a_window_keeps_only_the_motions_that_move_without_keys():
    """The bucket's [[motion]] turns only with the window's tilt keys: a headless run makes its
    solids static; the tip scene's key frames move it, so it keeps them, and so does a group
    that turns at a rate."""
    bucket, tip = Scene.load("bucket"), Scene.load("tip")
    assert len(bucket.motions) == 1 and bucket.motions[0].key_only
    still = bucket.without_key_motions()
    assert still.motions == () and still.static_solids == bucket.solids
    assert tip.without_key_motions().motions == tip.motions and not tip.motions[0].key_only
    data = {
        "domain": {"size": [1.0, 1.0]},
        "fluid": [{"min": [0.3, 0.3], "max": [0.7, 0.5]}],
        "solid": [{"min": [0.2, 0.1], "max": [0.8, 0.2]}],
        "motion": [
            {"solids": [1], "pivot": [0.5, 0.15], "rate": 5.0, "stop": 1.0, "limits": [-10, 10]}
        ],
    }
    assert Scene.from_dict(data).without_key_motions().motions != ()
