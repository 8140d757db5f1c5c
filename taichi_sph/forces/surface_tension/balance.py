"""The net force and the net torque of a surface force, taken off the water as a whole: a
uniform acceleration and a rigid angular one on every particle (equal masses: forces are m
times accelerations). Round a closed surface the surface force integrates to zero force and
torque; particle estimates do not quite, and a term that is not central (Brackbill's CSF,
Akinci's curvature term) spins a free drop up. Spread over the water, the correction moves
nothing but the whole (brackbill1992.py has the measurements)."""

import taichi as ti

from ...core.fields import Fields


@ti.data_oriented
class NetForceAndTorque:
    def __init__(self):
        with Fields() as fields:
            self.net = fields.vector(2, ti.f32)
            self.centre = fields.vector(2, ti.f32)
            self.spin = fields.vector(2, ti.f32)  # (torque, moment of inertia)

    @ti.func
    def remove(self, accel: ti.template(), x: ti.template(), n):
        """accel[i] of particles 0..n-1 at positions x, less their mean and their net spin
        about the centroid."""
        self.net[None] = ti.Vector([0.0, 0.0])
        self.centre[None] = ti.Vector([0.0, 0.0])
        for i in range(n):
            self.net[None] += accel[i]
            self.centre[None] += x[i]
        count = ti.max(ti.cast(n, ti.f32), 1.0)
        mean, centre = self.net[None] / count, self.centre[None] / count
        self.spin[None] = ti.Vector([0.0, 0.0])
        for i in range(n):
            accel[i] -= mean
            d = x[i] - centre
            self.spin[None] += ti.Vector([d[0] * accel[i][1] - d[1] * accel[i][0], d.dot(d)])
        angular = self.spin[None][0] / ti.max(self.spin[None][1], 1e-30)
        for i in range(n):
            d = x[i] - centre
            accel[i] -= angular * ti.Vector([-d[1], d[0]])
