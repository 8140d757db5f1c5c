"""The viscous drag of one pair, eq. 10's term (Mueller et al. 2003) for a given dynamic
viscosity. The viscosity force (viscosity.py) and Brackbill's damping floor at the surface
(surface_tension/brackbill1992.py) share it."""

import taichi as ti


@ti.func
def laplacian_drag(context: ti.template(), i, j, r, mu):
    """Fluid neighbour j's term on i of mu / rho_i sum_j m_j (v_j - v_i) / rho_j lap W_ij
    (eq. 10, with its 2D constant 40 / (pi h^5)), for the dynamic viscosity mu (Pa s)."""
    fluid, m = context.fluid, context.kernel_mass
    drag = mu * m / (fluid.rho[i] * fluid.rho[j]) * context.kernels.viscosity_laplacian(r)
    return drag * (fluid.v[j] - fluid.v[i])
