"""Dense neighbour grid: cells as wide as the support radius, filled by a counting sort.

Binning is a counting sort with no per-cell capacity: count the particles of each cell,
prefix-sum the counts into cell starts, and give every particle its place in cell order.
The owner of the particle arrays then scatters them into that order, so that the particles
of one cell lie together in memory and a neighbour query reads three contiguous runs (the
rows of a 3 x 3 block of cells). On the CPU counting runs serially so that the order inside
a cell, and so every floating-point sum over neighbours, is the same from run to run: the
same inputs on the same machine give bit-identical states, and a batch of steps the same
states as those steps one by one (tested); another machine or Taichi version may differ in
the last bits, and chaotic splashes then drift apart. Off
the CPU (`serial=False`) it counts with atomics and prefix-sums in blocks: a GPU runs a
serialized loop in one thread, and Mesa's lavapipe (a CPU Vulkan) silently cuts every loop
of a shader invocation short after 65,535 iterations in all (../shared/notes/taichi.md).
"""

import math

import numpy as np
import taichi as ti

from .fields import Fields
from .host import load

SCAN_BLOCK = 1024  # cells a thread prefix-sums in the parallel sort


@ti.data_oriented
class NeighbourGrid:
    """Bins up to `capacity` points of the box [origin, origin + extent] into square cells."""

    def __init__(self, origin, extent, cell_size, capacity, serial=True):
        self.origin = ti.Vector([float(origin[0]), float(origin[1])])
        self.cell_size = float(cell_size)
        self.nx = max(1, int(math.ceil(extent[0] / cell_size)))
        self.ny = max(1, int(math.ceil(extent[1] / cell_size)))
        self.capacity = int(capacity)
        self.serial = bool(serial)
        self.blocks = (self.nx * self.ny + SCAN_BLOCK - 1) // SCAN_BLOCK
        with Fields() as fields:
            self.cell_count = fields.scalar(ti.i32, self.nx * self.ny)
            self.cell_start = fields.scalar(ti.i32, self.nx * self.ny + 1)
            self.particle_cell = fields.scalar(ti.i32, max(1, self.capacity))
            self.destination = fields.scalar(ti.i32, max(1, self.capacity))
            self.block_sum = fields.scalar(ti.i32, max(1, self.blocks))
            # 1 where some point lies in the 3 x 3 block of cells around a cell (`bin_fixed`)
            self.occupied = fields.scalar(ti.i32, self.nx * self.ny)

    @ti.func
    def cell_of(self, x):
        """Integer cell coordinates of point x, clamped into the grid."""
        c = ti.cast(ti.floor((x - self.origin) / self.cell_size), ti.i32)
        return ti.Vector([ti.math.clamp(c[0], 0, self.nx - 1), ti.math.clamp(c[1], 0, self.ny - 1)])

    def bin_fixed(self, x):
        """Bin points that never move (x, (n, 2) NumPy, n <= capacity) on the host and return
        their order: order[p] is the index point p belongs at, the same counting sort as `bin`
        (stable within a cell). One launch (the cell starts' upload) instead of `bin`'s sort,
        a read and an upload: 0.28 s of a cold start. A point within rounding of a cell's edge
        may land in the cell beside the device's choice; it lies a cell width or more from every
        point the device's query then misses, where every kernel is 0."""
        x = np.asarray(x, np.float32).reshape(-1, 2)
        c = np.floor(
            (x - np.asarray(self.origin.to_numpy(), np.float32)) / np.float32(self.cell_size)
        )
        c = np.clip(c.astype(np.int64), 0, (self.nx - 1, self.ny - 1))
        cell = c[:, 1] * self.nx + c[:, 0]
        order = np.empty(len(x), np.int64)
        order[np.argsort(cell, kind="stable")] = np.arange(len(x))
        starts = np.zeros(self.nx * self.ny + 1, np.int32)
        counts = np.bincount(cell, minlength=self.nx * self.ny)
        np.cumsum(counts, out=starts[1:])
        block = np.pad(counts.reshape(self.ny, self.nx) > 0, 1)
        occupied = np.zeros((self.ny, self.nx), bool)
        for dy in range(3):
            for dx in range(3):
                occupied |= block[dy : dy + self.ny, dx : dx + self.nx]
        load((self.cell_start, starts), (self.occupied, occupied.astype(np.int32).ravel()))
        return order

    @ti.func
    def any_near(self, x):
        """1 where `bin_fixed`'s points lie in the 3 x 3 cells around x, else 0."""
        return self.occupied[self._cell_index(x)]

    @ti.kernel
    def bin(self, x: ti.template(), n: ti.i32):
        """Counting sort of x[0:n]: afterwards particle p belongs at index destination[p]. `place`
        on its own, launched from Python: the steps call `place` inside their kernels and the
        static walls are binned by `bin_fixed`, so this is the tests' entry to the device sort
        (tests/core/test_grid.py holds `bin_fixed` to it)."""
        self.place(x, n)

    @ti.func
    def place(self, x: ti.template(), n, first: ti.template() = 0):
        """The loops of `bin` (over x[first:first + n]), callable at the top level of another
        kernel (one launch less); n = 0 leaves the grid as it was, so a step that keeps its
        lists skips the sort."""
        cells = ti.select(n > 0, self.nx * self.ny, 0)
        for c in range(cells):
            self.cell_count[c] = 0
        if ti.static(self.serial):
            ti.loop_config(serialize=True)
            for p in range(n):
                cell = self._cell_index(x[first + p])
                self.particle_cell[p] = cell
                self.destination[p] = self.cell_count[cell]
                self.cell_count[cell] += 1
            ti.loop_config(serialize=True)
            for c in range(cells):
                self.cell_start[c + 1] = (
                    self.cell_start[c] + self.cell_count[c]
                )  # cell_start[0] stays 0
        else:
            for p in range(n):
                cell = self._cell_index(x[first + p])
                self.particle_cell[p] = cell
                self.destination[p] = ti.atomic_add(self.cell_count[cell], 1)
            self._blocked_scan(cells)
        for p in range(n):
            self.destination[p] += self.cell_start[self.particle_cell[p]]

    @ti.func
    def _cell_index(self, x):
        c = self.cell_of(x)
        return c[1] * self.nx + c[0]

    @ti.func
    def _blocked_scan(self, cells):
        """cell_start[c + 1] = sum of cell_count[0..c], in blocks of SCAN_BLOCK cells: each
        block scanned by one thread, then the block totals serially (few), then added back."""
        blocks = (cells + SCAN_BLOCK - 1) // SCAN_BLOCK
        for b in range(blocks):
            total = 0
            for c in range(b * SCAN_BLOCK, ti.min((b + 1) * SCAN_BLOCK, cells)):
                total += self.cell_count[c]
                self.cell_start[c + 1] = total
            self.block_sum[b] = total
        ti.loop_config(serialize=True)
        for b in range(1, blocks):
            self.block_sum[b] += self.block_sum[b - 1]
        for c in range(ti.max(cells - SCAN_BLOCK, 0)):
            self.cell_start[c + SCAN_BLOCK + 1] += self.block_sum[
                (c + SCAN_BLOCK) // SCAN_BLOCK - 1
            ]

    @ti.func
    def for_each_neighbour(
        self, i, xi, task: ti.template(), ret: ti.template(), cells: ti.template() = 1
    ):
        """Call task(i, j, ret) for every binned j in the (2 cells + 1)^2 cells around xi (3 x 3
        by default: everything within one cell width).

        Cells are numbered row by row, so the cells of a row are one index run."""
        c = self.cell_of(xi)
        first = ti.max(c[0] - cells, 0)
        last = ti.min(c[0] + cells, self.nx - 1)
        for row in range(ti.max(c[1] - cells, 0), ti.min(c[1] + cells, self.ny - 1) + 1):
            for j in range(
                self.cell_start[row * self.nx + first], self.cell_start[row * self.nx + last + 1]
            ):
                task(i, self._point(j), ret)

    @ti.func
    def _point(self, k):
        """The index of the k-th binned point (points stored in cell order: k itself)."""
        return k


@ti.data_oriented
class IndexedGrid(NeighbourGrid):
    """A NeighbourGrid of points that keep their own order, x[first:first + capacity] (the
    moving walls, whose index says which body they belong to): binning writes the cell order
    into `order` instead of moving the points, and a query reads through it."""

    def __init__(self, origin, extent, cell_size, first, capacity, serial=True):
        with Fields() as fields:  # the grid's fields and the order in one tree
            super().__init__(origin, extent, cell_size, capacity, serial)
            self.order = fields.scalar(ti.i32, max(1, self.capacity))
            self.binned = fields.scalar(ti.i32)  # the count of the last binning
            self.stale = fields.scalar(ti.i32)  # 1: a point left its cell since (`note`)
        self.first = int(first)

    @ti.func
    def note(self, p, x):
        """Point p now lies at x: the grid is stale where it left the cell it was binned in
        (`rebin`)."""
        if self._cell_index(x) != self.particle_cell[p]:
            self.stale[None] = 1

    @ti.func
    def rebin(self, x: ti.template(), live, count):
        """Bin the first `count` points where they are now (live = 0: leave the grid as it
        is; count = 0: empty it), if any point `note`d since the last binning left its cell or
        the count changed; else the grid already is that binning (the sort is stable) and is
        kept. The owner notes the points it moves as it moves them: a floating body moves a
        cell in tens of steps, the sort's pass over every cell cost 8 % of a WCSPH step of
        the float scene, and a pass over every point to find the moved ones (a still bucket's
        584 with three bodies' 224) 4 %."""
        if live > 0 and count != self.binned[None]:
            self.stale[None] = 1
        n = ti.select(live > 0 and self.stale[None] > 0, count, 0)
        if live > 0:
            self.binned[None] = count
            self.stale[None] = 0
        self.place(x, n, self.first)
        for p in range(n):
            self.order[self.destination[p]] = self.first + p
        for c in range(ti.select(live > 0 and count == 0, self.nx * self.ny + 1, 0)):
            self.cell_start[c] = 0

    @ti.func
    def _point(self, k):
        return self.order[k]


@ti.data_oriented
class WallGrids:
    """The static walls' grid and, where a scene has them, the moving walls' (an IndexedGrid),
    queried as one."""

    def __init__(self, static, moving=None, in_use=None):
        self.static, self.moving = static, moving
        self.has_moving = moving is not None
        # a 0-D field, the boundary particles in use (core/particles.py): the moving grid is
        # scanned only where some of its own are (a run's spare boxes, not dropped yet, are
        # not in use)
        self.in_use = in_use
        self.near, self.gated = None, False  # `gate`

    def gate(self, near):
        """near(i, xi), a ti.func of the moving walls' owner (boundary/moving.py): 0 where no
        moving particle is within a support of fluid particle i at xi, so that the moving
        grid's scan is skipped there."""
        self.near, self.gated = near, True

    @ti.func
    def for_each_neighbour(self, i, xi, task: ti.template(), ret: ti.template()):
        """task(i, b, ret) for every wall particle b in the 3 x 3 cells around xi, of both;
        i is a fluid particle and xi its position this step (the gate's). The static grid is
        scanned only where it has points in those cells (`any_near`): most of the water lies
        farther from a wall, and with a bucket of moving walls the water next to them scanned
        the static grid's empty cells as well (measured: the dam break 2-3 % faster, the float
        scene with a still moving bucket and three bodies 1.24 -> 1.19 x the step without them,
        WCSPH)."""
        if self.static.any_near(xi):
            self.static.for_each_neighbour(i, xi, task, ret)
        if ti.static(self.has_moving):
            near = 1
            if ti.static(self.gated):
                near = self.near(i, xi)
            if near and self.in_use[None] > self.moving.first:
                self.moving.for_each_neighbour(i, xi, task, ret)
