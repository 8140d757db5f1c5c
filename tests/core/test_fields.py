"""Field trees go back to Taichi with their owner (core/fields.py): Taichi's CPU backend holds at
most 512 SNode trees a process and crashed a test worker past them. A block's fields behave as
`ti.field(shape=...)`'s, a dropped simulation's trees are destroyed at the next reclaim while a
live one keeps stepping, and too many alive at once is one clear error, not a segfault."""

import gc
import re

import numpy as np
import pytest
from conftest import ROOT

from taichi_sph import Simulation
from taichi_sph.config.errors import TooManyFields
from taichi_sph.config.scene import Scene
from taichi_sph.core import fields

TANK = {
    "domain": {"size": [0.2, 0.2], "walls": True},
    "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.08]}],
    "params": {"particles": 160, "surface_tension": "none"},
}


def tank():
    return Simulation(Scene.from_dict(TANK), arch="cpu")


def test_a_block_makes_one_tree_laid_out_as_ti_field(ti_cpu):
    ti = ti_cpu
    before = fields.held()
    with fields.Fields() as block:
        a = block.scalar(ti.i32, (3, 4))
        v = block.vector(2, ti.f32, 5)
        with fields.Fields() as inner:  # a part's fields join the open block
            one = inner.scalar(ti.f32)
    assert fields.held() == before + 1
    assert a.shape == (3, 4) and v.shape == (5,) and one.shape == ()
    a.from_numpy(np.arange(12, dtype=np.int32).reshape(3, 4))
    one[None] = 2.5
    v.fill(1.0)
    assert a.to_numpy()[2, 3] == 11 and one[None] == 2.5 and v.to_numpy().sum() == 10.0


def test_a_block_that_raises_still_closes_its_tree(ti_cpu):
    ti = ti_cpu
    with pytest.raises(ValueError, match="inside"):
        with fields.Fields() as block:
            block.scalar(ti.f32, 4)
            raise ValueError("inside the block")
    with fields.Fields() as block:  # an open tree would stop every kernel from here on
        b = block.scalar(ti.f32, 4)
    b.fill(3.0)
    assert b.to_numpy().tolist() == [3.0] * 4


def test_a_dropped_simulation_gives_its_trees_back_and_a_live_one_steps_on(ti_cpu):
    gc.collect()
    fields.reclaim(at=0)  # what earlier tests dropped
    live = tank()
    live.step(5)
    held = fields.held()
    dropped = tank()
    dropped.step(5)
    assert fields.held() > held  # its own trees, a dozen or more
    del dropped
    gc.collect()
    fields.reclaim(at=0)
    assert fields.held() == held
    # destroying trees makes Taichi recompile every kernel: the live run's state carries on
    x = live.state()["x"].copy()
    live.step(5)
    moved = live.state()["x"]
    assert np.all(np.isfinite(moved)) and 0 < np.abs(moved - x).max() < 0.01


def test_too_many_simulations_alive_is_one_clear_error(ti_cpu, monkeypatch):
    keep = tank()
    gc.collect()
    fields.reclaim(at=0)  # what earlier tests dropped
    monkeypatch.setattr(fields, "RECLAIM_AT", 0)
    monkeypatch.setattr(fields, "REFUSE_AT", fields.held())  # as if Taichi's trees were all held
    with pytest.raises(TooManyFields, match=r"at most 512 field trees .* still alive hold \d+"):
        tank()
    assert keep.state()["x"].shape[0] == keep.particle_count


def test_no_field_is_made_outside_a_fields_block():
    """`ti.field(...)` and its kin put a field in a tree Taichi never frees: the package makes
    every field through core/fields.py."""
    made = re.compile(r"\bti\.(?:Vector\.|Matrix\.|Struct\.)?field\(")
    found = [
        f"{path.relative_to(ROOT)}:{number}"
        for path in sorted((ROOT / "taichi_sph").rglob("*.py"))
        if path.name != "fields.py"
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if made.search(line)
    ]
    assert found == []
