"""The bench's rows and tables, on a small matrix of the same row functions (the command's own
matrix, `python main.py bench --quick`, takes minutes): every registered solver gets its rows,
each of its settings is applied and labelled, and the tables are written. No timing is
asserted: speed is what the command prints."""

import csv
import subprocess
import sys

import pytest
from conftest import ROOT, solvers

from taichi_sph import registry
from taichi_sph.tools import bench


def small_matrix(quick, peers=None):
    for solver in solvers():
        yield from bench.rest_rows(solver, "20 deep", 0.4, 0.2, 300)
        yield bench.splash_row(solver, particles=400, start=0.3, seconds=0.05)
        yield bench.cost_row(625, solver)  # the layout of real_time_row: compiled once
        yield bench.real_time_row(0.05, solver)
        yield from (
            bench.tank_row(solver, s, particles=300, seconds=0.1) for s in bench.settings(solver)
        )
        yield bench.drop_row("brackbill", solver, seconds=0.05)
    yield from bench.dam_break_rows(400, seconds=0.05, samples=2)


@pytest.fixture(scope="module")
def rows(ti_cpu, tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    patch = pytest.MonkeyPatch()
    patch.setattr(bench, "matrix", small_matrix)
    patch.setattr(bench, "cold_start_seconds", lambda: 1.0)
    patch.setattr(bench, "REST_SETTLE", 0.1)
    patch.setattr(bench, "REST_WINDOW", 0.1)
    try:
        result = bench.run(True, out)
    finally:
        patch.undo()
    return result, out


def test_every_solver_gets_its_rows_and_settings(rows):
    result, _ = rows
    for solver in solvers():
        mine = [r for r in result if r["solver"] == solver]
        cases = {
            "bucket cost",
            "bucket run",
            "tank",
            "drop",
            "dam break",
            "at rest 20 deep",
            "splash",
        }
        assert {r["case"] for r in mine} >= cases
        tanks = [r["setting"] for r in mine if r["case"] == "tank"]
        assert tanks == [bench.label(s) for s in bench.settings(solver)]
    assert "time_step_factor x1.5" in [r["setting"] for r in result if r["solver"] == "wcsph"]
    rests = [
        r["setting"] for r in result if r["solver"] == "dfsph" and r["case"] == "at rest 20 deep"
    ]
    # as written, then its REST_OPTIONS
    assert rests == ["", "wall_pressure_lag=0.2", "wall_pressure_lag=0.2, warm_start=0.75",
                     "wall_pressure_lag=0.2, target_iterations=5"]  # fmt: skip


def test_a_setting_scales_the_value_in_force(ti_cpu):
    setting = registry.PRESSURE_SOLVERS["dfsph"].method.BENCH_SETTINGS[0]
    sim = bench.simulation("drop", setting, pressure_solver="dfsph")
    assert sim.params["density_tolerance"] == pytest.approx(0.01)  # 0.1 % x 0.1
    assert sim.params["max_iterations"] == 1000  # 100 x 10, an integer


def test_the_figures_are_measured(rows):
    result, _ = rows
    assert all(r["particle_steps_per_s"] > 0 and r["wall_per_sim_s"] > 0 for r in result)
    assert all(r["startup_s"] > 0 for r in result if r["case"] == "bucket cost")
    assert all(r["hydrostatic_err"] < 0.5 for r in result if r["case"] == "tank")
    dfsph = [r for r in result if r["solver"] == "dfsph" and r["case"] == "bucket cost"]
    assert all(r["iterations"] >= 2 for r in dfsph)  # an implicit solve reports its iterations
    dfsph_rest = [r for r in result if r["solver"] == "dfsph" and r["case"] == "at rest 20 deep"]
    (rest,) = [r for r in dfsph_rest if not r["setting"]]
    assert rest["iterations"] >= 2 and rest["iterations_per_sim_s"] > 10 * rest["iterations"]
    assert 0.0 <= rest["max_speed"] < 0.5 and 0.0 < rest["hydrostatic_err"] < 0.5
    (explicit,) = [r for r in result if r["solver"] == "wcsph" and r["case"] == "at rest 20 deep"]
    assert explicit["iterations"] is None and explicit["iterations_per_sim_s"] is None
    (reference,) = [r for r in result if r["case"] == "dam break reference"]
    assert reference["front_err"] == 0.0
    others = [r for r in result if r["case"] == "dam break"]
    assert len(others) == len(solvers()) and all(0.0 <= r["front_err"] < 0.1 for r in others)


def test_the_tables_are_written(rows):
    result, out = rows
    table = list(csv.DictReader(open(out / "bench.csv")))
    assert len(table) == len(result) and list(table[0]) == list(bench.COLUMNS)
    assert (out / "bench.md").read_text().count("\n| ") == len(result) + 1  # header and rows


def test_the_splishsplash_rows_need_their_scripts(tmp_path):
    assert bench.splishsplash_rows(tmp_path) == []


def test_the_command_describes_itself():
    out = subprocess.run(
        [sys.executable, str(ROOT / "main.py"), "bench", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0 and "--quick" in out.stdout
