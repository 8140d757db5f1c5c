"""Surface-tension models, chosen per run and switchable live.

- `becker`: Becker & Teschner 2007 cohesion (paper eq. 12) with the density kernel
  (eq. 6) as W, the form B&T and SPlisHSPlasH use.
- `becker_paper`: eq. 12 with the paper's kernel, eqs. 13-15, exactly as printed.
- `brackbill`: Brackbill's continuum surface force, f = sigma kappa n with n = grad c of
  the colour field (eq. 6's kernel) and the curvature kappa = -div(n/|n|), applied where
  |n| h > normal_threshold.
- `brackbill_paper`: eq. 11 as printed, f = -sigma lap(c) n/|n|: the Laplacian of c is
  not zero at a flat surface, so it pushes flat surfaces too (see README: it diverges).
- `none`: no surface tension; its passes are not even compiled.

One physical `sigma` (N/m) drives every model: the cohesion coefficient of the two
Becker forms is derived from it by the flat-interface calibration in
`reference.cohesion_line_tension_factor`, so a model switch keeps the same physics.
"""

import taichi as ti

from . import reference

NONE, BECKER, BECKER_PAPER, BRACKBILL, BRACKBILL_PAPER = 0, 1, 2, 3, 4
MODEL_IDS = {"none": NONE, "becker": BECKER, "becker_paper": BECKER_PAPER, "brackbill": BRACKBILL,
             "brackbill_paper": BRACKBILL_PAPER}
COLOUR_FIELD_MODELS = (BRACKBILL, BRACKBILL_PAPER)
COHESION_KERNELS = {BECKER: reference.quartic, BECKER_PAPER: reference.paper_cohesion}


def cohesion_coefficient(model, sigma, mass_density, spacing, support_radius):
    """k of a_i = -k sum_j (x_i - x_j) W(r) that gives line tension sigma (0 for other models);
    mass_density is n m, the particle mass over the lattice cell dx^2."""
    if model not in COHESION_KERNELS:
        return 0.0
    factor = reference.cohesion_line_tension_factor(COHESION_KERNELS[model], spacing, support_radius)
    return sigma / (mass_density * factor)


@ti.func
def cohesion_kernel(kernels: ti.template(), model: ti.template(), r2, r):
    """The W of eq. 12 for a Becker model (the compile-time `model` picks it)."""
    w = 0.0
    if ti.static(model == BECKER):
        w = kernels.quartic(r2)
    elif ti.static(model == BECKER_PAPER):
        w = kernels.paper_cohesion(r)
    return w


@ti.data_oriented
class ColourField:
    """Brackbill's colour field c (c_j = 1 on every fluid particle, eq. 3 with eq. 6's kernel):
    its gradient n = grad c, its Laplacian, and the curvature kappa = -div(n / |n|)."""

    def __init__(self, fluid, neighbours, kernels):
        self.fluid, self.neighbours, self.kernels = fluid, neighbours, kernels
        size = max(1, fluid.capacity)
        self.normal = ti.Vector.field(2, ti.f32, shape=size)
        self.unit_normal = ti.Vector.field(2, ti.f32, shape=size)  # n / |n| past the threshold, else 0
        self.laplacian = ti.field(ti.f32, shape=size)
        self.curvature = ti.field(ti.f32, shape=size)

    @ti.func
    def compute(self, mass, threshold, n, model: ti.template()):
        """Normals (and the Laplacian); then, for Brackbill's own CSF, the curvature."""
        self._normals(mass, threshold, n)
        if ti.static(model == BRACKBILL):
            self._curvature(threshold, n)

    @ti.func
    def _normals(self, mass, threshold, n):
        for i in range(n):
            acc = ti.Vector([0.0, 0.0, 0.0])
            self.neighbours.for_each(i, self._gradient_pair, acc)
            normal = mass * ti.Vector([acc[0], acc[1]])
            self.normal[i] = normal
            self.unit_normal[i] = normal.normalized() if normal.norm() > threshold else ti.Vector([0.0, 0.0])
            self.laplacian[i] = mass * acc[2]

    @ti.func
    def _gradient_pair(self, i, j, acc: ti.template()):
        # n = sum_j m_j / rho_j grad W_ij and lap c = sum_j m_j / rho_j lap W_ij (eqs. 3-4)
        dx = self.fluid.x[i] - self.fluid.x[j]
        r2 = dx.dot(dx)
        g = self.kernels.quartic_gradient(dx, r2)
        acc += ti.Vector([g[0], g[1], self.kernels.quartic_laplacian(r2)]) / self.fluid.rho[j]

    @ti.func
    def _curvature(self, threshold, n):
        """kappa_i = -sum_j V_j (n^_j - n^_i) . grad W_ij / sum_j V_j W_ij over particles whose
        |n| passes the threshold (Morris 2000, normalised for the missing outside)."""
        for i in range(n):
            kappa = 0.0
            if self.normal[i].norm() > threshold:
                acc = ti.Vector([0.0, 0.0])
                self.neighbours.for_each(i, self._divergence_pair, acc)
                if acc[1] > 0.0:
                    kappa = -acc[0] / acc[1]
            self.curvature[i] = kappa

    @ti.func
    def _divergence_pair(self, i, j, acc: ti.template()):
        unit_j = self.unit_normal[j]
        if unit_j.dot(unit_j) > 0.0:
            dx = self.fluid.x[i] - self.fluid.x[j]
            r2 = dx.dot(dx)
            volume = 1.0 / self.fluid.rho[j]  # times the mass, which cancels in the ratio
            acc[0] += volume * (unit_j - self.unit_normal[i]).dot(self.kernels.quartic_gradient(dx, r2))
            acc[1] += volume * self.kernels.quartic(r2)

    @ti.func
    def acceleration(self, model: ti.template(), i, rho_i, sigma, threshold):
        """Surface force per unit mass where |n| passes the threshold, else 0:
        `brackbill`, sigma kappa n / rho (Brackbill 1992); `brackbill_paper`, eq. 11,
        -sigma lap(c) n / |n| / rho."""
        a = ti.Vector([0.0, 0.0])
        n = self.normal[i]
        norm = n.norm()
        if norm > threshold:
            if ti.static(model == BRACKBILL):
                # x 2: particles sit only on the fluid side of the colour jump, where c falls
                # from 1 to about 0.5 at the outermost layer, so they carry half of the surface
                # delta |n|; measured, the drop's Laplace pressure is 0.45 sigma/R without it
                a = 2.0 * sigma * self.curvature[i] * n / rho_i
            else:
                a = -sigma * self.laplacian[i] * n / (norm * rho_i)
        return a
