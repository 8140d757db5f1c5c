"""The wall guard: a geometric backstop behind the boundary particles.

If a step would carry a particle into a solid or out of the domain, the particle stops at
the face and loses its normal velocity. Every such event is counted, so a test or a user
sees if the particles ever needed it.
"""

import numpy as np
import taichi as ti

from ..core.fields import Fields
from ..core.host import load


@ti.data_oriented
class WallGuard:
    """Stops particles at the faces of the domain and of every solid rectangle."""

    def __init__(self, domain, solids):
        self.domain = ti.Vector([float(domain[0]), float(domain[1])])
        self.count = max(1, len(solids))
        with Fields() as fields:
            self.box_min = fields.vector(2, ti.f32, self.count)
            self.box_max = fields.vector(2, ti.f32, self.count)
            self.hits = fields.scalar(ti.i32)
        self.has_solids = len(solids) > 0
        if self.has_solids:  # one launch for both (core/host.py)
            load((self.box_min, np.array([b.min for b in solids], np.float32)),
                 (self.box_max, np.array([b.max for b in solids], np.float32)))  # fmt: skip
        self.margin = 1e-6 * (domain[0] + domain[1])

    @ti.func
    def enforce(self, x_old, x_new, v):
        """Position and velocity after stopping the move x_old -> x_new at the first face hit."""
        x = x_new
        if ti.static(self.has_solids):
            for b in range(self.count):
                x, v = self.stop_at_box(x_old, x, v, self.box_min[b], self.box_max[b])
        for k in ti.static(range(2)):
            if x[k] < self.margin or x[k] > self.domain[k] - self.margin:
                x[k] = ti.math.clamp(x[k], self.margin, self.domain[k] - self.margin)
                v[k] = 0.0
                self.hits[None] += 1
        return x, v

    @ti.func
    def stop_at_box(self, p0, p1, v, lo, hi):
        """Stop the move p0 -> p1 where it enters the box [lo, hi]. The slab test runs only
        where the move's bounding box overlaps the box: no divisions for the many moves far
        from it (a tenth of a small scene's step)."""
        x = p1
        if all(ti.min(p0, p1) <= hi) and all(ti.max(p0, p1) >= lo):
            x, v = self._slab_test(p0, p1, v, lo, hi)
        return x, v

    @ti.func
    def _slab_test(self, p0, p1, v, lo, hi):
        """Slab test of the segment p0 -> p1 against the box [lo, hi]."""
        x = p1
        d = p1 - p0
        t_in, t_out, axis = 0.0, 1.0, -1
        for k in ti.static(range(2)):
            if ti.abs(d[k]) < 1e-12:
                if p0[k] <= lo[k] or p0[k] >= hi[k]:
                    t_in = 2.0  # parallel to this slab and outside it: no hit
            else:
                t0 = (lo[k] - p0[k]) / d[k]
                t1 = (hi[k] - p0[k]) / d[k]
                if t0 > t1:
                    t0, t1 = t1, t0
                if t0 >= t_in:  # >=: a move that starts on a face and goes in is stopped too
                    t_in, axis = t0, k
                t_out = ti.min(t_out, t1)
        if t_in <= t_out and t_in <= 1.0 and axis >= 0:  # <=: one that ends on a face too
            # entered through the face normal to `axis`: stop just outside it
            side = 1.0 if d[axis] < 0 else -1.0
            x = p0 + t_in * d
            face = hi[axis] if side > 0 else lo[axis]
            x[axis] = face + side * self.margin
            v[axis] = 0.0
            self.hits[None] += 1
        return x, v
