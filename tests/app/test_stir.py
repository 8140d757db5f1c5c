"""A stirring drag held for 10 simulated seconds (issue 22's target), as the soak's scripted
user does it (`soak.stir`: the left button held, the pointer going round a circle once a
second): in the settled bucket and in the drop, both solvers, no divergence, no particle
outside the domain or inside a wall after any frame, and the water stirred."""

import pytest
from conftest import solvers

# (scene, particles, seconds settled first): the drop at 15 x 15 under WCSPH, whose
# acoustic step at 625 would take minutes for 10 s
CASES = {"dfsph": (("bucket", 600, 1.5), ("drop", 625, 0.0)),
         "wcsph": (("bucket", 600, 1.5), ("drop", 225, 0.0))}  # fmt: skip


@pytest.mark.parametrize("solver", solvers())
@pytest.mark.parametrize("case", [0, 1], ids=["bucket", "drop"])
def test_a_stirring_drag_held_for_ten_seconds_holds(ti_cpu, solver, case):
    from taichi_sph import Simulation
    from taichi_sph.app.controls import Controller
    from taichi_sph.io.render import Renderer
    from taichi_sph.tools import soak

    scene, particles, settle = CASES[solver][case]
    sim = Simulation.from_scene(scene, pressure_solver=solver, particles=particles)
    sim.advance(settle)
    controller = Controller(sim, Renderer(sim, (160, 120)))
    result = soak.stir(controller, 10.0)
    assert result.diverged is None and result.leaked == 0, result
    assert result.seconds == pytest.approx(10.0, abs=soak.FRAME)
    # the water within reach goes along with the pointer (at 2 pi x 8 % of the domain a second)
    pointer_speed = 2 * 3.14159 * soak.STIR_RADIUS * soak.STIR_TURNS * min(sim.scene.domain)
    assert result.following > 0.2 * pointer_speed, (result, pointer_speed)
    assert sim.pointer() is None  # let go at the end
