"""Set-up's second step (particles -> passes): the Taichi fields and neighbour structures of a
layout (`build_context`), and the methods of a run by the names in its parameters, built from
`taichi_sph/registry.py` on first use and kept, so a switch back reuses compiled kernels
(`Methods`)."""

import math
from contextlib import contextmanager

from .. import registry
from ..boundary.guard import WallGuard
from ..boundary.moving import MovingWalls
from ..boundary.sampling import sample_boundaries, wall_band
from ..config import runtime
from ..core.context import Context
from ..core.fields import Fields
from ..core.grid import IndexedGrid, NeighbourGrid, WallGrids
from ..core.kernels import SmoothingKernels
from ..core.neighbours import NeighbourList
from ..core.particles import BoundaryParticles, FluidParticles
from ..core.stepper import Stepper
from ..forces.base import ForceSet
from ..forces.pointer import PointerForce

# A list holds this many times a lattice's neighbours within its reach, plus a few: room for
# water compressed to the divergence limit (1.5 rho0) and the clustering of a splash.
LIST_ROOM = 2.0


def build_context(scene, params, layout):
    """The particle sets, grids, lists and wall guard of `layout`: what every pass shares."""
    spacing, support = layout.spacing, layout.support_radius
    walls = sample_boundaries(scene, spacing, support, params["spare_boxes"], params["packing"])
    band = wall_band(spacing, support) if scene.walls else 0.0
    w, h = scene.domain
    # the lists' skin suits the solver the scene is built with (a live switch keeps it)
    solver = registry.PRESSURE_SOLVERS[params["pressure_solver"]].method
    skin = solver.LIST_SKIN * support
    fluid = FluidParticles(layout.capacity)
    boundary = BoundaryParticles(
        walls.x, walls.volume * layout.kernel_mass / spacing**2, walls.solid, walls.static_count
    )
    serial = runtime.on_cpu()
    fluid_grid = NeighbourGrid((0.0, 0.0), (w, h), support + skin, layout.capacity, serial)
    origin, extent = (-band, -band), (w + 2 * band, h + 2 * band)
    static_grid = NeighbourGrid(origin, extent, support, walls.static_count, serial)
    boundary.sort_into(static_grid)
    moving_grid = None
    if walls.groups:
        moving = boundary.count - walls.static_count
        moving_grid = IndexedGrid(origin, extent, support, walls.static_count, moving, serial)
    reach = support + skin
    slots = 8 * math.ceil((LIST_ROOM * math.pi * (reach / spacing) ** 2 + 8) / 8)  # a multiple of 8
    neighbours = NeighbourList(fluid.x, fluid_grid, fluid.capacity, reach, skin, slots)
    guard = WallGuard(scene.domain, scene.static_solids)
    context = Context(
        spacing=spacing,
        support_radius=support,
        mass=layout.mass,
        kernel_mass=layout.kernel_mass,
        rest_density=params["rest_density"],
        fluid=fluid,
        boundary=boundary,
        kernels=SmoothingKernels(support),
        neighbours=neighbours,
        fluid_grid=fluid_grid,
        boundary_grid=WallGrids(static_grid, moving_grid, boundary.in_use),
        guard=guard,
        domain=tuple(scene.domain),
        packing=params["packing"],
        lattice_steps=layout.lattice_steps,
        serial=serial,
        layout={name: params[name] for name in registry.PARAMETERS.layout_names()},
    )
    if walls.groups:
        context.moving = MovingWalls(context, walls.groups, moving_grid, guard, scene.walls)
        context.boundary_grid.gate(context.moving.near_fluid_at)
    return context


class Methods:
    """The methods of one run, each built once on first use: a Stepper per pressure solver
    (with its own compiled kernels), each surface-tension model, the forces that are always
    on, and a ForceSet per combination of the model and gravity in force."""

    def __init__(self, context, trees):
        self.context, self.trees = context, trees  # trees: the run's core.fields.Ledger
        with self._building():
            self.always_on = tuple(method(context) for method in registry.ALWAYS_ON)
        # the mouse's hand (Simulation.set_pointer), one instance in every ForceSet
        (self.pointer,) = (f for f in self.always_on if isinstance(f, PointerForce))
        self._steppers, self._models, self._force_sets = {}, {}, {}

    @contextmanager
    def _building(self):
        """A method's construction: its fields, and its parts', in one tree of the run's (no
        method reads a field before its first calibrate)."""
        with self.trees.building(), Fields():
            yield

    def stepper(self, params):
        """The Stepper of the pressure solver in force."""
        name = params["pressure_solver"]
        if name not in self._steppers:
            with self._building():
                solver = registry.PRESSURE_SOLVERS[name].build(self.context)
                self._steppers[name] = Stepper(self.context, solver)
        return self._steppers[name]

    def surface_tension(self, params):
        """The surface-tension model in force (None: none)."""
        name = params["surface_tension"]
        if name not in self._models:
            with self._building():
                self._models[name] = registry.SURFACE_TENSION[name].build(self.context)
        return self._models[name]

    def forces(self, params):
        """The ForceSet of the parameters in force."""
        key = (params["surface_tension"], params["gravity"] != 0.0)
        if key not in self._force_sets:
            model = self.surface_tension(params)
            members = self.always_on + ((model,) if model is not None else ())
            with self._building():
                self._force_sets[key] = ForceSet(self.context, members, key[1])
        return self._force_sets[key]

    def in_force(self, params):
        """The pressure solver and every active force (what declares the live parameters)."""
        return (self.stepper(params).solver, *self.forces(params).forces)
