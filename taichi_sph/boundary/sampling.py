"""Walls as particles: lattices of the fluid spacing that fill each solid rectangle and,
for a walled domain, a band as thick as the support radius outside each side ("frozen
fluid", or dummy, particles). They add to the fluid's density (paper eq. 5), and a
boundary method (`adami2012.py`) gives them the pressure they push back with.
"""

import math

import numpy as np

from ..core.lattices import lattice


def wall_band(spacing, support_radius):
    """Thickness of the frozen-fluid band outside a walled domain: whole layers covering
    the support radius."""
    return math.ceil(support_radius / spacing) * spacing


DOMAIN_WALLS = ("floor", "left wall", "right wall", "ceiling")


def solid_names(walls, solids):
    """The solids' names, in the order of `sample_boundaries`'s indices: the domain's four
    walls (where it has them), then the scene's solids, "solid 1", "solid 2"... as written."""
    return (*(DOMAIN_WALLS if walls else ()), *(f"solid {k + 1}" for k in range(len(solids))))


def sample_boundaries(domain, walls, solids, spacing, support_radius):
    """Boundary particle positions (n, 2), volumes (n,) and the index of the solid each belongs
    to (n,), in `solid_names`'s order, for the domain walls and solids. Of the domain's band,
    the corners go with the side walls, which then take all of the water's horizontal push."""
    parts, volumes, solid = [], [], []

    def add(x, steps, index):
        parts.append(x)
        volumes.append(np.full(len(x), steps[0] * steps[1]))
        solid.append(np.broadcast_to(index, len(x)).astype(np.int32))

    if walls:
        band = wall_band(spacing, support_radius)
        w, h = domain
        floor, left, right, ceiling = range(len(DOMAIN_WALLS))
        for (lo, hi), index in (
            (((-band, -band), (w + band, 0.0)), floor),
            (((-band, h), (w + band, h + band)), ceiling),
            (((-band, 0.0), (0.0, h)), left),
            (((w, 0.0), (w + band, h)), right),
        ):
            x, steps = lattice(lo, hi, spacing)
            add(x, steps, np.where(x[:, 0] < 0.0, left, np.where(x[:, 0] > w, right, index)))
    first = len(DOMAIN_WALLS) if walls else 0
    for k, box in enumerate(solids):
        add(*lattice(box.min, box.max, spacing), first + k)
    if not parts:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0, np.int32)
    return np.concatenate(parts), np.concatenate(volumes), np.concatenate(solid)
