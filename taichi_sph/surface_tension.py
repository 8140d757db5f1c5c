"""Surface-tension models, chosen per run and switchable live.

- `becker`: Becker & Teschner 2007 cohesion (paper eq. 12) with the density kernel
  (eq. 6) as W, the form B&T and SPlisHSPlasH use.
- `becker_paper`: eq. 12 with the paper's kernel, eqs. 13-15, exactly as printed.
- `brackbill`: Brackbill's continuum surface force (paper eq. 11), f = -sigma lap(c) n/|n|,
  with the colour field c of the density kernel, applied where |n| h > normal_threshold.
- `none`: no surface tension; its passes are not even compiled.

One physical `sigma` (N/m) drives every model: the cohesion coefficient of the two
Becker forms is derived from it by the flat-interface calibration in
`reference.cohesion_line_tension_factor`, so a model switch keeps the same physics.
"""

import taichi as ti

from . import reference

NONE, BECKER, BECKER_PAPER, BRACKBILL = 0, 1, 2, 3
MODEL_IDS = {"none": NONE, "becker": BECKER, "becker_paper": BECKER_PAPER, "brackbill": BRACKBILL}
COHESION_KERNELS = {BECKER: reference.density, BECKER_PAPER: reference.paper_cohesion}


def cohesion_coefficient(model, sigma, rest_density, spacing, support_radius):
    """k of a_i = -k sum_j (x_i - x_j) W(r) that gives line tension sigma (0 for other models)."""
    if model not in COHESION_KERNELS:
        return 0.0
    factor = reference.cohesion_line_tension_factor(COHESION_KERNELS[model], spacing, support_radius)
    return sigma / (rest_density * factor)


@ti.func
def cohesion_kernel(kernels: ti.template(), model: ti.template(), r2, r):
    """The W of eq. 12 for a Becker model (the compile-time `model` picks it)."""
    w = 0.0
    if ti.static(model == BECKER):
        w = kernels.density(r2)
    elif ti.static(model == BECKER_PAPER):
        w = kernels.paper_cohesion(r)
    return w


@ti.data_oriented
class ColourField:
    """Brackbill's colour-field gradient n = grad c and Laplacian lap c (paper eq. 11)."""

    def __init__(self, fluid, grid, kernels):
        self.fluid, self.grid, self.kernels = fluid, grid, kernels
        self.normal = ti.Vector.field(2, ti.f32, shape=max(1, fluid.capacity))
        self.laplacian = ti.field(ti.f32, shape=max(1, fluid.capacity))

    @ti.kernel
    def compute(self, mass: ti.f32, n: ti.i32):
        for i in range(n):
            acc = ti.Vector([0.0, 0.0, 0.0])
            self.grid.for_each_neighbour(i, self.fluid.x[i], self._pair, acc)
            self.normal[i] = mass * ti.Vector([acc[0], acc[1]])
            self.laplacian[i] = mass * acc[2]

    @ti.func
    def _pair(self, i, j, acc: ti.template()):
        # c_j = 1: n = sum m_j / rho_j grad W, lap c = sum m_j / rho_j lap W (eqs. 3-4)
        dx = self.fluid.x[i] - self.fluid.x[j]
        r2 = dx.dot(dx)
        inv_rho = 1.0 / self.fluid.rho[j]
        g = self.kernels.density_gradient(dx, r2)
        acc += ti.Vector([g[0], g[1], self.kernels.density_laplacian(r2)]) * inv_rho

    @ti.func
    def acceleration(self, i, rho_i, sigma, threshold):
        """-sigma lap(c) n/|n| / rho where |n| is above the threshold, else 0."""
        a = ti.Vector([0.0, 0.0])
        n = self.normal[i]
        norm = n.norm()
        if norm > threshold:
            a = -sigma * self.laplacian[i] * n / (norm * rho_i)
        return a
