"""2D smoothing kernels as Taichi functions (paper eqs. 6, 9, 10, 13-15).

Each is zero past the support by clamping (max(h - r, 0)) rather than by a branch: a
neighbour list's skin puts a third of its entries out of reach, in no predictable order,
and a mispredicted branch costs more than the arithmetic (measured: the density pass 20 %
faster).

The support radius and the constants are Python floats, so they are compiled into the
kernels as literals (a simulation's kernels are compiled for its own layout anyway).
`reference.py` has the NumPy twin of every function here, and the tests hold the two
together.
"""

import math

import taichi as ti

from . import reference


@ti.data_oriented
class SmoothingKernels:
    """The kernels for one support radius h (every kernel is zero for r >= h)."""

    def __init__(self, h):
        self.support = float(h)  # the support radius h
        self.support2 = self.support * self.support
        self.quartic_coef = 3.0 / (math.pi * h**6)  # eq. 6, right in the paper
        self.spiky_coef = 10.0 / (
            math.pi * h**5
        )  # eq. 9: the 2D constant, not the paper's 10/(3 pi h^5)
        self.viscosity_coef = 40.0 / (
            math.pi * h**5
        )  # eq. 10: the 2D constant, not the 3D 45/(pi h^6)
        self.cohesion_coef = 63.0 / (478.0 * math.pi * h * h)  # eqs. 13-15
        self.cubic_coef = 40.0 / (7.0 * math.pi * h * h)  # the 2D cubic spline, h its support
        # Akinci et al. 2013's cohesion spline, 2D-normalised (reference.akinci_cohesion)
        self.akinci_coef = reference.AKINCI_COHESION_2D / (math.pi * h**8)
        self.adhesion_coef = reference.AKINCI_ADHESION_2D / h**2.25  # reference.akinci_adhesion

    @ti.func
    def quartic(self, r2):
        """Eq. 6 as a function of r^2 (no square root needed)."""
        d = ti.max(self.support2 - r2, 0.0)
        return self.quartic_coef * d * d

    @ti.func
    def quartic_gradient(self, x_ij, r2):
        """Gradient of eq. 6 with respect to x_i for x_ij = x_i - x_j."""
        return -4.0 * self.quartic_coef * ti.max(self.support2 - r2, 0.0) * x_ij

    @ti.func
    def quartic_laplacian(self, r2):
        """2D Laplacian of eq. 6."""
        lap = 0.0
        if r2 < self.support2:
            lap = -8.0 * self.quartic_coef * (self.support2 - 2.0 * r2)
        return lap

    @ti.func
    def spiky(self, r):
        """Eq. 9's spiky kernel, 10 / (pi h^5) (h - r)^3."""
        d = ti.max(self.support - r, 0.0)
        return self.spiky_coef * d * d * d

    @ti.func
    def spiky_gradient(self, x_ij, r):
        """Gradient of eq. 9's spiky kernel with respect to x_i for x_ij = x_i - x_j, |x_ij| = r."""
        return self.spiky_gradient_factor(r) * x_ij

    @ti.func
    def spiky_gradient_factor(self, r):
        """The scalar g of grad W = g x_ij for eq. 9's spiky kernel (0 at r = 0 and past h)."""
        d = ti.max(self.support - r, 0.0)
        return -3.0 * self.spiky_coef * d * d / ti.max(r, 1e-6 * self.support)

    @ti.func
    def viscosity_laplacian(self, r):
        """Eq. 10's Laplacian kernel, 40 / (pi h^5) (h - r)."""
        return self.viscosity_coef * ti.max(self.support - r, 0.0)

    @ti.func
    def cubic(self, r):
        """The 2D cubic spline (Monaghan 1992; SPlisHSPlasH's CubicKernel2D), q = r / h:
        40 / (7 pi h^2) (6 q^3 - 6 q^2 + 1) below q = 1/2, 80 / (7 pi h^2) (1 - q)^3 up to 1."""
        q = ti.min(r / self.support, 1.0)
        inner = 6.0 * q * q * (q - 1.0) + 1.0
        outer = 2.0 * (1.0 - q) ** 3
        return self.cubic_coef * ti.select(q <= 0.5, inner, outer)

    @ti.func
    def cubic_gradient_factor(self, r):
        """The scalar g of grad W = g x_ij for the cubic spline (0 at r = 0 and past h)."""
        q = ti.min(r / self.support, 1.0)
        dq = ti.select(
            q <= 0.5, 6.0 * q * (3.0 * q - 2.0), -6.0 * (1.0 - q) ** 2
        )  # d/dq of the bracket
        return self.cubic_coef * dq / (self.support * ti.max(r, 1e-6 * self.support))

    @ti.func
    def akinci_cohesion(self, r):
        """Akinci et al. 2013's cohesion spline (reference.akinci_cohesion): repulsive below
        0.273 h, most attractive at h / 2, 0 from h."""
        h = self.support
        cubic = (h - r) ** 3 * r**3
        w = 0.0
        if r <= 0.5 * h:
            w = self.akinci_coef * (2.0 * cubic - h**6 / 64.0)
        elif r < h:
            w = self.akinci_coef * cubic
        return w

    @ti.func
    def akinci_adhesion(self, r):
        """Akinci et al. 2013's adhesion spline (reference.akinci_adhesion): 0 inside h / 2 and
        from h, largest at 3h / 4."""
        h = self.support
        w = 0.0
        if r > 0.5 * h and r < h:
            w = self.adhesion_coef * ti.max(-4.0 * r * r / h + 6.0 * r - 2.0 * h, 0.0) ** 0.25
        return w

    @ti.func
    def paper_cohesion(self, r):
        """Eqs. 13-15 as printed: 63 / (478 pi h^2) (66 - Q(3r/h)), discontinuous at r = h."""
        w = 0.0
        if r < self.support:
            q = 3.0 * r / self.support
            quintic = (
                ti.max(3.0 - q, 0.0) ** 5
                - 6.0 * ti.max(2.0 - q, 0.0) ** 5
                + 15.0 * ti.max(1.0 - q, 0.0) ** 5
            )
            w = self.cohesion_coef * (66.0 - quintic)
        return w
