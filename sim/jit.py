"""The compiler of the 1 kHz inner loop: numba's njit (a required dependency of the simulator).

The stabilizer loop runs every drone through its controller, mixer and rigid body at 1 kHz; at
a few drones the per-call overhead of numpy would dominate, so that loop is compiled. cache=True
keeps start-up short after the first run (the first compile takes a minute or two); fastmath is
off so results stay bit-identical from run to run.

numba's on-disk cache checks only the caller's own source file, not the kernels it calls from
other modules nor the module constants it freezes in, so the cache directory is keyed by a hash
of every kernel module and of the modules they take constants or compiler options from (the
firmware codes in firmware_params.param_file, cfswarm.jit): editing any of them recompiles
instead of silently running stale machine code.
"""

from __future__ import annotations

from pathlib import Path

import cfswarm.jit  # before numba: it says what to do when numba is missing
import firmware_params.param_file
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

KERNEL_MODULES = (
    "jit.py", "control_stack/kernel_constants.py", "control_stack/setpoint.py", "control_stack/pid.py",
    "control_stack/controller_pid.py", "control_stack/controller_mellinger.py", "control_stack/power_distribution.py",
    "dynamics.py", "control_stack/stabilizer.py", "random_pool.py", "imu.py", "lps.py", "control_stack/estimator.py",
    "control_stack/supervisor.py", "battery.py", "control_stack/commander.py", "lockstep.py", "wire.py",
)
_HERE = Path(__file__).resolve().parent
_COMPILER = cfswarm.jit.Compiler(_HERE, [_HERE / name for name in KERNEL_MODULES] + [
    Path(cfswarm.jit.__file__), Path(firmware_params.param_file.__file__)])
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
