"""Taichi fields that go back to Taichi when the simulation or picture holding them is gone.

Taichi 1.7's CPU and CUDA backends hold at most 512 SNode trees a process
(`kMaxNumSnodeTreesLlvm`, taichi/inc/constants.h) and crash past them (measured: the kernel that
first reads the 513th tree segfaults). A field made with `ti.field(shape=...)` lands in a tree
that Taichi never frees, so a process that builds simulation after simulation (a parameter
sweep, the bench, validate, a test worker, the window's scene switches) died after about a
hundred of them. Here every component declares its fields in a `Fields` block (one tree each,
placed exactly as `ti.field(shape=...)` places them), and the tree is entered in the `Ledger`
of the simulation or renderer being built (`Ledger.building`). A ledger whose owner has been
collected gives its trees back the next time a new owner starts and trees run short
(`RECLAIM_AT`), never in the middle of a run: destroying a tree makes Taichi recompile every
kernel at its next launch (`SNodeTree.destroy` clears them all), so it is done in bulk, rarely.
"""

import gc
import weakref
from contextlib import contextmanager

import taichi as ti

from ..config.errors import TooManyFields

TREE_LIMIT = 512  # kMaxNumSnodeTreesLlvm
# trees held before a new owner triggers a reclaim: room left for one more simulation (a bucket
# run holds 14), the fields Taichi and GGUI make for themselves and a margin
RECLAIM_AT = 320
REFUSE_AT = 440  # held after a reclaim: a new owner is refused rather than crash in Taichi
_state = {"live": 0}  # trees made here and not yet destroyed
_released = []  # trees whose owner is gone, destroyed at the next reclaim
_building = []  # the ledgers of the owners being built, innermost last
_open = []  # the Fields blocks open now, innermost last
_PROCESS = []  # the trees of fields declared outside any owner: kept for the process's life


class Ledger:
    """The SNode trees of one owner (a Simulation, a Renderer): given back once it is gone."""

    def __init__(self, owner):
        reclaim()
        self.trees = []
        weakref.finalize(owner, _release, self.trees)

    @contextmanager
    def building(self):
        """Fields declared inside belong to this ledger's owner (set-up and later builds)."""
        _building.append(self)
        try:
            yield self
        finally:
            _building.remove(self)


def _release(trees):
    _released.extend(trees)
    trees.clear()


def reclaim(at=None):
    """Destroy the trees of owners that are gone, once `at` (RECLAIM_AT) or more are held; a
    clear error where the owners still alive hold too many to start another."""
    if _state["live"] < (RECLAIM_AT if at is None else at):
        return
    gc.collect()  # owners in reference cycles (data-oriented objects are) die only here
    for tree in _released:
        tree.destroy()
    _state["live"] -= len(_released)
    _released.clear()
    if _state["live"] >= REFUSE_AT:
        raise TooManyFields(
            f"Taichi holds at most {TREE_LIMIT} field trees a process and the simulations and"
            f" pictures still alive hold {_state['live']}: drop the ones no longer needed"
        )


class Fields:
    """One component's fields, declared in a block and placed in one tree as it closes:

        with Fields() as fields:
            self.x = fields.vector(2, ti.f32, n)
            self.count = fields.scalar(ti.i32)

    No kernel may run and no field be read inside the block (Taichi refuses while a tree is
    open); each field gets its own dense block, as `ti.field(shape=...)` would give it. Parts
    built inside the block (a method's Coefficients) put their fields in the same tree."""

    def __enter__(self):
        # a block opened inside another (a component's parts declared in its own block)
        # adds to it: one tree for the whole
        self._outer = _open[-1] if _open else None
        self._builder = None
        _open.append(self)
        return self

    def scalar(self, dtype, shape=()):
        """A scalar field of `shape` (an int or a tuple; () for one value)."""
        return self._place(ti.field(dtype), shape)

    def vector(self, n, dtype, shape=()):
        """A field of `n`-vectors of `shape`."""
        return self._place(ti.Vector.field(n, dtype), shape)

    def _place(self, field, shape):
        if self._outer is not None:
            return self._outer._place(field, shape)
        if self._builder is None:
            self._builder = ti.FieldsBuilder()
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        if shape:
            self._builder.dense(ti.axes(*range(len(shape))), shape).place(field)
        else:
            self._builder.place(field)
        return field

    def __exit__(self, *exc):
        _open.pop()
        # closed even when the block raised: an open tree stops every kernel in the process
        if self._builder is not None:
            tree = self._builder.finalize(raise_warning=False)
            _state["live"] += 1
            (_building[-1].trees if _building else _PROCESS).append(tree)
        return False


def held():
    """How many trees this module has made and not yet destroyed."""
    return _state["live"]
