"""--arch auto takes the fastest real GPU backend present, else the CPU: never a software
Vulkan (lavapipe), and never ti.gpu or OpenGL, which crash machines without a display."""

import json

import pytest

from taichi_sph.config import runtime


@pytest.fixture
def machine(tmp_path, monkeypatch):
    """A fake machine: ICD manifests in a folder, device nodes and libraries as listed."""
    icd = tmp_path / "icd.d"
    icd.mkdir()
    state = {"devices": [], "cuda": None}
    monkeypatch.setattr(runtime, "ICD_FOLDERS", (str(icd),))
    monkeypatch.delenv("VK_ICD_FILENAMES", raising=False)
    monkeypatch.delenv("VK_DRIVER_FILES", raising=False)
    real_glob = runtime.glob.glob
    monkeypatch.setattr(
        runtime.glob,
        "glob",
        lambda p: (
            [d for d in state["devices"] if p.startswith(d[:8])]
            if p.startswith("/dev/")
            else real_glob(p)
        ),
    )
    monkeypatch.setattr(
        runtime.ctypes.util, "find_library", lambda name: state["cuda"] if name == "cuda" else None
    )
    monkeypatch.setattr(runtime.sys, "platform", "linux")

    def driver(name, library):
        (icd / name).write_text(json.dumps({"ICD": {"library_path": library}}))

    state["driver"] = driver
    return state


def test_no_gpu_means_the_cpu(machine):
    machine["driver"]("lvp_icd.x86_64.json", "/usr/lib/libvulkan_lvp.so")
    machine["driver"](
        "radeon_icd.x86_64.json", "/usr/lib/libvulkan_radeon.so"
    )  # Mesa installs it anyway
    assert (
        runtime.automatic_arch() == "cpu"
    )  # no device node: the radeon driver has nothing to drive
    machine["devices"] = ["/dev/dri/renderD128"]
    assert runtime.hardware_vulkan_drivers() and runtime.automatic_arch() == "vulkan"


def test_lavapipe_alone_is_never_chosen(machine):
    machine["driver"]("lvp_icd.x86_64.json", "/usr/lib/libvulkan_lvp.so")
    machine["devices"] = ["/dev/dri/renderD128"]
    assert runtime.hardware_vulkan_drivers() == [] and runtime.automatic_arch() == "cpu"


def test_cuda_first_where_the_nvidia_driver_and_device_exist(machine):
    machine["driver"]("nvidia_icd.json", "libGLX_nvidia.so.0")
    machine["cuda"] = "libcuda.so.1"
    assert (
        runtime.automatic_arch() == "cpu"
    )  # the library and the driver without a device are not enough
    machine["devices"] = ["/dev/nvidia0"]
    assert runtime.automatic_arch() == "cuda"


def test_the_offered_arches_leave_out_the_crashing_ones():
    assert runtime.CHOICES == ("auto", "cpu", "cuda", "vulkan", "metal")


def test_a_kernel_error_still_shows_taichi_s_underlined_excerpt(ti_cpu):
    """Source positions are one line while kernels build (runtime._one_line_source_positions)
    and Taichi's full excerpt, carets included, when a kernel fails to build."""
    ti = ti_cpu
    from taichi.lang.ast import ast_transformer_utils

    assert ast_transformer_utils.ASTTransformerContext.get_pos_info.one_line
    x = ti.field(ti.f32, shape=4)

    @ti.kernel
    def broken():
        for i in x:
            x[i] = not_defined + 1.0  # noqa: F821

    with pytest.raises(Exception, match=r"(?s)line \d+, in broken.*not_defined.*\^{11}"):
        broken()
