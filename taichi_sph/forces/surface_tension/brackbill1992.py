"""Brackbill, Kothe & Zemach 1992, "A continuum method for modeling surface tension": the
continuum surface force f = sigma kappa n, with n = grad c of a colour field c (eq. 6's
kernel) and the curvature kappa = -div(n / |n|), applied where |n| h > normal_threshold.

Departure: the curvature is averaged over the surface particles within the support (a
Shepard filter) before it is used. The raw particle estimate is noisy at the particle
scale, and where the physical viscosity is too small to damp that noise it feeds energy into
the surface: a drop at 100 x sigma (or at sigma with a tenth of the viscosity) tore apart
(WCSPH: 93 % of the particles beyond 1.5 R by 0.5 s, at 4 m/s; 2 % averaged).

Departure: a floor on the surface's damping. Capillary waves at the particle scale are the
fastest and the least damped; below an Ohnesorge number nu sqrt(rho0 / (sigma dx)) of about
0.06 (measured with DFSPH: 0.041 tore the drop apart, 0.083 held) the particle noise they
carry grows and sheds particles. Pairs with a surface particle get the viscosity (eq. 10's
term) that brings the surface up to `surface_ohnesorge`; at the drop scene's sigma and
viscosity it adds nothing.

Departure: the net force and torque of the surface force are taken off the water as a whole
(`_balance`). With the three, the 100 x sigma drop holds together in both solvers
(tests/forces/test_surface_tension.py; WCSPH flings 4 of 625 particles off at the first
corner collapse, none after).

x 2: particles sit only on the fluid side of the colour jump, so they carry half of the
surface delta (the drop's Laplace pressure was 0.45 sigma / R without it).

Measured by `python main.py validate` (docs/surface-tension.md): Laplace's law at 2,500
particles (-3.6 %, -0.6 %) but +15 to +22 % at 625 (the curvature of a drop 10-20 spacings
across is overestimated); the mode-2 period at 625 (+1.8 %) but +9.9 % at 2,500. Its mode-2
oscillation decays at 0.2-1.3 1/s with DFSPH where the viscosity alone gives 4 nu / R^2 =
3.1 1/s: the particle CSF is not the gradient of any surface energy, so it can feed energy
into a motion. A variational form (minus the gradient of sigma times the colour field's
perimeter) would conserve energy, momentum and spin by construction: not built.

The `curvature` option picks the curvature:
- "csf": kappa = -div(n / |n|) (Morris 2000), Brackbill's own form (model `brackbill`);
- "paper": the paper's eq. 11 as printed, f = -sigma lap(c) n / |n| (model
  `brackbill_paper`): the Laplacian of c is not zero at a flat surface, so it pushes flat
  surfaces too: positive just outside the surface and negative just inside, it pushes the
  outer layer out and the next layer in, whatever the curvature. Measured on the
  625-particle drop: particles thrown off at 0.4 m/s, roundness from 0.73 to 0.1 within
  0.5 s, momentum not kept (the force is not pairwise); finite, but the drop disintegrates.
  With "csf" the same drop is round (0.96) within 0.2 s and stays so. A normal_threshold of
  0.1 instead of 0.3 lets the near-zero normals inside the drop through and the shape
  wobbles (0.6 to 0.9).
"""

import math

import taichi as ti

from ...config.param import Param
from ...core.fields import Fields
from ..drag import laplacian_drag
from .balance import NetForceAndTorque
from .base import SurfaceTension
from .colour_field import ColourField


@ti.data_oriented
class SurfaceTension_Brackbill1992(SurfaceTension):
    PARAMS = {
        "normal_threshold": Param(
            float, 0.3, 0.0, 10.0, "", "Brackbill: apply the force where |grad c| h exceeds this"
        ),
        "surface_ohnesorge": Param(
            float,
            0.1,
            0.0,
            10.0,
            "",
            "Brackbill: least nu sqrt(rho0 / (sigma dx)) at the surface; surface pairs "
            "get the viscosity it lacks (0 = off)",
        ),
    }
    particle_term = has_passes = True
    # Four times the base's, half the 4 at which the drop held at 100 x sigma (base.py): a
    # margin of 2. Measured at 2 against 1 (DFSPH, one sitting, the viscous limit at 0.25): the
    # mode-2 period +1.4 % at both steps against +2.9 and +4.9 % (625), +12.6 and +12.2 %
    # against +11.1 and +10.9 % (2,500), decay 0.42 against 0.40 times the viscous rate; the
    # square drop 0.977-0.991 round from the square, hexagonal and jittered starts; 100 x sigma
    # held in both solvers; the drop 4.4 x real time headless instead of 2.5. (From 1 to 2
    # Akinci's period moved by 12 % with the step: it has its own.) Where it binds WCSPH (sigma
    # past about 300 N/m in a 1 cm tank) the run throws a particle past the sound speed at 1 as
    # at 2, within 21 steps at 1 and in the first at 2; at 1,000 x water's sigma on the drop
    # WCSPH stops with that named cause at both, DFSPH holds at both.
    CAPILLARY = 2.0

    def __init__(self, context, curvature="csf"):
        super().__init__(context, "normal_threshold", "surface_viscosity")
        self.curvature = curvature
        self.pair_term = (
            curvature == "csf"
        )  # the damping floor; the paper's eq. 11 stays as printed
        self.colour = ColourField(context.fluid, context.neighbours, context.kernels)
        with Fields() as fields:
            self.accel = fields.vector(2, ti.f32, max(1, context.fluid.capacity))
        self.balance = NetForceAndTorque()

    def calibrate(self, params):
        super().calibrate(params)
        rho0 = params["rest_density"]
        needed = params["surface_ohnesorge"] * math.sqrt(
            params["sigma"] * self.context.spacing / rho0
        )
        self.c.set(
            normal_threshold=params["normal_threshold"] / self.context.support_radius,
            surface_viscosity=max(0.0, needed - params["viscosity"]) * rho0,  # dynamic, Pa s
        )

    @ti.func
    def prepare(self, n):
        """The colour field, then each particle's surface acceleration; "csf" then removes
        their net force (see `_balance`)."""
        self.colour.compute(
            self.context.kernel_mass, self.c.normal_threshold[None], n, self.curvature == "csf"
        )
        for i in range(n):
            self.accel[i] = self._surface_acceleration(i)
        if ti.static(self.curvature == "csf"):
            self._balance(n)

    @ti.func
    def _balance(self, n):
        """Departure: the net force and the net torque of the surface force are taken off
        the water as a whole (a uniform acceleration and a rigid angular one on every
        particle). Round a closed surface sigma kappa n integrates to zero force and torque,
        but the particle estimates do not quite: a free drop at water's sigma drifted at
        0.015 m/s by 1.5 s, and at 100 x sigma at 0.2 m/s while it spun up to 15 rad/s in
        1.4 s. Taken off the surface particles alone, the same correction pushed one side in
        and the drop crept out of round (0.965 -> 0.931 over 1.5 s); spread over the water
        it moves nothing but the whole (equal masses: forces are m times accelerations)."""
        self.balance.remove(self.accel, self.context.fluid.x, n)

    @ti.func
    def pair(self, i, j, x_ij, r2, r):
        """The damping floor: eq. 10's drag with the missing viscosity on pairs where i or j
        is a surface particle (symmetric, so momentum is kept)."""
        a = ti.Vector([0.0, 0.0])
        mu = self.c.surface_viscosity[None]
        if mu > 0.0:
            surface_i, surface_j = self.colour.unit_normal[i], self.colour.unit_normal[j]
            if surface_i.dot(surface_i) + surface_j.dot(surface_j) > 0.0:
                a = laplacian_drag(self.context, i, j, r, mu)
        return a

    @ti.func
    def particle(self, i):
        return self.accel[i]

    @ti.func
    def _surface_acceleration(self, i):
        """Surface force per unit mass where |n| passes the threshold, else 0: "csf",
        sigma kappa n / rho (Brackbill 1992); "paper", eq. 11, -sigma lap(c) n / |n| / rho."""
        a = ti.Vector([0.0, 0.0])
        colour = self.colour
        n = colour.normal[i]
        norm = n.norm()
        rho_i, sigma = self.context.fluid.rho[i], self.c.sigma[None]
        if norm > self.c.normal_threshold[None]:
            if ti.static(self.curvature == "csf"):
                # x 2: particles sit only on the fluid side of the colour jump, where c falls
                # from 1 to about 0.5 at the outermost layer, so they carry half of the surface
                # delta |n|; measured, the drop's Laplace pressure is 0.45 sigma/R without it
                a = 2.0 * sigma * colour.curvature[i] * n / rho_i
            else:
                a = -sigma * colour.laplacian[i] * n / (norm * rho_i)
        return a
