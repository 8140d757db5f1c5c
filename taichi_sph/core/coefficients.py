"""Run-time constants of a method's passes: one 0-D f32 field each, so that a live parameter
change (sigma, viscosity, gravity, ...) reaches compiled kernels without a recompile."""

import taichi as ti

from .fields import Fields
from .host import Writes, fill, read


@ti.data_oriented
class Coefficients:
    """0-D fields by name: `c = Coefficients("stiffness", "sound_speed")`, set with
    `c.set(stiffness=B, sound_speed=c0)` (one launch) and read in kernels as `c.stiffness[None]`."""

    def __init__(self, *names):
        self.names = names
        with Fields() as fields:
            for name in names:
                setattr(self, name, fields.scalar(ti.f32))

    def set(self, **values):
        """Write the named coefficients (one launch)."""
        unknown = sorted(set(values) - set(self.names))
        if unknown:
            raise KeyError(f"no coefficient {', '.join(unknown)} here: {', '.join(self.names)}")
        with Writes() as w:
            for name, value in values.items():
                w[getattr(self, name)] = value

    def zero(self):
        """Every coefficient 0 (one launch)."""
        fill(0.0, *(getattr(self, name) for name in self.names))

    def values(self):
        """{name: value} as the device holds them (f32), in one launch."""
        held = read(*(getattr(self, name) for name in self.names))
        return {name: float(value) for name, value in zip(self.names, held)}
