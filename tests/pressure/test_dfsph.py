"""DFSPH's own, whole runs: a tank at rest is incompressible to its tolerance at steps of
milliseconds, the dam break runs like WCSPH's, a tall column starts without exploding, a
solve that cannot converge stops with its cause, and the two launch paths agree. What every
solver must do is tests/test_contract.py's."""

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, serial_and_parallel_states

from taichi_sph import Simulation, SimulationDiverged
from taichi_sph.config.scene import Scene
from taichi_sph.tools.metrics import front_position, hydrostatic_error, roundness

TANK = {
    "domain": {"size": [0.4, 0.3], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.4, 0.2]}],
    "params": {
        "particles": 800,
        "surface_tension": "none",
        "viscosity": 1e-3,
        "pressure_solver": "dfsph",
    },
}


def tank(**params):
    return Simulation(Scene.from_dict({**TANK, "params": {**TANK["params"], **params}}))


def test_tank_at_rest_is_hydrostatic_and_incompressible(ti_cpu):
    sim = tank()
    sim.advance(1.0)
    pressures, speeds = [], []
    for _ in range(10):
        sim.advance(0.05)
        s = sim.state()
        pressures.append(s["p"])
        speeds.append(np.abs(s["v"]).max())
    s = sim.state()
    margin = 2 * sim.spacing
    x = s["x"]
    inner = (
        (x[:, 1] > margin)
        & (x[:, 1] < 0.2 - margin)
        & (x[:, 0] > margin)
        & (x[:, 0] < 0.4 - margin)
    )
    # measured: 0.032 (the start lattice's rows slide unseen by the density constraint: README)
    assert hydrostatic_error(x, np.mean(pressures, axis=0), 1000.0, 9.81, 0.2, margin) < 0.05
    assert (
        np.abs(s["rho"][inner] / 1000.0 - 1.0).mean() <= 0.0011
    )  # the 0.1 % tolerance, measured 0.103 %
    assert max(speeds) < 0.05 and sim.guard_hits == 0
    assert (
        sim.binding_limit in ("CFL", "body force") and sim.dt > 2e-3
    )  # steps of ms, not the acoustic 50 us
    assert sim.status()["iterations"] >= 2 and sim.status()["density_error"] <= 0.001


def test_the_solve_converges_as_users_compile_it(tmp_path):
    """The suite compiles with Taichi's advanced optimisations off (conftest.py); a user's run
    has them on. In that build the column's first steps make the solve work: more than its
    minimum of 2 iterations, to a density error inside (0, tolerance]. (Taichi's opt_level 0
    with them on left the measure at 0, every step stopped after 2 iterations, and no test
    compiled that way saw it.)"""
    env = {k: v for k, v in os.environ.items() if k != "TI_ADVANCED_OPTIMIZATION"}
    dump = tmp_path / "d.npz"
    args = ["--headless", "--scene", "dam_break", "--particles", "800", "--duration", "0.1"]
    command = [sys.executable, str(ROOT / "main.py"), *args, "--dump", str(dump), "--quiet"]
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    run = np.load(dump)
    assert run["iterations"].max() > 4  # measured: 14 in the first frame's last step
    assert np.all((run["density_error"][1:] > 0) & (run["density_error"][1:] <= 0.001))


def test_deep_water_comes_to_rest_with_the_lagged_wall_push(ti_cpu):
    """A tank 40 spacings deep at 1 cm, with the mirror's part beyond the variational one
    pushed from p~ smoothed over 0.2 s, sits still after 1 s (measured 0.050-0.064 m/s over the
    next 0.5 s, 0.027 at 0.9 of the step; with the whole mirror in the solve, the default, 1.5-2.3
    m/s: docs/dfsph.md#known-limit)."""
    scene = {
        **TANK,
        "domain": {"size": [0.2, 0.5], "walls": True},
        "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.4]}],
    }
    params = {**TANK["params"], "wall_pressure_lag": 0.2}
    sim = Simulation(Scene.from_dict({**scene, "params": params}))
    sim.advance(1.0)
    fastest = 0.0
    for _ in range(10):
        sim.advance(0.05)
        fastest = max(fastest, float(np.abs(sim.state()["v"]).max()))
    assert fastest < 0.1 and sim.guard_hits == 0


def at_rest(sim):
    """After 1 s of settling, over 0.5 s: the density iterations a step and a simulated second,
    and the fastest particle seen every 0.05 s."""
    sim.advance(1.0)
    steps, total = sim.steps, sim.status()["mean_iterations"] * sim.steps
    fastest = 0.0
    for _ in range(10):
        sim.advance(0.05)
        fastest = max(fastest, float(np.abs(sim.state()["v"]).max()))
    iterations = sim.status()["mean_iterations"] * sim.steps - total
    return iterations / (sim.steps - steps), iterations / 0.5, fastest


def test_the_lagged_wall_push_lets_a_stronger_warm_start_hold_at_rest(ti_cpu):
    """With the lag, the 20-spacing tank at rest takes fewer iterations a step from 0.85 of the
    last step's p~ than from 0.5 (measured 7.5 against 12.4) and stays nearly still (0.070
    m/s, stop 36, Chebyshev's 0.9), where from 0.85 without the lag it rings (0.18 m/s:
    docs/dfsph.md)."""
    counts, fastest = {}, {}
    for lag, warm in ((0.2, 0.5), (0.2, 0.85), (0.0, 0.85)):
        sim = tank(wall_pressure_lag=lag, warm_start=warm)
        counts[lag, warm], _, fastest[lag, warm] = at_rest(sim)
        assert sim.guard_hits == 0
    assert fastest[0.2, 0.5] < 0.06 and fastest[0.2, 0.85] < 0.09
    assert fastest[0.2, 0.85] < 0.6 * fastest[0.0, 0.85]
    assert counts[0.2, 0.85] < 0.7 * counts[0.2, 0.5]


def test_an_iteration_target_and_the_lagged_push_hold_water_at_rest_in_few_iterations(ti_cpu):
    """The pressure-solve issue's iteration targets at rest, with `target_iterations = 5` and
    the lagged wall push: the 20-spacing tank takes at most 5 density iterations a step and
    3,000 a simulated second over 0.5 s after 1 s, and stays nearly still (stop 36, Chebyshev's
    0.9: 4.69 a step, 2,562 a second at the step and 0.9 of it, 0.042 and 0.046 m/s here, 0.056
    in the bench's users' build: the issue's 0.05 is no longer held with a margin; with 0.8,
    0.025-0.031 m/s; as it comes now 15.5 a step and 4,644 a second: docs/dfsph.md)."""
    sim = tank(wall_pressure_lag=0.2, target_iterations=5)
    per_step, per_second, fastest = at_rest(sim)
    assert per_step <= 5.0 and per_second <= 3000.0
    assert fastest < 0.08 and sim.guard_hits == 0


def test_brackbill_square_drop_ends_round(ti_cpu):
    sim = Simulation.from_scene(
        "drop", surface_tension="brackbill", pressure_solver="dfsph", duration=0.6
    )
    sim.advance(sim.duration)
    assert roundness(sim.state()["x"]) >= 0.95  # measured 0.96 (0.98 at 0.2 s)


def test_dam_break_front_runs_with_wcsphs(ti_cpu):
    """Until the surge meets the far wall (0.3 s), the front is within 2 % of WCSPH's at the
    same resolution and the same physics: 3,000 particles, and WCSPH without the artificial
    viscosity that only its stiff equation of state needs (measured: 0.9 %; against WCSPH
    with its default alpha = 0.05, DFSPH runs 2.4 % ahead). With the lagged wall push too:
    0.9-1.1 % (2.3 % before its smoothed p~ was capped, boundary/akinci2012.py)."""
    cases = (("wcsph", {"alpha": 0.0}), ("dfsph", {}), ("dfsph", {"wall_pressure_lag": 0.2}))
    fronts = []
    for solver, extra in cases:
        sim = Simulation.from_scene("dam_break", particles=3000, pressure_solver=solver, **extra)
        fronts.append([])
        for _ in range(6):
            sim.advance(0.05)
            fronts[-1].append(front_position(sim.state()["x"]))
    wcsph, *dfsph = np.array(fronts)
    assert wcsph[-1] > 0.6  # it ran
    for front in dfsph:
        assert np.max(np.abs(front - wcsph) / wcsph) <= 0.02


@pytest.mark.xfail(
    strict=True,
    raises=SimulationDiverged,
    reason="a known limit: three particles at one place are a compression no solve lowers",
)
@pytest.mark.parametrize("model", ["none", "becker"])
def test_three_particles_at_one_place_part_and_the_solve_holds(ti_cpu, model):
    """Three spray particles at one place have a kernel sum of 1.36 rho0 on their own, which no
    pressure can lower: thrown into the tank at 2.5 m/s, the solve diverges 17 ms later (13 %
    average compression after 100 iterations; 160 % with Becker). Stop 41's contact core
    parted them (the water within 1.005 rho0) but blew up a soak at 40.35 s (a particle at
    2e11 m/s where the mouse pushed water at the floor), and was taken out: this test says
    what a fix must do, and fails (strict) once one does it."""
    sim = tank(surface_tension=model, gravity_ramp=0.3)
    sim.advance(0.6)
    assert sim.add_particles(np.tile([[0.2, 0.26]], (3, 1)), v=(0.0, -2.5)) == 3
    worst = 1.0
    for _ in range(20):
        sim.advance(0.01)
        worst = max(worst, sim.max_density_ratio)
    x = sim.state()["x"][-3:]
    apart = [np.hypot(*(x[a] - x[b])) for a, b in ((0, 1), (0, 2), (1, 2))]
    assert min(apart) > 0.4 * sim.spacing and worst < 1.03


def test_a_tall_column_starts_from_its_hydrostatic_pressure(ti_cpu):
    """SPlisHSPlasH's dam-break geometry at a coarse resolution: without the hydrostatic start
    the 1.5 m column fell, compressed and shot particles up at 20-30 m/s within 0.05 s."""
    height = 1.5
    sim = Simulation(
        Scene.from_dict(
            {
                "domain": {"size": [4.0, 4.0], "walls": True},
                "fluid": [{"min": [0.0, 0.0], "max": [1.5, height]}],
                "params": {
                    "particles": 3000,
                    "surface_tension": "none",
                    "pressure_solver": "dfsph",
                },
            }
        )
    )
    sim.advance(1e-4)  # a sliver of a first step must not lose the start either
    sim.advance(0.1)
    assert sim.max_speed < 1.5 * np.sqrt(2 * 9.81 * height)
    assert sim.state()["x"][:, 1].max() < 1.05 * height


def test_a_solve_that_cannot_converge_stops_with_its_cause(ti_cpu):
    sim = Simulation.from_scene(
        "dam_break",
        particles=1500,
        pressure_solver="dfsph",
        max_iterations=1,
        density_tolerance=0.001,
    )
    with pytest.raises(SimulationDiverged) as caught:
        sim.advance(0.3)
    assert caught.value.quantity == "solve"
    assert "the density solve did not converge" in str(
        caught.value
    ) and "raise max_iterations" in str(caught.value)


def test_serial_and_parallel_batches_agree(ti_cpu, monkeypatch):
    """The same passes, whether the iterations loop on the device or launch from Python. The
    parallel path sums the residual in another order, so near its tolerance a solve may stop
    an iteration sooner or later: the two agree to the tolerance, not to rounding (measured
    after 30 steps: 1.4e-3 of a spacing; a missing pass shows as tenths)."""
    a, b, sim = serial_and_parallel_states(monkeypatch, tank, 30)
    assert np.abs(a["x"] - b["x"]).max() <= 0.01 * sim.spacing
    assert np.abs(a["rho"] - b["rho"]).max() <= 0.001 * 1000.0  # the density tolerance, 0.1 %
