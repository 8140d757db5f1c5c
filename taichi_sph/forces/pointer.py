"""The mouse's hand in the water: a force on the particles within a reach of the pointer,
while a button is held in the window (`Simulation.set_pointer`). Not a paper's method: the
interaction of interactive fluid demos, written so that no drag can blow a run up.

Within the reach R of the pointer c, each particle i at distance r gets the weight
w = 1 - r / R (1 at the pointer, 0 at the rim), and with A = V / PULL_TIME, V = R /
CROSSING_TIME:

- pull (left drag, "stir"): a well that draws the water to the pointer, and a drag towards
  the pointer's velocity u (|u| <= V), so the water under a moving pointer goes with it:
  a_i = w [A (c - x_i) / r + (u - v_i) / PULL_TIME], |a_i| <= GAIN A;
- push (right drag): a hill that opens a hole under the pointer, a_i = w GAIN A (x_i - c) / r.

The well's depth A R / 2 and the hill's height GAIN A R / 2 are heads of 21 and 42 cm of water
at the bucket's reach: the pull lifts water a few centimetres to the pointer, the push clears
about half its disc 3 cm under the surface (a cavity of radius a holds where GAIN A (R - a)^2
/ (2 R) passes the head g d at the pointer's depth d). Both are set by R alone (V = 40 R / s,
A = 800 R / s^2: 2.9 m/s and 58 m/s^2 at the bucket's 7 cm reach, 0.24 m/s and 4.8 m/s^2 at
the drop's 6 mm), so a drag is as strong in every scene for the size it looks on screen.

Bounded: |a_i| <= GAIN A and the drag's target speed <= V; a particle leaves the push's disc no
faster than sqrt(GAIN A R) = 2 V. While the hand acts the step is held to the body-force
limit of that bound, 0.25 sqrt(h / (GAIN A)) (Monaghan 1992, as core/timestep.py's; 2.3 ms
in the drop, 1.5 ms in the window's bucket by its panel), known before the step (the
measured acceleration is the last step's: a drop with no other force would otherwise take
an unlimited first step), and the drag, explicit, is stable while dt < 2 PULL_TIME.
"""

import taichi as ti

from ..core.coefficients import Coefficients
from ..core.timestep import NO_LIMIT
from .base import Force

MODES = {"pull": 1.0, "push": 2.0}  # the `mode` coefficient: 0 off
PULL_TIME = 0.05  # s: the water under the pointer takes up its velocity in this time
CROSSING_TIME = 0.025  # s: the fastest the drag drives water is R per CROSSING_TIME
GAIN = 2.0  # the push's strength, and the bound on any acceleration, in A


@ti.data_oriented
class PointerForce(Force):
    """A pull or a push within `reach` of the pointer (the module's docstring has the form).
    Its state is set live (`aim`), not from the parameter table: a drag is not a parameter."""

    particle_term = True
    limit_name = "mouse"

    def __init__(self, context):
        super().__init__(context)
        self.c = Coefficients("mode", "cx", "cy", "ux", "uy", "reach")

    def aim(self, mode=None, centre=(0.0, 0.0), velocity=(0.0, 0.0), reach=0.0):
        """Set the pointer: mode "pull", "push" or None (off), centre (m), its velocity (m/s,
        for the pull), reach R (m, > 0 where on)."""
        self.c.set(mode=MODES[mode] if mode is not None else 0.0,
                   cx=float(centre[0]), cy=float(centre[1]),
                   ux=float(velocity[0]), uy=float(velocity[1]), reach=float(reach))  # fmt: skip

    @ti.pyfunc
    def _bounds(self):
        """(V, A) of the reach now: the drag's fastest target and the acceleration scale."""
        most_speed = self.c.reach[None] / CROSSING_TIME
        return most_speed, most_speed / PULL_TIME

    @ti.func
    def particle(self, i):
        a = ti.Vector([0.0, 0.0])
        mode = self.c.mode[None]
        if mode > 0.0:  # off: one load and a branch a particle
            reach = self.c.reach[None]
            d = self.context.fluid.x[i] - ti.Vector([self.c.cx[None], self.c.cy[None]])
            r = d.norm()
            if 1e-9 * reach < r < reach:
                w = 1.0 - r / reach
                most_speed, most = self._bounds()
                if mode < 1.5:  # pull: the well, and the drag to the pointer's velocity
                    u = ti.Vector([self.c.ux[None], self.c.uy[None]])
                    speed = u.norm()
                    if speed > most_speed:
                        u *= most_speed / speed
                    a = w * (-most * d / r + (u - self.context.fluid.v[i]) / PULL_TIME)
                    size = a.norm()
                    if size > GAIN * most:
                        a *= GAIN * most / size
                else:  # push: the hill
                    a = w * GAIN * most * d / r
        return a

    @ti.pyfunc
    def time_step_limit(self, smoothing_length, max_speed, max_acceleration):
        """dt <= 0.25 sqrt(h / (GAIN A)) while the hand acts (the module's docstring)."""
        dt = NO_LIMIT
        if self.c.mode[None] > 0.0:
            dt = 0.25 * ti.sqrt(smoothing_length / (GAIN * self._bounds()[1]))
        return dt
