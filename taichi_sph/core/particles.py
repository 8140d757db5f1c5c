"""Particle storage: Taichi fields for the fluid (with a free pool) and the walls.

Fluid arrays are double-buffered: the force pass reads (x, v) and writes the moved
particles to (x_next, v_next); the next step's counting sort scatters them back into
(x, v) in cell order. Each particle carries a permanent id, so outputs keep its identity,
and a method may ask for more fields that follow their particle the same way (`carry`).
"""

import numpy as np
import taichi as ti

from .fields import Fields
from .host import fill, load


@ti.data_oriented
class FluidParticles:
    """Up to `capacity` fluid particles, of which the first `count` are live."""

    def __init__(self, capacity):
        self.capacity = int(capacity)
        size = max(1, self.capacity)
        with Fields() as fields:
            self.x, self.v, self.x_next, self.v_next = (
                fields.vector(2, ti.f32, size) for _ in range(4)
            )
            self.rho = fields.scalar(ti.f32, size)
            self.p = fields.scalar(ti.f32, size)
            self.id = fields.scalar(ti.i32, size)
            self.id_next = fields.scalar(ti.i32, size)
        self.count = 0
        self.next_id = 0
        self.carried = []  # (field, next) pairs that scatter moves with the particles

    def carry(self):
        """A per-particle f32 field that follows its particle through the re-sorts: a step
        writes next[i] for particle i, and the next step reads field[i]. Returns (field, next);
        new particles start at 0."""
        size = max(1, self.capacity)
        with Fields() as fields:
            pair = (fields.scalar(ti.f32, size), fields.scalar(ti.f32, size))
        self.carried.append(pair)
        return pair

    def append(self, x, v, rest_density):
        """Add particles (positions and velocities, (k, 2) arrays) at rest density and zero
        pressure until their first density pass; returns how many fitted."""
        k = min(len(x), self.capacity - self.count)
        if k > 0:
            ids = np.arange(self.next_id, self.next_id + k, dtype=np.int32)
            self._write(
                self.count,
                np.asarray(x[:k], np.float32),
                np.asarray(v[:k], np.float32),
                ids,
                rest_density,
            )
            if self.carried:
                self._zero(self.count, k, tuple(nxt for _, nxt in self.carried))
            self.count += k
            self.next_id += k
        return k

    def clear(self):
        self.count = 0
        self.next_id = 0

    def remove(self, keep):
        """Take out the live particles where `keep` (a mask over the first `count`, in their
        order now) is False, the others closing up in order with their positions, velocities,
        ids, densities, pressures and carried fields as the last step left them; returns how
        many went. The ids of the rest stay theirs."""
        kept = np.flatnonzero(np.asarray(keep, bool)[: self.count]).astype(np.int32)
        gone = self.count - len(kept)
        if gone:
            fields = (self.x_next, self.v_next, self.id_next, self.rho, self.p)
            self._close_up(kept, len(kept), (*fields, *(nxt for _, nxt in self.carried)))
            self.count = len(kept)
        return gone

    @ti.kernel
    def _close_up(self, kept: ti.types.ndarray(), m: ti.i32, fields: ti.template()):
        # in order, one at a time: kept[k] >= k, so no slot is read after it is written
        ti.loop_config(serialize=True)
        for k in range(m):
            i = kept[k]
            for field in ti.static(fields):
                field[k] = field[i]

    @ti.kernel
    def _write(
        self,
        start: ti.i32,
        x: ti.types.ndarray(),
        v: ti.types.ndarray(),
        ids: ti.types.ndarray(),
        rest_density: ti.f32,
    ):
        for k in range(x.shape[0]):
            self.x_next[start + k] = ti.Vector([x[k, 0], x[k, 1]])
            self.v_next[start + k] = ti.Vector([v[k, 0], v[k, 1]])
            self.id_next[start + k] = ids[k]
            self.rho[start + k] = rest_density
            self.p[start + k] = 0.0

    @ti.kernel
    def _zero(self, start: ti.i32, k: ti.i32, fields: ti.template()):
        for i in range(start, start + k):
            for field in ti.static(fields):
                field[i] = 0.0

    def zero_carried(self):
        """Every carried field back to 0 (a method starting on particles it has not followed)."""
        fill(0.0, *(field for pair in self.carried for field in pair))

    @ti.func
    def scatter(self, destination: ti.template(), n, reorder):
        """Move the particles written by the last step back, into cell order if `reorder`."""
        for p in range(n):
            d = ti.select(reorder, destination[p], p)
            self.x[d] = self.x_next[p]
            self.v[d] = self.v_next[p]
            self.id[d] = self.id_next[p]
            for field, nxt in ti.static(self.carried):
                field[d] = nxt[p]

    def densest(self, radius):
        """Of the last density pass, the densest live particle: (its position then, (2,) m,
        how many others lay within `radius` of it), or None with none live."""
        n = self.count
        if n == 0:
            return None
        x = self.x.to_numpy()[:n].astype(np.float64)
        i = int(np.argmax(self.rho.to_numpy()[:n]))
        near = int(np.count_nonzero(np.hypot(*(x - x[i]).T) < radius)) - 1
        return x[i], near

    def arrays(self):
        """Live particles as NumPy arrays, ordered by id: x, v (latest), rho, p (the last
        density pass)."""
        n = self.count
        order = np.argsort(self.id_next.to_numpy()[:n], kind="stable")
        return {
            "x": self.x_next.to_numpy()[:n][order].astype(np.float64),
            "v": self.v_next.to_numpy()[:n][order].astype(np.float64),
            "rho": self.rho.to_numpy()[:n][order].astype(np.float64),
            "p": self.p.to_numpy()[:n][order].astype(np.float64),
        }


@ti.data_oriented
class BoundaryParticles:
    """Wall particles (boundary/sampling.py), each with the kernel mass of the fluid it stands
    in for, the index of the solid it belongs to and its velocity (0 for a static wall); a
    boundary method gives them their pressure. The first `static_count` never move and are
    stored in their grid's cell order (`sort_into`); the rest belong to moving groups and keep
    their order (boundary/moving.py moves them)."""

    def __init__(self, positions, masses, solids, static_count=None):
        self.count = len(positions)
        self.static_count = self.count if static_count is None else int(static_count)
        size = max(1, self.count)
        with Fields() as fields:
            self.x = fields.vector(2, ti.f32, size)
            self.v = fields.vector(2, ti.f32, size)
            self.mass = fields.scalar(ti.f32, size)
            self.solid = fields.scalar(ti.i32, size)
            # 1: a moving group has moved since the fluid's neighbour lists were built (set by
            # boundary/moving.py, cleared by whoever keeps a list of the walls near the water)
            self.moved = fields.scalar(ti.i32)
            # 1: this particle has moved since then (set and cleared alike; a still group's
            # particles keep to the list as the static walls do)
            self.displaced = fields.scalar(ti.i32, size)
            # the particles in use, the first in_use: the spare boxes not dropped yet come last
            self.in_use = fields.scalar(ti.i32)
        self.positions = np.asarray(positions, np.float32)
        self.masses = np.asarray(masses, np.float32)
        self.solids = np.asarray(solids, np.int32)

    def sort_into(self, grid):
        """Bin the static walls once into `grid` and store them in its cell order (the moving
        ones after them, as given), at rest and all in use."""
        if self.count == 0:
            return
        x, m, solid = (a.copy() for a in (self.positions, self.masses, self.solids))
        ns = self.static_count
        if ns:
            order = grid.bin_fixed(self.positions[:ns])
            x[order], m[order], solid[order] = (
                a[:ns] for a in (self.positions, self.masses, self.solids)
            )
        at_rest, in_use = np.zeros_like(x), np.array(self.count)
        load((self.x, x), (self.mass, m), (self.solid, solid), (self.v, at_rest),
             (self.in_use, in_use))  # fmt: skip
