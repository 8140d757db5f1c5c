"""Step statistics: what the last step saw, reduced on the device and read once per batch."""

import taichi as ti

from .fields import Fields

STATS = (
    "max_speed",
    "max_acceleration",
    "max_density_ratio",
    "compression",
    "non_finite",
    "outgrown",
    "overflow",
)
# compression: the sum over particles of max(rho / rho0 - 1, 0), the density passes' average
# error times n


@ti.data_oriented
class StepStats:
    """One 0-D field per statistic (named as in STATS): a parallel loop reduces into a 0-D
    field through per-thread copies, while every update of a vector field's component is a
    contended atomic (measured: half the step at 100k particles)."""

    def __init__(self):
        with Fields() as fields:
            self.fields = tuple(fields.scalar(ti.f32) for _ in STATS)
        for name, field in zip(STATS, self.fields):
            setattr(self, name, field)

    @ti.func
    def clear(self):
        for field in ti.static(self.fields):
            field[None] = 0.0

    @ti.kernel
    def restart(self, max_speed: ti.f32, max_acceleration: ti.f32):
        """As a first step needs them (its dt comes from them), with the lists stale."""
        self.clear()
        self.max_speed[None], self.max_acceleration[None] = max_speed, max_acceleration
        self.max_density_ratio[None], self.outgrown[None] = 1.0, 1.0

    @ti.kernel
    def invalidate_lists(self):
        """Particles were added: the next step rebuilds the neighbour lists."""
        self.outgrown[None] = 1.0

    @ti.kernel
    def _read(self) -> ti.types.vector(len(STATS), ti.f32):
        return ti.Vector([field[None] for field in ti.static(self.fields)])

    def read(self):
        """The statistics as a dict (one launch)."""
        return dict(zip(STATS, self._read().to_list()))
