"""A non-editable install carries every subpackage and the scenes: run from another folder,
the installed package (not this checkout) writes a GIF of a shipped scene."""

import shutil
import subprocess
import sys

from conftest import ROOT


def test_a_plain_install_finds_its_scenes(tmp_path):
    source, target = (
        tmp_path / "source",
        tmp_path / "site",
    )  # a copy: the build leaves build/ behind
    shutil.copytree(
        ROOT,
        source,
        ignore=shutil.ignore_patterns(".*", "build", "*.egg-info", "__pycache__", "assets"),
    )
    build = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--target",
            str(target),
            str(source),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr
    assert sorted(p.name for p in (target / "taichi_sph" / "scenes").glob("*.toml")) == [
        "bucket.toml",
        "dam_break.toml",
        "dam_break_wide.toml",
        "drop.toml",
        "float.toml",
        "spill.toml",
        "tip.toml",
    ]
    work = tmp_path / "elsewhere"
    work.mkdir()
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import taichi_sph, taichi_sph.cli as cli; "
        "print(taichi_sph.__file__); sys.exit(cli.main(sys.argv[2:]))"
    )
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            code,
            str(target),
            "--headless",
            "--scene",
            "drop",
            "--duration",
            "0.02",
            "--size",
            "32x32",
            "--out",
            "drop.gif",
            "--quiet",
        ],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[0].startswith(str(target))  # the installed copy ran
    assert (work / "drop.gif").stat().st_size > 0
