"""Regular lattices: the start positions of water blocks, the wall particles, and the node
offsets over which the kernel sums that calibrate a layout (`reference.lattice_sum`)."""

import math

import numpy as np

HEX_PITCH = math.sqrt(2.0 / math.sqrt(3.0))  # hexagonal pitch with one particle per spacing^2


def _fit(lo, hi, nominal):
    """(counts, steps) of a lattice of `nominal` (pitch, row) steps stretched to fit [lo, hi]:
    the nearest whole number of steps along each axis, at least one."""
    counts = tuple(max(1, int(round((hi[k] - lo[k]) / nominal[k]))) for k in (0, 1))
    return counts, tuple((hi[k] - lo[k]) / counts[k] for k in (0, 1))


def lattice(lo, hi, spacing):
    """Cell-centred square lattice filling [lo, hi] with a spacing close to `spacing`.

    Returns positions (n, 2) and the (sx, sy) spacing actually used."""
    counts, steps = _fit(lo, hi, (spacing, spacing))
    xs = lo[0] + (np.arange(counts[0]) + 0.5) * steps[0]
    ys = lo[1] + (np.arange(counts[1]) + 0.5) * steps[1]
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx.ravel(), gy.ravel()], axis=1), steps


def hexagonal_lattice(lo, hi, spacing):
    """Hexagonal lattice filling [lo, hi] with one particle per spacing^2: rows sqrt(3)/2
    pitch apart, odd rows shifted by half a pitch and one particle shorter.

    Returns positions (n, 2) and the (pitch, row) steps actually used (stretched to fit)."""
    counts, (sx, sy) = _fit(lo, hi, nominal_steps(spacing, "hexagonal"))
    # rows j from lo: x = lo + (k + 1/2 + (j mod 2) / 2) sx, y = lo + (j + 1/2) sy (`continued`)
    rows = [
        np.stack(
            [
                lo[0] + (np.arange(counts[0] - (j % 2)) + 0.5 + 0.5 * (j % 2)) * sx,
                np.full(counts[0] - (j % 2), lo[1] + (j + 0.5) * sy),
            ],
            axis=1,
        )
        for j in range(counts[1])
    ]
    return np.concatenate(rows), (sx, sy)


def continued(origin, steps, packing, lo, hi):
    """The nodes of the lattice that `fill` lays from `origin` with `steps` (a block's), carried
    on past the block into the box [lo, hi] (bounds included): rows j at origin + (j + 1/2)
    row, nodes at origin + (k + 1/2) pitch, the hexagonal lattice's odd rows shifted by half a
    pitch (a jittered lattice's nodes are its square lattice's). The frozen fluid that
    continues the water's start lattice into a wall (boundary/sampling.py)."""
    pitch, row = steps
    eps = 1e-9 * (abs(lo[0]) + abs(hi[0]) + abs(lo[1]) + abs(hi[1]) + 1.0)
    k, j = np.meshgrid(
        np.arange(
            math.floor((lo[0] - origin[0]) / pitch) - 2, math.ceil((hi[0] - origin[0]) / pitch) + 2
        ),
        np.arange(
            math.floor((lo[1] - origin[1]) / row) - 1, math.ceil((hi[1] - origin[1]) / row) + 1
        ),
    )
    shift = 0.5 * (j % 2) if packing == "hexagonal" else 0.0
    x = np.stack(
        [(origin[0] + (k + 0.5 + shift) * pitch).ravel(), (origin[1] + (j + 0.5) * row).ravel()],
        axis=1,
    )
    inside = np.all((x >= np.asarray(lo) - eps) & (x <= np.asarray(hi) + eps), axis=1)
    return x[inside]


JITTER = 0.15  # of a spacing, the largest move of a jittered lattice's particles in each axis


def fill(lo, hi, spacing, packing):
    """Positions (n, 2) filling the box [lo, hi] on the named packing ("square", "hexagonal",
    or "jittered": the square lattice with each particle moved by up to JITTER spacings in
    each axis, from a fixed seed), and the steps actually used (the lattice stretches to fit
    the box)."""
    if packing == "hexagonal":
        return hexagonal_lattice(lo, hi, spacing)
    x, steps = lattice(lo, hi, spacing)
    if packing == "jittered":
        rng = np.random.default_rng(2007)
        x = x + rng.uniform(-JITTER, JITTER, size=x.shape) * np.asarray(steps)
    return x, steps


def fill_steps(lo, hi, spacing, packing):
    """The steps `fill` lays the box [lo, hi] with, without laying it."""
    return _fit(lo, hi, nominal_steps(spacing, packing))[1]


def nominal_steps(spacing, packing):
    """The (pitch, row) steps of an unstretched lattice with one particle per spacing^2 (a
    jittered one is calibrated as the square lattice it comes from)."""
    if packing == "hexagonal":
        return spacing * HEX_PITCH, spacing * HEX_PITCH * math.sqrt(0.75)
    return spacing, spacing


def lattice_offsets(spacing, h, packing="square", steps=None):
    """Offsets (n, 2) from one node to every node within h + spacing of it, on a square
    lattice of the given spacing or a hexagonal one of the same number density, or, where
    `steps` (pitch, row) are given, on that lattice as laid out."""
    pitch, row = steps if steps is not None else nominal_steps(spacing, packing)
    reach = int(math.ceil(h / min(pitch, row))) + 1
    j, i = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    shift = 0.5 * (j % 2) if packing == "hexagonal" else 0.0
    return np.stack([((i + shift) * pitch).ravel(), (j * row).ravel()], axis=1)
