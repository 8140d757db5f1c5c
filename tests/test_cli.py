"""The command line: a headless GIF, and one clear message for every bad input."""

import os
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
from conftest import ROOT, run_main

from taichi_sph.config.scene import SCENE_DIR as SCENES
from taichi_sph.config.scene import Scene

run = run_main


def test_headless_gif_has_the_frames_and_they_change(tmp_path):
    out = tmp_path / "drop.gif"
    dump = tmp_path / "drop.npz"
    result = run(
        "--headless",
        "--scene",
        "dam_break",
        "--particles",
        "300",
        "--duration",
        "0.2",
        "--fps",
        "20",
        "--size",
        "160x96",
        "--out",
        str(out),
        "--dump",
        str(dump),
        "--quiet",
    )
    assert result.returncode == 0, result.stderr
    frames = iio.imread(out)
    assert frames.shape == (5, 96, 160, 3)  # t = 0 and four more
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1.0
    summary = result.stdout.strip().splitlines()[-1]
    assert summary.startswith("dam_break: ") and " particles, " in summary and "steps/s" in summary
    data = np.load(dump)
    assert data["x"].shape[0] == 5 and np.allclose(data["time"], [0, 0.05, 0.1, 0.15, 0.2])
    assert list(data["solids"]) == ["floor", "left wall", "right wall", "ceiling"]
    assert data["wall_forces"].shape == (5, 4, 2)
    # nothing pushes before the first step; then the floor holds the collapsing column up
    # (one step's force: measured 0.4-2.3 times the weight over 0.05-0.4 s), nothing the ceiling
    weight = 1000.0 * 9.81 * sum(box.area for box, _ in Scene.load("dam_break").fluid)
    assert np.all(data["wall_forces"][0] == 0.0) and np.all(data["wall_forces"][:, 3] == 0.0)
    assert 0.2 * weight < -data["wall_forces"][-1, 0, 1] < 3.0 * weight


def test_png_is_one_frame(tmp_path):
    out = tmp_path / "last.png"
    result = run(
        "--headless",
        "--scene",
        "drop",
        "--duration",
        "0.02",
        "--size",
        "64x64",
        "--out",
        str(out),
        "--quiet",
    )
    assert result.returncode == 0, result.stderr
    assert iio.imread(out).shape == (64, 64, 3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--scene", "buckt"], "unknown scene 'buckt' (did you mean 'bucket'?)"),
        (["--model", "marangoni"], "invalid choice: 'marangoni'"),
        (["--particles", "-5"], "particles = -5 is out of range"),
        (["--fps", "0"], "fps = 0 is out of range"),
        (["--set", "sigmaa=0.1"], "unknown --set name 'sigmaa' (did you mean 'sigma'?)"),
        (["--set", "sigma"], "--set 'sigma' is malformed"),
        (["--set", "sigma=abc"], "sigma = 'abc' is not a number"),
        (["--size", "12x"], "--size '12x' must be WIDTHxHEIGHT"),
        (["--arch", "gpu"], "invalid choice: 'gpu'"),
        (["--out", "OUT.avi"], "unsupported extension '.avi'"),
        (["--out", "/nonexistent/dir/x.gif"], "folder '/nonexistent/dir' does not exist"),
        (["--out", "."], "unsupported extension '(none)'"),
        (["--set", "duration=nan"], "duration = nan is not a finite number"),
        (["--set", "sigma=-1"], "sigma = -1.0 is out of range"),
        (["--duration", "-2"], "duration = -2.0 is out of range"),
        (["--scene", "/nonexistent.toml"], "scene file '/nonexistent.toml' does not exist"),
        (["--dump", "states.csv"], "unsupported extension '.csv'; use .npz"),
    ],
)
def test_bad_input_gives_one_clear_message(tmp_path, args, message):
    argv = ["--headless", *args] + ([] if "--out" in args else ["--out", str(tmp_path / "x.gif")])
    result = run(*argv, cwd=tmp_path)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert message in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_scene_file_typo_is_named_with_a_suggestion(tmp_path):
    scene = (SCENES / "drop.toml").read_text().replace("[domain]", "[domian]")
    path = tmp_path / "typo.toml"
    path.write_text(scene)
    result = run("--headless", "--scene", str(path), "--out", str(tmp_path / "x.gif"))
    assert result.returncode == 2
    assert "unknown key 'domian' (did you mean 'domain'?)" in result.stderr
    assert not (tmp_path / "x.gif").exists()


def test_scene_value_of_wrong_type(tmp_path):
    scene = (SCENES / "drop.toml").read_text().replace("particles = 625", 'particles = "many"')
    path = tmp_path / "bad.toml"
    path.write_text(scene)
    result = run("--headless", "--scene", str(path), "--out", str(tmp_path / "x.gif"))
    assert result.returncode == 2 and "particles = 'many' is not an integer" in result.stderr


def test_divergence_keeps_a_valid_truncated_file(tmp_path):
    out = tmp_path / "blowup.gif"
    result = run(
        "--headless",
        "--scene",
        "dam_break",
        "--particles",
        "300",
        "--duration",
        "0.5",
        "--fps",
        "20",
        "--size",
        "96x64",
        "--set",
        "time_step_factor=60",
        "--out",
        str(out),
        "--quiet",
    )
    assert result.returncode == 3
    assert "Traceback" not in result.stderr
    assert "simulation diverged at t = " in result.stderr and "output truncated" in result.stderr
    frames = iio.imread(out)
    assert 1 <= len(frames) < 11


def test_ctrl_c_keeps_the_frames_so_far(tmp_path):
    import signal
    import time

    out = tmp_path / "partial.gif"
    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON"}
    proc = subprocess.Popen(
        [
            sys.executable,
            str(ROOT / "main.py"),
            "--headless",
            "--scene",
            "drop",
            "--duration",
            "60",
            "--size",
            "64x64",
            "--out",
            str(out),
        ],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert "taichi_sph: scene drop" in proc.stderr.readline()  # set up; the loop starts now
    # long enough for the first frames' compile on a loaded machine (4 s caught only one frame
    # while a soak ran beside the suite), short of the 60 s the run would take
    time.sleep(12.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert len(iio.imread(out)) >= 2
    assert [p.name for p in tmp_path.iterdir()] == ["partial.gif"]  # no temporary file left


def test_quality_presets_scale_the_scene_and_yield_to_explicit_settings():
    from taichi_sph.simulation import configured_scene

    scene = configured_scene("bucket")
    fast = configured_scene("bucket", "fast", pressure_solver="wcsph")
    assert fast.params["time_step_factor"] == 2.0
    accurate = configured_scene("bucket", "accurate", pressure_solver="wcsph")
    assert accurate.params["sound_speed"] == 2 * scene.params["sound_speed"]
    assert configured_scene("bucket", "balanced").params == scene.params
    explicit = configured_scene("bucket", "fast", pressure_solver="wcsph", time_step_factor=1.5)
    assert explicit.params["time_step_factor"] == 1.5
    # DFSPH's presets are its tolerance (the scene's solver by default)
    assert configured_scene("bucket", "accurate").params["density_tolerance"] == pytest.approx(0.01)
    assert configured_scene("bucket", "accurate").params["max_iterations"] == 1000
    assert configured_scene("bucket", "fast").params["divergence_tolerance"] == 0.0
    result = run("--headless", "--quality", "quick", "--out", "x.gif")
    assert result.returncode == 2 and "invalid choice: 'quick'" in result.stderr


def test_a_headless_bucket_runs_its_solids_as_static(tmp_path):
    """`--headless` runs the bucket without its tilt machinery (no window, no tilt keys:
    Scene.without_key_motions): the dump lists no moving shapes, and the water's load on the
    bucket's floor is still reported under its scene name."""
    dump = tmp_path / "b.npz"
    result = run_main("--headless", "--particles", "300", "--duration", "0.6", "--dump", str(dump))
    assert result.returncode == 0, result.stderr
    data = np.load(dump)
    assert data["shapes"].shape[1] == 0
    names = list(data["solids"])
    floor = data["wall_forces"][-1, names.index("solid 1")]
    assert floor[1] < 0.0  # the water has landed on the bucket's floor and pushes it down
