"""Akinci, Akinci & Teschner 2013, "Versatile surface tension and adhesion for SPH fluids"
(ACM TOG 32(6)), as SPlisHSPlasH's SurfaceTension_Akinci2013 writes it: a pairwise cohesion
and a "curvature" (surface-area minimising) term, both scaled by K_ij = 2 rho0 / (rho_i +
rho_j), which boosts them where the surface is particle-deficient:

    a_i = -gamma sum_j K_ij (m_j C(|x_ij|) x_ij / |x_ij| + (n_i - n_j)),
    n_i = h sum_j (m_j / rho_j) grad W_ij,

n_i the colour field's gradient (colour_field.py) times the SPH support h: about 0 in the
bulk, the inward normal at the surface. Both terms are antisymmetric in i and j (symmetric
K_ij, equal masses), so the net force is 0; the cohesion is central, the curvature term is
not: at 100 x sigma a free drop spun up to 5 rad/s in 0.5 s (DFSPH), so its net torque is
taken off the water as a whole, as Brackbill's is (balance.py).

Departures from SPlisHSPlasH, each for a reason the notes give
(../shared/notes/surface-tension.md, section 2):
- The cohesion spline C normalised in 2D (25280 / (627 pi h^8), TrixiParticles PR #1259),
  not the 3D 32 / (pi h^9) that SPlisHSPlasH uses in 2D, and with its repulsive core: there
  the h^6 / 64 is not multiplied by the constant, so the spline is attractive everywhere and
  jumps at h / 2 (core/reference.py: `akinci_cohesion`).
- gamma from the physical sigma, not set by hand: the cohesion's 2D Kirkwood-Buff sum, the
  one Becker's model uses (`cohesion_line_tension_factor` with the pair weight C(r) / r),
  sigma = n m (gamma m) / (3 dx^2) int r^3 C dr, divided by DELIVERED_PER_SIGMA = 4, measured
  (below). The curvature term takes the same gamma, as in the paper and SPlisHSPlasH (its
  units are not the cohesion's, so its share depends on the resolution).
- The reach is `akinci_range` spacings (the cohesion and the curvature term; the normals keep
  the SPH support), 4 by default. SPlisHSPlasH's is the SPH support, 2 spacings: there the
  square drop froze as an elastic solid (roundness 0.87 at 1 s, DFSPH, 625 particles), as
  Becker's does at that reach; at 3, 0.953, and at 2,500 particles it rang at 0.087 s (an
  elastic mode, not the capillary one); at 4, 0.977 (0.963 from the hexagonal start, 0.976
  from the jittered one).

Measured (mode-2 period of the elliptic drop against Rayleigh's, `validate`'s check, with the
Kirkwood-Buff gamma alone): the drop oscillates as if sigma were 3.6 (625 particles) and 4.5
(2,500) times the asked one at a reach of 4, 3.6 and 4.3 at 5 (DFSPH); 5.0 with WCSPH at 625.
Taken apart at 625 with WCSPH: the cohesion alone with K_ij = 1 delivers 2.6 times; K_ij
brings it to 2.8, the curvature term (K_ij = 1) to 3.8, both to 5.0. So most of the excess is
the pairwise cohesion's itself, like Becker's factor of 3 (the Kirkwood-Buff sum over the
start lattice's pairs across a cut is within 4 % of the integral: the lattice is not the
cause). The sum is right for a flat film (its cohesion's pairs carry 1.00-1.02 times the
tension it gives: `film_tension`), so what the 4 matches is the drop's period, not its
tension (docs/surface-tension.md#what-the-factors-measure); 4 is that measured factor.

Adhesion to the walls, the paper's eq. 6: a_i = -beta sum_b Psi_b A(|x_ib|) x_ib / |x_ib| over
the wall particles b within the SPH support (Psi_b = rho0 V_b, the wall particle's mass; A the
adhesion spline, 2D-normalised: core/reference.py `akinci_adhesion`). It is a wall term, so
both solvers evaluate it in their own wall loops, and the walls' loads and the bodies feel it
back. beta is not set by hand: `contact_angle` theta gives it by Young and Dupre, the work of
adhesion W = sigma (1 + cos theta), with W the 2D Kirkwood-Buff sum of the pair potential
between a fluid half-plane and a wall half-plane in contact (`adhesion_work_factor`) and sigma
the cohesion's own Kirkwood-Buff tension (the asked sigma over DELIVERED_PER_SIGMA), so that
what the cohesion delivers beyond its sum the adhesion does too. theta = 180 degrees: no
adhesion (the wall is a surface the water does not wet). Measured by `validate`'s sessile
drop (docs/surface-tension.md#contact-angles).
"""

import math

import taichi as ti

from ...config.param import Param
from ...core import reference
from ...core.fields import Fields
from ...core.kernels import SmoothingKernels
from .balance import NetForceAndTorque
from .base import SurfaceTension
from .becker2007 import PairwiseCohesion, cohesion_line_tension_factor
from .colour_field import ColourField

# What the cohesion delivers per sigma of its Kirkwood-Buff calibration, measured by the mode-2
# period of an elliptic drop with DFSPH (`python main.py validate`; the module's docstring)
DELIVERED_PER_SIGMA = 4.0


def adhesion_work_factor(kernel_mass, spacing, h):
    """The work of adhesion per unit beta (J/m per unit coefficient) of a flat wall.

    The adhesion's pair force on a fluid particle of mass m from a wall particle of mass Psi
    is beta m Psi A(r), attractive; its potential phi(r) = -beta m Psi int_r^h A ds. Between
    a fluid half-plane and a wall half-plane in contact, of number densities 1 / spacing^2
    each, the energy per unit length is (1 / spacing^4) int over the pairs = -(2 / 3)
    (m Psi / spacing^4) beta int_0^h r^3 A dr (the 2D Kirkwood-Buff sum of becker2007's
    `cohesion_line_tension_factor`, between two media), so W = beta times this."""
    n_m = kernel_mass / spacing**2  # the fluid's and the wall's mass per unit area
    return 2.0 / 3.0 * n_m * n_m * reference.radial_moment(reference.akinci_adhesion, h, 3)


def akinci_pair_weight(r, h):
    """C(r) / r, the weight of x_ij in the cohesion sum (0 at r = 0)."""
    safe = r + (r == 0.0)
    return reference.akinci_cohesion(r, h) / safe * (r > 0.0)


@ti.data_oriented
class SurfaceTension_Akinci2013(PairwiseCohesion, SurfaceTension):
    PARAMS = {
        "akinci_range": Param(
            float,
            4.0,
            1.5,
            6.0,
            "",
            "Akinci: reach of the cohesion and curvature terms, in particle spacings "
            "(SPlisHSPlasH: the SPH support, 2; measured, docs/surface-tension.md)",
            layout=True,
        ),
        "contact_angle": Param(
            float,
            180.0,
            0.0,
            180.0,
            "deg",
            "Akinci: the angle at which the water meets the walls, that the adhesion is set "
            "for (Young-Dupre; 180: no adhesion)",
            tune=("plus", 15.0),
        ),
    }
    particle_term = has_passes = wall_term = adhesion = True
    # 1.5 times the base's: the 0.8 ms step (625 particles) every figure of this model was
    # measured at, when the viscous limit bound at 0.125 h^2 / nu. With that limit derived
    # (viscosity.py) the capillary one at 1 (1.06 ms) bound instead, and the mode-2 period
    # read +8.5 and +5.6 % at the two steps (625) against +3.4 and +4.8 %; at 2,500 the fit is
    # noise at either step (-11 and +35 % at 1; +1.3 and -10 % before, -21 and -27 % at 0.75:
    # the drop is overdamped there; its step there is 0.28 ms against the viscous 0.20 before).
    # The drop held at 100 x sigma up to 4 (base.py).
    CAPILLARY = 0.75

    def __init__(self, context):
        super().__init__(context, "gamma", "cohesion", "adhesion")
        self.kernels = SmoothingKernels(context.layout["akinci_range"] * context.spacing)
        # the cohesion's weight of x_ij, for its calibration and validate's virial figures (at
        # rest K_ij is about 1 and, in the bulk and along a flat film, the curvature term
        # about 0; that term is not central, so no pair virial holds it)
        self.pair_weight = akinci_pair_weight
        # the grid's cells around a particle that hold every neighbour within the reach (the
        # grid is rebinned every step under DFSPH, and its cells hold a skin under WCSPH)
        reach = self.kernels.support + context.neighbours.skin
        self.cells = max(1, math.ceil(reach / context.fluid_grid.cell_size - 1e-9))
        self.colour = ColourField(context.fluid, context.neighbours, context.kernels)
        with Fields() as fields:
            self.accel = fields.vector(2, ti.f32, max(1, context.fluid.capacity))
        self.balance = NetForceAndTorque()

    def calibrate(self, params):
        super().calibrate(params)
        ctx = self.context
        factor = cohesion_line_tension_factor(self.pair_weight, ctx.spacing, self.kernels.support)
        # a_i = -k sum_j (C / r) x_ij with k = gamma m (n m = m / dx^2, the sums' kernel mass)
        k = params["sigma"] / (ctx.kernel_mass / ctx.spacing**2 * factor)
        # Young-Dupre: W = sigma (1 + cos theta), sigma the cohesion's Kirkwood-Buff tension
        cohesion_sigma = params["sigma"] / DELIVERED_PER_SIGMA
        work = cohesion_sigma * (1.0 + math.cos(math.radians(params["contact_angle"])))
        adhesion = adhesion_work_factor(ctx.kernel_mass, ctx.spacing, ctx.support_radius)
        cohesion = k / DELIVERED_PER_SIGMA
        gamma = cohesion / ctx.kernel_mass
        self.c.set(cohesion=cohesion, gamma=gamma, adhesion=max(0.0, work) / adhesion)

    @ti.func
    def prepare(self, n):
        """The normals n_i / h (the colour field's gradient), then each particle's
        acceleration (the module's docstring), less the net torque of the curvature term
        (balance.py: the net force is 0 already, the pairs being antisymmetric)."""
        ctx = self.context
        self.colour.compute(ctx.kernel_mass, 0.0, n, False)
        for i in range(n):
            a = ti.Vector([0.0, 0.0])
            ctx.fluid_grid.for_each_neighbour(
                i, ctx.fluid.x[i], self._pair, a, ti.static(self.cells)
            )
            self.accel[i] = a
        self.balance.remove(self.accel, ctx.fluid.x, n)

    @ti.func
    def _pair(self, i, j, a: ti.template()):
        ctx = self.context
        x_ij = ctx.fluid.x[i] - ctx.fluid.x[j]
        r = ti.sqrt(x_ij.dot(x_ij))
        if r < self.kernels.support and i != j:
            rho0 = ctx.physics.rest_density[None]
            correction = 2.0 * rho0 / (ctx.fluid.rho[i] + ctx.fluid.rho[j])  # K_ij
            # C / r with r kept off 0 as the kernels' gradients do: two particles at one place
            # (the soak's spray made such pairs under DFSPH) pull nowhere, not C(0) / 0 * 0 =
            # NaN, which the torque balance then spread to every particle
            weight = self.kernels.akinci_cohesion(r) / ti.max(r, 1e-6 * self.kernels.support)
            cohesion = self.c.cohesion[None] * weight * x_ij
            h = ctx.support_radius
            curvature = self.c.gamma[None] * h * (self.colour.normal[i] - self.colour.normal[j])
            a -= correction * (cohesion + curvature)

    @ti.func
    def particle(self, i):
        return self.accel[i]

    @ti.func
    def wall_pair(self, i, b, x_ib, r2, r, rho_b):
        """Adhesion (eq. 6): -beta Psi_b A(r) x_ib / r, Psi_b the wall particle's mass; nothing
        to evaluate at beta = 0 (the default contact angle, 180 degrees)."""
        a = ti.Vector([0.0, 0.0])
        beta = self.c.adhesion[None]
        if beta > 0.0:
            psi = self.context.boundary.mass[b]
            a = -beta * psi * self.context.kernels.akinci_adhesion(r) / ti.max(r, 1e-12) * x_ib
        return a
