"""NumPy reference versions of the 2D smoothing kernels.

They define the kernels the Taichi functions in `kernels.py` must agree with, and
they do the set-up arithmetic that runs once per scene (the particle mass and gradient
scale from lattice sums, kernel moments for the methods' calibrations). `h` is the
support radius throughout: every kernel is zero for r >= h.

Constants are the 2D ones, normalised so that the integral of W over the plane is 1
(`../shared/notes/physics.md`); two of the paper's constants are 3D or wrong and are
corrected here, as noted beside each.
"""

import math

import numpy as np

from .lattices import lattice_offsets


def quartic(r, h):
    """Paper eq. 6, its density kernel: W = 3 / (pi h^6) (h^2 - r^2)^2, normalised in 2D (eq. 7).

    Here it weighs the colour field, the Becker cohesion and the wall pressure; density
    itself is summed with the spiky kernel (core/context.py, Context.density)."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < h, 3.0 / (math.pi * h**6) * (h * h - r * r) ** 2, 0.0)


def quartic_gradient(dx, h):
    """Gradient of eq. 6 with respect to x_i, for offsets dx = x_i - x_j of shape (..., 2)."""
    dx = np.asarray(dx, dtype=np.float64)
    r2 = np.sum(dx * dx, axis=-1, keepdims=True)
    return np.where(r2 < h * h, -12.0 / (math.pi * h**6) * (h * h - r2) * dx, 0.0)


def quartic_laplacian(r, h):
    """2D Laplacian of eq. 6: -24 / (pi h^6) (h^2 - 2 r^2)."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < h, -24.0 / (math.pi * h**6) * (h * h - 2.0 * r * r), 0.0)


def spiky(r, h):
    """Paper eq. 9's kernel (h - r)^3 with the 2D constant 10 / (pi h^5).

    The paper prints 10 / (3 pi h^5), which integrates to 1/3."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < h, 10.0 / (math.pi * h**5) * (h - r) ** 3, 0.0)


def spiky_gradient(dx, h):
    """Gradient of the spiky kernel: -30 / (pi h^5) (h - r)^2 r_hat."""
    dx = np.asarray(dx, dtype=np.float64)
    r = np.sqrt(np.sum(dx * dx, axis=-1, keepdims=True))
    safe = np.maximum(r, 1e-12 * h)
    return np.where((r < h) & (r > 0), -30.0 / (math.pi * h**5) * (h - r) ** 2 * dx / safe, 0.0)


def viscosity_laplacian(r, h):
    """Paper eq. 10's Laplacian (h - r) with the 2D constant 40 / (pi h^5).

    The paper prints 45 / (pi h^6), Mueller's 3D constant."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < h, 40.0 / (math.pi * h**5) * (h - r), 0.0)


def cubic(r, h):
    """The 2D cubic spline (Monaghan 1992, SPlisHSPlasH's CubicKernel2D), support h, q = r/h:
    40 / (7 pi h^2) (6q^3 - 6q^2 + 1) for q <= 1/2, 80 / (7 pi h^2) (1 - q)^3 up to q = 1.
    DFSPH's kernel: smooth at r = 0, its lattice sums are within 0.3 % of 1 at h = 2 dx."""
    q = np.asarray(r, dtype=np.float64) / h
    k = 40.0 / (7.0 * math.pi * h * h)
    return np.where(
        q <= 0.5,
        k * (6.0 * q**3 - 6.0 * q**2 + 1.0),
        np.where(q < 1.0, 2.0 * k * (1.0 - q) ** 3, 0.0),
    )


def cubic_gradient(dx, h):
    """Gradient of the cubic spline with respect to x_i, for offsets dx = x_i - x_j of shape
    (..., 2)."""
    dx = np.asarray(dx, dtype=np.float64)
    r = np.sqrt(np.sum(dx * dx, axis=-1, keepdims=True))
    q = r / h
    k = 40.0 / (7.0 * math.pi * h * h)
    dq = np.where(
        q <= 0.5, 6.0 * q * (3.0 * q - 2.0), np.where(q < 1.0, -6.0 * (1.0 - q) ** 2, 0.0)
    )
    return np.where(r > 0, k * dq / h * dx / np.maximum(r, 1e-12 * h), 0.0)


def paper_cohesion(r, h):
    """Paper eqs. 13-15: 63 / (478 pi h^2) (66 - Q(3r/h)), Q the quintic spline sum.

    As written it is 0 at r = 0, about 2.77 / h^2 just inside r = h, and jumps to 0 at h."""
    r = np.asarray(r, dtype=np.float64)
    q = 3.0 * r / h
    quintic = (
        np.maximum(3.0 - q, 0) ** 5
        - 6.0 * np.maximum(2.0 - q, 0) ** 5
        + 15.0 * np.maximum(1.0 - q, 0) ** 5
    )
    return np.where(r < h, 63.0 / (478.0 * math.pi * h * h) * (66.0 - quintic), 0.0)


AKINCI_COHESION_2D = 25280.0 / 627.0  # over pi h^8: 32 / (pi h^9) x 790 h / 627 (2D-normalised)


def akinci_cohesion(r, h):
    """Akinci et al. 2013's cohesion spline, normalised in 2D: C(r) = 25280 / (627 pi h^8) x
    (h - r)^3 r^3 for h/2 < r <= h, and 2 (h - r)^3 r^3 - h^6 / 64 for 0 < r <= h/2 (the 3D
    constant 32 / (pi h^9) scaled so that its integral over the plane equals the 3D one over
    space, 79/336 at h = 1: TrixiParticles PR #1259; the repulsive core kept, unlike
    SPlisHSPlasH's, whose h^6 / 64 is not multiplied by the constant). Repulsive below
    0.273 h, most attractive at h / 2."""
    r = np.asarray(r, dtype=np.float64)
    c = AKINCI_COHESION_2D / (math.pi * h**8)
    cubic = (h - r) ** 3 * r**3
    inner = 2.0 * cubic - h**6 / 64.0
    return np.where(r <= 0.5 * h, c * inner, np.where(r < h, c * cubic, 0.0))


AKINCI_ADHESION_2D = 0.007 * 65.0 / 42.0  # over h^2.25: the 3D 0.007 / h^3.25, 2D-normalised


def akinci_adhesion(r, h):
    """Akinci et al. 2013's adhesion spline (their eq. 7), normalised in 2D: A(r) =
    0.007 x 65/42 / h^2.25 x (-4 r^2 / h + 6 r - 2 h)^(1/4) for h/2 < r <= h, else 0 (the 3D
    constant 0.007 / h^3.25 scaled so that its plane integral equals the 3D one over space:
    the factor 65/42 of TrixiParticles PR #1259, ../shared/notes/surface-tension.md section
    2). 0 inside h/2, largest at 3h/4."""
    r = np.asarray(r, dtype=np.float64)
    inside = (r > 0.5 * h) & (r < h)
    shape = np.maximum(-4.0 * r * r / h + 6.0 * r - 2.0 * h, 0.0) ** 0.25
    return np.where(inside, AKINCI_ADHESION_2D / h**2.25 * shape, 0.0)


def lattice_sum(kernel, spacing, h, packing="square", steps=None):
    """Sum of kernel(|x|) over a lattice of the given spacing, centred on a node."""
    return float(
        np.sum(kernel(np.linalg.norm(lattice_offsets(spacing, h, packing, steps), axis=1), h))
    )


def kernel_mass(spacing, h, rest_density, packing="square", steps=None):
    """rho0 over the spiky kernel's sum on a lattice (nominal, or with `steps` as laid out):
    the weight of a neighbour in spiky-kernel sums that puts that lattice at rest density. It
    is the particle's mass times the kernel's normalisation on the lattice, 1 / (spacing^2
    sum_lattice W) (0.79 at 2 spacings): the sums see a normalised kernel, and the mass stays
    the water's (the forces on the walls and the weight are m a)."""
    return rest_density / lattice_sum(spiky, spacing, h, packing, steps)


def gradient_normalisation(gradient, spacing, h, volume, packing="square", steps=None):
    """-(1/2) sum_j V grad W(x_ij) . x_ij over a lattice: 1 for an exact gradient.

    SPH's pressure force is only as right as this sum; with the peaked spiky kernel at
    h = 2 dx and the calibrated particle volume it is 0.70, so forces are rescaled by its
    inverse (the constant, lattice-calibrated form of Bonet & Lok's gradient correction)."""
    offsets = lattice_offsets(spacing, h, packing, steps)
    return float(-0.5 * volume * np.sum(gradient(offsets, h) * offsets))


def radial_moment(kernel, h, power, samples=20001):
    """Integral of r^power kernel(r) dr over [0, h) by the trapezoid rule (kernels may jump at
    h)."""
    r = np.linspace(0.0, h, samples)[:-1]
    w = r**power * kernel(r, h)
    return float(np.sum(0.5 * (w[1:] + w[:-1])) * (r[1] - r[0]))
