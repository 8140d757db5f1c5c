"""The viscous step limit against the stability of the discrete diffusion it bounds."""

import math

import numpy as np
import pytest

from taichi_sph.core import reference
from taichi_sph.core.lattices import lattice_offsets
from taichi_sph.forces.viscosity import VISCOUS


def _neighbourhood(packing, support):
    """Offsets (spacing 1) within the support, the particle itself left out, and the area a
    particle of the lattice holds."""
    offsets = lattice_offsets(1.0, support, packing)
    offsets = offsets[np.hypot(*offsets.T) > 0.0]
    area = 1.0 if packing == "square" else math.sqrt(3.0) / 2.0
    return offsets, area


def _lambda_max(offsets, area, support, modes=121):
    """The largest eigenvalue of v_i -> sum_j V (v_i - v_j) lap W_ij on the infinite lattice:
    its Fourier symbol sum_j V (1 - cos k.x_j) lap W(|x_j|), largest over the wave vectors."""
    lap = area * reference.viscosity_laplacian(np.hypot(*offsets.T), support)
    k = np.linspace(-math.pi, math.pi, modes)
    kx, ky = (a.ravel() for a in np.meshgrid(k, k))
    phase = np.outer(kx, offsets[:, 0]) + np.outer(ky, offsets[:, 1])
    return float(((1.0 - np.cos(phase)) * lap).sum(axis=1).max())


@pytest.mark.parametrize("packing", ["square", "hexagonal"])
@pytest.mark.parametrize("support", [2.0, 2.5, 3.0])
def test_the_viscous_limit_keeps_half_the_explicit_steps_stability_bound(packing, support):
    """An explicit step of the diffusion is stable while dt nu lambda_max <= 2. Gershgorin's
    bound (lambda <= 2 sum_j V lap W, whatever the neighbours' phases: walls on one side
    included) gives the step 0.34-0.45 h^2 / nu for supports of 2-3 spacings; the uniform
    lattice's own highest mode allows more. VISCOUS keeps at most 60 % of the smaller."""
    offsets, area = _neighbourhood(packing, support)
    h = support / 2.0  # the smoothing length, in spacings
    gershgorin = 2.0 * (area * reference.viscosity_laplacian(np.hypot(*offsets.T), support)).sum()
    fourier = _lambda_max(offsets, area, support)
    assert fourier <= gershgorin * (1 + 1e-9)
    edge = 2.0 / gershgorin / h**2  # in units of h^2 / nu
    assert 0.33 < edge < 0.46
    assert VISCOUS <= 0.6 * edge
    assert 2.0 / fourier / h**2 > edge  # the lattice itself is further from its edge
