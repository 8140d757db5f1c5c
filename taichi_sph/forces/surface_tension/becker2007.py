"""Becker & Teschner 2007, "Weakly compressible SPH for free surface flows": pairwise cohesion
(the paper's eq. 12), a_i = -k sum_j (m_j / m_i) (x_i - x_j) W(|x_i - x_j|).

Two kernels W, chosen by the `kernel` option:
- "quartic": eq. 6's density kernel, the form B&T and SPlisHSPlasH use (model `becker`),
  with a support of its own, `cohesion_range` spacings;
- "paper": the paper's eqs. 13-15 exactly as printed, a kernel that jumps at r = h and does
  not integrate to 1, at the SPH kernels' support (model `becker_paper`).

Departure from the paper's range: with the cohesion reaching only the SPH support (2
spacings, the 8 nearest neighbours) the square drop became an elastic solid and froze as a
rounded square (roundness 0.76; kicked, it rang at 0.057 s, against a fluid drop's mode-2
period of 0.36 s): the pairwise energy along a lattice row is corrugated enough to give the
lattice a shear strength. At 5 spacings the drop rounds (0.95-0.98 from the square,
hexagonal and jittered starts at 625 particles). The cohesion has a pass of its own, so the
SPH passes keep their short lists. Under WCSPH, whose lists have a skin and last tens of
steps, it keeps a list of its own (about 80 neighbours, 756 bytes a particle). Under DFSPH
the particles are re-sorted every step, so such a list was rebuilt every step; there it scans
the grid's cells around each particle (about 200 candidates) instead, and the drop runs 1.6
times as fast (0.70 -> 1.11-1.16 x real time at 625 particles, the bucket with Becker
0.50-0.55 -> 0.79-0.81 x at 1,500; one step's velocities within 2e-7 m/s of the list's, the
order of the sum changed). With WCSPH the grid scan was slower: 2.32 against 3.14 M
particle-steps a second on the 608-particle bucket (`python main.py bench --quick`). Tried
(stop 39): each row of the 7 x 7 cells trimmed to the columns the cohesion's disc crosses
(0.69 of the candidates): whole headless runs A B A B, the drop 1.01 times the time
(0.99-1.07), the bucket with Becker at 1,491 particles 1.15 (1.11-1.34): the full rows'
runs are cheap to scan, and the trimming's square root and bounds a row are not.

k is not a physical sigma, so it is calibrated from one: `cohesion_line_tension_factor`, the
2D Kirkwood-Buff sum, which assumes a uniform fluid with a sharp edge. Departure: the model
`becker` delivers more than that sum says. Measured with DFSPH by the mode-2 period of an
elliptic drop at 2,500 particles (`python main.py validate`), k from the sum alone gave
2.85 sigma (period 41 % short), k / 2.6 a period 12 % short, k / 3.2 4 % long; so k is
divided by DELIVERED_PER_SIGMA = 3, measured at the default cohesion_range of 5. The sum
itself is right: the cohesion's pairs in a flat film at rest carry 1.04-1.09 times the
tension it gives (`virial_tension`, the mechanical route; tests/forces/test_surface_tension.py),
so with the 3 a film's cohesion carries 0.45 sigma, and 0.35 sigma with the SPH pressure's
share (WCSPH); what the 3 matches is the drop's mode-2 period, which rings 2.2-2.6 times as
stiff as that tension (docs/surface-tension.md#what-the-factors-measure). Of the 3, a factor
1.27 is the mass: n m above is the spiky sums' kernel mass, 0.785 of a particle's own.
`becker_paper` keeps the sum alone, as the paper would.

Known limits (`python main.py validate`, docs/surface-tension.md): at 625 particles the
cohesion reaches almost half the drop's radius and the drop is overdamped (decay 6.9 1/s);
the elliptic drop settles 1-1.5 % elliptic, the trace of the lattice's shear strength; from
the hexagonal start at 2,500 the square drop stays at 0.942 (0.949 with k from the sum
alone or cohesion_range 6). Its Laplace pressure is the difference of two terms of 100-400
Pa (the SPH pressure and the cohesion's virial, `bulk_pressure`); with DFSPH's solve
converged the drops repeat within 0.1-2 % and the slope over three radii gives 0.33 sigma
at 625 and 0.40 at 2,500 (0.30 and 0.38 at half today's step; the static tension, a
third of the period's; with k from the sum and the particles' own mass, 1.06 and 0.70, the
period 24-30 % short). At 100 x sigma WCSPH
stops it with a named cause (compression); DFSPH holds it.
"""

import math

import numpy as np
import taichi as ti

from ...config.param import Param
from ...core import reference
from ...core.fields import Fields
from ...core.kernels import SmoothingKernels
from ...core.neighbours import NeighbourList
from .base import SurfaceTension

KERNELS = {"quartic": reference.quartic, "paper": reference.paper_cohesion}
DELIVERED_PER_SIGMA = {"quartic": 3.0, "paper": 1.0}  # measured (above)


def cohesion_line_tension_factor(kernel, spacing, h):
    """Line tension per unit (n m x cohesion coefficient) of a flat interface.

    For a pairwise cohesion acceleration a_i = -k sum_j (m_j / m_i) (x_i - x_j) W(r)
    in a fluid of number density 1 / spacing^2, the pair potential is
    phi(r) = -m k int_r^h s W(s) ds, and the 2D Kirkwood-Buff sum gives
    sigma = -n^2 int_0^h r^2 phi dr = n m k / (3 spacing^2) int_0^h r^4 W(r) dr.
    So k = sigma / (n m factor), which makes one physical sigma drive either model."""
    return reference.radial_moment(kernel, h, 4) / (3.0 * spacing * spacing)


class PairwiseCohesion:
    """What a pairwise cohesion a_i = -k sum_j w(r_ij) x_ij holds in the bulk and carries
    across a flat film, for validate: from its NumPy pair weight `pair_weight(r, support)`, its
    coefficient k (`c.cohesion`) and its reach (`kernels.support`)."""

    pairwise = True

    def bulk_pressure(self, x, inner):
        """The cohesion's mean virial pressure at the particles `inner` (`virial_pressure`)."""
        k, support = float(self.c.cohesion[None]), self.kernels.support
        return virial_pressure(x, inner, k, self.pair_weight, support, self.context.rest_density)

    def film_tension(self, x, window):
        """The cohesion's share of the line tension of a flat horizontal film (`virial_tension`),
        N/m per interface."""
        k, support = float(self.c.cohesion[None]), self.kernels.support
        return virial_tension(x, window, k, self.pair_weight, support, self.context.mass)


@ti.data_oriented
class SurfaceTension_Becker2007(PairwiseCohesion, SurfaceTension):
    PARAMS = {
        "cohesion_range": Param(
            float,
            5.0,
            1.5,
            8.0,
            "",
            "Becker: support of the cohesion kernel, in particle spacings (measured, README)",
            layout=True,
        )
    }
    particle_term = has_passes = True
    # Brackbill's bound itself, twice the base's 0.5 (at 0.5, 1 and 4 it held at 100 x sigma,
    # base.py). Stop 39, DFSPH, validate's elliptic drop at 2,500 particles at step factors
    # 0.8, 0.9, 1 and 1.1: mode-2 period +1.3, +1.5, +0.4, +4.3 % and decay 1.19, 1.21, 1.48,
    # 1.13 x the viscous rate (at 0.5, the same checks at 0.9 and 1: +0.9, +2.7 %; 1.18,
    # 1.31 x; at 0.75 +1.0 to +6.1 %, 1.06-1.42 x: the step moves them that much at any
    # fraction); stop 27's 1.8 x at 1 did not come back. The drop (625) takes half the steps.
    CAPILLARY = 1.0

    def __init__(self, context, kernel="quartic"):
        super().__init__(context, "cohesion")
        self.kernel = kernel
        self.pair_weight = KERNELS[kernel]
        spacing = context.spacing
        if kernel == "quartic":
            support = context.layout["cohesion_range"] * spacing
        else:
            support = context.support_radius
        self.kernels = SmoothingKernels(support)
        # binned and rebuilt with the SPH lists, so the support plus their skin (particles move
        # up to half of it between rebuilds)
        skin = context.neighbours.skin
        reach = support + skin
        self.cells = max(1, math.ceil(reach / context.fluid_grid.cell_size - 1e-9))
        # Lists that last (a skin: WCSPH's, rebuilt every few tens of steps) are worth a list of
        # its own; lists rebuilt every step (DFSPH's, no skin) are not: it scans the grid
        self.has_lists = skin > 0.0
        if self.has_lists:
            slots = 8 * math.ceil((2.0 * math.pi * (reach / spacing) ** 2 + 8) / 8)
            self.neighbours = NeighbourList(
                context.fluid.x, context.fluid_grid, context.fluid.capacity, reach, skin, slots
            )
        with Fields() as fields:
            self.accel = fields.vector(2, ti.f32, max(1, context.fluid.capacity))

    def calibrate(self, params):
        super().calibrate(params)
        ctx = self.context
        factor = cohesion_line_tension_factor(self.pair_weight, ctx.spacing, self.kernels.support)
        # n m = m / dx^2, with the kernel mass of the sums
        kirkwood_buff = params["sigma"] / (ctx.kernel_mass / ctx.spacing**2 * factor)
        self.c.set(cohesion=kirkwood_buff / DELIVERED_PER_SIGMA[self.kernel])

    @ti.func
    def lists_rebuilt(self, n):
        if ti.static(self.has_lists):
            self.neighbours.build(n, self.context.stats.overflow)

    @ti.func
    def prepare(self, n):
        """a_i = -k sum_j W(r_ij) (x_i - x_j) over its own list, or without one the grid's cells
        around i (equal masses; the module's docstring)."""
        ctx = self.context
        for i in range(n):
            a = ti.Vector([0.0, 0.0])
            if ti.static(self.has_lists):
                self.neighbours.for_each(i, self._pair, a)
            else:
                ctx.fluid_grid.for_each_neighbour(
                    i, ctx.fluid.x[i], self._pair, a, ti.static(self.cells)
                )
            self.accel[i] = -self.c.cohesion[None] * a

    @ti.func
    def _pair(self, i, j, a: ti.template()):
        x_ij = self.context.fluid.x[i] - self.context.fluid.x[j]
        r2 = x_ij.dot(x_ij)
        w = 0.0
        if ti.static(self.kernel == "quartic"):
            w = self.kernels.quartic(r2)  # 0 past the support: the skin's entries
        else:
            w = self.kernels.paper_cohesion(ti.sqrt(r2))
        a += w * x_ij

    @ti.func
    def particle(self, i):
        return self.accel[i]


def virial_pressure(x, inner, k, kernel, support, rest_density):
    """The mean virial pressure of a pairwise cohesion at the particles `inner` of x (n, 2), in
    Pa: with the pair force F_ij = -m k x_ij W(r_ij) (eq. 12, equal masses), the 2D virial
    p_i = sum_j x_ij . F_ij / (2 d V_i) with d = 2 and V_i = m / rho0 gives
    p_i = -(rho0 k / 4) sum_j r_ij^2 W(r_ij). Negative: the cohesion pulls the bulk together,
    and the SPH pressure inside a Becker drop holds that pull back as well as sigma / R (Irving
    & Kirkwood 1950: the mechanical pressure is the sum of the two)."""
    total = 0.0
    for chunk in np.array_split(inner, max(1, len(inner) // 256)):
        r2 = ((x[chunk, None, :] - x[None, :, :]) ** 2).sum(axis=2)
        total += float((r2 * kernel(np.sqrt(r2), support)).sum())
    return -0.25 * rest_density * k * total / max(1, len(inner))


def virial_tension(x, window, k, kernel, support, mass):
    """The line tension (N/m, per interface) that a pairwise cohesion carries across a flat
    horizontal film at positions x (n, 2), measured in the strip window = (x0, x1): the
    mechanical route, sigma = (1/2) int (P_N - P_T) dy over the film's thickness (two
    interfaces), with the pair part of the Irving-Kirkwood stress (Irving & Kirkwood 1950),
    P_ab = (1 / A) sum_(i<j) x_ij,a F_ij,b. With F_ij = -m k W(r_ij) x_ij (eq. 12, the
    particles' own mass m) and the pairs whose midpoints lie in the strip, of width L:
    sigma = (1 / (2 L)) sum m k W(r_ij) (x_ij^2 - y_ij^2). It needs no fit and no pressure:
    for a uniform fluid up to a sharp edge it is the Kirkwood-Buff sum that calibrates k
    (`cohesion_line_tension_factor`); the SPH pressure's own share (the pressure pairs'
    anisotropy at the surface) is not in it."""
    x0, x1 = window
    near = x[(x[:, 0] > x0 - support) & (x[:, 0] < x1 + support)]
    d = near[:, None, :] - near[None, :, :]
    r = np.sqrt((d**2).sum(axis=2))
    middle = 0.5 * (near[:, None, 0] + near[None, :, 0])
    pairs = np.triu(np.ones(r.shape, dtype=bool), 1) & (middle > x0) & (middle < x1)
    anisotropy = (d[..., 0] ** 2 - d[..., 1] ** 2) * kernel(r, support)
    return float(mass * k * anisotropy[pairs].sum() / (2.0 * (x1 - x0)))
