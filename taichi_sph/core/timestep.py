"""The time step, chosen on the device step by step (../shared/notes/physics.md; Monaghan
1992, Brackbill et al. 1992).

Every method that bounds the step (the pressure solver, the viscosity, surface tension)
supplies a `limit_name` and a `time_step_limit(smoothing_length, max_speed, max_acceleration)`
written once as a `ti.pyfunc`, so that the device's clock and the Python reports use the same
formula; the stepper adds the body-force limit. The smoothing length is half the support
radius (the h of the textbook limits, ../shared/notes/physics.md).
Each limit is scaled by the user's `time_step_factor`, the step is the smallest, and its
name says which one binds; a fixed `time_step` overrides them all.
"""

import taichi as ti

from .coefficients import Coefficients
from .fields import Fields

NO_LIMIT = 1e30  # what a limit that does not apply (no viscosity, no acceleration) returns
CLOCK = ("elapsed", "target", "steps", "max_steps", "dt", "limit", "binding", "stopped", "start")
ELAPSED, TARGET, STEPS, MAX_STEPS, DT, LIMIT, BINDING, STOPPED, START = range(len(CLOCK))
FIXED = -1.0  # the binding index of a fixed time step


@ti.data_oriented
class BodyForceLimit:
    """dt <= 0.25 sqrt(h / a_max), h the smoothing length (Monaghan 1992)."""

    limit_name = "body force"

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        dt = NO_LIMIT
        if max_acceleration > 0.0:
            dt = 0.25 * ti.sqrt(smoothing_length / max_acceleration)
        return dt


def limit_names(providers):
    """The names of the limits `providers` impose, by the binding index the clock reports."""
    return tuple(p.limit_name for p in providers)


def limits(providers, smoothing_length, max_speed, max_acceleration, factor):
    """Dict of limit name -> largest stable time step in seconds, for the limits that apply."""
    out = {
        p.limit_name: factor
        * float(p.time_step_limit(smoothing_length, max_speed, max_acceleration))
        for p in providers
    }
    return {name: dt for name, dt in out.items() if dt < factor * NO_LIMIT}


def choose(limits_by_name):
    """(dt, name) of the binding limit."""
    name = min(limits_by_name, key=limits_by_name.get)
    return limits_by_name[name], name


@ti.data_oriented
class Clock:
    """The time step chosen on the device from the last step's statistics, and the progress
    of a batch of steps towards a target: steps stretch or split near it so that the batch
    ends on it, with no sliver."""

    def __init__(self, smoothing_length):
        self.smoothing_length = float(smoothing_length)
        with Fields() as fields:
            self.state = fields.scalar(ti.f32, len(CLOCK))
        self.c = Coefficients("time_step_factor", "fixed_time_step")

    def read(self):
        """The state as a dict (one field read)."""
        return dict(zip(CLOCK, self.state.to_numpy().tolist()))

    def calibrate(self, params):
        self.c.set(time_step_factor=params["time_step_factor"], fixed_time_step=params["time_step"])

    @ti.func
    def begin(self, max_steps, seconds, start):
        """A new batch of at most max_steps steps, ending after `seconds`, from the run's time
        `start` (s)."""
        for k in ti.static((ELAPSED, STEPS, STOPPED)):
            self.state[k] = 0.0
        self.state[TARGET] = seconds
        self.state[MAX_STEPS] = max_steps
        self.state[START] = start

    @ti.func
    def time(self):
        """The run's time (s) where the coming step starts."""
        return self.state[START] + self.state[ELAPSED]

    @ti.func
    def limit(self, providers: ti.template(), max_speed, max_acceleration):
        """(dt, binding limit index) of the adaptive step: the smallest of the providers' limits."""
        dt, binding = (
            providers[0].time_step_limit(self.smoothing_length, max_speed, max_acceleration),
            0,
        )
        for k in ti.static(range(1, len(providers))):
            candidate = providers[k].time_step_limit(
                self.smoothing_length, max_speed, max_acceleration
            )
            if candidate < dt:
                dt, binding = candidate, k
        return self.c.time_step_factor[None] * dt, binding

    @ti.func
    def next_step(self, providers: ti.template(), max_speed, max_acceleration):
        """The next step's dt, or 0 where the batch is over (target reached, steps spent, or
        stopped)."""
        dt = 0.0
        s = ti.static(self.state)
        if s[STOPPED] == 0.0 and s[STEPS] < s[MAX_STEPS]:
            limit, binding = self.limit(providers, max_speed, max_acceleration)
            dt = limit
            if self.c.fixed_time_step[None] > 0.0:
                dt, binding = self.c.fixed_time_step[None], ti.cast(FIXED, ti.i32)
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
