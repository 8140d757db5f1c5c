"""Taichi start-up: one arch per process, chosen by the user or by `auto`, never ti.gpu blindly.

ti.gpu, opengl and gles crash the process on machines without a GPU and display
(see ../shared/notes/taichi.md), so they are not offered; cuda, vulkan and metal fall
back to the CPU with Taichi's own warning where they are missing. `auto` picks the fastest
real GPU backend it finds (CUDA where the NVIDIA driver is installed, Metal on macOS,
Vulkan where a hardware Vulkan driver is installed), else the CPU: never a software
Vulkan such as Mesa's lavapipe, which runs about 10 times slower than ti.cpu."""

import ctypes.util
import functools
import glob
import json
import linecache
import os
import sys
import textwrap
import types

import taichi as ti
from taichi.lang import kernel_impl
from taichi.lang.ast import ast_transformer_utils

from .errors import ConfigError

ARCHES = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan, "metal": ti.metal}
CHOICES = ("auto", *ARCHES)
# Vulkan drivers that draw on the CPU: never worth choosing over ti.cpu
SOFTWARE_VULKAN = ("lvp", "lavapipe", "llvmpipe", "swiftshader")
ICD_FOLDERS = ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")
_state = {"requested": None}
# Taichi's kernel cache cleans itself once it passes 100 MB (its default), least recently
# used first, as each process exits; past that size a scene compiled again on every start
# (measured: the drop's window took 27-30 s to its first steps on each of two starts with a
# 141 MB cache, 3.4 s once under the cap). The project's variants fit well inside 1 GiB.
KERNEL_CACHE_BYTES = 1 << 30
# Taichi's control-flow-graph passes (store-to-load forwarding and dead-store elimination on its
# own IR, `cfg_optimization`) took 6.8 s of a 13 s cold compile of the headless bucket, 5.5 s
# of them on the serial batch kernel alone (its reaching-definition analysis is superlinear in
# a kernel's size); LLVM's own passes do that work afterwards: off, the cold start of `python
# main.py --headless --duration 0.034 --out f.png` fell from 16.9 to 10.0 s and a step costs
# the same (bucket 1.66-1.70 ms, with Becker 2.15, WCSPH 0.45-0.47, dam break at 22,000
# 12.7-14.2 ms, each within the spread of the other; docs/limits.md, Cold start).
# Tried for a faster first compile, not used (Taichi 1.7.4, the CPU): opt_level 0 halves a
# cold compile (headless bucket 19.4 -> 10.3 s) but, with the advanced optimisations on, the
# density solve's convergence measure reads 0 and every step stops after 2 iterations
# (tests/pressure/test_dfsph.py catches it); advanced_optimization off (what the tests compile
# with) halves it too but the steps run 10-20 % slower at 1,500 and 22,000 particles.
COMPILE_OPTIONS = {"cfg_optimization": False}


def hardware_vulkan_drivers():
    """The installed Vulkan drivers (ICD manifests) that are not software renderers."""
    named = [
        p
        for var in ("VK_DRIVER_FILES", "VK_ICD_FILENAMES")
        for p in os.environ.get(var, "").split(os.pathsep)
        if p
    ]
    manifests = named or [
        p for folder in ICD_FOLDERS for p in sorted(glob.glob(os.path.join(folder, "*.json")))
    ]
    found = []
    for path in manifests:
        try:
            with open(path) as f:
                library = str(json.load(f).get("ICD", {}).get("library_path", ""))
        except (OSError, ValueError):
            continue
        text = (os.path.basename(path) + " " + library).lower()
        if not any(name in text for name in SOFTWARE_VULKAN):
            found.append(path)
    return found


def gpu_devices():
    """The GPU device nodes of this machine (DRM render nodes, NVIDIA's): a hardware Vulkan
    driver needs one (Mesa installs the Intel and AMD drivers whether or not such a GPU exists)."""
    return sorted(glob.glob("/dev/dri/renderD*") + glob.glob("/dev/nvidia[0-9]*"))


def automatic_arch():
    """The arch `auto` chooses on this machine (see the module's docstring)."""
    if ctypes.util.find_library("cuda") and glob.glob("/dev/nvidia[0-9]*"):
        return "cuda"
    if sys.platform == "darwin":
        return "metal"
    if hardware_vulkan_drivers() and gpu_devices():
        return "vulkan"
    return "cpu"


def init(arch=None):
    """Initialise Taichi once (arch None means the CPU); returns the name of the arch that runs."""
    if _state["requested"] is None:
        name = arch or "cpu"
        if name not in CHOICES:
            raise ConfigError(f"unknown arch '{name}': choose one of {', '.join(CHOICES)}")
        chosen = ARCHES[automatic_arch() if name == "auto" else name]
        ti.init(arch=chosen, default_fp=ti.f32, log_level=ti.WARN, **_init_options())
        _state["requested"] = name
        _one_line_source_positions()
        _sources_read_once()
    elif arch is not None and arch != _state["requested"]:
        raise ConfigError(
            f"Taichi already runs on '{_state['requested']}' in this process; "
            f"cannot switch to '{arch}'"
        )
    return running_arch()


def _one_line_source_positions():
    """Taichi 1.7 formats, for every node of every kernel it builds (each process builds every
    kernel's AST again, to look it up in its kernel cache), its source excerpt wrapped at 80
    columns and underlined with carets, as debug information that is read only when something
    fails: 0.7 s of a 5.4 s warm start (measured: `python main.py --headless --duration 0.034
    --out f.png`, 4.6 s with this). Here a node's position is its file, line and that line;
    while an exception is being handled (Taichi reporting a kernel's error) Taichi's own full
    excerpt is kept. Left alone where the method is not Taichi 1.7's."""
    context = getattr(ast_transformer_utils, "ASTTransformerContext", None)
    full = getattr(context, "get_pos_info", None)
    if full is None or getattr(full, "one_line", False):
        return

    def get_pos_info(self, node):
        if sys.exc_info()[0] is not None:
            return full(self, node)
        line, name = node.lineno + self.lineno_offset, self.func.func.__name__
        return f'File "{self.file}", line {line}, in {name}:\n{self.src[node.lineno - 1]}\n'

    get_pos_info.one_line = True
    context.get_pos_info = get_pos_info


def _sources_read_once():
    """Taichi 1.7 reads a kernel's or ti.func's source again each time it builds one (a kernel
    per template instance, a ti.func at each of its call sites: 535 builds for the 34 kernels
    of `python main.py --headless --duration 0.034 --out f.png`), with inspect (which
    tokenises the file to find the function's end) and textwrap.fill on every line: 0.6 s of
    its warm start under cProfile. Here each function's lines are read once and each line
    filled once; Taichi still parses the source into a new tree each time (its transformer
    writes into the tree). Left alone where the module is not Taichi 1.7's."""
    names = ("getsourcelines", "getsourcefile", "textwrap")
    if not all(hasattr(kernel_impl, name) for name in names) or hasattr(
        kernel_impl.getsourcelines, "cache_info"
    ):
        return
    kernel_impl.getsourcelines = functools.cache(kernel_impl.getsourcelines)
    kernel_impl.getsourcefile = functools.cache(kernel_impl.getsourcefile)
    kernel_impl.textwrap = types.SimpleNamespace(
        fill=functools.cache(textwrap.fill), dedent=textwrap.dedent
    )


def _class_test_by_line():
    """Taichi 1.7 asks, for each @ti.kernel and ti.func it decorates, whether the statement
    being run in the frame above it is a class (`kernel_impl._inside_class`), through
    inspect.getframeinfo, which looks the frame's module up among all loaded modules each
    time: 190 decorations, 0.09 s of the package's import under cProfile. The same line is
    read here from linecache (the same answer for all 190, checked). Left alone where the
    module is not Taichi 1.7's."""
    patterns = getattr(kernel_impl, "_KERNEL_CLASS_STACKFRAME_STMT_RES", None)
    if patterns is None or not hasattr(kernel_impl, "_inside_class"):
        return

    def inside_class(level_of_class_stackframe):
        try:
            frame = sys._getframe(level_of_class_stackframe)
        except ValueError:
            return False
        line = linecache.getline(frame.f_code.co_filename, frame.f_lineno).strip()
        return any(pattern.match(line) for pattern in patterns)

    kernel_impl._inside_class = inside_class


_class_test_by_line()  # at import: the package's modules decorate their kernels as they load


def _init_options():
    """ti.init's kernel-cache cap and compile options (above), each left to Taichi where the
    user has set its TI_ variable (a ti.init argument would override it)."""
    chosen = {"offline_cache_max_size_of_files": KERNEL_CACHE_BYTES, **COMPILE_OPTIONS}
    return {k: v for k, v in chosen.items() if "TI_" + k.upper() not in os.environ}


def running_arch():
    """Name of the backend Taichi is running on ('x64' for the CPU)."""
    return ti.lang.impl.current_cfg().arch.name


def on_cpu():
    """Whether Taichi runs on a CPU backend (where serial loops are cheap and reproducible)."""
    return running_arch() in ("x64", "arm64")
