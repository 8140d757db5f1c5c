"""A colour field over the fluid (Brackbill, Kothe & Zemach 1992, eqs. 3-4 of the paper): c_j = 1
on every fluid particle, smoothed with eq. 6's kernel; its gradient n = grad c (the surface
normal, long outside the bulk), its Laplacian, and the curvature kappa = -div(n / |n|) (Morris
2000), averaged over the surface. What a curvature-based surface force reads: Brackbill's CSF
(brackbill1992.py), and the curvature term of Akinci et al. 2013."""

import taichi as ti

from ...core.fields import Fields


@ti.data_oriented
class ColourField:
    """Brackbill's colour field c (c_j = 1 on every fluid particle, eq. 3 with eq. 6's kernel):
    its gradient n = grad c, its Laplacian, and the curvature kappa = -div(n / |n|)."""

    def __init__(self, fluid, neighbours, kernels):
        self.fluid, self.neighbours, self.kernels = fluid, neighbours, kernels
        size = max(1, fluid.capacity)
        with Fields() as fields:
            self.normal = fields.vector(2, ti.f32, size)
            self.unit_normal = fields.vector(2, ti.f32, size)  # n / |n| past the threshold, else 0
            self.laplacian = fields.scalar(ti.f32, size)
            self.raw_curvature = fields.scalar(ti.f32, size)  # before the average
            self.curvature = fields.scalar(ti.f32, size)

    @ti.func
    def compute(self, mass, threshold, n, curvature: ti.template()):
        """Normals (and the Laplacian); then, if `curvature`, the curvature."""
        self._normals(mass, threshold, n)
        if ti.static(curvature):
            self._curvature(threshold, n)
            self._average_curvature(n)

    @ti.func
    def _normals(self, mass, threshold, n):
        for i in range(n):
            acc = ti.Vector([0.0, 0.0, 0.0])
            self.neighbours.for_each(i, self._gradient_pair, acc)
            normal = mass * ti.Vector([acc[0], acc[1]])
            self.normal[i] = normal
            self.unit_normal[i] = (
                normal.normalized() if normal.norm() > threshold else ti.Vector([0.0, 0.0])
            )
            self.laplacian[i] = mass * acc[2]

    @ti.func
    def _gradient_pair(self, i, j, acc: ti.template()):
        # n = sum_j m_j / rho_j grad W_ij and lap c = sum_j m_j / rho_j lap W_ij (eqs. 3-4)
        x_ij = self.fluid.x[i] - self.fluid.x[j]
        r2 = x_ij.dot(x_ij)
        g = self.kernels.quartic_gradient(x_ij, r2)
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
            self.raw_curvature[i] = kappa

    @ti.func
    def _average_curvature(self, n):
        """kappa_i = sum_j kappa_j W_ij / sum_j W_ij over the surface particles j within the
        support (those with a unit normal), i among them."""
        for i in range(n):
            kappa = 0.0
            if self.unit_normal[i].dot(self.unit_normal[i]) > 0.0:
                acc = ti.Vector([0.0, 0.0])
                self.neighbours.for_each(i, self._average_pair, acc)
                kappa = acc[0] / acc[1]  # > 0: i is on its own list
            self.curvature[i] = kappa

    @ti.func
    def _average_pair(self, i, j, acc: ti.template()):
        if self.unit_normal[j].dot(self.unit_normal[j]) > 0.0:
            x_ij = self.fluid.x[i] - self.fluid.x[j]
            w = self.kernels.quartic(x_ij.dot(x_ij))
            acc += ti.Vector([w * self.raw_curvature[j], w])

    @ti.func
    def _divergence_pair(self, i, j, acc: ti.template()):
        unit_j = self.unit_normal[j]
        if unit_j.dot(unit_j) > 0.0:
            x_ij = self.fluid.x[i] - self.fluid.x[j]
            r2 = x_ij.dot(x_ij)
            volume = 1.0 / self.fluid.rho[j]  # times the mass, which cancels in the ratio
            gradient = self.kernels.quartic_gradient(x_ij, r2)
            acc[0] += volume * (unit_j - self.unit_normal[i]).dot(gradient)
            acc[1] += volume * self.kernels.quartic(r2)
