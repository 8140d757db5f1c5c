"""Every Taichi backend runs the same passes: on Vulkan (Mesa's lavapipe here, the SPIR-V path
a GPU runs) a small scene agrees with the CPU to float32 rounding. Taichi takes one arch per
process, so each runs in a subprocess (backend_probe.py)."""

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

PROBE = ROOT / "tests" / "core" / "backend_probe.py"


def probe(tmp_path, arch, scene, solver, steps, *overrides):
    out = tmp_path / f"{arch}.npz"
    run = subprocess.run(
        [sys.executable, str(PROBE), arch, scene, solver, steps, str(out), *overrides],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    return np.load(out)


def vulkan_present():
    return any(
        os.path.isdir(d) and os.listdir(d) for d in ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d")
    )


@pytest.mark.skipif(
    not vulkan_present(), reason="no Vulkan driver (apt-get install mesa-vulkan-drivers libvulkan1)"
)
@pytest.mark.parametrize("scene, solver", [("drop", "wcsph"), ("dam_break", "wcsph")])
def test_vulkan_agrees_with_the_cpu(tmp_path, scene, solver):
    args = (scene, solver, "40", "particles=600")
    cpu, gpu = probe(tmp_path, "cpu", *args), probe(tmp_path, "vulkan", *args)
    assert (
        str(gpu["arch"]) == "vulkan" and not gpu["serial"]
    )  # the parallel path, as a GPU takes it
    assert str(cpu["arch"]) == "x64" and cpu["serial"]
    assert gpu["time"] == pytest.approx(cpu["time"], rel=1e-6)
    # positions to float32 rounding; velocities are differences of large pressure forces (the
    # drop at 600 particles starts at rest density, so under pressure from its first step:
    # 3.3e-3 measured; below 2e-3 when it started 2.8 % light, its pressure clamped at 0)
    for key, tolerance in (("x", 1e-6), ("rho", 1e-5), ("v", 5e-3)):
        assert np.abs(gpu[key] - cpu[key]).max() <= tolerance * np.abs(cpu[key]).max(), key
