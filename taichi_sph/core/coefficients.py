"""Run-time constants of a method's passes: one 0-D f32 field each, so that a live parameter
change (sigma, viscosity, gravity, ...) reaches compiled kernels without a recompile."""

import taichi as ti

from .fields import Fields


@ti.data_oriented
class Coefficients:
    """0-D fields by name: `c = Coefficients("stiffness", "sound_speed"); c.stiffness[None] = B`."""

    def __init__(self, *names):
        self.names = names
        with Fields() as fields:
            for name in names:
                setattr(self, name, fields.scalar(ti.f32))

    def values(self):
        """{name: value} as the device holds them (f32)."""
        return {name: float(getattr(self, name)[None]) for name in self.names}
