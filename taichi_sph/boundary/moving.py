"""Moving walls and rigid bodies: the boundary particles of the moving groups (a [[motion]]'s
solids, each [[body]]), moved as rigid groups once a step, after the fluid's.

A group's particles sit at x = P + R(angle) (x0 - P) + d, x0 where the scene puts them, P its
pivot (a body's: its centre of mass at the start; a motion may have a second pivot for
clockwise tilts, so a bucket tips about the corner it leans on) and d its offset; they move at
v = d' + omega x (x - P - d), which both solvers' wall terms read (the walls' share of the
density rate, the viscosity's drag).

Per step, after the solver has moved the fluid (`after_step`):
1. The water's force and torque on each body: F = -sum_i m_i sum_(b in body) a_ib and
   T = -sum (x_b - c) x m_i a_ib, from the solver's wall accelerations of the step (Akinci
   et al. 2012, section 4: the boundary particles' forces summed over a rigid body, as
   SPlisHSPlasH's addForce / addTorque; boundary/loads.py sums the same per solid), so the
   water's momentum change and the body's are equal and opposite.
2. Prescribed motions take their pose at the step's end (key frames, rates, the tilt keys,
   within the limits); bodies take v += dt (F / M + g), omega += dt T / I (symplectic Euler).
3. Contacts: a body's particles (radius half a spacing, and a film of water one spacing
   thick: `CONTACT_FILM`) against the domain's faces, the
   static solids, the moving solids and the other bodies, as sequential impulses (Catto 2005,
   "Iterative dynamics with temporal coherence"): no approach at a contact, a push-out of
   `CONTACT_BIAS` of the overlap a step (at most `PUSH_OUT`), Coulomb friction `FRICTION`;
   and the squeeze film's lubrication before they touch (`LUBRICATION`).
4. Bodies move; the particles follow; the moving walls' grid is binned again.
5. The guard: a fluid particle whose move ended inside a moving shape is stopped at the face
   it crossed, in the shape's own frame (the move from its old pose to its new one), and
   loses its speed into the shape (boundary/guard.py does the same for the static solids); a
   body takes the momentum it lost, so the guard too keeps the total.

Departure from Adami et al. 2012 and from the hydrostatic mirror of akinci2012.py: the wall
pressure's hydrostatic part takes g, not g - a_wall (the walls' acceleration is small next to
g in every scene shipped).
"""

import math

import numpy as np
import taichi as ti

from ..core.fields import Fields
from ..core.host import Writes, fill, load, read
from ..core.timestep import NO_LIMIT
from .sampling import body_name

CONTACT_BIAS = 0.2  # of the overlap pushed out a step (Baumgarte)
PUSH_OUT = 0.2  # m/s: the most a contact's push-out adds (a deep overlap is no launch)
FRICTION = 0.4  # Coulomb, body on wall and body on body
WALL_CFL = 0.4  # dt <= WALL_CFL spacing / the fastest wall particle
SWEEPS = 3  # of the contacts a step
CONTACT_FILM = 1.0  # spacings of water kept between a body and what it rests on
# The squeeze film that SPH underresolves (Reynolds lubrication: its force grows as the gap
# closes): within LUBRICATION spacings of touching, a body approaches an obstacle no faster
# than LUBRICATION_SPEED times the gap's fraction of that reach. Without it DFSPH's Jacobi
# solve could not push the water out from under a 0.2 m box landing at 0.15 m/s (past 100
# iterations; the run diverged) and the box bounced off the floor at up to 0.5 m/s.
LUBRICATION = 3.0
LUBRICATION_SPEED = 0.1  # m/s
MOST_KEYS = 64
# s: the tilt keys' rate ramps up and down over this (a still bucket started at once at
# 30 degrees/s threw the settled water at its floor, and DFSPH diverged at the step it began)
TILT_RAMP = 0.3


@ti.data_oriented
class MovingWalls:
    """The moving groups of boundary/sampling.py's Boundaries, on the device."""

    limit_name = "moving walls"

    def __init__(self, context, groups, grid, static_boxes, walls):
        self.context, self.groups, self.grid = context, tuple(groups), grid
        self.walls = bool(walls)  # the domain's faces stop bodies
        self.first = context.boundary.static_count
        self.count = context.boundary.count - self.first
        self.body_groups = tuple(k for k, g in enumerate(self.groups) if g.motion is None)
        # the spare boxes (sampling.py), last: inactive until drop_box, then bodies like the rest
        self.spare_groups = tuple(k for k, g in enumerate(self.groups) if g.spare)
        self.motion_groups = tuple(k for k, g in enumerate(self.groups) if g.motion is not None)
        # a body's particle touches an obstacle this far from it: its own half spacing and
        # a layer of water, which the SPH cannot drain from under a body and which, squeezed
        # thinner, bounced a sinking box off the floor at 0.17 m/s (DFSPH: an incompressible
        # film under an explicitly coupled body)
        self.radius = (0.5 + CONTACT_FILM) * context.spacing
        gc = max(1, len(self.groups))
        with Fields() as fields:
            vec, scalar = (
                (lambda: fields.vector(2, ti.f32, gc)),
                (lambda: fields.scalar(ti.f32, gc)),
            )
            # a body's velocity and spin in f64 where the device has it: in f32 the rounding of
            # 30,000 small increments a second (WCSPH's steps) lost 2.7e-6 of the momentum
            real = ti.f64 if context.serial else ti.f32
            self.omega = fields.scalar(real, gc)
            self.velocity = fields.vector(2, real, gc)
            self.angle, self.offset = scalar(), vec()
            self.last_angle, self.last_offset = scalar(), vec()
            # (cos, sin) of angle and of last_angle, made once a step: the guard turns every
            # fluid particle near a shape into its frame, and the trigonometry there was a sixth
            # of a still bucket's WCSPH step
            self.turn, self.last_turn = vec(), vec()
            self.pivot, self.pivot_clockwise = vec(), vec()
            self.mass, self.inertia = scalar(), scalar()
            self.force, self.torque = vec(), scalar()
            self.tilt, self.tilt_rate = scalar(), scalar()  # the window's keys: angle, rad/s
            self.tilt_speed, self.key_rate = scalar(), scalar()  # the turn now (ramped), rad/s
            self.low, self.high = scalar(), scalar()
            self.rate, self.translation = scalar(), vec()  # of a motion, between start and stop
            self.start, self.stop = scalar(), scalar()
            self.keys = fields.vector(4, ti.f32, (gc, MOST_KEYS))
            self.key_count = fields.scalar(ti.i32, gc)
            self.max_speed = fields.scalar(ti.f32)  # the fastest wall particle's last step
            self.still_steps = fields.scalar(ti.i32, gc)  # since each group last moved
            self.placing = fields.scalar(ti.i32)  # 1: some group's particles are placed this step
            self.speed_bound = fields.scalar(ti.f32)  # the motions' fastest, ahead of time
            n = max(1, self.count)
            self.rest = fields.vector(2, ti.f32, n)
            self.group = fields.scalar(ti.i32, n)
            shapes = [(k, *shape) for k, g in enumerate(self.groups) for shape in g.shapes]
            self.shape_count = len(shapes)
            sc = max(1, self.shape_count)
            self.shape_group = fields.scalar(ti.i32, sc)
            self.shape_kind = fields.scalar(ti.i32, sc)  # 0 a box, 1 a disc
            self.shape_centre, self.shape_half = (fields.vector(2, ti.f32, sc) for _ in "ab")
            self.shape_world = fields.vector(2, ti.f32, sc)  # its centre where it is now
            self.shape_reach = fields.scalar(ti.f32, sc)  # its bounding circle's radius
            # its bounding box where it is now, grown by a support
            self.shape_low, self.shape_high = (fields.vector(2, ti.f32, sc) for _ in "ab")
            self.body_reach = fields.scalar(ti.f32, gc)  # a group's particles' farthest from P
            self.touching = fields.scalar(ti.i32, gc)  # 1: near enough an obstacle for contacts
            # which obstacles body k is near this step (`_near_obstacle`): static solid s,
            # shape s
            self.near_solid = fields.scalar(ti.i32, (gc, static_boxes.count))
            self.near_other = fields.scalar(ti.i32, (gc, sc))
            self.active = fields.scalar(ti.i32, gc)  # 0: a spare box not dropped yet
            # `near` of each fluid particle where the step starts (`mark`)
            self.near_fluid = fields.scalar(ti.i32, max(1, context.fluid.capacity))
        self.dropped = set()  # the spare boxes dropped since the reset (Python's copy of active)
        self.body_ranges = tuple((g.first, g.first + g.count, k) for k, g in enumerate(self.groups)
                                 if g.motion is None)  # fmt: skip
        self.static_boxes = static_boxes  # the guard's fields (box_min, box_max, count, has_solids)
        self._upload(shapes)

    def _upload(self, shapes):
        """The groups, their motions and shapes onto the device (one launch for the values,
        one for the particles' arrays); `reset`, which every Simulation runs next, sets the
        poses and the speed bound."""
        with Writes() as w:
            for k, g in enumerate(self.groups):
                w[self.pivot, k], w[self.pivot_clockwise, k] = g.pivot, g.pivot_clockwise
                w[self.mass, k], w[self.inertia, k] = g.mass, g.inertia
                x = self.context.boundary.positions[g.first : g.first + g.count]
                w[self.body_reach, k] = float(np.hypot(*(x - np.array(g.pivot)).T).max(initial=0))
                if g.motion is not None:
                    self._upload_motion(w, k, g.motion)
            for s, (k, kind, centre, half) in enumerate(shapes):
                w[self.shape_group, s], w[self.shape_kind, s] = k, kind
                w[self.shape_centre, s], w[self.shape_half, s] = centre, half
                w[self.shape_reach, s] = half[0] if kind == 1 else math.hypot(*half)
        if self.count:
            owner = np.zeros(self.count, np.int32)
            for k, g in enumerate(self.groups):
                owner[g.first - self.first : g.first - self.first + g.count] = k
            load((self.rest, self.context.boundary.positions[self.first :]), (self.group, owner))

    def _upload_motion(self, w, k, m):
        """Group k's prescribed motion into the writes `w`."""
        if len(m.keys) > MOST_KEYS:
            raise ValueError(f"a motion has more than {MOST_KEYS} key frames")
        w[self.low, k], w[self.high, k] = m.limits
        w[self.key_rate, k] = m.key_rate
        w[self.rate, k], w[self.translation, k] = m.rate, m.velocity
        w[self.start, k], w[self.stop, k] = m.start, min(m.stop, 1e30)
        w[self.key_count, k] = len(m.keys)
        for j, key in enumerate(m.keys):
            w[self.keys, k, j] = key

    def _speed_bound(self, tilt_rates):
        """The fastest a prescribed motion's particles can move, ahead of the step, with each
        group turned by the tilt keys at `tilt_rates` (rad/s): its key frames', rates' and tilt
        keys' turn rate times its reach from a pivot, plus its translation (the step then
        shortens before a fast tilt starts, not after)."""
        rest, bound = self.context.boundary.positions, 0.0
        for k, g in enumerate(self.groups):
            if g.motion is None:
                continue
            m, x = g.motion, rest[g.first : g.first + g.count]
            reach = max(np.hypot(*(x - p).T).max() for p in (g.pivot, g.pivot_clockwise))
            turn, move = abs(m.rate) + abs(tilt_rates[k]), math.hypot(*m.velocity)
            for a, b in zip(m.keys, m.keys[1:]):
                span = b[0] - a[0]
                turn_keys = abs(b[1] - a[1]) / span
                move_keys = math.hypot(b[2] - a[2], b[3] - a[3]) / span
                bound = max(bound, (turn + turn_keys) * reach + move + move_keys)
            bound = max(bound, turn * reach + move)
        return bound

    # --- set-up and commands ---------------------------------------------------------------
    def reset(self):
        """Every group back to its pose at t = 0, at rest; the grid binned."""
        fill(0.0, self.angle, self.omega, self.tilt, self.tilt_rate, self.tilt_speed, self.torque,
             self.offset, self.force)  # fmt: skip
        self.dropped = set()
        spares = [self.groups[k].first for k in self.spare_groups]
        with Writes() as w:
            for k, g in enumerate(self.groups):
                w[self.velocity, k] = g.velocity
                w[self.active, k] = int(not g.spare)
            w[self.context.boundary.in_use] = min(spares, default=self.context.boundary.count)
            w[self.speed_bound] = self._speed_bound([0.0] * len(self.groups))
        self._start()

    @ti.kernel
    def _start(self):
        for k in ti.static(self.motion_groups):
            angle, offset = self._prescribed(k, 0.0)
            self.angle[k] = ti.math.clamp(angle, self.low[k], self.high[k])
            self.offset[k] = offset
        self._placed()

    @ti.func
    def _placed(self):
        """The particles and the grid where the groups' poses are now, their last poses the
        same."""
        for k in range(self.angle.shape[0]):
            self.last_angle[k], self.last_offset[k] = self.angle[k], self.offset[k]
        self._place_shapes()
        for k in range(self.angle.shape[0]):
            self.last_turn[k] = self.turn[k]
        for k in range(self.angle.shape[0]):
            self.still_steps[k] = 0
        self._place_particles_where(1)
        self.grid.rebin(self.context.boundary.x, 1, self._in_use())
        self.context.boundary.moved[None] = 1

    @ti.func
    def _in_use(self):
        """The moving particles in use (the spare boxes not dropped yet are the rest)."""
        return self.context.boundary.in_use[None] - self.first

    def _is_active(self, k):
        return not self.groups[k].spare or k in self.dropped

    def spares_left(self):
        """How many spare boxes drop_box can still drop."""
        return len(self.spare_groups) - len(self.dropped)

    def spare_half(self):
        """A spare box's half width and half height, m (None: the run keeps none)."""
        return self.groups[self.spare_groups[0]].shapes[0][2] if self.spare_groups else None

    def drop_box(self, centre):
        """The next spare box into the run, centred at `centre` (m), level and at rest: a body
        from now on. The caller has checked that it fits (Simulation.drop_box)."""
        k = next(k for k in self.spare_groups if k not in self.dropped)
        g = self.groups[k]
        self.dropped.add(k)
        with Writes() as w:
            w[self.active, k] = 1
            w[self.context.boundary.in_use] = g.first + g.count
            w[self.angle, k], w[self.omega, k] = 0.0, 0.0
            w[self.offset, k] = (centre[0] - g.pivot[0], centre[1] - g.pivot[1])
            w[self.velocity, k] = (0.0, 0.0)
        self._drop()

    @ti.kernel
    def _drop(self):
        self._placed()

    def set_tilt(self, direction):
        """The tilt keys: every prescribed motion turns at its key rate, anticlockwise for
        direction 1, clockwise for -1, not at all for 0."""
        rates = [0.0] * len(self.groups)
        for k in self.motion_groups:
            rates[k] = float(np.sign(direction)) * self.groups[k].motion.key_rate
        with Writes() as w:
            for k in self.motion_groups:
                w[self.tilt_rate, k] = rates[k]
            w[self.speed_bound] = self._speed_bound(rates)

    def bodies(self):
        """Each body's state, in scene order (Simulation.bodies)."""
        angle, omega, offset, velocity, pivot = read(
            self.angle, self.omega, self.offset, self.velocity, self.pivot
        )
        return [
            {
                "x": (pivot[k] + offset[k]).astype(np.float64),
                "angle": float(angle[k]),
                "v": velocity[k].astype(np.float64),
                "omega": float(omega[k]),
            }
            for k in self.body_groups
            if self._is_active(k)
        ]

    def loads(self):
        """{"body k": (Fx, Fy)}: the water's force on each body in its last step, N/m."""
        force = self.force.to_numpy()
        return {
            body_name(j): tuple(map(float, force[k]))
            for j, k in enumerate(self.body_groups)
            if self._is_active(k)
        }

    def shapes(self):
        """The moving shapes where they are now, as (kind, centre x, centre y, angle, half
        width, half height, is a body) rows: for drawing and for placing new water."""
        if not any(self._is_active(k) for k in range(len(self.groups))):
            return np.zeros((0, 7))  # (free_points asks for every row the emitter pours)
        angle, offset = read(self.angle, self.offset)
        rows = []
        for k, g in enumerate(self.groups):
            if not self._is_active(k):
                continue
            pivot = np.array(g.pivot if angle[k] >= 0 else g.pivot_clockwise)
            c, s = math.cos(angle[k]), math.sin(angle[k])
            for kind, centre, half in g.shapes:
                r = np.array(centre) - pivot
                world = pivot + (c * r[0] - s * r[1], s * r[0] + c * r[1]) + offset[k]
                rows.append((kind, *world, angle[k], *half, float(g.motion is None)))
        return np.array(rows, np.float64).reshape(-1, 7)

    # --- the step ---------------------------------------------------------------------------
    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """dt <= WALL_CFL spacing / the fastest wall particle (of the last step, or of the
        motions ahead, `speed_bound`)."""
        dt = NO_LIMIT
        speed = ti.max(self.max_speed[None], self.speed_bound[None])
        if speed > 0.0:
            dt = WALL_CFL * self.context.spacing / speed
        return dt

    @ti.func
    def after_step(self, live, dt, time, solver: ti.template(), forces: ti.template()):
        """Steps 1-5 of the module's docstring, after a step of dt from the run's time `time`
        (live = 0: the batch is over, nothing moves)."""
        for _ in range(ti.select(live > 0, 1, 0)):  # a loop of one: at the top level, serial
            for k in range(self.angle.shape[0]):
                self.force[k], self.torque[k] = ti.Vector([0.0, 0.0]), 0.0
                self.last_angle[k], self.last_offset[k] = self.angle[k], self.offset[k]
                self.last_turn[k] = self.turn[k]
        if ti.static(len(self.body_groups) > 0):
            self._loads(live, dt, solver, forces)
        if live > 0:
            self._move_groups(dt, time + dt)
        for _ in range(ti.select(live > 0, 1, 0)):
            self._place_shapes()
            self.max_speed[None] = 0.0
            self.placing[None] = 0
            for k in range(self.angle.shape[0]):
                self.still_steps[k] += 1
                offset = self.offset[k] - self.last_offset[k]
                if self.angle[k] != self.last_angle[k] or offset.dot(offset) > 0.0:
                    self.context.boundary.moved[None] = 1
                    self.still_steps[k] = 0
                if self.still_steps[k] < 2:
                    self.placing[None] = 1
        # a group's particles are placed while it moves and once after (their velocities then
        # 0), not after a still step that followed another (`_place_particles_where`)
        placed = ti.select(self.placing[None] > 0, live, 0)
        self._place_particles_where(placed)
        self.grid.rebin(self.context.boundary.x, placed, self._in_use())
        self._guard(live)

    @ti.func
    def _loads(self, live, dt, solver: ti.template(), forces: ti.template()):
        ctx = self.context
        for first, last, k in ti.static(self.body_ranges):
            for b in range(first, ti.select(live > 0 and self.active[k] > 0, last, first)):
                if solver.wall_wet(b):  # a dry particle's accelerations are all 0
                    acc = ti.Vector([0.0, 0.0, 0.0])
                    ctx.fluid_grid.for_each_neighbour(
                        b, ctx.boundary.x[b], ti.static(self._load_pair(dt, solver, forces)), acc
                    )
                    self.force[k] += ti.Vector([acc[0], acc[1]])
                    self.torque[k] += acc[2]

    def _load_pair(self, dt, solver, forces):
        ctx = self.context

        @ti.func
        def pair(b, f, acc: ti.template()):
            k = self.group[b - self.first]
            push = -ctx.mass * solver.wall_acceleration(f, b, dt, forces)
            r = ctx.boundary.x[b] - self.pivot[k] - self.offset[k]
            acc += ti.Vector([push[0], push[1], r[0] * push[1] - r[1] * push[0]])

        return pair

    @ti.func
    def _move_groups(self, dt, t):
        """The motions' poses at t; the bodies' velocities, their contacts and their poses."""
        for k in ti.static(self.motion_groups):
            angle, offset = self._prescribed(k, t)
            # a hand's turn: the keys' rate ramps up and down over TILT_RAMP seconds
            ramp = self.key_rate[k] * dt / TILT_RAMP
            change = ti.math.clamp(self.tilt_rate[k] - self.tilt_speed[k], -ramp, ramp)
            self.tilt_speed[k] += change
            tilted = ti.math.clamp(angle + self.tilt[k] + self.tilt_speed[k] * dt, self.low[k],
                                   self.high[k])  # fmt: skip
            if tilted != angle + self.tilt[k] + self.tilt_speed[k] * dt:
                self.tilt_speed[k] = 0.0  # at a limit
            self.tilt[k] = tilted - angle  # held at a limit, the keys do not wind up
            self.angle[k], self.offset[k] = tilted, offset
            self.omega[k] = (tilted - self.last_angle[k]) / dt
            self.velocity[k] = (offset - self.last_offset[k]) / dt
        if ti.static(len(self.body_groups) > 0):
            g = ti.Vector([0.0, -self.context.gravity[None]])
            for k in ti.static(self.body_groups):
                if self.active[k]:
                    self.velocity[k] += dt * (self.force[k] / self.mass[k] + g)
                    self.omega[k] += dt * self.torque[k] / self.inertia[k]
            self._place_shapes()
            for k in ti.static(self.body_groups):
                self.touching[k] = self._near_obstacle(k) * self.active[k]
            for _ in range(SWEEPS):
                for first, last, k in ti.static(self.body_ranges):
                    for b in range(first, ti.select(self.touching[k] > 0, last, first)):
                        self._contacts(b, k, dt)
            for k in ti.static(self.body_groups):
                self.offset[k] += ti.cast(dt * self.velocity[k], ti.f32)
                self.angle[k] += ti.cast(dt * self.omega[k], ti.f32)

    @ti.func
    def _prescribed(self, k, t):
        """(angle, offset) of motion k's key frames and rates at time t."""
        angle, offset = 0.0, ti.Vector([0.0, 0.0])
        n = self.key_count[k]
        if n > 0:
            key = self.keys[k, 0]
            angle, offset = key[1], ti.Vector([key[2], key[3]])
            for j in range(1, n):
                a, b = self.keys[k, j - 1], self.keys[k, j]
                if t > a[0]:
                    w = ti.min((t - a[0]) / (b[0] - a[0]), 1.0)
                    angle = a[1] + w * (b[1] - a[1])
                    offset = ti.Vector([a[2] + w * (b[2] - a[2]), a[3] + w * (b[3] - a[3])])
        span = ti.math.clamp(t - self.start[k], 0.0, self.stop[k] - self.start[k])
        return angle + self.rate[k] * span, offset + self.translation[k] * span

    # --- contacts -----------------------------------------------------------------------------
    @ti.func
    def _contacts(self, b, k, dt):
        """Body k's particle b against every obstacle: the domain's faces, the static solids,
        the other groups' shapes."""
        x = self.context.boundary.x[b]
        if ti.static(self.walls):
            for axis in ti.static(range(2)):
                n = ti.Vector([0.0, 0.0])
                n[axis] = 1.0
                size = self.context.domain[axis]
                self._impulse(k, -1, x, self.radius - x[axis], n, ti.Vector([0.0, 0.0]), dt)
                self._impulse(k, -1, x, self.radius - (size - x[axis]), -n,
                              ti.Vector([0.0, 0.0]), dt)  # fmt: skip
        if ti.static(self.static_boxes.has_solids):
            for s in range(self.static_boxes.count):
                if self.near_solid[k, s]:
                    lo, hi = self.static_boxes.box_min[s], self.static_boxes.box_max[s]
                    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
                    distance, n = _box_distance(x - centre, half)
                    self._impulse(k, -1, x, self.radius - distance, n, ti.Vector([0.0, 0.0]), dt)
        for s in range(self.shape_count):
            other = self.shape_group[s]
            if self.near_other[k, s]:
                distance, n = self._shape_distance(s, x)
                v_other = self._point_velocity(other, x)
                self._impulse(k, other, x, self.radius - distance, n, v_other, dt)

    @ti.func
    def _place_shapes(self):
        """Each group's turn and each shape's centre where its group is now."""
        for k in range(self.angle.shape[0]):
            self.turn[k] = ti.Vector([ti.cos(self.angle[k]), ti.sin(self.angle[k])])
        for s in range(self.shape_count):
            k = self.shape_group[s]
            centre = self._world(k, self.shape_centre[s])
            self.shape_world[s] = centre
            half, turn = self.shape_half[s], ti.abs(self.turn[k])
            extent = ti.Vector([half[0], half[0]])  # a disc's
            if self.shape_kind[s] == 0:
                extent = ti.Vector([turn[0] * half[0] + turn[1] * half[1],
                                    turn[1] * half[0] + turn[0] * half[1]])  # fmt: skip
            extent += self.context.support_radius
            self.shape_low[s], self.shape_high[s] = centre - extent, centre + extent

    @ti.func
    def mark(self, live):
        """`near` of fluid particles 0..live-1 where this step starts (the fluid in this step's
        order): the step's wall loops read it (`near_fluid_at`) instead of testing every shape
        in each, and the guard skips the shapes for a particle far from all of them."""
        for i in range(live):
            self.near_fluid[i] = self.near(self.context.fluid.x[i])

    @ti.func
    def near_fluid_at(self, i, xi):
        """`near` of fluid particle i at xi, its position this step, as `mark` found it."""
        return self.near_fluid[i]

    @ti.func
    def near(self, x):
        """1 where some active shape, as placed after the last step, comes within a support
        of x (its particles lie inside it), else 0: the moving grid's scan is skipped there
        (core/grid.py, WallGrids). Its bounding circle first, then its bounding box (a
        bucket's floor, 1 m x 4 cm, has a circle over all its water); the box alone, or the
        shape's own distance, cost more than they saved (measured, docs/bodies.md)."""
        found = 0
        for s in range(self.shape_count):
            reach = self.shape_reach[s] + self.context.support_radius
            d = x - self.shape_world[s]
            if d.dot(d) < reach * reach and self.active[self.shape_group[s]]:
                found |= self._in_box(s, x)
        return found

    @ti.func
    def _in_box(self, s, x):
        """1 where x lies in shape s's bounding box grown by a support (`_place_shapes`)."""
        low, high = self.shape_low[s], self.shape_high[s]
        return (x[0] > low[0]) & (x[0] < high[0]) & (x[1] > low[1]) & (x[1] < high[1])

    @ti.func
    def _near_obstacle(self, k):
        """1 where body k's bounding circle comes within the contacts' reach of an obstacle
        (else its particles' contact tests are skipped this step)."""
        c = self.pivot[k] + self.offset[k]
        reach = self.body_reach[k] + self.radius + LUBRICATION * self.context.spacing
        near = 0
        if ti.static(self.walls):
            for axis in ti.static(range(2)):
                if c[axis] < reach or self.context.domain[axis] - c[axis] < reach:
                    near = 1
        if ti.static(self.static_boxes.has_solids):
            for s in range(self.static_boxes.count):
                lo, hi = self.static_boxes.box_min[s], self.static_boxes.box_max[s]
                distance, _ = _box_distance(c - 0.5 * (lo + hi), 0.5 * (hi - lo))
                self.near_solid[k, s] = ti.select(distance < reach, 1, 0)
                near |= self.near_solid[k, s]
        for s in range(self.shape_count):
            self.near_other[k, s] = 0
            if self.shape_group[s] != k and self.active[self.shape_group[s]]:
                if (c - self.shape_world[s]).norm() - self.shape_reach[s] < reach:
                    self.near_other[k, s] = 1
                    near = 1
        return near

    @ti.func
    def _impulse(self, k, other, x, overlap, n, v_other, dt):
        """Where the overlap is positive: the impulse along n that stops body k's point x
        approaching faster than CONTACT_BIAS overlap / dt, split with body `other` (-1 or a
        motion: immovable), and the friction that stops its sliding up to FRICTION times it.
        Within LUBRICATION spacings of touching, the squeezed film's: no approach faster than
        LUBRICATION_SPEED times the gap's fraction of that reach (no friction)."""
        reach = LUBRICATION * self.context.spacing
        if overlap > -reach:
            r = x - self.pivot[k] - self.offset[k]
            relative = self._point_velocity(k, x) - v_other
            approach = relative.dot(n)
            target = ti.min(CONTACT_BIAS * overlap / dt, PUSH_OUT)
            friction = FRICTION
            if overlap <= 0.0:
                target, friction = LUBRICATION_SPEED * overlap / reach, 0.0
            if approach < target:
                tangent = ti.Vector([-n[1], n[0]])
                rn, rt = _cross(r, n), _cross(r, tangent)
                k_n = 1.0 / self.mass[k] + rn * rn / self.inertia[k]
                k_t = 1.0 / self.mass[k] + rt * rt / self.inertia[k]
                ro = ti.Vector([0.0, 0.0])
                movable = other >= 0 and self.mass[ti.max(other, 0)] > 0.0
                if movable:
                    ro = x - self.pivot[other] - self.offset[other]
                    ron, rot = _cross(ro, n), _cross(ro, tangent)
                    k_n += 1.0 / self.mass[other] + ron * ron / self.inertia[other]
                    k_t += 1.0 / self.mass[other] + rot * rot / self.inertia[other]
                j = (target - approach) / k_n
                slide = relative.dot(tangent)
                jt = ti.math.clamp(-slide / k_t, -friction * j, friction * j)
                impulse = j * n + jt * tangent
                self.velocity[k] += impulse / self.mass[k]
                self.omega[k] += _cross(r, impulse) / self.inertia[k]
                if movable:
                    self.velocity[other] -= impulse / self.mass[other]
                    self.omega[other] -= _cross(ro, impulse) / self.inertia[other]

    @ti.func
    def _point_velocity(self, k, x):
        r = x - self.pivot_of(k) - self.offset[k]
        return ti.cast(self.velocity[k] + self.omega[k] * ti.Vector([-r[1], r[0]]), ti.f32)

    @ti.func
    def pivot_of(self, k):
        """Group k's pivot at its present angle."""
        return self._pivot_at(k, self.angle[k])

    @ti.func
    def _pivot_at(self, k, angle):
        """Group k's pivot at `angle`: the clockwise one below 0."""
        return ti.select(angle >= 0.0, self.pivot[k], self.pivot_clockwise[k])

    @ti.func
    def _world(self, k, rest):
        """Where group k's pose now carries its rest-frame point `rest`."""
        pivot = self.pivot_of(k)
        return pivot + _rotate(rest - pivot, self.turn[k]) + self.offset[k]

    @ti.func
    def _local(self, k, x, last: ti.template()):
        """The rest-frame point of group k that its pose now (last: before the step) carries
        to x."""
        angle, offset, turn = self.angle[k], self.offset[k], self.turn[k]
        if ti.static(last):
            angle, offset, turn = self.last_angle[k], self.last_offset[k], self.last_turn[k]
        pivot = self._pivot_at(k, angle)
        return pivot + _unrotate(x - offset - pivot, turn)

    @ti.func
    def _shape_distance(self, s, x):
        """(signed distance, outward normal in the world) of x from shape s where it is now."""
        k = self.shape_group[s]
        q = self._local(k, x, False) - self.shape_centre[s]
        distance, n = _box_distance(q, self.shape_half[s])
        if self.shape_kind[s] == 1:
            radius = q.norm()
            distance = radius - self.shape_half[s][0]
            n = q / ti.max(radius, 1e-12)
        return distance, _rotate(n, self.turn[k])

    # --- the particles and the fluid's guard -----------------------------------------------------
    @ti.func
    def _place_particles_where(self, live):
        """The particles of each group that moved this step or the one before where its pose
        puts them, with their velocities; those of a group moved this step marked displaced
        (`BoundaryParticles.displaced`). With a body moving, a still bucket's particles were
        placed again and took Adami's pressure every step (the float scene with its bucket a
        still motion: 1.42 x the step without either, docs/bodies.md)."""
        boundary = self.context.boundary
        for p in range(ti.select(live > 0, self._in_use(), 0)):
            k = self.group[p]
            if self.still_steps[k] < 2:
                x = self._world(k, self.rest[p])
                boundary.x[self.first + p] = x
                self.grid.note(p, x)  # the grid re-sorts only if one left its cell
                v = self._point_velocity(k, x)
                boundary.v[self.first + p] = v
                ti.atomic_max(self.max_speed[None], v.norm())
                if self.still_steps[k] == 0:
                    boundary.displaced[self.first + p] = 1

    @ti.func
    def _guard(self, live):
        """Step 5 of the module's docstring, for fluid 0..live-1 (the shapes placed)."""
        fluid, guard, spacing = self.context.fluid, self.context.guard, self.context.spacing
        for i in range(live):
            x, v = fluid.x_next[i], fluid.v_next[i]
            # where the step started a support or more from every shape's box (`mark`), a move
            # of less than a spacing ends a spacing or more from it, as the shapes move less
            # than a spacing a step (WALL_CFL): no shape to stop at
            move = x - fluid.x[i]
            far = self.near_fluid[i] == 0 and move.dot(move) < spacing * spacing
            for s in range(ti.select(far, 0, self.shape_count)):
                # a move ends inside a shape only within its bounding circle (and a step
                # moves less than a spacing: none passes through a wall's thickness)
                d, reach = x - self.shape_world[s], self.shape_reach[s] + self.context.spacing
                near = d.dot(d) < reach * reach and self.active[self.shape_group[s]]
                if near and self._in_box(s, x):  # its box grown by a support (> a spacing)
                    x, v = self._stop_at_shape(s, fluid.x[i], x, v)
            for axis in ti.static(range(2)):
                x[axis] = ti.math.clamp(x[axis], guard.margin,
                                        self.context.domain[axis] - guard.margin)  # fmt: skip
            fluid.x_next[i], fluid.v_next[i] = x, v

    @ti.func
    def _stop_at_shape(self, s, x_old, x_new, v):
        """The move x_old -> x_new stopped where it enters shape s, in the shape's frame (from
        its last pose to its new one), with the speed into it taken away."""
        k, guard = self.shape_group[s], self.context.guard
        centre, half = self.shape_centre[s], self.shape_half[s]
        q0 = self._local(k, x_old, True) - centre
        q1 = self._local(k, x_new, False) - centre
        x, v_out = x_new, v
        if all(ti.min(q0, q1) <= half) and all(ti.max(q0, q1) >= -half):
            wall = self._point_velocity(k, x_new)
            u = _unrotate(v - wall, self.turn[k])  # the relative velocity, in the shape's frame
            q, u_new, hit = q1, u, 0
            if self.shape_kind[s] == 0:
                hits = guard.hits[None]
                q, u_new = guard.stop_at_box(q0, q1, u, -half, half)
                hit = ti.select(guard.hits[None] != hits, 1, 0)
                if all(ti.abs(q) < half):  # it started inside: out through the nearest face
                    q, u_new = _push_out_of_box(q, u, half, guard.margin)
                    guard.hits[None] += 1
                    hit = 1
            else:
                radius = q1.norm()
                if radius < half[0]:
                    n = q1 / ti.max(radius, 1e-12)
                    q = n * (half[0] + guard.margin)
                    u_new = u - ti.min(u.dot(n), 0.0) * n
                    guard.hits[None] += 1
                    hit = 1
            if hit:  # else the move stands as it was, bit for bit
                x = self._world(k, q + centre)
                v_out = wall + _rotate(u_new, self.turn[k])
                if self.mass[k] > 0.0:  # a body takes the momentum the particle lost
                    impulse = self.context.mass * (v - v_out)
                    r = x - self.pivot[k] - self.offset[k]
                    self.velocity[k] += impulse / self.mass[k]
                    self.omega[k] += _cross(r, impulse) / self.inertia[k]
        return x, v_out


@ti.func
def _rotate(r, turn):
    """r turned by the angle whose (cos, sin) is `turn`."""
    c, s = turn[0], turn[1]
    return ti.Vector([c * r[0] - s * r[1], s * r[0] + c * r[1]])


@ti.func
def _unrotate(r, turn):
    """r turned back by the angle whose (cos, sin) is `turn`."""
    c, s = turn[0], turn[1]
    return ti.Vector([c * r[0] + s * r[1], -s * r[0] + c * r[1]])


@ti.func
def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


@ti.func
def _box_distance(q, half):
    """(signed distance, outward normal) of the point q from the box [-half, half]."""
    d = ti.abs(q) - half
    outside = ti.max(d, 0.0)
    distance = outside.norm() + ti.min(ti.max(d[0], d[1]), 0.0)
    n = ti.Vector([0.0, 0.0])
    if outside.norm() > 0.0:
        n = outside / outside.norm()
    elif d[0] > d[1]:
        n[0] = 1.0
    else:
        n[1] = 1.0
    return distance, ti.Vector(
        [ti.select(q[0] < 0.0, -n[0], n[0]), ti.select(q[1] < 0.0, -n[1], n[1])]
    )


@ti.func
def _push_out_of_box(q, u, half, margin):
    """q inside the box [-half, half] moved out through its nearest face, u losing its speed
    into the box."""
    gap = half - ti.abs(q)
    side = ti.Vector([ti.select(q[0] < 0.0, -1.0, 1.0), ti.select(q[1] < 0.0, -1.0, 1.0)])
    if gap[0] < gap[1]:
        q[0] = side[0] * (half[0] + margin)
        if u[0] * side[0] < 0.0:
            u[0] = 0.0
    else:
        q[1] = side[1] * (half[1] + margin)
        if u[1] * side[1] < 0.0:
            u[1] = 0.0
    return q, u
