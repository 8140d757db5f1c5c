import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
# Taichi's IR optimisations off for the tests (subprocesses inherit it): compiling a new layout's
# kernels takes half as long (DFSPH's batch kernel 5 s instead of 10 s), and most of the suite is
# compiling; the runs are 10-15 % slower, which no test measures.
os.environ.setdefault("TI_ADVANCED_OPTIMIZATION", "0")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def run_main(*args, cwd=ROOT):
    """`python main.py ARGS` in `cwd`, its output captured."""
    env = {**os.environ, "TI_SKIP_VERSION_CHECK": "ON"}
    return subprocess.run(
        [sys.executable, str(ROOT / "main.py"), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def solvers():
    """The registered pressure solvers' names: what a test of every solver runs over."""
    from taichi_sph import registry

    return registry.PRESSURE_SOLVERS.names()


@pytest.fixture(scope="session")
def ti_cpu():
    from taichi_sph.config import runtime

    runtime.init("cpu")
    import taichi as ti

    return ti


def serial_and_parallel_states(monkeypatch, build, steps):
    """The states after `steps` steps of `build()` forced onto the serial batch path, then
    onto the parallel launches: (serial, parallel, the parallel run's Simulation)."""
    from taichi_sph.core import stepper

    states = []
    for capacity in (10**9, 0):
        monkeypatch.setattr(stepper, "SERIAL_CAPACITY", capacity)
        sim = build()
        assert sim.stepper.serial == (capacity > 0)
        sim.step(steps)
        states.append(sim.state())
    return states[0], states[1], sim
