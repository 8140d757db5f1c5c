"""`--out run.pvd`: a ParaView time series whose files read back as what was simulated, the
solids and bodies beside the water, and never a half-written series."""

import re

import meshio
import numpy as np
import pytest
from conftest import run_main

from taichi_sph.io import export

NO_SHAPES = np.zeros((0, 7))


def record(t, n, shapes=NO_SHAPES):
    x = np.column_stack([np.linspace(0.0, 1.0, n), np.full(n, t)])
    return {
        "time": t,
        "x": x,
        "v": np.column_stack([np.full(n, 0.5), np.zeros(n)]),
        "rho": np.full(n, 1000.0 + t),
        "p": np.arange(n, dtype=float),
        "shapes": shapes,
    }


def datasets(pvd):
    return re.findall(r'timestep="([^"]+)" part="(\d)" file="([^"]+)"', pvd.read_text())


def test_the_series_reads_back_as_the_records(tmp_path):
    """Each frame's water as vertices with velocity, density and pressure; a static box, a
    turned moving box and a body disc in the solids file of the same time."""
    static = [((0.0, 0.0), (1.0, 0.1))]
    turned = [0, 0.5, 0.5, np.pi / 2, 0.2, 0.1, 0]  # a moving solid, a quarter turn
    disc = [1, 0.3, 0.7, 0.0, 0.05, 0.05, 1]  # a body
    records = [record(0.0, 5, np.array([turned, disc])), record(0.05, 7)]
    export.write_paraview(tmp_path / "run.pvd", records, static)
    entries = datasets(tmp_path / "run.pvd")
    assert entries == [
        ("0", "0", "run/run_00000.vtu"),
        ("0", "1", "run/run_solids_00000.vtu"),
        ("0.05", "0", "run/run_00001.vtu"),
        ("0.05", "1", "run/run_solids_00001.vtu"),
    ]
    water = meshio.read(tmp_path / "run" / "run_00001.vtu")
    assert water.points.shape == (7, 3) and np.allclose(water.points[:, 1], 0.05)
    assert np.allclose(water.point_data["velocity"], [0.5, 0.0, 0.0])
    assert np.allclose(water.point_data["density"], 1000.05)
    assert np.allclose(water.point_data["pressure"], np.arange(7))
    solids = meshio.read(tmp_path / "run" / "run_solids_00000.vtu")
    quads, polygons = solids.cells_dict["quad"], solids.cells_dict["polygon"]
    assert len(quads) == 2 and polygons.shape == (1, export.DISC_SIDES)
    turned_corners = solids.points[quads[1], :2]
    assert np.allclose(np.sort(turned_corners[:, 0]), [0.4, 0.4, 0.6, 0.6])  # 0.2 tall now
    assert np.allclose(np.sort(turned_corners[:, 1]), [0.3, 0.3, 0.7, 0.7])
    assert np.allclose(np.hypot(*(solids.points[polygons[0], :2] - [0.3, 0.7]).T), 0.05)
    assert [list(b) for b in solids.cell_data["body"]] == [[0.0, 0.0], [1.0]]


def test_a_rerun_replaces_the_series_whole(tmp_path):
    export.write_paraview(tmp_path / "run.pvd", [record(0.0, 3), record(0.1, 3)], [])
    export.write_paraview(tmp_path / "run.pvd", [record(0.0, 4)], [])
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["run_00000.vtu"]
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    assert meshio.read(tmp_path / "run" / "run_00000.vtu").points.shape == (4, 3)


run = run_main


def test_headless_pvd_has_every_frame_of_the_run(tmp_path):
    out = tmp_path / "dam.pvd"
    args = ("--headless", "--scene", "dam_break", "--particles", "300", "--duration", "0.1")
    result = run(*args, "--fps", "20", "--out", str(out), "--quiet")
    assert result.returncode == 0, result.stderr
    entries = datasets(out)
    assert [float(t) for t, part, _ in entries if part == "0"] == pytest.approx([0, 0.05, 0.1])
    water = [meshio.read(tmp_path / name) for _, part, name in entries if part == "0"]
    assert len(water[0].points) == len(water[-1].points) >= 250
    speed = [np.abs(w.point_data["velocity"]).max() for w in water]
    assert speed[0] == 0.0 < speed[-1]  # the column starts at rest and falls
    solids = meshio.read(tmp_path / entries[1][2])  # the domain's walls
    assert len(solids.cells_dict["quad"]) == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dam", "dam.pvd"]


def test_a_pvd_whose_frames_folder_is_a_file_is_refused(tmp_path):
    (tmp_path / "run").write_text("not a folder")
    result = run("--headless", "--scene", "drop", "--out", str(tmp_path / "run.pvd"))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "its frames go into" in result.stderr and "which is a file" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
