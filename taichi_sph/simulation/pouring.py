"""Water added while a run goes: the stream (the scene's emitter on its schedule, or the
window's jet on the user's word) and the places where new water may go.

A row poured into water already there pours only its free points: water placed inside water
or a wall is compressed at once (that is how a stream poured into a splash blew up).
"""

import math

import numpy as np

from ..config.errors import NoRoom
from ..core.emitter import Nozzle

# The window's stream where a scene has no emitter: this fraction of the solver's speed scale.
JET_SPEED = 0.4


class Pouring:
    """The stream of one run: the scene's emitter, or a jet once the user asks for one."""

    def __init__(self, scene, spacing):
        self.scene, self.spacing = scene, spacing
        e = scene.emitter
        self.nozzle = Nozzle(e.position, e.velocity, e.width, spacing) if e is not None else None
        self.choice = None  # None: the scene's emitter schedule; True or False: the user's
        self.poured_until = 0.0

    def start_jet(self, speed):
        """Where the scene has no emitter: a jet down from the top middle at `speed`, at least
        4 % of the domain wide."""
        if self.nozzle is None:
            w, h = self.scene.domain
            width = max(4.0 * self.spacing, 0.04 * w)
            top = (0.5 * w, h - 2.0 * self.spacing)
            self.nozzle = Nozzle(top, (0.0, -speed), width, self.spacing)

    def is_on(self, time):
        """Whether the nozzle pours at `time`: the user's choice, else the scene's schedule."""
        if self.nozzle is None:
            return False
        if self.choice is not None:
            return self.choice
        e = self.scene.emitter
        return e is not None and e.start <= time < e.stop

    def next_row_due(self, time, dt):
        """Seconds from `time` until the next row is due (a row due a sliver of the step dt
        away is poured with the row after it, so a batch never stalls on it)."""
        due = self.nozzle.time_to_next_row()
        if due < 0.01 * dt:
            due += self.nozzle.spacing / self.nozzle.speed
        return due

    def rows(self, time):
        """The rows owed since the nozzle last poured (none where it is off), as they are
        taken: a row not taken (the capacity is full) stays owed."""
        rows = self.nozzle.rows(time - self.poured_until) if self.is_on(time) else iter(())
        self.poured_until = time
        return rows


def free_points(points, fluid_x, scene, spacing, clearance=0.99, shapes=None):
    """The points (k, 2) where new water may go: inside the domain, off every static solid and
    every moving shape (`shapes`, Simulation.shapes's rows) by half a spacing, and at least
    `clearance` spacings from every fluid particle of fluid_x (n, 2)."""
    points = np.asarray(points, np.float64).reshape(-1, 2)
    s = spacing
    w, h = scene.domain
    keep = np.all((points > 0.5 * s) & (points < np.array([w, h]) - 0.5 * s), axis=1)
    for box in scene.static_solids:
        inside = (points > np.array(box.min) - 0.5 * s) & (points < np.array(box.max) + 0.5 * s)
        keep &= ~np.all(inside, axis=1)
    for row in () if shapes is None else shapes:
        keep &= shape_distance(points, row) >= 0.5 * s
    if len(fluid_x) and keep.any():
        candidates = points[keep]
        # a box test first, then the distance only where the box holds water
        near = np.abs(fluid_x[None, :, :] - candidates[:, None, :]).max(axis=2) < clearance * s
        close = np.zeros(len(candidates), bool)
        for k in np.flatnonzero(near.any(axis=1)):
            d2 = ((fluid_x[near[k]] - candidates[k]) ** 2).sum(axis=1)
            close[k] = (d2 < (clearance * s) ** 2).any()
        keep[np.flatnonzero(keep)[close]] = False
    return points[keep]


def check_box_room(free, centre, half, spacing, left):
    """Raise NoRoom (a line that says why) unless a spare box of half extents `half` may
    drop at `centre`: one is left (`left` of them), and every point of a lattice a spacing apart
    over it is free (`free`: Simulation.free_points), so it starts off the walls, the other
    bodies and the water."""
    x, y = centre
    if half is None or left <= 0:
        raise NoRoom("no box left to drop (the run's spare_boxes are all in; r resets)")
    axes = [np.linspace(c - h, c + h, max(2, math.ceil(2 * h / spacing) + 1))
            for c, h in zip(centre, half)]  # fmt: skip
    points = np.stack(np.meshgrid(*axes), -1).reshape(-1, 2)
    if len(free(points)) < len(points):
        raise NoRoom(f"no room for a box at ({x:.2f}, {y:.2f}): it would overlap water or a solid")


def shape_distance(points, row):
    """Signed distance (k,) of the points (k, 2) from one of Simulation.shapes's rows: positive
    outside, negative inside (by the depth to the nearest face)."""
    kind, cx, cy, angle, hx, hy, _ = row
    r = np.asarray(points, np.float64) - (cx, cy)
    if kind == 1:
        return np.hypot(r[:, 0], r[:, 1]) - hx
    c, s = np.cos(angle), np.sin(angle)
    q = np.stack([c * r[:, 0] + s * r[:, 1], -s * r[:, 0] + c * r[:, 1]], 1)  # the box's frame
    d = np.abs(q) - (hx, hy)
    return np.hypot(*np.maximum(d, 0.0).T) + np.minimum(d.max(axis=1), 0.0)
