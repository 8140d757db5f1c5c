"""Fields read and written from Python in one launch a call (core/host.py) hold what
Taichi's own accessors would: every element in place, every value exact in its type (an
int32 past float32's 2^24, a float32 to its last bit), the last write to an element kept, and
a shape that does not fit refused with a message rather than written in part."""

import numpy as np
import pytest

from taichi_sph.core import host
from taichi_sph.core.coefficients import Coefficients
from taichi_sph.core.fields import Fields


@pytest.fixture
def some_fields(ti_cpu):
    ti = ti_cpu
    with Fields() as f:
        made = {
            "scalar": f.scalar(ti.f32),
            "count": f.scalar(ti.i32),
            "point": f.vector(2, ti.f32),
            "line": f.scalar(ti.f32, 5),
            "ids": f.scalar(ti.i32, 4),
            "points": f.vector(2, ti.f32, 3),
            "keys": f.vector(4, ti.f32, (2, 3)),
            "grid": f.scalar(ti.i32, (2, 3)),
        }
    return made


def test_writes_put_each_value_in_its_element_exactly(some_fields):
    f = some_fields
    third = np.float32(1.0) / np.float32(3.0)
    with host.Writes() as w:
        w[f["scalar"]] = third
        w[f["count"]] = 7
        w[f["point"]] = (1.5, -2.0)
        w[f["line"], 3] = 0.1
        w[f["ids"], 2] = 16_777_217  # 2^24 + 1: no float32 holds it
        w[f["points"], 1] = (3.5, -1.0)
        w[f["keys"], 1, 2] = (1.0, 2.0, 3.0, 4.0)
        w[f["grid"], (1, 1)] = 9
    assert f["scalar"][None] == third  # to the last bit
    assert f["count"][None] == 7
    assert tuple(f["point"][None]) == (1.5, -2.0)
    np.testing.assert_array_equal(f["line"].to_numpy(), np.float32([0, 0, 0, 0.1, 0]))
    np.testing.assert_array_equal(f["ids"].to_numpy(), [0, 0, 16_777_217, 0])
    np.testing.assert_array_equal(f["points"].to_numpy()[1], [3.5, -1.0])
    np.testing.assert_array_equal(f["keys"].to_numpy()[1, 2], [1, 2, 3, 4])
    assert f["keys"].to_numpy().sum() == 10.0  # nothing else written
    assert f["grid"].to_numpy()[1, 1] == 9 and f["grid"].to_numpy().sum() == 9


def test_an_element_written_twice_keeps_the_last_value(some_fields):
    f = some_fields
    with host.Writes() as w:
        w[f["line"], 2] = 1.0
        w[f["scalar"]] = 5.0
        w[f["line"], 2] = 4.0
        w[f["scalar"]] = 6.0
    assert f["line"][2] == 4.0 and f["scalar"][None] == 6.0


def test_a_block_that_raises_writes_nothing(some_fields):
    f = some_fields
    with pytest.raises(RuntimeError), host.Writes() as w:
        w[f["count"]] = 3
        raise RuntimeError("stop")
    assert f["count"][None] == 0


def test_fill_load_and_read_move_whole_fields(some_fields):
    f = some_fields
    host.fill(2.0, f["scalar"], f["line"], f["points"], f["ids"], f["keys"])
    assert f["scalar"][None] == 2.0 and set(f["ids"].to_numpy()) == {2}
    np.testing.assert_array_equal(f["keys"].to_numpy(), np.full((2, 3, 4), 2.0))
    line = np.arange(5, dtype=np.float32) / np.float32(7.0)
    keys = np.arange(24, dtype=np.float32).reshape(2, 3, 4)
    grid = np.arange(6, dtype=np.int32).reshape(2, 3) + 16_777_215
    host.load((f["line"], line), (f["keys"], keys), (f["grid"], grid), (f["count"], np.array(5)))
    np.testing.assert_array_equal(f["line"].to_numpy(), line)
    np.testing.assert_array_equal(f["keys"].to_numpy(), keys)
    np.testing.assert_array_equal(f["grid"].to_numpy(), grid)
    read = host.read(f["line"], f["keys"], f["grid"], f["count"], f["point"])
    for got, want in zip(read, (line, keys, grid, np.array(5, np.int32), np.zeros(2))):
        np.testing.assert_array_equal(got, want)
    assert [a.dtype for a in read] == [np.float32, np.float32, np.int32, np.int32, np.float32]


def test_a_shape_that_does_not_fit_is_refused_before_anything_is_written(some_fields):
    f = some_fields
    with pytest.raises(ValueError, match=r"shape \(4,\) for a field of shape \(5,\)"):
        host.load((f["ids"], np.ones(4)), (f["line"], np.ones(4)))
    assert f["ids"].to_numpy().sum() == 0
    with pytest.raises(ValueError, match="3 values for a field of 2"):
        host.Writes()[f["points"], 0] = (1.0, 2.0, 3.0)
    with pytest.raises(IndexError, match="1 indices for a field of shape"):
        host.Writes()[f["keys"], 0] = (1.0, 2.0, 3.0, 4.0)


def test_coefficients_are_set_and_read_by_name(ti_cpu):
    with Fields():
        c = Coefficients("stiffness", "sound_speed")
    c.set(stiffness=1.25e5, sound_speed=12.5)
    assert c.values() == {"stiffness": 1.25e5, "sound_speed": 12.5}
    with pytest.raises(KeyError, match="no coefficient gravity here: stiffness, sound_speed"):
        c.set(gravity=9.81)
    c.zero()
    assert c.values() == {"stiffness": 0.0, "sound_speed": 0.0}
