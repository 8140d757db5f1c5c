"""Verlet neighbour lists: each fluid particle's fluid neighbours, kept for many steps.

A list holds every particle within the support radius plus a skin at the time it was
built; it stays exact while no particle has moved more than half the skin since, so it
is rebuilt (from the grid, after a fresh counting sort) only when one has. At the acoustic
time step a particle moves about a quarter spacing times its Mach number per step, so a
list lasts from a few steps (the bucket's splash, 8 m/s) to hundreds (a drop at rest), and
each pass then visits about 20 candidates instead of the 40 of a 3 x 3 cell scan, with no
sort in between (Verlet 1967; Dominguez et al. 2011). The skin is the pressure solver's
(`LIST_SKIN`). tests/core/test_stepping.py checks the lists against a brute-force search,
also after 0.3 s of a collapsing column.
"""

import math

import taichi as ti

from .fields import Fields


@ti.data_oriented
class NeighbourList:
    """Up to `max_neighbours` indices per particle of the points of `x` within `reach`."""

    def __init__(self, x, grid, capacity, reach, skin, max_neighbours):
        self.x, self.grid = x, grid
        self.reach2 = float(reach) ** 2
        self.cells = max(
            1, math.ceil(float(reach) / grid.cell_size - 1e-9)
        )  # grid cells to scan either way
        self.skin = float(skin)
        self.half_skin2 = (0.5 * float(skin)) ** 2
        self.max_neighbours = int(max_neighbours)
        size = max(1, int(capacity))
        with Fields() as fields:
            self.count = fields.scalar(ti.i32, size)
            self.index = fields.scalar(ti.i32, (size, self.max_neighbours))
            self.built_at = fields.vector(2, ti.f32, size)

    @ti.func
    def build(self, n, overflow: ti.template()):
        """Fill the lists of particles 0..n-1 from the grid (binned with x as it is now);
        neighbours past max_neighbours are dropped and counted in the 0-D field `overflow`."""
        for i in range(n):
            xi = self.x[i]
            self.built_at[i] = xi
            k = 0
            self.grid.for_each_neighbour(i, xi, self._append, k, ti.static(self.cells))
            if k > self.max_neighbours:
                overflow[None] += k - self.max_neighbours
                k = self.max_neighbours
            self.count[i] = k

    @ti.func
    def _append(self, i, j, k: ti.template()):
        """Write j into the next slot and keep it only if it is within reach: no branch, since
        about two thirds of a 3 x 3 cell scan's candidates lie out of reach in no predictable
        order (measured: the build 0.51 -> 0.21 ms at 3,000 particles, the headless bucket's
        steps 0.91 x the time). Once the list is full its last slot takes every candidate;
        such a run stops (its overflow counted)."""
        dx = self.x[i] - self.x[j]
        self.index[i, ti.min(k, self.max_neighbours - 1)] = j
        k += ti.select(dx.dot(dx) < self.reach2, 1, 0)

    @ti.func
    def for_each(self, i, task: ti.template(), ret: ti.template()):
        """Call task(i, j, ret) for every j on i's list (i itself included)."""
        for k in range(self.count[i]):
            task(i, self.index[i, k], ret)

    @ti.func
    def outgrown(self, i, x_new):
        """1 where particle i, moving to x_new, has left half the skin behind since the build."""
        d = x_new - self.built_at[i]
        return ti.select(d.dot(d) > self.half_skin2, 1, 0)
