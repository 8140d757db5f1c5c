"""The scene's water laid out as particles: the spacing its particle count gives, the start
lattice of its water blocks, the particle mass, and the capacity the run holds.

The first step of set-up (scene -> particles); nothing here knows a method.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..config.errors import ConfigError
from ..core import reference
from ..core.lattices import fill, nominal_steps


@dataclass(frozen=True)
class Layout:
    """The particles a scene starts from, and the constants that their lattice fixes."""

    spacing: float  # m: the water's area per particle is spacing^2
    support_radius: float  # m: support_factor spacings
    mass: float  # kg per particle (per m of depth): rho0 times its share of the water's area
    kernel_mass: float  # kg: what a neighbour weighs in the spiky-kernel sums (reference.py)
    start_x: np.ndarray  # (N, 2) m, the water blocks on their lattice
    start_v: np.ndarray  # (N, 2) m/s
    lattice_steps: tuple | None  # (pitch, row) of the largest block as laid out; None: dry start
    capacity: int  # the most fluid particles the run holds

    @classmethod
    def of(cls, scene, params):
        """The layout of `scene` with the checked parameters `params` in force."""
        area = scene.fluid_area(params["duration"])
        if area <= 0:
            raise ConfigError(
                f"scene {scene.name} has no water by t = {params['duration']:g} s "
                "(its emitter starts later)"
            )
        spacing = math.sqrt(area / params["particles"])
        support = params["support_factor"] * spacing
        (start_x, start_v), steps = fluid_lattice(scene, spacing, params["packing"])
        capacity = params["capacity"] or automatic_capacity(scene, params, len(start_x))
        if capacity < len(start_x):
            raise ConfigError(
                f"capacity = {capacity} is below the scene's {len(start_x)} starting particles"
            )
        rho0 = params["rest_density"]
        # rho0 times the water's area over its particles (a hexagonal lattice's odd rows are
        # a particle short: its pitch times its row is 0.9 % more than a particle's share)
        water = sum(box.area for box, _ in scene.fluid)
        mass = rho0 * (water / len(start_x) if len(start_x) else spacing * spacing)
        if scene.bodies and len(start_x):  # the water a body displaces is not created
            clear = np.ones(len(start_x), bool)
            for body in scene.bodies:
                clear &= body.clear_of(start_x, 0.5 * spacing)
            start_x, start_v = start_x[clear], start_v[clear]
        # the shared spiky sums' weight (the viscosity, the colour field, Becker's cohesion), on
        # the nominal lattice; WCSPH's density and DFSPH's volume calibrate on `steps`
        kernel = reference.kernel_mass(spacing, support, rho0, params["packing"])
        return cls(spacing, support, mass, kernel, start_x, start_v, steps, capacity)


def fluid_lattice(scene, spacing, packing):
    """((positions, velocities), steps) of the water blocks: the steps of the largest (None
    where the scene starts dry: its emitter pours on the nominal spacing)."""
    xs, vs, steps = [], [], None
    for block, velocity in scene.fluid:
        lo, hi = block.lattice_box(nominal_steps(spacing, packing))
        x, block_steps = fill(lo, hi, spacing, packing)
        x = x[block.contains(x)]  # cut to the block's shape (an ellipse)
        if not xs or len(x) > max(len(b) for b in xs):
            steps = tuple(block_steps)
        xs.append(x)
        vs.append(np.tile(velocity, (len(x), 1)))
    if not xs:
        return (np.zeros((0, 2)), np.zeros((0, 2))), None
    return (np.concatenate(xs), np.concatenate(vs)), steps


def automatic_capacity(scene, params, initial):
    """The start's particles and what the emitter will pour, with a tenth to spare."""
    emitted = 0
    if scene.emitter is not None:
        emitted = params["particles"] - initial
    return max(1, int(1.1 * (initial + max(0, emitted)) + 64))
