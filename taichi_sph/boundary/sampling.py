"""Walls as particles: lattices of the fluid spacing that fill each solid rectangle and,
for a walled domain, a band as thick as the support radius outside each side ("frozen
fluid", or dummy, particles). They add to the fluid's density (paper eq. 5), and a
boundary method (`adami2012.py`, `akinci2012.py`) gives them the pressure they push back with.

The particles come in two parts: the static walls first (binned once), then each moving
group's (a [[motion]]'s solids, then each [[body]]), contiguous, in scene order
(boundary/moving.py moves and re-bins them).
"""

import math
from dataclasses import dataclass

import numpy as np

from ..config.scene import Body, Box, Disc
from ..core.lattices import continued, fill_steps, lattice, nominal_steps


def wall_band(spacing, support_radius):
    """Thickness of the frozen-fluid band outside a walled domain: whole layers covering
    the support radius."""
    return math.ceil(support_radius / spacing) * spacing


DOMAIN_WALLS = ("floor", "left wall", "right wall", "ceiling")


def domain_wall_boxes(domain, band):
    """The walled domain's four walls as boxes (min, max) of thickness `band` outside it, in
    DOMAIN_WALLS' order (the corners go with the floor and the ceiling)."""
    w, h = domain
    return (
        ((-band, -band), (w + band, 0.0)),
        ((-band, 0.0), (0.0, h)),
        ((w, 0.0), (w + band, h)),
        ((-band, h), (w + band, h + band)),
    )


# The boxes a run keeps in reserve for Simulation.drop_box (the window's b key): SPARE_BOX
# spacings wide and high, of SPARE_DENSITY (they float, a little under half submerged).
SPARE_BOX = (12, 6)
SPARE_DENSITY = 600.0  # kg/m^3


def spare_bodies(scene, spacing, count):
    """`count` spare boxes, at rest about the domain's centre (drop_box moves one where it
    is dropped; until then it takes no part)."""
    centre = np.array(scene.domain) / 2.0
    half = 0.5 * spacing * np.array(SPARE_BOX)
    box = Box(tuple(centre - half), tuple(centre + half))
    return (Body(box, SPARE_DENSITY),) * count


def solid_names(scene, spares=0):
    """The solids' names, in the order of `sample_boundaries`'s indices: the domain's four
    walls (where it has them), the scene's solids, "solid 1", "solid 2"... as written, then its
    bodies, "body 1", "body 2"..., then the spare boxes, numbered on."""
    return (
        *(DOMAIN_WALLS if scene.walls else ()),
        *(f"solid {k + 1}" for k in range(len(scene.solids))),
        *(body_name(k) for k in range(len(scene.bodies) + spares)),
    )


def body_name(k):
    """The name of the scene's k-th body (0 = the first): "body 1", ..."""
    return f"body {k + 1}"


@dataclass(frozen=True)
class Group:
    """A rigid group of boundary particles: its particles [first, first + count), the pivots
    it turns about (the same twice for a body: its centre of mass), its shapes (each (kind,
    centre, half extents) at rest, kind 0 a box and 1 a disc of radius half[0]), and for a body
    its mass and moment of inertia (0 for a prescribed motion)."""

    first: int
    count: int
    pivot: tuple
    pivot_clockwise: tuple
    shapes: tuple
    mass: float = 0.0
    inertia: float = 0.0
    motion: object = None  # the scene's Motion (None: a body)
    velocity: tuple = (0.0, 0.0)  # a body's at the start, m/s
    spare: bool = False  # a spare box: no part in the run until dropped


@dataclass(frozen=True)
class Boundaries:
    x: np.ndarray  # (n, 2) m, at rest
    volume: np.ndarray  # (n,) m^2
    solid: np.ndarray  # (n,) index into solid_names
    static_count: int  # the first static_count are the static walls
    groups: tuple  # of Group, their particles after the static ones


def _box_shape(box):
    centre = tuple(0.5 * (a + b) for a, b in zip(box.min, box.max))
    return (0, centre, tuple(0.5 * (b - a) for a, b in zip(box.min, box.max)))


def _water_against(scene, spacing, packing):
    """For each of the domain's walls (DOMAIN_WALLS' order), the start lattice (origin,
    steps) of the first block of water that rests against it, or None."""
    w, h = scene.domain
    tol = 1e-6 * spacing
    against = [None] * len(DOMAIN_WALLS)
    for block, _ in scene.fluid:
        if not isinstance(block, Box):
            continue
        lo, hi = block.lattice_box(nominal_steps(spacing, packing))
        steps = fill_steps(lo, hi, spacing, packing)
        touches = (lo[1] <= tol, lo[0] <= tol, hi[0] >= w - tol, hi[1] >= h - tol)
        for wall, touching in enumerate(touches):
            if touching and against[wall] is None:
                against[wall] = (lo, steps)
    return against


def _band(lo, hi, start_lattice, spacing, packing):
    """(positions, steps) of one wall's band, the box [lo, hi]: where water starts against
    the wall, its start lattice carried on through the band (frozen fluid), else the square
    lattice of the spacing. A hexagonal lattice's odd rows end a whole pitch from a side wall:
    against a square band the first column started 13 % below rest density (measured, the
    1.5 m dam break; it threw the column off the wall at 5 m/s within 0.03 s) and a tank's
    pressure next to the walls was off by up to 26 % (docs/walls.md)."""
    if start_lattice is None:
        return lattice(lo, hi, spacing)
    origin, steps = start_lattice
    return continued(origin, steps, packing, lo, hi), steps


def sample_boundaries(scene, spacing, support_radius, spares=0, packing="square"):
    """The boundary particles of the scene's domain walls, solids and bodies, and of `spares`
    spare boxes after them (Boundaries). Of the domain's band, the corners go with the side
    walls, which then take all of the water's horizontal push; where water starts against a
    wall, its band continues the water's start lattice (`packing`: `_band`)."""
    parts, volumes, solid = [], [], []

    def add(x, steps, index):
        parts.append(x)
        volumes.append(np.full(len(x), steps[0] * steps[1]))
        solid.append(np.broadcast_to(index, len(x)).astype(np.int32))
        return len(x)

    if scene.walls:
        band = wall_band(spacing, support_radius)
        w, h = scene.domain
        floor, left, right, ceiling = range(len(DOMAIN_WALLS))
        against = _water_against(scene, spacing, packing)
        for (lo, hi), index in (
            (((-band, -band), (w + band, 0.0)), floor),
            (((-band, h), (w + band, h + band)), ceiling),
            (((-band, 0.0), (0.0, h)), left),
            (((w, 0.0), (w + band, h)), right),
        ):
            x, steps = _band(lo, hi, against[index], spacing, packing)
            add(x, steps, np.where(x[:, 0] < 0.0, left, np.where(x[:, 0] > w, right, index)))
    first_solid = len(DOMAIN_WALLS) if scene.walls else 0
    moving = {k for m in scene.motions for k in m.solids}
    for k, box in enumerate(scene.solids):
        if k not in moving:
            add(*lattice(box.min, box.max, spacing), first_solid + k)
    static_count = sum(len(x) for x in parts)
    groups = []
    for motion in scene.motions:
        start = sum(len(x) for x in parts)
        count = sum(
            add(*lattice(scene.solids[k].min, scene.solids[k].max, spacing), first_solid + k)
            for k in motion.solids
        )
        shapes = tuple(_box_shape(scene.solids[k]) for k in motion.solids)
        clockwise = motion.pivot_clockwise or motion.pivot
        groups.append(Group(start, count, motion.pivot, clockwise, shapes, motion=motion))
    first_body = first_solid + len(scene.solids)
    band = wall_band(spacing, support_radius)
    for k, body in enumerate(scene.bodies + spare_bodies(scene, spacing, spares)):
        start, s = sum(len(x) for x in parts), body.shape
        x, steps = lattice(s.min, s.max, spacing)
        # a band as deep as the support under its surface: the water never reaches past it
        # (its mass and inertia are the shape's, not its particles')
        if isinstance(s, Disc):
            depth = s.radius - np.hypot(*(x - np.array(s.centre)).T)
            x = x[(depth > 0.0) & (depth < band)]
            shape = (1, s.centre, (s.radius, s.radius))
        else:
            x = x[np.minimum(x - s.min, np.array(s.max) - x).min(axis=1) < band]
            shape = _box_shape(s)
        count = add(x, steps, first_body + k)
        centre = body.centre
        groups.append(
            Group(
                start,
                count,
                centre,
                centre,
                (shape,),
                body.mass,
                body.inertia,
                velocity=body.velocity,
                spare=k >= len(scene.bodies),
            )  # fmt: skip
        )
    if not parts:
        return Boundaries(np.zeros((0, 2)), np.zeros(0), np.zeros(0, np.int32), 0, ())
    return Boundaries(
        np.concatenate(parts),
        np.concatenate(volumes),
        np.concatenate(solid),
        static_count,
        tuple(groups),
    )
