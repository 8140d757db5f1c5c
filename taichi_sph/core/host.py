"""Fields read and written from Python, a call site's values in one launch.

In Taichi 1.7 every `field[i] = value`, `field[i]`, `field.fill`, `field.from_numpy` and
`field.to_numpy` made from Python compiles a small kernel of its own, per field: 20-60 ms
each on an empty kernel cache, 2-15 ms each from the cache (where LLVM compiles it again from
its IR). A simulation's set-up made about 70 of them: 4.2 s of the 11.7 s of a cold
`python main.py --headless --duration 0.034 --out f.png` and 1.0 s of its warm 3.5-4 s
(measured with a wrapper timing each call; docs/limits.md, Cold start). Here the fields of
one call go to one kernel, compiled once for the tuple of fields it names (a template
argument) and run serially as one task; the values travel in two arrays, float32 for float
fields and int32 for integer ones (the elements' indices in a third), so every value arrives
exactly as numpy's astype would make it (no float64, which Metal lacks; no field here is
64-bit).

    with Writes() as w:
        w[self.mass, k] = g.mass           # element k of a 1-D field
        w[self.speed_bound] = bound        # a 0-D field
        w[self.pivot, k] = (0.3, 0.05)     # a vector field's element
    fill(0.0, self.angle, self.omega)      # every element of each field
    load((self.x, positions), (self.group, owner))  # whole fields from arrays
    angle, offset = read(self.angle, self.offset)   # whole fields as arrays
"""

import functools

import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type
from taichi.types.primitive_types import integer_types


class Writes:
    """Values to write into elements of fields, sent in one launch when the block ends (or
    by `send`). The key is `field` (a 0-D field) or `field, i` (`field, i, j`, ...); the
    value a number, or the sequence of a vector's components. An element written twice keeps
    the last value."""

    def __init__(self):
        self._writes = {}  # field: ([index tuples], [their components]), in the order first set

    def __setitem__(self, key, value):
        field, *index = key if isinstance(key, tuple) else (key,)
        if len(index) == 1 and isinstance(index[0], tuple):
            index = index[0]
        if len(index) != len(field.shape):
            raise IndexError(f"{len(index)} indices for a field of shape {tuple(field.shape)}")
        components = (value,) if isinstance(value, (int, float)) else np.ravel(value).tolist()
        if len(components) != _width(field):
            raise ValueError(f"{len(components)} values for a field of {_width(field)} a point")
        indices, values = self._writes.setdefault(field, ([], []))
        indices.append(tuple(int(i) for i in index))
        values.extend(components)

    def send(self):
        """Write what has been set so far (one kernel launch) and start afresh."""
        if self._writes:
            targets, floats, ints, places = [], [], [], []
            for field, (indices, components) in self._writes.items():
                kept = ints if _is_integer(field) else floats
                targets.append((field, len(indices), len(kept), len(places)))
                kept.extend(components)
                places.extend(i for index in indices for i in index)
            arrays = ((floats, np.float32), (ints, np.int32), (places, np.int32))
            _write(tuple(targets), *(np.array(a or [0], dtype) for a, dtype in arrays))
        self._writes = {}

    def __enter__(self):
        return self

    def __exit__(self, kind, *_):
        if kind is None:
            self.send()
        return False


def fill(value, *fields):
    """Every element (and component) of each field set to `value`."""
    if fields:
        _fill(tuple(fields), float(value), int(value))


def load(*pairs):
    """(field, array) pairs: each field's elements from an array of its shape (a vector
    field's shape and its components), as `field.from_numpy` would."""
    targets, values = [], _Values()
    for field, array in pairs:
        array = np.asarray(array)
        if array.shape != _array_shape(field):
            shape = _array_shape(field)
            raise ValueError(f"an array of shape {array.shape} for a field of shape {shape}")
        targets.append((field, values.add(field, array.ravel())))
    if targets:
        _transfer(tuple(targets), *values.arrays(), True)


def read(*fields):
    """Each field as a numpy array of its own type (float32, int32), as `to_numpy` gives."""
    if not fields:
        return []
    sources, sizes, parts = _read_plan(fields)
    floats, ints = np.zeros(sizes[0], np.float32), np.zeros(sizes[1], np.int32)
    _transfer(sources, floats, ints, False)
    return [
        (ints if integer else floats)[at : at + size].reshape(shape).astype(dtype)
        for integer, at, size, shape, dtype in parts
    ]


@functools.lru_cache(maxsize=1024)
def _read_plan(fields):
    """What `read` launches for these fields, made once (status() and bodies() read every
    frame): the kernel's sources, the two arrays' sizes, and each field's slice of them."""
    layout, parts = _Values(), []
    for field in fields:
        shape, integer = _array_shape(field), _is_integer(field)
        size = int(np.prod(shape))
        parts.append((integer, layout.add(field, np.zeros(size)), size, shape,
                      to_numpy_type(field.dtype)))  # fmt: skip
    sizes = tuple(max(1, sum(len(a) for a in kept)) for kept in (layout.floats, layout.ints))
    sources = tuple((field, part[1]) for field, part in zip(fields, parts))
    return sources, sizes, tuple(parts)


class _Values:
    """The values of a launch, float fields' in a float32 array and integer fields' in an
    int32 one; `add` returns where a field's values start in its array."""

    def __init__(self):
        self.floats, self.ints = [], []

    def add(self, field, components):
        kept = self.ints if _is_integer(field) else self.floats
        kept.append(np.asarray(components, np.int32 if kept is self.ints else np.float32))
        return sum(len(a) for a in kept) - len(components)

    def arrays(self):
        return tuple(
            np.concatenate(kept) if kept else np.zeros(1, dtype)
            for kept, dtype in ((self.floats, np.float32), (self.ints, np.int32))
        )


def _is_vector(field):
    return isinstance(field, ti.MatrixField)


@functools.lru_cache(maxsize=4096)
def _is_integer(field):
    return field.dtype in integer_types


def _width(field):
    return field.n * field.m if _is_vector(field) else 1


def _array_shape(field):
    return tuple(field.shape) + ((field.n,) if _is_vector(field) else ())


def _strides(field):
    """Element `index` is the field's sum(index[d] * strides[d])-th, in order."""
    out, step = [], 1
    for size in reversed(tuple(field.shape)):
        out.append(step)
        step *= size
    return tuple(reversed(out))


def _layout(field):
    """What a kernel needs to know of a field, ahead of time: its rank, strides, components
    (0 for a scalar field) and whether it holds integers."""
    components = field.n if _is_vector(field) else 0
    return len(field.shape), _strides(field), components, _is_integer(field)


# Each kernel runs its loops serially in one task: a kernel's cost to load from Taichi's cache
# grows with its tasks (about 10 ms each), and set-up moves little data. The fields' loops run
# over ti.ndrange, as a struct-for (ti.grouped(field)) cannot nest in the serial loop.


@ti.kernel
def _write(
    targets: ti.template(),
    floats: ti.types.ndarray(),
    ints: ti.types.ndarray(),
    places: ti.types.ndarray(),
):
    """targets: (field, count, where its values start, where its indices start) each."""
    ti.loop_config(serialize=True)
    for _ in range(1):
        for k in ti.static(range(len(targets))):
            field, count, at, place = ti.static(targets[k])
            rank, components, integer = ti.static(_layout(field)[:1] + _layout(field)[2:])
            flat, dtype = ti.static((ints, ti.i32) if integer else (floats, ti.f32))
            width = ti.static(max(components, 1))
            for j in range(count):  # a loop, not unrolled: a call may write hundreds
                if ti.static(rank == 0):
                    _move(field, None, flat, dtype, at + j * width, True)
                else:
                    index = ti.Vector(
                        [places[place + j * rank + d] for d in ti.static(range(rank))]
                    )
                    _move(field, index, flat, dtype, at + j * width, True)


@ti.kernel
def _fill(fields: ti.template(), as_float: ti.f32, as_int: ti.i32):
    ti.loop_config(serialize=True)
    for _ in range(1):
        for k in ti.static(range(len(fields))):
            field = ti.static(fields[k])
            rank, components, integer = ti.static(_layout(field)[:1] + _layout(field)[2:])
            value = ti.cast(as_int if ti.static(integer) else as_float, field.dtype)
            if ti.static(rank == 0):
                if ti.static(components):
                    field[None] = ti.Vector([value] * components, field.dtype)
                else:
                    field[None] = value
            else:
                for index in ti.grouped(ti.ndrange(*field.shape)):
                    if ti.static(components):
                        field[index] = ti.Vector([value] * components, field.dtype)
                    else:
                        field[index] = value


@ti.kernel
def _transfer(
    targets: ti.template(),
    floats: ti.types.ndarray(),
    ints: ti.types.ndarray(),
    into_fields: ti.template(),
):
    """Whole fields from the arrays (`load`, into_fields True) or into them (`read`): each
    target is (field, where its values start in its type's array), elements in order."""
    ti.loop_config(serialize=True)
    for _ in range(1):
        for k in ti.static(range(len(targets))):
            field, at = ti.static(targets[k])
            rank, strides, components, integer = ti.static(_layout(field))
            flat, dtype = ti.static((ints, ti.i32) if integer else (floats, ti.f32))
            width = ti.static(max(components, 1))
            if ti.static(rank == 0):
                _move(field, None, flat, dtype, at, into_fields)
            else:
                for index in ti.grouped(ti.ndrange(*field.shape)):
                    place = at
                    for d in ti.static(range(rank)):
                        place += index[d] * strides[d] * width
                    _move(field, index, flat, dtype, place, into_fields)


@ti.func
def _move(
    field: ti.template(),
    index: ti.template(),
    flat: ti.template(),
    dtype: ti.template(),
    at,
    into_field: ti.template(),
):
    """Element `index` (None: the 0-D field's) from flat[at...] or into it, cast on the way."""
    for d in ti.static(range(_width(field))):
        if ti.static(into_field):
            if ti.static(_is_vector(field)):
                field[index][d] = ti.cast(flat[at + d], field.dtype)
            else:
                field[index] = ti.cast(flat[at], field.dtype)
        else:
            if ti.static(_is_vector(field)):
                flat[at + d] = ti.cast(field[index][d], dtype)
            else:
                flat[at] = ti.cast(field[index], dtype)
