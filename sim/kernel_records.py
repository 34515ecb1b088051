"""Named records of arrays for the compiled kernels: borrowing their arrays, and calling a kernel on fixed records.

Each compiled subsystem keeps its arrays and constants in one typing.NamedTuple (numba types it
field by field and reads a field as it reads a local); kernels take a few records instead of
dozens of arrays. Two costs come with records, and this module removes both: numba counts
references to an array taken out of a record (atomic operations in the 1 kHz loop), and it
types a record argument in Python at every call (about 1 us per field, in a call made every
control tick).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
from numba import types
from numba.extending import intrinsic


def _borrow_value(context, builder, value_type, value):
    """The value with every array in it (nested records included) stripped of its reference count."""
    if isinstance(value_type, types.Array):
        view = context.make_array(value_type)(context, builder, value=value)
        view.meminfo = context.get_constant_null(types.MemInfoPointer(types.voidptr))
        view.parent = context.get_constant_null(types.pyobject)
        return view._getvalue()
    if isinstance(value_type, types.BaseTuple):
        for index, field_type in enumerate(value_type):
            field = _borrow_value(context, builder, field_type, builder.extract_value(value, index))
            value = builder.insert_value(value, field, index)
    return value


@intrinsic
def borrowed_record(typingctx, record):
    """The same record with its arrays borrowed (as sim.jit.borrowed does for one array): for a kernel's own
    record arguments, which its Python caller holds for the whole call, so fields taken out of it in hot
    loops cost no reference counting."""

    def codegen(context, builder, signature, args):
        return _borrow_value(context, builder, signature.args[0], args[0])

    return record(record), codegen


class FixedKernel:
    """A kernel called again and again with arguments of the same types: typed by numba at the first call only.

    Later calls go straight to the compiled entry point, which still converts every array (in
    machine code) but skips numba's per-call typing of each record. The caller guarantees that
    the types stay those of the first call: records that hold the same arrays, scalars of the
    same kinds.
    """

    def __init__(self, kernel: Any):
        self._kernel = kernel
        self._entry: Callable | None = None

    def __call__(self, *args: Any) -> Any:
        """The kernel's result for args."""
        if self._entry is not None:
            return self._entry(*args)
        result = self._kernel(*args)
        self._entry = self._kernel.get_overload(tuple(numba.typeof(arg) for arg in args))
        return result
