"""The compiler of the 1 kHz inner loop: numba's njit (a required dependency of the simulator).

The stabilizer loop runs every drone through its controller, mixer and rigid body at 1 kHz; at
a few drones the per-call overhead of numpy would dominate, so that loop is compiled. cache=True
keeps start-up short after the first run (the first compile takes a minute or two); fastmath is
off so results stay bit-identical from run to run.

numba's on-disk cache checks only the caller's own source file, not the kernels it calls from
other modules nor the module constants it freezes in, so the cache directory is keyed by a hash
of every module of sim (control_stack and the other subpackages included), of firmware_params
(the firmware codes and constants the kernels freeze in), of cfswarm.jit (the compiler options)
and of cfswarm.setpoint_wire (the wire's quantiser the radio inlines): editing or adding any of
them recompiles instead of silently running stale machine code.
"""

from __future__ import annotations

from pathlib import Path

import cfswarm.jit  # before numba: it says what to do when numba is missing
import firmware_params
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_HERE = Path(__file__).resolve().parent
_COMPILER = cfswarm.jit.Compiler(_HERE, [Path(firmware_params.__file__).resolve().parent, Path(cfswarm.jit.__file__),
                                         Path(cfswarm.jit.__file__).with_name("setpoint_wire.py")])
kernel = _COMPILER.kernel  # the project's one set of compiler options, cached under sim's own directory
inlined_kernel = _COMPILER.inlined_kernel


@intrinsic
def borrowed(typingctx, array):
    """The same array without its reference count, for the arguments of a kernel's hot loops.

    numba counts references to an array with atomic increments and decrements each time it is
    handed to an inlined helper; in the 1 kHz loop those cost more than the arithmetic. A
    borrowed view skips them, so it must not outlive the array it views: use it only on a
    kernel's own arguments, which its Python caller holds for the whole call.
    """

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        view.meminfo = context.get_constant_null(types.MemInfoPointer(types.voidptr))
        view.parent = context.get_constant_null(types.pyobject)
        return view._getvalue()

    return array(array), codegen


@intrinsic
def atomic_load(typingctx, array, index):
    """array[index] of an int64 array, read atomically (sequentially consistent): another thread may write it."""

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        pointer = cgutils.get_item_pointer(context, builder, signature.args[0], view, [args[1]])
        return builder.load_atomic(pointer, "seq_cst", 8)

    return types.int64(array, index), codegen


@intrinsic
def atomic_store(typingctx, array, index, value):
    """array[index] := value in an int64 array, atomically (sequentially consistent): another thread may read it."""

    def codegen(context, builder, signature, args):
        view = context.make_array(signature.args[0])(context, builder, value=args[0])
        pointer = cgutils.get_item_pointer(context, builder, signature.args[0], view, [args[1]])
        builder.store_atomic(context.cast(builder, args[2], signature.args[2], types.int64), pointer, "seq_cst", 8)
        return context.get_dummy_value()

    return types.void(array, index, value), codegen
