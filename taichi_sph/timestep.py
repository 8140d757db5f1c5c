"""Time-step limits (../shared/notes/physics.md; Monaghan 1992, Brackbill et al. 1992).

h here is the smoothing length, half the support radius. Each limit is scaled by the
user's `time_step_factor`; the step is the smallest, and its name says which one binds.
`limits` is the Python form (for reports and tests); `Clock` takes the steps on the device."""

import math

import taichi as ti


def limits(smoothing_length, sound_speed, max_speed, viscosity, max_acceleration,
           rest_density, sigma, surface_tension_on, factor=1.0):
    """Dict of limit name -> largest stable time step in seconds."""
    h = smoothing_length
    out = {"acoustic": 0.25 * h / (sound_speed + max_speed)}
    if viscosity > 0:
        out["viscous"] = 0.125 * h * h / viscosity
    if max_acceleration > 0:
        out["body force"] = 0.25 * math.sqrt(h / max_acceleration)
    if surface_tension_on and sigma > 0:
        out["capillary"] = 0.25 * math.sqrt(rest_density * h**3 / (2.0 * math.pi * sigma))
    return {name: factor * dt for name, dt in out.items()}


def choose(limits_by_name):
    """(dt, name) of the binding limit."""
    name = min(limits_by_name, key=limits_by_name.get)
    return limits_by_name[name], name


LIMITS = ("acoustic", "viscous", "body force", "capillary", "fixed")
CLOCK = ("elapsed", "target", "steps", "max_steps", "dt", "limit", "binding", "stopped")
ELAPSED, TARGET, STEPS, MAX_STEPS, DT, LIMIT, BINDING, STOPPED = range(len(CLOCK))


@ti.data_oriented
class Clock:
    """The time step chosen on the device, step by step, from the last step's statistics
    (the same limits as `limits` above), and the progress of a batch of steps towards a
    target: steps stretch or split near it so that the batch ends on it, with no sliver."""

    def __init__(self, smoothing_length):
        self.h = float(smoothing_length)
        self.state = ti.field(ti.f32, shape=len(CLOCK))

    def read(self):
        """The state as a dict (one field read)."""
        return dict(zip(CLOCK, self.state.to_numpy().tolist()))

    @ti.func
    def begin(self, max_steps, seconds):
        """A new batch of at most max_steps steps, ending after `seconds`."""
        for k in ti.static((ELAPSED, STEPS, STOPPED)):
            self.state[k] = 0.0
        self.state[TARGET] = seconds
        self.state[MAX_STEPS] = max_steps

    @ti.func
    def limit(self, c: ti.template(), max_speed, max_acceleration, capillary: ti.template()):
        """(dt, binding limit index) of the adaptive step, as `limits` computes it."""
        h = self.h
        dt, binding = 0.25 * h / (c.sound_speed[None] + max_speed), 0
        if c.kinematic_viscosity[None] > 0.0:
            viscous = 0.125 * h * h / c.kinematic_viscosity[None]
            if viscous < dt:
                dt, binding = viscous, 1
        if max_acceleration > 0.0:
            body = 0.25 * ti.sqrt(h / max_acceleration)
            if body < dt:
                dt, binding = body, 2
        if ti.static(capillary):
            if c.sigma[None] > 0.0:
                cap = 0.25 * ti.sqrt(c.rest_density[None] * h**3 / (2.0 * math.pi * c.sigma[None]))
                if cap < dt:
                    dt, binding = cap, 3
        return c.time_step_factor[None] * dt, binding

    @ti.func
    def next_step(self, c: ti.template(), max_speed, max_acceleration, capillary: ti.template()):
        """The next step's dt, or 0 where the batch is over (target reached, steps spent, or stopped)."""
        dt = 0.0
        s = ti.static(self.state)
        if s[STOPPED] == 0.0 and s[STEPS] < s[MAX_STEPS]:
            limit, binding = self.limit(c, max_speed, max_acceleration, capillary)
            dt = limit
            if c.fixed_time_step[None] > 0.0:
                dt, binding = c.fixed_time_step[None], 4
            remaining = s[TARGET] - s[ELAPSED]
            if remaining <= 1e-3 * dt:
                dt = 0.0
            elif remaining < 1.5 * dt:
                dt = ti.select(remaining <= dt, remaining, 0.5 * remaining)
            if dt > 0.0:
                s[DT], s[LIMIT], s[BINDING] = dt, limit, binding
        return dt

    @ti.func
    def finish_step(self, dt, stop):
        """Count a step of dt; stop = 1 ends the batch (the run has diverged)."""
        self.state[ELAPSED] += dt
        self.state[STEPS] += 1.0
        if stop:
            self.state[STOPPED] = 1.0
