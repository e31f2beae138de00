"""Many arrays as one argument of a compiled kernel: :class:`ArrayTable` and the views a kernel
takes of its rows (:func:`vec`, :func:`mat`, :func:`ten`, :func:`idx`, :func:`flags`, :func:`mask`).

Why. numba unboxes each array argument of a call from Python: it reads the array object and its
shape and strides and allocates a MemInfo for it. Hot that is about 0.05 us an array, but in the
1 kHz loop, where the plant's step has pushed those objects out of the cache, 0.15-0.25 us (59
more array arguments to a call a tick cost a standing simulation 9-14 us a tick, in one process
against the same diagram without them). The controller's kernels took 30-60 arrays each, most of
them the same buffers every tick. A table of those buffers' addresses and shapes is one array
argument, and the views a kernel takes of its rows cost a few instructions each, with no MemInfo
(60 views: 0.23 us hot, against 3.2 us for 60 array arguments).

Safety. The table holds references to its arrays, so the addresses stay valid as long as the
table lives; it accepts only C-contiguous float64, int64 and bool arrays of up to 3 dimensions
(their memory is then exactly what the views assume). A kernel may write into any row, as it may
into an array argument; pass read-only arrays only where the kernel only reads.
"""

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

import dcm_drake._numba  # noqa: F401 (numba's cache directory, set before the kernels below are declared)

#: The numba type of an :attr:`ArrayTable.rows` argument.
TABLE = types.Array(types.int64, 2, "C", readonly=True)

_DTYPES = (np.dtype(np.float64), np.dtype(np.int64), np.dtype(np.bool_))


class ArrayTable:
    """The addresses and shapes of ``arrays``, one row ``[address, n0, n1, n2]`` each (``rows``, the
    kernel's argument), and the arrays themselves (``arrays``: kept alive with the table).

    Raises ValueError naming the position of an array that is not a C-contiguous float64, int64 or
    bool array of at most 3 dimensions.
    """

    def __init__(self, arrays):
        self.arrays = tuple(arrays)
        rows = np.zeros((len(self.arrays), 4), dtype=np.int64)
        for k, array in enumerate(self.arrays):
            if not (isinstance(array, np.ndarray) and array.dtype in _DTYPES and array.ndim <= 3
                    and array.flags.c_contiguous):
                raise ValueError(f"array {k} of the table is not a C-contiguous float64, int64 or bool array "
                                 f"of at most 3 dimensions: {type(array).__name__} "
                                 f"{getattr(array, 'dtype', '')} {getattr(array, 'shape', '')}")
            rows[k, 0] = array.ctypes.data
            rows[k, 1:1 + array.ndim] = array.shape
        rows.setflags(write=False)
        self.rows = rows

    def __reduce__(self):
        # A copy (copy, deepcopy, pickle) is built again from its arrays: a deep copy's or an
        # unpickled table's rows then hold the addresses of its own arrays, not this table's.
        return ArrayTable, (self.arrays,)

    def holds(self, arrays) -> bool:
        """True if ``arrays`` are this table's arrays, object for object (then ``rows`` views them)."""
        return len(arrays) == len(self.arrays) and all(a is b for a, b in zip(arrays, self.arrays))


def _pointer_to(numba_type):
    """An intrinsic: an int64 address as a pointer to ``numba_type`` (what ``numba.carray`` views)."""

    @intrinsic
    def pointer(typingctx, address):
        signature = types.CPointer(numba_type)(types.int64)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], ir.PointerType(context.get_data_type(numba_type)))

        return signature, codegen

    return pointer


_float_pointer, _int_pointer, _bool_pointer = (_pointer_to(t) for t in (types.float64, types.int64, types.boolean))


@numba.njit(cache=True)
def vec(table, k):
    """Row ``k`` of ``table`` as a float64 vector."""
    return numba.carray(_float_pointer(table[k, 0]), (table[k, 1],))


@numba.njit(cache=True)
def mat(table, k):
    """Row ``k`` of ``table`` as a float64 matrix."""
    return numba.carray(_float_pointer(table[k, 0]), (table[k, 1], table[k, 2]))


@numba.njit(cache=True)
def ten(table, k):
    """Row ``k`` of ``table`` as a float64 array of 3 dimensions."""
    return numba.carray(_float_pointer(table[k, 0]), (table[k, 1], table[k, 2], table[k, 3]))


@numba.njit(cache=True)
def idx(table, k):
    """Row ``k`` of ``table`` as an int64 vector."""
    return numba.carray(_int_pointer(table[k, 0]), (table[k, 1],))


@numba.njit(cache=True)
def flags(table, k):
    """Row ``k`` of ``table`` as a bool vector."""
    return numba.carray(_bool_pointer(table[k, 0]), (table[k, 1],))


@numba.njit(cache=True)
def mask(table, k):
    """Row ``k`` of ``table`` as a bool matrix."""
    return numba.carray(_bool_pointer(table[k, 0]), (table[k, 1], table[k, 2]))
