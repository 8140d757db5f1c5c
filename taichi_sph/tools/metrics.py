"""Figures of merit computed from particle states (NumPy): used by tests and benchmarks."""

import numpy as np


def roundness(x, bins=24):
    """Min over max of the outline radius in `bins` angular sectors about the centroid.

    1 for a disc of many particles; about 0.72 for the paper's 25 x 25 square; 0 where a
    sector holds no particle (a blob split in two, a ring with a gap)."""
    centre = x.mean(axis=0)
    edge = outline(x, centre, bins)
    radius = np.hypot(*(x[edge] - centre).T)
    if radius.max() <= 0:
        return 1.0
    return float(radius.min() / radius.max()) if len(edge) == bins else 0.0


def outline(x, centre, bins, start=-np.pi, span=2.0 * np.pi):
    """Indices of the farthest particle from `centre` in each of `bins` equal angular sectors
    of [start, start + span) that holds any (the outline of a blob, sector by sector); a
    whole turn wraps round, a part of one keeps the angles past its ends in its end sectors."""
    d = x - centre
    angle = np.arctan2(d[:, 1], d[:, 0])
    sector = ((angle - start) / span * bins).astype(int)
    sector = sector % bins if span >= 2.0 * np.pi else np.clip(sector, 0, bins - 1)
    radius = np.hypot(d[:, 0], d[:, 1])
    order = np.lexsort((radius, sector))  # by sector, the farthest last
    last = np.flatnonzero(np.diff(sector[order], append=-1) != 0)
    return order[last]


def hydrostatic_error(x, p, rest_density, gravity, surface_height, margin):
    """Relative RMS of p - rho0 g (H - y) over particles at least `margin` from the walls
    and the surface, normalised by the pressure at the floor, rho0 g H."""
    y = x[:, 1]
    inner = (
        (y > margin)
        & (y < surface_height - margin)
        & (x[:, 0] > margin)
        & (x[:, 0] < x[:, 0].max() - margin)
    )
    expected = rest_density * gravity * (surface_height - y[inner])
    return float(
        np.sqrt(np.mean((p[inner] - expected) ** 2)) / (rest_density * gravity * surface_height)
    )


def pressure_by_region(x, p, rest_density, gravity, surface_height, width, spacing):
    """Relative errors of p against rho0 g (H - y) over every particle deeper than 3 spacings,
    walls and corners included, normalised by rho0 g H: {"rms", "worst" (signed), "floor_mean"
    and "floor_rms" (the 2 rows on the floor), "sides_rms" (the 2 columns at each side wall,
    off the floor rows), "rest_rms"}."""
    y = x[:, 1]
    deep = y < surface_height - 3 * spacing
    e = (p - rest_density * gravity * (surface_height - y)) / (
        rest_density * gravity * surface_height
    )
    floor = deep & (y < 2 * spacing)
    sides = deep & ~floor & ((x[:, 0] < 2 * spacing) | (x[:, 0] > width - 2 * spacing))
    rest = deep & ~floor & ~sides

    def rms(mask):
        return float(np.sqrt(np.mean(e[mask] ** 2))) if mask.any() else 0.0

    worst = e[deep][np.argmax(np.abs(e[deep]))] if deep.any() else 0.0
    return {"rms": rms(deep), "worst": float(worst), "floor_mean": float(e[floor].mean()),
            "floor_rms": rms(floor), "sides_rms": rms(sides), "rest_rms": rms(rest)}  # fmt: skip


def density_error(rho, rest_density):
    """(mean, max) of |rho - rho0| / rho0."""
    e = np.abs(np.asarray(rho) - rest_density) / rest_density
    return float(e.mean()), float(e.max())


def front_position(x, spray=0.005):
    """How far the water has run: the x below which all but a `spray` fraction of the
    particles lie (a few droplets thrown ahead do not count)."""
    return float(np.quantile(x[:, 0], 1.0 - spray))


def contact_angle(x, spacing, floor=0.0, bins=36):
    """The angle (degrees, measured through the liquid) at which a sessile drop at positions x
    (n, 2) meets the floor y = `floor`: a circle fitted to the drop's outline, the farthest
    particle in each of `bins` sectors about the point of the floor under the centroid (off
    the two rows at the floor, whose shape the wall sets), its radius grown by half a spacing
    (the surface lies half a spacing beyond the outermost particles). The circle meets the
    floor at 90 degrees plus the arcsine of its centre's height over its radius: no gravity,
    so the drop's free surface is a circular arc (Young-Laplace, constant curvature). NaN where
    the drop does not touch the floor (its lowest particle more than a spacing above it).
    Within 2 degrees on lattice caps 30 spacings across from 60 to 150 degrees; a cap fewer
    than about 8 spacings high reads high (51 for 30 at 4 spacings: the floor rows it leaves
    out are most of it)."""
    if x[:, 1].min() > floor + spacing:
        return float("nan")
    base = np.array([x[:, 0].mean(), floor])
    above = x[x[:, 1] - floor > 2.0 * spacing]
    p = above[outline(above, base, bins, start=0.0, span=np.pi)]
    # Kasa's algebraic fit: x^2 + y^2 + D x + E y + F = 0
    a = np.column_stack([p[:, 0], p[:, 1], np.ones(len(p))])
    b = -(p[:, 0] ** 2 + p[:, 1] ** 2)
    (dx, dy, f), *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = np.array([-dx / 2.0, -dy / 2.0])
    r = np.sqrt(max(centre @ centre - f, 0.0)) + 0.5 * spacing
    height = np.clip((centre[1] - floor) / r, -1.0, 1.0)
    return float(np.degrees(0.5 * np.pi + np.arcsin(height)))
