"""The walls' frozen-fluid band (boundary/sampling.py): where water starts against a wall, the
band carries the water's start lattice on, so the first column and row start at rest density."""

import numpy as np
import pytest

from taichi_sph import Simulation
from taichi_sph.boundary.sampling import sample_boundaries
from taichi_sph.config.scene import Scene
from taichi_sph.core.lattices import continued, fill

SPACING, SUPPORT = 0.01, 0.02


def dam(packing):
    return Scene.from_dict({
        "domain": {"size": [1.0, 0.6], "walls": True},
        "fluid": [{"min": [0.0, 0.0], "max": [0.4, 0.4]}],
        "params": {"particles": 1600, "surface_tension": "none", "packing": packing},
    })  # fmt: skip


@pytest.mark.parametrize("packing", ["hexagonal", "square"])
def test_the_continued_lattice_has_the_blocks_nodes(packing):
    """Inside the block, `continued` gives fill's nodes, and the hexagonal lattice's odd rows
    also their two nodes on the block's sides (which fill leaves out)."""
    x, steps = fill((0.1, 0.2), (0.6, 0.5), SPACING, packing)
    y = continued((0.1, 0.2), steps, packing, (0.1, 0.2), (0.6, 0.5))
    inner = y[(y[:, 0] > 0.1 + 1e-9) & (y[:, 0] < 0.6 - 1e-9)]
    assert np.allclose(np.sort(inner.view("f8,f8"), axis=0).view(float),
                       np.sort(x.view("f8,f8"), axis=0).view(float))  # fmt: skip
    odd_rows = int(round(0.3 / steps[1])) // 2
    assert len(y) - len(x) == (2 * odd_rows if packing == "hexagonal" else 0)


def test_a_side_walls_band_continues_the_hexagonal_rows():
    """Against the left wall the band holds the odd rows' node on the wall's face and the even
    rows' half a pitch behind it; away from the water (the right wall) the square lattice."""
    walls = sample_boundaries(dam("hexagonal"), SPACING, SUPPORT, packing="hexagonal")
    left = walls.x[(walls.x[:, 0] <= 1e-9) & (walls.x[:, 1] > 0.0) & (walls.x[:, 1] < 0.4)]
    pitch = fill((0.0, 0.0), (0.4, 0.4), SPACING, "hexagonal")[1][0]
    assert np.isclose(left[:, 0].max(), 0.0)
    assert np.isclose(np.sort(np.unique(left[:, 0].round(9)))[-2], -0.5 * pitch)
    right = walls.x[(walls.x[:, 0] >= 1.0 - 1e-9) & (walls.x[:, 1] > 0.0) & (walls.x[:, 1] < 0.6)]
    assert np.allclose(np.unique(right[:, 0].round(9)), [1.005, 1.015])


@pytest.mark.parametrize("packing", ["hexagonal", "square"])
def test_water_against_a_wall_starts_at_rest_density(ti_cpu, packing):
    """After the first density pass, the first column by the side wall and the first row on
    the floor within 0.5 % of rest density (against a square band the hexagonal lattice's
    first column read 0.87 rho0: its odd rows end a pitch from the wall)."""
    sim = Simulation(dam(packing).with_params(pressure_solver="dfsph"))
    sim.step(1)
    s = sim.state()
    x, rho = s["x"], s["rho"] / sim.params["rest_density"]
    below_top = x[:, 1] < 0.4 - 3 * SPACING
    first_column = (x[:, 0] < SPACING) & below_top
    first_row = (x[:, 1] < SPACING) & (x[:, 0] < 0.4 - 3 * SPACING)
    assert first_column.sum() > 10 and first_row.sum() > 10
    assert np.abs(rho[first_column] - 1.0).max() < 0.005, rho[first_column].min()
    assert np.abs(rho[first_row] - 1.0).max() < 0.005, rho[first_row].min()
