"""The counting-sort grid finds exactly the neighbours a brute-force search finds."""

import numpy as np
import pytest


@pytest.mark.parametrize("serial, h", [(True, 0.05), (False, 0.05), (False, 0.012)])
def test_neighbours_equal_brute_force(ti_cpu, serial, h):
    """The serial sort (CPU) and the parallel one (atomics and a blocked prefix sum, for GPUs;
    at h = 0.012 the grid has 4,150 cells: five scan blocks) find the same neighbours."""
    ti = ti_cpu
    from taichi_sph.core.grid import NeighbourGrid

    rng = np.random.default_rng(7)
    extent = (1.0, 0.6)
    x = rng.uniform((0, 0), extent, size=(3000, 2))
    # particles in cell 0, on the domain's edges and corners, and on cell boundaries
    x[:4] = [(0.0, 0.0), (1e-6, 2e-6), (extent[0], extent[1]), (extent[0], 0.0)]
    x[4:8] = [(0.0, 0.3), (0.5, 0.0), (0.5, extent[1]), (h, h)]
    x = x.astype(np.float32)
    n = len(x)
    grid = NeighbourGrid((0.0, 0.0), extent, h, n, serial=serial)
    raw = ti.Vector.field(2, ti.f32, shape=n)
    sorted_x = ti.Vector.field(2, ti.f32, shape=n)
    ids = ti.field(ti.i32, shape=n)
    raw.from_numpy(x)
    grid.bin(raw, n)
    order = grid.destination.to_numpy()
    assert sorted(order) == list(range(n))  # a permutation: nobody dropped, nobody doubled
    sx, sid = np.empty_like(x), np.empty(n, np.int32)
    sx[order], sid[order] = x, np.arange(n)
    sorted_x.from_numpy(sx)
    ids.from_numpy(sid)
    found = ti.Vector.field(3, ti.f64, shape=n)  # count, sum of ids, sum of squared ids

    @ti.func
    def visit(i, j, acc: ti.template()):
        d = sorted_x[i] - sorted_x[j]
        if d.dot(d) < h * h:
            k = ti.cast(ids[j], ti.f64)
            acc += ti.Vector([1.0, k, k * k], ti.f64)

    @ti.kernel
    def query():
        for i in range(n):
            acc = ti.Vector([0.0, 0.0, 0.0], ti.f64)
            grid.for_each_neighbour(i, sorted_x[i], visit, acc)
            found[i] = acc

    query()
    got = found.to_numpy()[order]  # back to the original order
    d2 = ((sx[order][:, None, :] - sx[order][None, :, :]) ** 2).sum(-1)
    near = d2 < np.float32(h * h)
    k = np.arange(n, dtype=np.float64)
    expected = np.stack([near.sum(1), near @ k, near @ (k * k)], axis=1)
    assert np.array_equal(got, expected)
    cells = grid.cell_start.to_numpy()
    assert cells[0] == 0 and cells[-1] == n and np.all(np.diff(cells) >= 0)


def test_a_list_too_short_counts_its_overflow_and_keeps_true_neighbours(ti_cpu):
    """A list with 12 slots over particles with 19-61 within reach each: the count is capped
    at 12, the overflow counts every neighbour past it, and the slots before the last hold
    true neighbours (the last one is rewritten by each candidate once the list is full: a run
    whose lists overflow stops, core/stepper.py)."""
    ti = ti_cpu
    from taichi_sph.core.grid import NeighbourGrid
    from taichi_sph.core.neighbours import NeighbourList

    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 0.2, size=(1000, 2)).astype(np.float32)
    n, reach, slots = len(x), 0.025, 12
    grid = NeighbourGrid((0.0, 0.0), (0.2, 0.2), reach, n)
    points = ti.Vector.field(2, ti.f32, shape=n)
    points.from_numpy(x)
    grid.bin(points, n)
    sx = np.empty_like(x)
    sx[grid.destination.to_numpy()] = x
    points.from_numpy(sx)  # in cell order, as the fluid's arrays are after a sort
    grid.bin(points, n)
    lists = NeighbourList(points, grid, n, reach, 0.0, slots)
    overflow = ti.field(ti.f32, shape=())

    @ti.kernel
    def build():
        lists.build(n, overflow)

    build()
    within = ((sx[:, None, :] - sx[None, :, :]) ** 2).sum(-1) < np.float32(reach * reach)
    true_count = within.sum(1)
    assert true_count.min() > slots  # every list overflows
    assert np.array_equal(lists.count.to_numpy(), np.minimum(true_count, slots))
    assert overflow[None] == (true_count - slots).sum()
    index = lists.index.to_numpy()
    assert all(within[i, index[i, : slots - 1]].all() for i in range(n))


def test_binning_fixed_points_on_the_host_matches_the_device_sort(ti_cpu):
    """`bin_fixed` (the static walls, binned once on the host) gives the order and the cell
    starts of the device's counting sort, lattice points on the cells' edges included."""
    ti = ti_cpu
    from taichi_sph.core.grid import NeighbourGrid

    h, extent, origin = 0.02, (0.6, 0.4), (-0.03, -0.03)
    rng = np.random.default_rng(11)
    lattice = np.stack(np.meshgrid(np.arange(-0.03, 0.57, 0.01), np.arange(-0.03, 0.37, 0.01)), -1)
    x = np.concatenate([lattice.reshape(-1, 2), rng.uniform(origin, 0.55, size=(500, 2))])
    x = x.astype(np.float32)
    n = len(x)
    device = NeighbourGrid(origin, extent, h, n)
    raw = ti.Vector.field(2, ti.f32, shape=n)
    raw.from_numpy(x)
    device.bin(raw, n)
    host = NeighbourGrid(origin, extent, h, n)
    order = host.bin_fixed(x)
    assert np.array_equal(order, device.destination.to_numpy())
    assert np.array_equal(host.cell_start.to_numpy(), device.cell_start.to_numpy())


def test_any_near_says_where_the_fixed_points_scan_finds_one(ti_cpu):
    """`any_near(x)` (the static walls' gate in every wall loop) is 1 exactly where the 3 x 3
    cells' scan around x meets a point `bin_fixed` binned, here for a wall along the floor and
    one lone point, queried all over the box."""
    ti = ti_cpu
    from taichi_sph.core.grid import NeighbourGrid

    h, extent, origin = 0.02, (0.4, 0.3), (0.0, 0.0)
    floor = np.stack([np.arange(0.0, 0.4, 0.005), np.full(80, 0.003)], -1)
    x = np.concatenate([floor, [[0.31, 0.21]]]).astype(np.float32)
    grid = NeighbourGrid(origin, extent, h, len(x))
    grid.bin_fixed(x)
    queries = np.stack(
        np.meshgrid(np.linspace(0.001, 0.399, 57), np.linspace(0.001, 0.299, 43)), -1
    )
    q = ti.Vector.field(2, ti.f32, shape=queries.size // 2)
    q.from_numpy(queries.reshape(-1, 2).astype(np.float32))
    gate, found = (ti.field(ti.i32, shape=q.shape[0]) for _ in range(2))

    @ti.func
    def count(i, j, n: ti.template()):
        n += 1

    @ti.kernel
    def ask():
        for i in range(q.shape[0]):
            gate[i] = grid.any_near(q[i])
            n = 0
            grid.for_each_neighbour(i, q[i], count, n)
            found[i] = n

    ask()
    assert np.array_equal(gate.to_numpy(), (found.to_numpy() > 0).astype(np.int32))
    assert 0 < gate.to_numpy().sum() < len(gate.to_numpy()) // 2  # both answers occur
